//! TEST GOAL: torque of either sign enters through `simulate --profile` and through replay of
//! a bag (issue 15, item 7). `simulate` runs a profile that steps the sun torque from +1412 to
//! −1412 N·m at 20 ms (1620 rpm) and writes its bag; `replay` of that bag, through the twin
//! engine the node uses, accepts every operating point (none rejected) and computes the same
//! windows. References and tolerances: the same model stepped with the same inputs, so every
//! window statistic is equal bit for bit (tolerance 0; only the flags may differ, as in
//! tests/replay_reproduces_simulate_and_is_deterministic.rs); no unsolved LCP step. And the
//! replayed range is the node's: with `limits.max_input_torque` tightened to 1000 N·m, the
//! same bag's ±1412 N·m points are rejected naming `input_torque` and [-1000, 1000] N*m.

mod common;

use gearbox_twin::bag::BagReader;
use gearbox_twin::drivers::replay;
use gearbox_twin::drivers::simulate::{self, OperatingProfile, SimulateOptions};
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::msgs::{BearingLoads, OperatingPoint};
use gearbox_twin::twin::params::{ParamSet, ParamValue};

#[test]
fn a_torque_reversal_is_simulated_and_replayed_without_rejection() {
    let cfg = common::four_planet();
    let set = common::gear_set(&cfg);
    let tables = common::tables(&cfg);
    let tmp = tempfile::tempdir().unwrap();
    let profile = OperatingProfile::new(vec![
        [0.0, 169.65, 1412.0],
        [0.02, 169.65, 1412.0],
        [0.02, 169.65, -1412.0],
    ])
    .expect("a braking torque is a valid profile point");
    let sim_out = tmp.path().join("sim");
    let summary = simulate::run(
        &cfg,
        &tables,
        &ManufacturingErrors::default(),
        SimulateOptions {
            settle: 0.0,
            duration: 0.06,
            profile: Some(profile),
            bag: true,
            start_time_ns: 0,
        },
        &sim_out,
        |_| {},
    )
    .expect("simulate runs");
    assert_eq!(summary.unsolved_steps, 0);
    let sim = BagReader::open(sim_out.join("bag")).expect("opens simulate's bag");
    let ops = sim
        .decode_topic::<OperatingPoint>("/operating_point")
        .unwrap();
    assert!(ops.iter().any(|(_, o)| o.input_torque == -1412.0));
    let sim_loads = sim.decode_topic::<BearingLoads>("/bearing_loads").unwrap();
    assert_eq!(sim_loads.len(), 6, "6 windows of 10 ms");

    let params = ParamSet::new(&cfg, set.planets.len(), set.sun.teeth, set.ring.teeth);
    let out = tmp.path().join("predictions");
    let report =
        replay::replay(&sim, None, &cfg, &tables, &params, &out, |_| {}, |_| {}).expect("replays");
    assert!(report.rejected.is_empty(), "{:?}", report.rejected);
    assert_eq!(report.operating_points, ops.len() as u64);
    assert_eq!(report.windows, 6);
    let rep = BagReader::open(&out).unwrap();
    let rep_loads = rep.decode_topic::<BearingLoads>("/bearing_loads").unwrap();
    common::assert_same_windows(&sim_loads, &rep_loads);

    // The replay applies the node's range: tightened below 1412 N·m, every point is rejected.
    let mut tight = params.clone();
    tight
        .apply("limits.max_input_torque", &ParamValue::Double(1000.0))
        .unwrap();
    let out = tmp.path().join("tight");
    let report =
        replay::replay(&sim, None, &cfg, &tables, &tight, &out, |_| {}, |_| {}).expect("replays");
    assert_eq!(report.rejected.len(), ops.len());
    let e = &report.rejected[0];
    assert!(
        e.contains("`input_torque`") && e.contains("[-1000, 1000] N*m"),
        "{e}"
    );
}
