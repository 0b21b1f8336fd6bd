//! TEST GOAL (issue 18 item 11): `run --foxglove ADDR` is a live view without any ROS install,
//! read by an independent client. tests/interop/foxglove_client.py (`live`, see its docstring)
//! starts `run --demo --foxglove 127.0.0.1:18765` inside scripts/isolated (loopback only: the
//! node's DDS participant and the WebSocket), speaks the Foxglove WebSocket protocol by hand
//! over PyPI's `websockets` (subprotocol `foxglove.sdk.v1`; a client offering only the old name
//! `foxglove.websocket.v1` is refused), checks that every published topic is advertised as
//! `cdr` with the `ros2msg` schema of its msg/ file, subscribes to `bearing_loads` and decodes a
//! window with mcap-ros2-support's CDR decoder from the advertised schema: planet loads
//! positive, load sharing summing to 1 within 1e-9 and overload sharing N·max(peak) within
//! 1e-9 (the definitions in msg/BearingLoads.msg). A second client that subscribes to
//! everything and never reads does not stop the windows; `/diagnostics` reports the view's
//! counters; SIGTERM stops the node (exit 0) and the server with it. Nothing of the twin's
//! Rust stack is on the client side. No timed assertion: generous deadlines only. Domain 49.

mod interop_common;

#[test]
fn foxglove_websocket_client_decodes_a_bearing_loads_window() {
    interop_common::run_script("foxglove_client.py", "live", "49");
}
