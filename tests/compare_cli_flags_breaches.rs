//! TEST GOAL: `gearbox-twin compare PREDICTED MEASURED` finds the topics, writes report.md,
//! report.json and the overlay plots, and exits 3 when a threshold is breached, 0 within the
//! thresholds, 1 for input it cannot compare (naming the topic and the candidates) and 2 for
//! usage errors (docs/compare.md).
//!
//! Reference: two bags written with BagWriter, the measured one with planet 1 10 % high, so
//! its normalised RMSE is 0.1·rms(p)/(1.1·mean(p)) ≈ 0.091: above the default 0.05, below 0.1.

mod compare_common;

use compare_common::*;
use gearbox_twin::bag::{BagWriter, QosProfile};
use gearbox_twin::msgs::{BearingLoads, OperatingPoint};
use serde_json::Value;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

fn twin(args: &[&OsStr]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .arg("compare")
        .args(args)
        .output()
        .expect("runs gearbox-twin");
    Run {
        code: out.status.code().expect("exited, not killed"),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A bag with `BearingLoads` series on the given topics.
fn write_bag(dir: &Path, topics: &[(&str, &[BearingLoads])]) {
    let mut bag = BagWriter::create(dir).unwrap();
    let handles: Vec<_> = topics
        .iter()
        .map(|(name, _)| {
            bag.add_topic::<BearingLoads>(name, &QosProfile::default())
                .unwrap()
        })
        .collect();
    for (h, (_, series)) in handles.iter().zip(topics) {
        for m in series.iter() {
            bag.write(h, m.header.stamp.to_nanos() as u64, m).unwrap();
        }
    }
    bag.finish().unwrap();
}

fn planet1_high(t: f64) -> Values {
    let mut v = nominal(t);
    v.planets[0] *= 1.1;
    let sum: f64 = v.planets.iter().sum();
    v.load_sharing = Some(v.planets.iter().map(|p| p / sum).collect());
    v
}

struct Bags {
    _tmp: tempfile::TempDir,
    root: PathBuf,
    predicted: PathBuf,
    measured: PathBuf,
}

fn bags() -> Bags {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().to_path_buf();
    let n = 200;
    let (predicted, measured) = (root.join("predicted"), root.join("measured"));
    write_bag(
        &predicted,
        &[(
            "/gearbox/bearing_loads",
            &compare_common::predicted(n, nominal),
        )],
    );
    write_bag(
        &measured,
        &[(
            "/gearbox/measured/bearing_loads",
            &compare_common::measured(n, planet1_high),
        )],
    );
    Bags {
        _tmp: tmp,
        root,
        predicted,
        measured,
    }
}

#[test]
fn a_breached_threshold_exits_3_and_writes_the_reports_naming_the_bearing() {
    let b = bags();
    let out = b.root.join("report");
    let r = twin(&[
        b.predicted.as_os_str(),
        b.measured.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_eq!(r.code, 3, "stdout:\n{}\nstderr:\n{}", r.stdout, r.stderr);
    assert!(
        r.stdout.contains("verdict: FAIL, 1 threshold breached"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout
            .contains("planet 1 bearing: normalized_rmse = 0.09"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("topic /gearbox/bearing_loads"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("topic /gearbox/measured/bearing_loads"),
        "{}",
        r.stdout
    );
    for f in [
        "report.md",
        "report.json",
        "bearing_loads.svg",
        "bearing_loads.png",
        "residuals.svg",
        "residuals.png",
        "load_sharing.svg",
        "load_sharing.png",
    ] {
        let path = out.join(f);
        let len = std::fs::metadata(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .len();
        assert!(len > 200, "{f} has {len} bytes");
    }
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["verdict"]["passed"], false);
    let breaches = json["verdict"]["breaches"].as_array().unwrap();
    assert_eq!(breaches.len(), 1, "{breaches:?}");
    assert_eq!(breaches[0]["bearing"], "planet_1");
    assert_eq!(breaches[0]["metric"], "normalized_rmse");
    assert_eq!(breaches[0]["limit"], 0.05);
    let value = breaches[0]["value"].as_f64().unwrap();
    assert!(value > 0.09 && value < 0.091, "{value}");
    let bearings = json["comparison"]["bearings"].as_array().unwrap();
    let ids: Vec<&str> = bearings.iter().map(|b| b["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "sun",
            "carrier",
            "planet_1",
            "planet_2",
            "planet_3",
            "planet_4",
            "load_sharing_1",
            "load_sharing_2",
            "load_sharing_3",
            "load_sharing_4"
        ]
    );
    assert_eq!(json["comparison"]["aligned_samples"], 200);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("Verdict: **FAIL**"), "{md}");
    assert!(md.contains("| planet 1 bearing [N] | 200 |"), "{md}");
    assert!(md.contains("**BREACH**"), "{md}");
    assert!(
        md.contains(
            "![Mean bearing load, predicted and measured, against time](bearing_loads.png)"
        ),
        "{md}"
    );
    let svg = std::fs::read_to_string(out.join("bearing_loads.svg")).unwrap();
    assert!(
        svg.contains("Planet 1 bearing") && svg.contains("measured"),
        "plot titles and legend"
    );
}

#[test]
fn within_the_thresholds_exits_0_and_flags_and_files_set_them() {
    let b = bags();
    let within = twin(&[
        b.predicted.as_os_str(),
        b.measured.as_os_str(),
        "--max-nrmse".as_ref(),
        "0.1".as_ref(),
    ]);
    assert_eq!(within.code, 0, "{}\n{}", within.stdout, within.stderr);
    assert!(within.stdout.contains("verdict: PASS"), "{}", within.stdout);
    // Without --out nothing is written.
    assert_eq!(std::fs::read_dir(&b.root).unwrap().count(), 2);

    let file = b.root.join("thresholds.yaml");
    std::fs::write(&file, "planet_nrmse: 0.1\nload_sharing_rmse: 0.03\n").unwrap();
    let args = |extra: &[&str]| {
        let mut v: Vec<&OsStr> = vec![
            b.predicted.as_os_str(),
            b.measured.as_os_str(),
            "--thresholds".as_ref(),
            file.as_os_str(),
        ];
        v.extend(extra.iter().map(OsStr::new));
        twin(&v)
    };
    let r = args(&[]);
    assert_eq!(r.code, 0, "{}\n{}", r.stdout, r.stderr);
    // A flag overrides the file.
    let r = args(&["--max-planet-nrmse", "0.08"]);
    assert_eq!(r.code, 3, "{}\n{}", r.stdout, r.stderr);
    // Load sharing of planet 1: 3300 / 12300 against 1/4, RMSE ≈ 0.018 < 0.02, > 0.01.
    let r = args(&["--max-ls-rmse", "0.01"]);
    assert_eq!(r.code, 3, "{}\n{}", r.stdout, r.stderr);
    assert!(
        r.stdout.contains("planet 1 load sharing: rmse = 0.018"),
        "{}",
        r.stdout
    );
}

#[test]
fn one_bag_with_both_topics_is_compared_with_itself() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("both");
    let p = compare_common::predicted(100, nominal);
    let m = compare_common::measured(100, nominal);
    write_bag(
        &bag,
        &[
            ("/plant1/bearing_loads", &p),
            ("/plant1/measured/bearing_loads", &m),
        ],
    );
    let r = twin(&[bag.as_os_str(), bag.as_os_str()]);
    assert_eq!(r.code, 0, "{}\n{}", r.stdout, r.stderr);
    assert!(
        r.stdout.contains("topic /plant1/measured/bearing_loads"),
        "{}",
        r.stdout
    );
    let r = twin(&[
        bag.as_os_str(),
        bag.as_os_str(),
        "--namespace".as_ref(),
        "plant1".as_ref(),
    ]);
    assert_eq!(r.code, 0, "{}\n{}", r.stdout, r.stderr);

    // Two measured topics: the one in the predicted topic's namespace is taken.
    let three = tmp.path().join("three");
    let high = compare_common::measured(100, planet1_high);
    write_bag(
        &three,
        &[
            ("/a/measured/bearing_loads", &high),
            ("/b/bearing_loads", &p),
            ("/b/measured/bearing_loads", &m),
        ],
    );
    let r = twin(&[three.as_os_str(), three.as_os_str()]);
    assert_eq!(r.code, 0, "{}\n{}", r.stdout, r.stderr);
    assert!(
        r.stdout.contains("topic /b/measured/bearing_loads"),
        "{}",
        r.stdout
    );
    let r = twin(&[
        three.as_os_str(),
        three.as_os_str(),
        "--measured-topic".as_ref(),
        "/a/measured/bearing_loads".as_ref(),
    ]);
    assert_eq!(r.code, 3, "{}\n{}", r.stdout, r.stderr);
}

#[test]
fn a_missing_or_ambiguous_topic_exits_1_naming_it_and_the_candidates() {
    let b = bags();
    let r = twin(&[
        b.predicted.as_os_str(),
        b.measured.as_os_str(),
        "--measured-topic".as_ref(),
        "/gearbox/sensor/loads".as_ref(),
    ]);
    assert_eq!(r.code, 1, "{}\n{}", r.stdout, r.stderr);
    assert!(
        r.stderr.contains("no topic /gearbox/sensor/loads (measured)")
            && r.stderr.contains(
                "the bag's gearbox_twin_msgs/msg/BearingLoads topics: /gearbox/measured/bearing_loads"
            ),
        "{}",
        r.stderr
    );
    let r = twin(&[
        b.predicted.as_os_str(),
        b.measured.as_os_str(),
        "--namespace".as_ref(),
        "/plant2".as_ref(),
    ]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("no topic /plant2/bearing_loads (predicted)")
            && r.stderr.contains("topics: /gearbox/bearing_loads"),
        "{}",
        r.stderr
    );
    // The measured bag given as predicted: no predicted topic, only a measured one.
    let r = twin(&[b.measured.as_os_str(), b.measured.as_os_str()]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("no predicted topic")
            && r.stderr.contains("/gearbox/measured/bearing_loads")
            && r.stderr.contains("--predicted-topic"),
        "{}",
        r.stderr
    );

    let tmp = tempfile::tempdir().unwrap();
    let two = tmp.path().join("two");
    let p = compare_common::predicted(20, nominal);
    write_bag(&two, &[("/a/bearing_loads", &p), ("/b/bearing_loads", &p)]);
    let r = twin(&[two.as_os_str(), b.measured.as_os_str()]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains(
            "the predicted topic is ambiguous: candidates /a/bearing_loads, /b/bearing_loads"
        ),
        "{}",
        r.stderr
    );
    let r = twin(&[
        two.as_os_str(),
        b.measured.as_os_str(),
        "--predicted-topic".as_ref(),
        "/b/bearing_loads".as_ref(),
    ]);
    assert_eq!(
        r.code, 3,
        "an explicit topic resolves it: {}\n{}",
        r.stdout, r.stderr
    );
}

#[test]
fn a_wrong_type_or_unreadable_bag_exits_1_and_bad_flags_exit_2() {
    let b = bags();
    let tmp = tempfile::tempdir().unwrap();
    let ops = tmp.path().join("ops");
    let mut bag = BagWriter::create(&ops).unwrap();
    let topic = bag
        .add_topic::<OperatingPoint>("/gearbox/bearing_loads", &QosProfile::default())
        .unwrap();
    bag.write(&topic, T0 as u64, &OperatingPoint::default())
        .unwrap();
    bag.finish().unwrap();
    let r = twin(&[
        ops.as_os_str(),
        b.measured.as_os_str(),
        "--predicted-topic".as_ref(),
        "/gearbox/bearing_loads".as_ref(),
    ]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains(
            "topic /gearbox/bearing_loads (predicted) has type gearbox_twin_msgs/msg/OperatingPoint, not gearbox_twin_msgs/msg/BearingLoads"
        ),
        "{}",
        r.stderr
    );

    let missing = tmp.path().join("no-such-bag");
    let r = twin(&[missing.as_os_str(), b.measured.as_os_str()]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("no-such-bag"), "{}", r.stderr);

    let r = twin(&[
        b.predicted.as_os_str(),
        b.measured.as_os_str(),
        "--max-nrmse".as_ref(),
        "-1".as_ref(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    let r = twin(&[
        b.predicted.as_os_str(),
        b.measured.as_os_str(),
        "--max-nrmse=-1".as_ref(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("--max-nrmse = -1: valid range is finite and > 0"),
        "{}",
        r.stderr
    );
    let r = twin(&[
        b.predicted.as_os_str(),
        b.measured.as_os_str(),
        "--max-carrier-nrmse=NaN".as_ref(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("--max-carrier-nrmse = NaN: valid range is finite and > 0"),
        "{}",
        r.stderr
    );
    let r = twin(&[
        b.predicted.as_os_str(),
        b.measured.as_os_str(),
        "--lag-range".as_ref(),
        "0".as_ref(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("--lag-range = 0 s"), "{}", r.stderr);
    let file = tmp.path().join("bad.yaml");
    std::fs::write(&file, "planet_nrmse: 0.1\nmax_lag: 5 ms\n").unwrap();
    let r = twin(&[
        b.predicted.as_os_str(),
        b.measured.as_os_str(),
        "--thresholds".as_ref(),
        file.as_os_str(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("bad.yaml") && r.stderr.contains("max_lag"),
        "{}",
        r.stderr
    );
    // clap's own usage errors exit 2 as well.
    let r = twin(&[b.predicted.as_os_str()]);
    assert_eq!(r.code, 2, "{}", r.stderr);
}
