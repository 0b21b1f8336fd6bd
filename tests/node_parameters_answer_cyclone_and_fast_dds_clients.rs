//! TEST GOAL (issue 18 item 3): the node's parameter services answer clients of both request
//! forms that ROS 2's RMW layers write, on the same `rq/<node>/<service>Request` and
//! `rr/<node>/<service>Reply` topics, from peers that are not ros2-client:
//! - the rmw_cyclonedds form (the request header, the client's writer instance handle and a
//!   sequence number, in the payload before the request), written by Eclipse Cyclone DDS from
//!   Python (PyPI `cyclonedds`, .venv) as rmw_cyclonedds writes it; the reply must start with
//!   the same header, which is how an rmw_cyclonedds client takes it;
//! - the Fast DDS form (sample identity in inline QoS, related sample identity on the reply),
//!   written by rclpy on rmw_fastrtps_cpp (PyPI `ros-jazzy-rclpy[fastrtps]`, .venv-rclpy, both
//!   installed by scripts/setup): a real ROS 2 client library and RMW.
//!
//! In each, tests/interop/param_services.py (see its docstring) gets a value from the params
//! file, sets a valid value and reads it back, and has an out-of-range value refused with a
//! reason naming the parameter and its range. With ros2-client's Enhanced server (the node
//! before issue 18 item 3) the Cyclone client gets no reply. The breadth of the six services
//! (describe, list, types, atomically) is checked with a ros2-client client in
//! tests/node_parameters_are_settable_through_the_services.rs. Inside scripts/isolated,
//! domains 43 and 44.

use std::path::Path;
use std::process::Command;

fn run(python: &str, mode: &str, domain: &str) {
    let root = env!("CARGO_MANIFEST_DIR");
    let python = Path::new(root).join(python);
    assert!(
        python.exists(),
        "{} missing: run scripts/setup (it installs the peers' Python environments)",
        python.display()
    );
    let out = Command::new(Path::new(root).join("scripts/isolated"))
        .arg(&python)
        .arg(Path::new(root).join("tests/interop/param_services.py"))
        .arg(mode)
        .arg(env!("CARGO_BIN_EXE_gearbox-twin"))
        .arg(env!("CARGO_TARGET_TMPDIR"))
        .env("ROS_DOMAIN_ID", domain)
        .output()
        .expect("run the parameter client peer");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    println!("{text}");
    assert!(
        out.status.success(),
        "param_services.py {mode} failed:\n{text}"
    );
    for expected in [
        "ok: get publish_rate: the params file's 50 as a DOUBLE",
        "ok: get publish_rate then gives 200.0",
        "ok: set max_lag -1.0 is refused naming the parameter and its range",
        "ok: SIGTERM shuts the node down with exit code 0",
    ] {
        assert!(text.contains(expected), "missing `{expected}`:\n{text}");
    }
}

#[test]
fn an_rmw_cyclonedds_form_client_on_cyclone_dds_gets_and_sets_parameters() {
    run(".venv/bin/python3", "cyclone", "43");
}

#[test]
fn an_rclpy_client_on_fast_dds_gets_and_sets_parameters() {
    run(".venv-rclpy/bin/python3", "fastdds", "44");
}
