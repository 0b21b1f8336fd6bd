//! TEST GOAL (issue 18 item 5): the node's `/rosout` and `/parameter_events` look as rcl's do
//! to an independent peer (Cyclone DDS, rcl_interfaces types, tests/interop/ros_pipeline.py
//! `rosout`, see its docstring): at start a `new_parameters` ParameterEvent from
//! `/plant1/twin_a` announces all 39 parameters (hardware_id with its default value); a
//! rejected input is logged with logger name `plant1.twin_a` (rcl: namespace and name joined by
//! `.`, no leading `/`), function `gearbox_twin::node::twin_loop` (not `<unknown_func>`), file
//! src/node/mod.rs, level WARN. No timed assertion. Inside scripts/isolated, domain 44.

mod interop_common;

#[test]
fn rosout_logger_and_function_and_the_startup_parameter_event_follow_rcl() {
    interop_common::run_script("ros_pipeline.py", "rosout", "44");
}
