//! TEST GOAL: the CLI's exposed commands work end to end: --help and --version, `config check`
//! on the presets (exit 0, derived quantities printed) and on a bad file (exit 1, message names
//! the field), `geometry --json` parses and `--svg` writes a drawing.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = bin().args(args).output().expect("run gearbox-twin");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn help_and_version() {
    let (ok, out, _) = run(&["--help"]);
    assert!(
        ok && out.contains("config") && out.contains("geometry"),
        "{out}"
    );
    let (ok, out, _) = run(&["--version"]);
    assert!(
        ok && out.trim() == format!("gearbox-twin {}", env!("CARGO_PKG_VERSION")),
        "{out}"
    );
}

#[test]
fn config_check_validates_presets_and_names_bad_fields() {
    let dir = tempfile::tempdir().unwrap();
    for preset in ["oh58-4planet", "oh58-3planet"] {
        let path = format!("{}/config/{preset}.yaml", env!("CARGO_MANIFEST_DIR"));
        let (ok, out, err) = run(&["config", "check", &path]);
        assert!(ok, "{preset}: {err}");
        assert!(
            out.contains("valid") && out.contains("mesh frequency 572.786 Hz"),
            "{out}"
        );
    }
    let (_, preset, _) = run(&["config", "preset"]);
    let bad = dir.path().join("bad.yaml");
    std::fs::write(
        &bad,
        preset.replace("face_width: 25.4 mm", "face_width: -1 mm"),
    )
    .unwrap();
    let (ok, _, err) = run(&["config", "check", bad.to_str().unwrap()]);
    assert!(!ok);
    assert_eq!(
        err.trim(),
        "error: config field `gears.face_width` = -0.001 m is out of range: valid range is a finite value in (0, 2] m"
    );
}

#[test]
fn geometry_json_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("gears.svg");
    let (ok, out, err) = run(&["geometry", "--json", "--svg", svg.to_str().unwrap()]);
    assert!(ok, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    let a = json["centre_distance"].as_f64().unwrap();
    assert!((a - 88.90e-3).abs() < 0.02e-3, "centre distance {a}");
    assert_eq!(json["planets"].as_array().unwrap().len(), 4);
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.starts_with("<svg") && drawing.matches("<path").count() > 5);
}

#[test]
fn simulate_writes_steps_and_summary_and_rejects_bad_flags() {
    // A short run: 5 ms settling, 5 ms recorded; the FE tables go to a private cache.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let errors = dir.path().join("errors.yaml");
    std::fs::write(&errors, "planet_tangential: [25 um]\n").unwrap();
    let run = |args: &[&str]| {
        let out = bin()
            .env("GEARBOX_TWIN_CACHE", env!("CARGO_TARGET_TMPDIR"))
            .args(args)
            .output()
            .unwrap();
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stdout).to_string(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    let (ok, stdout, stderr) = run(&[
        "simulate",
        "--settle",
        "0.005",
        "--duration",
        "0.005",
        "--errors",
        errors.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("planet 1 LS [%]"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("steps.csv")).unwrap();
    // 5 ms at the presets' 1e-4 s.
    assert_eq!(csv.lines().count(), 1 + 50, "header and 50 steps");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 50);
    assert_eq!(summary["planet_bearing"].as_array().unwrap().len(), 4);
    assert_eq!(summary["tier"], "realtime");

    // `--tier reference` runs the same case on the reference tier and says so. This checks the
    // command, not the tier's accuracy: the reference tier must give a different (not the
    // real-time tier's own) but comparable planet 1 mean, within 1% of the real-time run above.
    // The tiers' agreement itself is tested against each other over a quarter revolution in
    // tests/verify_real_time_tier_against_reference.rs (planet forces within 3%).
    let out_ref = dir.path().join("run_ref");
    let (ok, stdout, stderr) = run(&[
        "simulate",
        "--tier",
        "reference",
        "--settle",
        "0.005",
        "--duration",
        "0.005",
        "--errors",
        errors.to_str().unwrap(),
        "--no-bag",
        "--out",
        out_ref.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("reference tier"), "{stdout}");
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_ref.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(reference["tier"], "reference");
    let mean = |s: &serde_json::Value| s["planet_bearing"][0]["mean"].as_f64().unwrap();
    assert_ne!(
        mean(&reference),
        mean(&summary),
        "the reference tier ran, not the real-time tier again"
    );
    assert!(
        (mean(&reference) / mean(&summary) - 1.0).abs() < 0.01,
        "planet 1 mean {} (reference) vs {} N (real-time)",
        mean(&reference),
        mean(&summary)
    );
    let (ok, _, stderr) = run(&[
        "simulate",
        "--tier",
        "fine",
        "--out",
        out_ref.to_str().unwrap(),
    ]);
    assert!(!ok && stderr.contains("--tier"), "{stderr}");

    let (ok, _, stderr) = run(&["simulate", "--duration=0", "--out", out.to_str().unwrap()]);
    assert!(!ok);
    assert_eq!(
        stderr.trim(),
        "error: --duration = 0: valid range is 0 s < value ≤ 60 s"
    );
    std::fs::write(&errors, "planet_tangential: [25]\n").unwrap();
    let (ok, _, stderr) = run(&[
        "simulate",
        "--errors",
        errors.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("field `planet_tangential[0]`: `25` has no unit"),
        "{stderr}"
    );

    // A scripted operating point: a torque step at 3 ms and a speed ramp from 0 to 170 rad/s
    // over 10 ms; the CSV's input columns follow the linear interpolation of the profile.
    let profile = dir.path().join("profile.csv");
    std::fs::write(
        &profile,
        "# ramp and step\ntime_s,sun_speed_rad_s,sun_torque_N_m\n0,0,100\n0.003,51,100\n0.003,51,1412\n0.01,170,1412\n",
    )
    .unwrap();
    let (ok, _, stderr) = run(&[
        "simulate",
        "--settle",
        "0",
        "--profile",
        profile.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let csv = std::fs::read_to_string(out.join("steps.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(3).map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(
        rows.len(),
        100,
        "default duration: to the profile's last point (10 ms at 1e-4 s)"
    );
    for r in &rows {
        let (t, speed, torque) = (r[0], r[1], r[2]);
        let expected_speed = 17_000.0 * t.min(0.01);
        assert!(
            (speed - expected_speed).abs() < 1e-3,
            "t = {t}: speed {speed}"
        );
        let expected_torque = if t < 0.003 - 1e-9 { 100.0 } else { 1412.0 };
        assert_eq!(torque, expected_torque, "t = {t}");
    }
    std::fs::write(
        &profile,
        "time_s,sun_speed_rad_s,sun_torque_N_m\n0,0,100\n0.002,-5,100\n",
    )
    .unwrap();
    let (ok, _, stderr) = run(&[
        "simulate",
        "--profile",
        profile.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert_eq!(
        stderr.trim(),
        format!(
            "error: --profile {}: point 2: `sun_speed_rad_s` = -5: valid range is a finite value in [0, 1000] rad/s",
            profile.display()
        )
    );
    std::fs::write(&profile, "time_s,speed,torque\n0,0,100\n").unwrap();
    let (ok, _, stderr) = run(&[
        "simulate",
        "--profile",
        profile.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains(
            ":1: header `time_s,speed,torque`: expected `time_s,sun_speed_rad_s,sun_torque_N_m`"
        ),
        "{stderr}"
    );
}
