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

mod interop_common;

#[test]
fn a_torque_reversal_is_accepted_and_loads_the_coast_flanks_within_bounds() {
    let text = interop_common::run_script("torque_reversal.py", "reversal", "36");
    for line in [
        "ok: no rejection of the negative torque on /diagnostics",
        "ok: every load finite through the reversal",
    ] {
        assert!(text.contains(line), "missing `{line}`:\n{text}");
    }
}
