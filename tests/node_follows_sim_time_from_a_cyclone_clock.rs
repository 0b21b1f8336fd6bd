//! TEST GOAL (issue 18 item 2): under `use_sim_time` the node follows `/clock` published by an
//! independent DDS implementation with ROS 2's type, `rosgraph_msgs::msg::dds_::Clock_` (one
//! `builtin_interfaces/Time` field `clock`), and rclcpp's ClockQoS (best-effort, keep-last 1).
//! Cyclone DDS matches endpoints on type names, so a node reading `rt/clock` under another type
//! (ros2-client's own `builtin_interfaces::msg::dds_::Time_` reader) gets nothing and publishes
//! nothing; tests/node_follows_sim_time_from_clock.rs cannot see that, since ros2-client and
//! rustdds sit on both of its sides. tests/interop/ros_pipeline.py (`sim-clock`, see its
//! docstring): windows arrive stamped on /clock from 1000 s (never past the latest /clock
//! published, nowhere near wall time), stop while /clock stands still and resume after it.
//! No timed assertion: generous deadlines only. Inside scripts/isolated, domain 41.

mod interop_common;

#[test]
fn windows_are_stamped_on_a_cyclone_dds_rosgraph_clock() {
    interop_common::run_script("ros_pipeline.py", "sim-clock", "41");
}
