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
        "error: config field `gears.face_width` = -0.001 m is out of range: valid range is > 0 m"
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
