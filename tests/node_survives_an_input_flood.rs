//! TEST GOAL (issue 20 items 2-4): against an independent DDS peer (Eclipse Cyclone DDS from
//! Python, types from msg/*.msg by ROS 2's parser; tests/interop/input_flood.py, see its
//! docstring for every check):
//! - `flood`: a flood of NaN operating points (tens of thousands in 5 s) gives at most 3
//!   `/diagnostics` and 3 `/rosout` messages per second (reference: the one-per-second rate
//!   limit of src/node/diagnostics.rs beside the 1 Hz publication; without it, one of each per
//!   rejection), windows keep coming in every second of it, rosout summarises the held
//!   rejections naming topic and field, and afterwards the OK inputs status reports
//!   `rejected_inputs` > 0 (at most what the peer sent), not 0;
//! - `future`: an error set stamped 1e6 s ahead is rejected naming `header.stamp` and its
//!   range, a valid set sent after it is in force within 10 s, and of 2000 more such sets
//!   (1 ms apart) at least 1000 reach the node (DDS keeps the last 10 for a slower reader)
//!   and every one is rejected and counted, none left waiting.
//!
//! No rate or latency is asserted (the waits are deadlines, generous for a loaded machine).
//! Inside scripts/isolated; domains 61 and 62.

mod interop_common;

#[test]
fn a_flood_of_rejected_inputs_is_reported_at_a_bounded_rate_and_counted() {
    interop_common::run_script("input_flood.py", "flood", "61");
}

#[test]
fn a_future_stamped_error_set_is_rejected_and_blocks_nothing() {
    interop_common::run_script("input_flood.py", "future", "62");
}
