//! TEST GOAL: the node (`gearbox-twin run`, the real model) accepts torque of either sign
//! (issue 15, item 7): an independent DDS peer (Eclipse Cyclone DDS from Python, types from
//! msg/*.msg by ROS 2's own parser; tests/interop/torque_reversal.py) steps the operating
//! point's torque from +1412 to −1412 N·m at 1620 rpm and checks from the node's published
//! windows: no rejection on /diagnostics; contact on the coast flanks (each planet's mean
//! bearing force vector reversed, the sun's and ring's max tensile fillet on their other
//! flank); every planet peak through the reversal at most 3.21 × its +1412 N·m mean (the
//! one-degree-of-freedom energy bound across the backlash, see the script and
//! tests/model_torque_reversal_loads_the_coast_flanks.rs); the settled means within 1% of the
//! +1412 N·m ones (mirror symmetry of the flanks); clean SIGTERM shutdown.
//! Runs inside the loopback-only network namespace (scripts/isolated); its own ROS_DOMAIN_ID.

use std::path::Path;
use std::process::Command;

#[test]
fn a_torque_reversal_is_accepted_and_loads_the_coast_flanks_within_bounds() {
    let root = env!("CARGO_MANIFEST_DIR");
    let python = Path::new(root).join(".venv/bin/python3");
    assert!(
        python.exists(),
        "{} missing: run scripts/setup (it installs cyclonedds into .venv)",
        python.display()
    );
    let out = Command::new(Path::new(root).join("scripts/isolated"))
        .arg(&python)
        .arg(Path::new(root).join("tests/interop/torque_reversal.py"))
        .arg(env!("CARGO_BIN_EXE_gearbox-twin"))
        .arg(env!("CARGO_TARGET_TMPDIR"))
        .env("ROS_DOMAIN_ID", "36")
        .output()
        .expect("run the Cyclone DDS peer");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    println!("{text}");
    assert!(out.status.success(), "torque reversal peer failed:\n{text}");
    for line in [
        "ok: no rejection of the negative torque on /diagnostics",
        "ok: every load finite through the reversal",
        "ok: SIGTERM shuts the node down with exit code 0",
    ] {
        assert!(text.contains(line), "missing `{line}`:\n{text}");
    }
}
