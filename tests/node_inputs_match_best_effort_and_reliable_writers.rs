//! TEST GOAL (issue 18 item 1): the node's inputs match the QoS a ROS 2 pipeline publishes
//! with, and a writer they cannot match is reported. Against Cyclone DDS
//! (tests/interop/ros_pipeline.py `qos`, see its docstring): a best-effort (sensor-data)
//! operating_point writer alone drives the node (RUNNING, windows not STALE_INPUT), then a
//! reliable one alone does; best-effort measured/bearing_loads give residuals; a reliable
//! transient-local manufacturing_errors writer is matched and its error set reported in status;
//! a best-effort manufacturing_errors writer, which the reliable error reader refuses (error
//! sets must not be lost, src/node/mod.rs `input_qos`), appears on /diagnostics as
//! `<node>: qos` WARN naming the topic and RELIABILITY, and its error set never arrives.
//! No timed assertion: generous deadlines only. Inside scripts/isolated, domain 42.

mod interop_common;

#[test]
fn best_effort_and_reliable_writers_drive_the_node_and_a_qos_mismatch_is_reported() {
    interop_common::run_script("ros_pipeline.py", "qos", "42");
}
