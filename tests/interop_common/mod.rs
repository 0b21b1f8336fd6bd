//! Runs a Cyclone DDS peer script of tests/interop inside scripts/isolated.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// Runs `tests/interop/SCRIPT MODE NODE_BINARY CACHE_DIR` with `.venv`'s Python on DDS domain
/// `domain` inside scripts/isolated, asserts that every check passed and the node exited 0, and
/// returns what the peer printed.
pub fn run_script(script: &str, mode: &str, domain: &str) -> String {
    run_script_with_env(script, mode, domain, &[])
}

/// [`run_script`] with extra environment variables for the peer (e.g. a data file it reads).
pub fn run_script_with_env(script: &str, mode: &str, domain: &str, env: &[(&str, &str)]) -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    let python = Path::new(root).join(".venv/bin/python3");
    assert!(
        python.exists(),
        "{} missing: run scripts/setup (it installs cyclonedds into .venv)",
        python.display()
    );
    let mut cmd = Command::new(Path::new(root).join("scripts/isolated"));
    cmd.arg(&python)
        .arg(Path::new(root).join("tests/interop").join(script))
        .arg(mode)
        .arg(env!("CARGO_BIN_EXE_gearbox-twin"))
        .arg(env!("CARGO_TARGET_TMPDIR"))
        .env("ROS_DOMAIN_ID", domain);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().expect("run the Cyclone DDS peer");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    println!("{text}");
    assert!(out.status.success(), "{script} ({mode}) failed:\n{text}");
    assert!(
        text.contains("ok: SIGTERM shuts the node down with exit code 0"),
        "{text}"
    );
    text
}
