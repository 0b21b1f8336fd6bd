//! TEST GOAL (issue 20, item 9): a gate that judged nothing does not pass. `compare` of
//! all-NaN predictions against finite measurements used to print PASS and exit 0 with every
//! bearing "not judged"; `replay` of a bag whose every operating point is undecodable exited 0
//! with 0 windows. Both now exit 4 (EXIT_NOTHING_JUDGED, README's command table and
//! docs/compare.md) with a verdict that says NOTHING JUDGED, and exit 0 only with
//! `--allow-nothing-judged`. The control: the same finite predictions pass (exit 0, checks
//! counted), so the test can tell the two apart. Reference: the exit-code table itself.

mod compare_common;

use compare_common::*;
use gearbox_twin::bag::{BagReader, BagWriter, QosProfile};
use gearbox_twin::monitor::compare::EXIT_NOTHING_JUDGED;
use gearbox_twin::msgs::{BearingLoads, OperatingPoint};
use std::ffi::OsStr;
use std::path::Path;
use std::process::Command;

fn twin(args: &[&OsStr]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(args)
        .output()
        .expect("runs gearbox-twin");
    (
        out.status.code().expect("exited, not killed"),
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr),
    )
}

fn write_loads(dir: &Path, topic: &str, series: &[BearingLoads]) {
    let mut bag = BagWriter::create(dir).unwrap();
    let h = bag
        .add_topic::<BearingLoads>(topic, &QosProfile::default())
        .unwrap();
    for m in series {
        bag.write(&h, m.header.stamp.to_nanos() as u64, m).unwrap();
    }
    bag.finish().unwrap();
}

#[test]
fn compare_of_all_nan_predictions_exits_4_not_pass() {
    assert_eq!(EXIT_NOTHING_JUDGED, 4);
    let tmp = tempfile::tempdir().unwrap();
    let n = 100;
    let nan = |_t: f64| {
        let mut v = Values::from_planets(f64::NAN, f64::NAN, vec![f64::NAN; PLANETS]);
        v.load_sharing = Some(vec![f64::NAN; PLANETS]);
        v
    };
    let (nan_bag, fine_bag, measured_bag) = (
        tmp.path().join("nan"),
        tmp.path().join("fine"),
        tmp.path().join("measured"),
    );
    write_loads(&nan_bag, "/gearbox/bearing_loads", &predicted(n, nan));
    write_loads(&fine_bag, "/gearbox/bearing_loads", &predicted(n, nominal));
    write_loads(
        &measured_bag,
        "/gearbox/measured/bearing_loads",
        &measured(n, nominal),
    );

    // Control: finite predictions equal to the measurements pass, with checks counted.
    let (code, text) = twin(&[
        "compare".as_ref(),
        fine_bag.as_os_str(),
        measured_bag.as_os_str(),
    ]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("verdict: PASS"), "{text}");

    let out = tmp.path().join("report");
    let (code, text) = twin(&[
        "compare".as_ref(),
        nan_bag.as_os_str(),
        measured_bag.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_eq!(code, 4, "{text}");
    assert!(text.contains("verdict: NOTHING JUDGED"), "{text}");
    assert!(!text.contains("PASS"), "{text}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["verdict"]["passed"], false, "{report}");
    assert_eq!(report["verdict"]["judged"], 0, "{report}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("NOTHING JUDGED"), "{md}");

    // Asked otherwise: exit 0, and the verdict still says what happened.
    let (code, text) = twin(&[
        "compare".as_ref(),
        nan_bag.as_os_str(),
        measured_bag.as_os_str(),
        "--allow-nothing-judged".as_ref(),
    ]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("verdict: NOTHING JUDGED"), "{text}");
}

#[test]
fn replay_of_a_bag_of_undecodable_inputs_exits_4() {
    let tmp = tempfile::tempdir().unwrap();
    // A bag of our OperatingPoint topic whose every message is 3 bytes of garbage (a CDR
    // header and nothing): each is undecodable, so no operating point reaches the engine.
    let good = tmp.path().join("good");
    let mut w = BagWriter::create(&good).unwrap();
    let op = w
        .add_topic::<OperatingPoint>("/gearbox/operating_point", &QosProfile::default())
        .unwrap();
    w.write(&op, 1_700_000_000_000_000_000, &OperatingPoint::default())
        .unwrap();
    w.finish().unwrap();
    let info = BagReader::open(&good).unwrap().topics()[0].info.clone();
    let bad = tmp.path().join("bad");
    let mut w = BagWriter::create(&bad).unwrap();
    let raw = w
        .add_raw_topic(
            &info.name,
            &info.type_name,
            &info.schema_encoding,
            &info.schema,
            &info.offered_qos_profiles,
        )
        .unwrap();
    for k in 0..50u64 {
        let t = 1_700_000_000_000_000_000 + k * 10_000_000;
        w.write_raw(&raw, t, t, &[0, 1, 0]).unwrap();
    }
    w.finish().unwrap();

    let cache = env!("CARGO_TARGET_TMPDIR");
    let run = |out: &Path, allow: bool| {
        let mut args: Vec<&OsStr> = vec![
            "replay".as_ref(),
            bad.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
            "--cache-dir".as_ref(),
            cache.as_ref(),
        ];
        if allow {
            args.push("--allow-nothing-judged".as_ref());
        }
        twin(&args)
    };
    let (code, text) = run(&tmp.path().join("out1"), false);
    assert_eq!(code, 4, "{text}");
    assert!(text.contains("computed no window"), "{text}");
    assert!(text.contains("50 inputs rejected"), "{text}");
    let (code, text) = run(&tmp.path().join("out2"), true);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("computed no window"), "{text}");
}
