//! TEST GOAL (issue 18 item 8): the node's DDS participant follows ROS 2's discovery range as
//! rcl (Jazzy) decides it, seen from an independent Cyclone DDS peer
//! (tests/interop/discovery.py `range`, see its docstring): with
//! ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST the node is discovered and drives the peer's
//! readers; ROS_LOCALHOST_ONLY=1 prevails over a range of OFF (rcl: "deprecated but still
//! honored"); with OFF the node is never discovered (no window, no participant in the peer's
//! DCPSParticipant builtin topic, while the other two are); a bad value is refused before DDS
//! starts, naming the variable and the valid values. Inside scripts/isolated (only loopback:
//! what separates LOCALHOST from SUBNET, the interfaces used, is not observable here). Domain 48.

mod interop_common;

#[test]
fn the_discovery_range_is_followed_as_rcl_decides_it() {
    interop_common::run_script("discovery.py", "range", "48");
}
