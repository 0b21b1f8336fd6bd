//! TEST GOAL (issue 18 item 4): twins of many gearboxes share one `/diagnostics` topic and are
//! told apart there. Two nodes in two namespaces (/plant1/twin_a, /plant2/twin_b) run inside
//! one scripts/isolated; a Cyclone DDS peer (tests/interop/ros_pipeline.py `names`, see its
//! docstring) feeds only plant1 and finds every status named after its node's fully qualified
//! name (`/plant1/twin_a: engine`, `: inputs`, `: qos`, `: residuals`), plant1's hardware_id
//! from its `hardware_id` parameter and plant2's the configuration's name, plant1 RUNNING and
//! plant2 not; measured loads 15 % over plant1's planet 1 prediction raise its residual status
//! to WARN (threshold 0.1), 60 % over to ERROR (beyond twice the threshold), while plant2's
//! stays OK. No timed assertion: generous deadlines only. Domain 43.

mod interop_common;

#[test]
fn two_namespaced_twins_are_told_apart_on_diagnostics_with_residual_alarms() {
    interop_common::run_script("ros_pipeline.py", "names", "43");
}
