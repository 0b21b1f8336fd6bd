//! TEST GOAL (issue 8 points 3 and 4): the bags in bags/ are what bags/README.md says, every
//! one is decoded by the independent readers to our values, and `replay` of each measured bag
//! compares the nominal twin's predictions with the measurements: the nominal gearbox passes
//! (exit 0), the gearbox whose planet 1 pin is 50 µm off tangentially is flagged (exit 3),
//! naming planet 1.
//!
//! References and tolerances:
//! - the measured loads are a finer model of the same gearbox (dt = 2.5e-5 s) through a
//!   sensor with 1% noise (bags/README.md): against the twin (dt = 1e-4 s) the planet loads
//!   agree within the default threshold, normalised RMSE 0.05 (the time-step study of
//!   docs/model.md puts the planets' means within 0.04%);
//! - with the 50 µm tangential error, planet 1 carries more than the nominal twin predicts by
//!   more than 5% (tests/model_balances_torque_and_shares_load.rs: 25 µm shifts LS by ~1%,
//!   ×2 for 50 µm, on a mean load of 18.5 kN: ~8%), so its normalised RMSE breaches 0.05;
//! - independent readers: Python mcap + mcap-ros2-support and rosbags, exact (bag_common).

mod bag_common;

use std::path::Path;
use std::process::Command;

fn bag(name: &str) -> std::path::PathBuf {
    bag_common::root().join("bags").join(name)
}

fn replay(bag: &Path, out: &Path) -> (i32, String, serde_json::Value) {
    let o = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .arg("replay")
        .arg(bag)
        .arg("--out")
        .arg(out)
        .arg("--cache-dir")
        .arg(env!("CARGO_TARGET_TMPDIR"))
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let report = std::fs::read_to_string(out.join("report.json"))
        .map(|t| serde_json::from_str(&t).unwrap())
        .unwrap_or(serde_json::Value::Null);
    (o.status.code().unwrap_or(-1), text, report)
}

#[test]
fn the_nominal_bag_passes_and_the_tangential_error_bag_is_flagged_on_planet_1() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, text, report) = replay(&bag("oh58_4p_nominal_measured"), &tmp.path().join("n"));
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("PASS"), "{text}");
    assert!(report.is_object(), "report.json: {text}");
    for f in [
        "report.md",
        "bearing_loads.png",
        "residuals.svg",
        "load_sharing.png",
    ] {
        assert!(tmp.path().join("n").join(f).exists(), "{f}");
    }

    let (code, text, report) = replay(
        &bag("oh58_4p_planet1_tangential_50um_measured"),
        &tmp.path().join("t"),
    );
    assert_eq!(code, 3, "a breach exits 3: {text}");
    assert!(text.contains("planet 1 bearing: normalized_rmse"), "{text}");
    let json = report.to_string();
    assert!(json.contains("planet 1"), "{json}");
}

#[test]
fn every_bag_in_bags_is_read_by_the_independent_readers() {
    let mut total = 0;
    for name in [
        "oh58_4p_nominal_measured",
        "oh58_4p_planet1_tangential_50um_measured",
        "rosbags_inputs_only",
    ] {
        let n = bag_common::assert_independent_readers_agree(&bag(name));
        assert!(n > 0, "{name}");
        total += n;
    }
    // bags/README.md: 401 + 40 messages in each measured bag, 41 in the rosbags one.
    assert_eq!(total, 2 * 441 + 41);
    let size: u64 = std::fs::read_dir(bag_common::root().join("bags"))
        .unwrap()
        .flatten()
        .flat_map(|d| std::fs::read_dir(d.path()).into_iter().flatten().flatten())
        .map(|f| f.metadata().map(|m| m.len()).unwrap_or(0))
        .sum();
    assert!(
        size < 5_000_000,
        "bags/ holds {size} bytes; the limit is 5 MB"
    );
}
