//! TEST GOAL (issue 18 item 13): a fleet is many twins on one DDS domain, one per gearbox.
//! Three nodes of one name in three namespaces (/plant1, /plant2, /plant3) run inside one
//! scripts/isolated, each driven by its own independent Cyclone DDS publisher at its own torque
//! (1412, 1000, 600 N·m; tests/interop/fleet.py `test`, see its docstring). Reference: statics,
//! the mean planet pin force is T (1 + z_r/z_s)/(N r_c), so each twin's mean planet load over
//! 20 windows follows its own input: the ratio of two plants' loads is their torque ratio
//! within 1%. On /diagnostics the three are told apart by their fully qualified names and
//! hardware_ids, each fed and computing (not STALE). No timed assertion: generous deadlines only. Domain 47.

mod interop_common;

#[test]
fn three_twins_in_three_namespaces_follow_their_own_inputs_and_are_told_apart() {
    interop_common::run_script("fleet.py", "test", "47");
}
