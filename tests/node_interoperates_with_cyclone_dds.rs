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

mod interop_common;

fn run_peer(mode: &str, domain: &str) {
    interop_common::run_script("cyclone_peer.py", mode, domain);
}

#[test]
fn outputs_decode_in_cyclone_dds_and_track_inputs_errors_residuals_and_staleness() {
    run_peer("interop", "21");
}

#[test]
fn every_bad_input_is_rejected_naming_field_and_range_while_the_node_runs_on() {
    run_peer("bad-input", "22");
}
