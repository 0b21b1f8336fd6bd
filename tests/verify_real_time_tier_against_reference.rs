//! TEST GOAL: the real-time tier (one contact point per tooth pair, Weber–Banaschek near field)
//! predicts what the reference tier (15 pressure strips per pair with the half-plane near
//! field between them, tests/model_reference_tier_resolves_hertz_contact.rs) predicts, in the
//! accuracy report's three cases (4 planets: nominal, planet 1 tangential and planet 1 runout
//! error of 25 µm), over a quarter carrier revolution after the study's settling time.
//! Reference: the reference tier at the same time step and FE mesh. Tolerances (issue 5):
//! - every planet bearing force within 3% (rms of the difference / rms), and the sun's max and
//!   min critical stress within 5%;
//! - the sun and carrier bearing forces within 3%, or, where they are small residuals of
//!   nearly balanced mesh forces (nominal: about 1% of a planet force), with a difference below
//!   0.1% of planet 1's rms force. The report (`verify`) marks those ✗ and says why; the test
//!   holds the tiers to the scale on which they can be compared;
//! - and `gearbox-twin verify` writes its report and exits 0 when every check holds, 3 when
//!   one does not.

mod common;

use common::*;
use gearbox_twin::drivers::verify::{self, Source, VerifyOptions};
use std::path::Path;

#[test]
fn real_time_tier_matches_the_reference_tier() {
    let cfg = four_planet();
    let mut options = VerifyOptions {
        time_step_divisors: vec![],
        mesh_refinement: None,
        ..Default::default()
    };
    options.study.revolutions = 0.25;
    let v = verify::run(
        &cfg,
        Path::new(env!("CARGO_TARGET_TMPDIR")),
        &options,
        |_, _| {},
    )
    .unwrap();
    assert_eq!(v.cases.len(), 3);
    // Count guard: one tier comparison per case, each with every quantity the tolerances
    // name (sun, carrier, 4 planets, the sun's max and min critical stress), so that the loop below cannot pass on nothing.
    let tier: Vec<_> = v
        .comparisons
        .iter()
        .filter(|c| c.source == Source::Tier)
        .collect();
    assert_eq!(tier.len(), 3, "one tier comparison per case");
    for c in &tier {
        let has = |q: &str| c.differences.iter().any(|d| d.quantity == q);
        for q in [
            "sun bearing",
            "carrier bearing",
            "planet 1 bearing",
            "planet 2 bearing",
            "planet 3 bearing",
            "planet 4 bearing",
            "sun max critical stress",
            "sun min critical stress",
        ] {
            assert!(has(q), "{}: no `{q}` compared", c.case);
        }
    }
    for c in tier {
        let planet = c
            .differences
            .iter()
            .find(|d| d.quantity == "planet 1 bearing")
            .unwrap()
            .variant;
        for d in &c.differences {
            eprintln!(
                "{:<40} {:<24} {:>6.2}% ({:.1} abs)",
                c.case,
                d.quantity,
                100.0 * d.relative,
                d.absolute
            );
            let ok = if d.quantity.contains("stress") {
                d.relative <= 0.05
            } else if d.quantity.starts_with("planet") {
                d.relative <= 0.03
            } else {
                d.relative <= 0.03 || d.absolute <= 1e-3 * planet
            };
            assert!(
                ok,
                "{}, {}: {:.2}% ({:.1} abs)",
                c.case,
                d.quantity,
                100.0 * d.relative,
                d.absolute
            );
        }
    }
}

#[test]
fn verify_writes_its_report_and_says_whether_every_check_holds() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("verify_cli");
    let _ = std::fs::remove_dir_all(&dir);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(["verify", "--no-mesh", "--revolutions", "0.05", "--out"])
        .arg(&dir)
        .env("GEARBOX_TWIN_CACHE", env!("CARGO_TARGET_TMPDIR"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let code = out.status.code();
    assert!(
        code == Some(0) || code == Some(3),
        "exit {code:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("## Error budget") && report.contains("4p planet 1 runout 25 µm"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    let checks = json["checks"].as_array().unwrap();
    assert_eq!(checks.len(), 3 * 8, "3 cases × (6 bearings + 2 stresses)");
    let all_hold = checks.iter().all(|c| c["holds"].as_bool().unwrap());
    assert_eq!(code == Some(0), all_hold, "{stdout}");
    // Every failing check is explained in the report.
    for c in checks.iter().filter(|c| !c["holds"].as_bool().unwrap()) {
        let line = format!(
            "- **{}, {}**:",
            c["case"].as_str().unwrap(),
            c["quantity"].as_str().unwrap()
        );
        assert!(report.contains(&line), "no explanation for {line}");
    }
    for case in ["4p_normal", "4p_planet_1_tangential_position_25_um"] {
        assert!(dir.join(format!("verify_{case}.png")).exists(), "{case}");
    }
}

#[test]
fn verify_rejects_bad_flags_naming_them() {
    for (flag, value, range) in [
        ("--revolutions", "0", "0 < value ≤ 50"),
        ("--revolutions", "nan", "0 < value ≤ 50"),
        ("--threads", "0", "[1, 256]"),
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
            .args(["verify", flag, value, "--out"])
            .arg(Path::new(env!("CARGO_TARGET_TMPDIR")).join("verify_bad"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{flag} {value} accepted");
        assert!(
            stderr.contains(flag) && stderr.contains(range),
            "{flag} {value}: {stderr}"
        );
    }
}
