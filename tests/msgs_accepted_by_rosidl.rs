//! TEST GOAL: ROS 2's own interface tooling accepts every definition, reads the same structure
//! our generator does, and accepts the exported package's manifest.
//!
//! Reference: rosidl (Debian python3-rosidl): `rosidl_adapter` converts .msg to .idl as
//! `rosidl_generate_interfaces` does, `rosidl_parser` parses the .idl as every generator does;
//! catkin_pkg (Debian python3-catkin-pkg) parses package.xml as colcon does.
//! `scripts/check_msgs_rosidl.py` runs them; this test hands it the field and constant tables
//! of the generated types and requires rosidl's view to equal them exactly (names, IDL types,
//! order, constant values). The tooling is installed by `scripts/setup` into `.venv`; when it
//! is missing this test fails and says so: it never skips.

use gearbox_twin::msgs::MESSAGES;
use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;

fn python() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("GEARBOX_TWIN_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join(".venv/bin/python3"));
    assert!(
        python.exists(),
        "{} not found: the rosidl check needs the project's Python environment; run scripts/setup \
         (it installs Debian's python3-rosidl, python3-empy and python3-catkin-pkg and creates .venv), \
         or set GEARBOX_TWIN_PYTHON to a Python that has them",
        python.display()
    );
    python
}

fn expected_json() -> Value {
    let mut all = Map::new();
    for m in MESSAGES {
        let fields: Vec<Value> = m
            .fields
            .iter()
            .map(|f| json!([f.name, f.idl_type]))
            .collect();
        let constants: Vec<Value> = m
            .constants
            .iter()
            .map(|c| json!([c.name, c.idl_type, c.value]))
            .collect();
        all.insert(
            m.ros_name.to_string(),
            json!({ "fields": fields, "constants": constants }),
        );
    }
    Value::Object(all)
}

#[test]
fn rosidl_parses_every_exported_and_vendored_definition_as_we_generate_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("temp dir");
    let pkg = dir.path().join("gearbox_twin_msgs");
    gearbox_twin::node::export::export_package(&pkg).expect("export");
    let expect = dir.path().join("expected.json");
    std::fs::write(&expect, expected_json().to_string()).expect("write expected.json");

    let mut cmd = Command::new(python());
    cmd.arg(root.join("scripts/check_msgs_rosidl.py"))
        .arg("--expect")
        .arg(&expect)
        .arg("--package-xml")
        .arg(pkg.join("package.xml"))
        .arg("--package")
        .arg("gearbox_twin_msgs")
        .arg(pkg.join("msg"));
    let mut std_dirs: Vec<PathBuf> = std::fs::read_dir(root.join("msg/std"))
        .expect("msg/std")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_dir())
        .collect();
    std_dirs.sort();
    cmd.args(&std_dirs);
    let out = cmd.output().expect("runs the rosidl check");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "rosidl check failed (exit {:?}):\n{stdout}\n{stderr}",
        out.status.code()
    );
    assert!(
        stdout.contains(&format!(
            "rosidl: {} definitions parsed, 0 failures",
            MESSAGES.len()
        )),
        "{stdout}\n{stderr}"
    );
    assert!(stdout.contains("package gearbox_twin_msgs"), "{stdout}");
}

#[test]
fn the_check_fails_when_rosidl_disagrees() {
    // The checker itself must be able to fail: a wrong expectation is reported.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("temp dir");
    let mut wrong = expected_json();
    wrong["builtin_interfaces/msg/Time"]["fields"][0][1] = json!("uint32");
    let expect = dir.path().join("wrong.json");
    std::fs::write(&expect, wrong.to_string()).expect("write");
    let out = Command::new(python())
        .arg(root.join("scripts/check_msgs_rosidl.py"))
        .arg("--expect")
        .arg(&expect)
        .arg("--package")
        .arg("gearbox_twin_msgs")
        .arg(root.join("msg"))
        .args(
            [
                "builtin_interfaces",
                "diagnostic_msgs",
                "geometry_msgs",
                "rosgraph_msgs",
                "std_msgs",
            ]
            .map(|p| root.join("msg/std").join(p)),
        )
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("builtin_interfaces/msg/Time: structure differs"),
        "{stderr}"
    );
}
