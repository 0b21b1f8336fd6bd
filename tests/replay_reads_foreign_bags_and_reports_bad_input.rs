//! TEST GOAL (issue 8 points 2 and 5; the bad-input rule): `gearbox-twin replay` reads an
//! inputs-only bag written by an independent tool (rosbags' rosbag2 writer, its own schema
//! text and CDR encoder), computes predictions, and writes them as a bag that the
//! independent readers decode to our values; a bad message inside the bag is reported with
//! its field and valid range while the replay goes on; and bad command lines (missing bag,
//! no input topic, existing output, wrong namespace, out-of-range play options) fail with a
//! message that names what is wrong and what is valid. No DDS.
//!
//! References: rosbags (PyPI, pinned in scripts/setup) writes the input bag; the input
//! limits of crates/engine/src/input/mod.rs (torque finite) decide the rejection. Tolerances: exact
//! (counts, messages).

mod bag_common;

use gearbox_twin::bag::{BagReader, BagWriter, QosProfile};
use gearbox_twin::msgs::{BearingLoads, OperatingPoint, RosMessage};
use std::path::Path;
use std::process::{Command, Output};

const T0: u64 = 1_650_000_000_000_000_000;
const MS: u64 = 1_000_000;

fn gearbox_twin(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(args)
        .arg("--cache-dir")
        .arg(env!("CARGO_TARGET_TMPDIR"))
        .output()
        .expect("runs gearbox-twin")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// 0.2 s of operating points at 100 Hz written by rosbags; the 8th has a NaN torque (JSON
/// text written by hand: Python's json reads `NaN`).
fn foreign_bag(tmp: &Path) -> std::path::PathBuf {
    let bag = tmp.join("foreign");
    let cases: Vec<String> = (0..=20u64)
        .map(|k| {
            let t = T0 + k * 10 * MS;
            let torque = if k == 7 {
                "NaN".to_string()
            } else {
                "1412.0".to_string()
            };
            format!(
                r#"{{"log_time": {t}, "value": {{"header": {{"stamp": {{"sec": {}, "nanosec": {}}}, "frame_id": ""}}, "input_speed": 169.65, "input_torque": {torque}}}}}"#,
                t / 1_000_000_000,
                t % 1_000_000_000
            )
        })
        .collect();
    let cases_file = tmp.join("cases.json");
    std::fs::write(&cases_file, format!("[{}]", cases.join(",\n"))).unwrap();
    let msg_file = bag_common::root().join(OperatingPoint::INFO.source);
    bag_common::check_bag(&[
        "write-foreign".as_ref(),
        bag.as_os_str(),
        msg_file.as_os_str(),
        cases_file.as_os_str(),
    ]);
    bag
}

#[test]
fn a_rosbags_inputs_only_bag_is_replayed_and_its_bad_message_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = foreign_bag(tmp.path());
    let out = tmp.path().join("out");
    let o = gearbox_twin(&[
        "replay".as_ref(),
        bag.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    // The namespace is found from the topic (/gearbox/operating_point).
    assert!(t.contains("namespace /gearbox"), "{t}");
    assert!(t.contains("21 operating points"), "{t}");
    assert!(t.contains("1 inputs rejected"), "{t}");
    assert!(
        t.contains("input_torque"),
        "the rejection names the field: {t}"
    );
    assert!(t.contains("NaN"), "{t}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("replay.json")).unwrap()).unwrap();
    assert_eq!(report["rejected"].as_array().unwrap().len(), 1);
    // 0.2 s of inputs: 20 windows of 10 ms.
    assert_eq!(report["windows"], 20, "{report}");
    let predictions = out.join("predictions");
    let r = BagReader::open(&predictions).unwrap();
    let loads = r
        .decode_topic::<BearingLoads>("/gearbox/bearing_loads")
        .unwrap();
    assert_eq!(loads.len(), 20);
    // The NaN never reached the model.
    assert!(
        loads
            .iter()
            .all(|(_, b)| b.planets.iter().all(|p| p.mean_magnitude.is_finite()))
    );
    // What the replay recorded of the inputs: the 21 messages as rosbags wrote them.
    let ops = r
        .decode_topic::<OperatingPoint>("/gearbox/operating_point")
        .unwrap();
    assert_eq!(ops.len(), 21);
    assert!(ops[7].1.input_torque.is_nan());
    bag_common::assert_independent_readers_agree(&predictions);
}

#[test]
fn bad_command_lines_name_what_is_wrong_and_what_is_valid() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");

    // A bag that does not exist.
    let missing = tmp.path().join("nope");
    let o = gearbox_twin(&[
        "replay".as_ref(),
        missing.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("nope"), "{}", text(&o));

    // A bag without the twin's inputs: the error lists what the bag has.
    let outputs_only = tmp.path().join("outputs_only");
    let mut w = BagWriter::create(&outputs_only).unwrap();
    let topic = w
        .add_topic::<BearingLoads>("/plant1/bearing_loads", &QosProfile::default())
        .unwrap();
    w.write(&topic, T0, &BearingLoads::default()).unwrap();
    w.finish().unwrap();
    let o = gearbox_twin(&[
        "replay".as_ref(),
        outputs_only.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("operating_point"), "{t}");
    assert!(
        t.contains("/plant1/bearing_loads"),
        "lists the bag's topics: {t}"
    );
    assert!(!out.exists(), "nothing written on a failed start");

    // A namespace the bag does not have.
    let inputs = tmp.path().join("inputs");
    let mut w = BagWriter::create(&inputs).unwrap();
    let topic = w
        .add_topic::<OperatingPoint>("/plant1/operating_point", &QosProfile::default())
        .unwrap();
    let op = OperatingPoint {
        input_speed: 169.65,
        input_torque: 1412.0,
        ..Default::default()
    };
    w.write(&topic, T0, &op).unwrap();
    w.finish().unwrap();
    let o = gearbox_twin(&[
        "replay".as_ref(),
        inputs.as_os_str(),
        "--namespace".as_ref(),
        "/plant2".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("/plant1/operating_point"), "{t}");

    // An output directory that exists is not overwritten.
    std::fs::create_dir_all(&out).unwrap();
    let o = gearbox_twin(&[
        "replay".as_ref(),
        inputs.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("--out") && t.contains("exists"), "{t}");

    // play's options are checked before any DDS participant opens.
    for (flag, value, range) in [
        ("--rate", "0", "0 < value <= 100"),
        ("--lead", "-1", "0 <= value <= 1 s"),
        ("--clock-rate", "1e9", "1 <= value <= 10000 Hz"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
            .args(["play", inputs.to_str().unwrap(), &format!("{flag}={value}")])
            .output()
            .unwrap();
        let t = text(&o);
        assert!(!o.status.success(), "{t}");
        assert!(t.contains(flag) && t.contains(range), "{flag}: {t}");
    }
    // A topic the bag does not have (checked before DDS too): the bag's topics are listed.
    let o = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(["play", inputs.to_str().unwrap(), "--topic", "/nope"])
        .output()
        .unwrap();
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(
        t.contains("/nope") && t.contains("/plant1/operating_point"),
        "{t}"
    );
}
