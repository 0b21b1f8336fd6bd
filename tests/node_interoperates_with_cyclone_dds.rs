//! TEST GOAL: the node (`gearbox-twin run`, the real model) interoperates with an independent
//! DDS implementation, Eclipse Cyclone DDS (PyPI `cyclonedds`, installed by scripts/setup),
//! whose types are built from our msg/*.msg files by ROS 2's own parser (rosidl_adapter).
//! tests/interop/cyclone_peer.py starts the node and checks (see its docstring): decoding on
//! reliable and best-effort readers, ascending and tiling stamps in model time on the ROS
//! clock, a 50 µm planet tangential error raising planet 1's LS within 0.5 s, residual alarms,
//! STALE after the input stops and recovery, clean SIGTERM shutdown (`interop`); and every bad
//! input rejected on /diagnostics naming the field and range while the last valid input stays
//! in force (`bad-input`). Each test uses its own ROS_DOMAIN_ID, which the node honours.
//! Runs inside the loopback-only network namespace (scripts/isolated; scripts/test does that).

use std::path::Path;
use std::process::Command;

fn run_peer(mode: &str, domain: &str) {
    let root = env!("CARGO_MANIFEST_DIR");
    let python = Path::new(root).join(".venv/bin/python3");
    assert!(
        python.exists(),
        "{} missing: run scripts/setup (it installs cyclonedds into .venv)",
        python.display()
    );
    let out = Command::new(Path::new(root).join("scripts/isolated"))
        .arg(&python)
        .arg(Path::new(root).join("tests/interop/cyclone_peer.py"))
        .arg(mode)
        .arg(env!("CARGO_BIN_EXE_gearbox-twin"))
        .arg(env!("CARGO_TARGET_TMPDIR"))
        .env("ROS_DOMAIN_ID", domain)
        .output()
        .expect("run the Cyclone DDS peer");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    println!("{text}");
    assert!(
        out.status.success(),
        "cyclone peer ({mode}) failed:\n{text}"
    );
    assert!(
        text.contains("ok: SIGTERM shuts the node down with exit code 0"),
        "{text}"
    );
}

#[test]
fn outputs_decode_in_cyclone_dds_and_track_inputs_errors_residuals_and_staleness() {
    run_peer("interop", "21");
}

#[test]
fn every_bad_input_is_rejected_naming_field_and_range_while_the_node_runs_on() {
    run_peer("bad-input", "22");
}
