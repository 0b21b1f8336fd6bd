//! TEST GOAL: a node whose time step leaves its bearing loads unconverged says so at start, on
//! stderr (and /rosout), naming the step count, what the step gets right (from the committed
//! time-step sweep, docs/model.md) and the time step that would do; one that resolves them does
//! not. Reference: the closed form 1 / (3 f_mesh dt) at the configured 1620 rpm (f_mesh =
//! 572.8 Hz): 2.9 steps at dt = 2e-4 s, below the 5.5 at which the presets' SDIRK3 was
//! measured within the floor (5.8 at their 1e-4 s, which does not warn). Inside
//! scripts/isolated (scripts/test), domains 33, 34.

mod common;

use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::sync::mpsc;
use std::time::Duration;

/// The node's stderr up to its first demo summary line (at most 60 s), with `params`.
fn startup_lines(params: &str, domain: &str) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("params.yaml");
    std::fs::write(&file, params).unwrap();
    let mut child = common::twin_run(domain)
        .arg("--demo")
        .arg("--params-file")
        .arg(&file)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let _node = common::Terminated(child);
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let mut lines = Vec::new();
    while let Ok(line) = rx.recv_timeout(Duration::from_secs(60)) {
        let summary = line.starts_with("t ");
        lines.push(line);
        if summary {
            return lines;
        }
    }
    panic!("no summary line within 60 s; stderr: {lines:?}");
}

#[test]
fn the_node_warns_at_2e_4_s_and_not_at_1e_4_s() {
    common::require_isolated();
    let coarse = startup_lines(
        "/**:\n  ros__parameters:\n    publish_rate: 100.0\n    solver: {time_step: 2.0e-4}\n",
        "33",
    );
    let warning: Vec<&String> = coarse
        .iter()
        .filter(|l| l.contains("may not be converged"))
        .collect();
    assert_eq!(warning.len(), 1, "{coarse:?}");
    let w = warning[0];
    for part in [
        "at dt 2e-4 s",
        "2.9 steps per period of the third mesh harmonic",
        "SDIRK3 gets the planet means within",
        "1620 rpm",
        "Set solver.time_step to 1.1e-4 s or less",
    ] {
        assert!(w.contains(part), "`{part}` missing from: {w}");
    }
    assert!(
        coarse
            .iter()
            .any(|l| l.contains("dt 2e-4 s, 100 Hz windows"))
    );
    let fine = startup_lines(
        "/**:\n  ros__parameters:\n    solver: {time_step: 1.0e-4}\n",
        "34",
    );
    assert!(fine.iter().any(|l| l.contains("dt 1e-4 s")), "{fine:?}");
    assert!(
        !fine.iter().any(|l| l.contains("may not be converged")),
        "{fine:?}"
    );
}
