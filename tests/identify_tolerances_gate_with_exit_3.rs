//! TEST GOAL: `gearbox-twin identify --tolerances F` gates: exit 3 when an estimate is outside
//! its band with confidence, and the same run judges an error inside its band as inside.
//! Reference: the committed reference-tier bag with planet 1's pin 25 µm off tangentially
//! (bags/identify/, scripts/make-identify-data), whose estimate is 25 µm within ±3 µm
//! (tests/identify_names_single_errors_from_reference_tier.rs): a 10 µm band on
//! planet_tangential must be breached (25 − z σ > 10 for any σ under 9 µm), a 60 µm band on
//! every other kind must hold for the resolvable errors estimated near zero. One run of the
//! binary (its sensitivities cost about a minute on 2 cores).

use std::process::Command;

#[test]
fn a_breached_tolerance_exits_3_and_reports_both_verdicts() {
    let dir = tempfile::tempdir().unwrap();
    let tol = dir.path().join("tol.yaml");
    std::fs::write(
        &tol,
        "confidence: 0.95\ndefault: 60 um\nplanet_tangential: 10 um\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args([
            "identify",
            "bags/identify/planet1_tangential_25um",
            "--threads",
            "2",
        ])
        .arg("--tolerances")
        .arg(&tol)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stdout}\n{stderr}");
    assert!(stdout.contains("OUTSIDE TOLERANCE"), "{stdout}");
    assert!(
        stdout.contains("planet 1 tangential position error") && stdout.contains("exceeds 10.0 µm"),
        "{stdout}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let items = report["tolerances"]["items"].as_array().unwrap();
    let outcome = |name: &str| {
        items
            .iter()
            .find(|i| i["name"] == name)
            .map(|i| i["outcome"].as_str().unwrap().to_string())
            .unwrap_or_default()
    };
    assert_eq!(outcome("planet_tangential[0]"), "outside");
    assert_eq!(outcome("sun_position_x"), "inside");
    // A not identifiable error is never judged inside or outside.
    for i in items {
        let est = report["estimates"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["name"] == i["name"])
            .unwrap();
        if est["status"] == "not_identifiable" {
            assert_eq!(i["outcome"], "cannot_check", "{i}");
        }
    }
    assert!(out.join("report.md").exists());
}
