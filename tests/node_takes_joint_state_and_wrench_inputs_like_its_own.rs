//! TEST GOAL (issue 18 item 9): the node takes its inputs from the types pipelines already
//! publish, against an independent peer (Cyclone DDS from Python, types from the .msg files
//! through ROS 2's parser; tests/interop/standard_inputs.py `test`, see its docstring), inside
//! scripts/isolated, domain 53.
//!
//! References and tolerances:
//! - Issue 18's acceptance: "a JointState-driven node matches an OperatingPoint-driven one
//!   within 1e-9": two nodes on one Cyclone /clock (sim time, half the wall rate, so neither
//!   skips ahead), one fed OperatingPoint, the other sensor_msgs/JointState carrying the same
//!   speed and torque as one joint's velocity and effort; every field of every window with the
//!   same stamp agrees within 1e-9 relative (at least 100 windows, loads varying by more than
//!   100 N).
//! - Measured loads as geometry_msgs/WrenchStamped per bearing and MeasuredBearingLoads (a
//!   vector and a magnitude-only planet) give the residuals of the equivalent
//!   measured/bearing_loads (the window statistics of the same samples, computed in Python)
//!   within 1e-9, NaN for NaN (at least 50 windows).
//! - Bad JointState / WrenchStamped inputs are answered on /diagnostics naming the field and
//!   its valid range, and counted per input.
//!
//! No timed assertion: generous deadlines only.

mod interop_common;

#[test]
fn joint_state_and_wrench_inputs_give_what_operating_point_and_bearing_loads_give() {
    interop_common::run_script("standard_inputs.py", "test", "53");
}
