//! TEST GOAL: `simulate --out` writes a bag of its inputs and the node's window outputs, and
//! `replay` of that bag, through the twin engine the node uses, computes the same windows;
//! replay is deterministic (the same bag gives byte-identical predictions); both bags are
//! decoded by the independent readers to our values.
//!
//! References and tolerances:
//! - simulate steps the `Model` directly; replay steps it inside `twin::Engine` from the bag's
//!   operating-point messages. Same model, same inputs at every step, same aggregation: every
//!   window statistic is equal bit for bit (tolerance 0). Only the flags may differ (simulate
//!   flags its own settling time, the engine its `settle_time`).
//! - determinism: the two replays' MCAP files and metadata.yaml are byte-identical.
//! - independent readers: Python mcap + mcap-ros2-support and rosbags, exact (bag_common).
//! - the bag starts at a real time (`simulate --start-time`, here 2026-12-18T00:00:00Z): the
//!   first operating point is stamped and logged then, and replay computes the same windows
//!   at the same stamps.

mod bag_common;
mod common;

use gearbox_twin::bag::BagReader;
use gearbox_twin::drivers::replay;
use gearbox_twin::drivers::simulate::{self, SimulateOptions};
use gearbox_twin::fe::cache;
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::msgs::{BearingLoadWaveform, BearingLoads, CriticalStress, OperatingPoint};
use gearbox_twin::twin::params::ParamSet;
use std::path::Path;

/// 2026-12-18T00:00:00Z [ns since the Unix epoch] (`date -u -d 2026-12-18 +%s`: 1797552000).
const START: i64 = 1_797_552_000_000_000_000;

fn mcap_bytes(dir: &Path) -> Vec<u8> {
    let name = dir.file_name().unwrap().to_string_lossy().to_string();
    std::fs::read(dir.join(format!("{name}_0.mcap"))).expect("the bag's MCAP file")
}

#[test]
fn replay_of_a_simulate_bag_gives_the_same_windows_byte_identically_each_time() {
    let cfg = common::four_planet();
    let set = common::gear_set(&cfg);
    let (tables, _) =
        cache::load_or_compute(&cfg, &set, Path::new(env!("CARGO_TARGET_TMPDIR"))).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    // A planet tangential error, so that the error set travels through the bag as well.
    let errors = ManufacturingErrors {
        planet_tangential: vec![25e-6],
        ..Default::default()
    };
    let sim_out = tmp.path().join("sim");
    simulate::run(
        &cfg,
        &tables,
        &errors,
        SimulateOptions {
            settle: 0.01,
            duration: 0.04,
            profile: None,
            bag: true,
            start_time_ns: START,
        },
        &sim_out,
        |_| {},
    )
    .expect("simulate runs");
    let sim_bag = sim_out.join("bag");
    let sim = BagReader::open(&sim_bag).expect("opens simulate's bag");
    assert!(sim.warnings().is_empty(), "{:?}", sim.warnings());
    let ops = sim
        .decode_topic::<OperatingPoint>("/operating_point")
        .unwrap();
    // 0.05 s at the presets' 1e-4 s.
    assert_eq!(ops.len(), 501, "one per step plus one at 0");
    assert_eq!(ops[0].0 as i64, START, "logged at the start time");
    assert_eq!(
        ops[0].1.header.stamp.to_nanos(),
        START,
        "stamped at the start time"
    );
    let sim_loads = sim.decode_topic::<BearingLoads>("/bearing_loads").unwrap();
    assert_eq!(sim_loads.len(), 5, "5 windows of 10 ms");

    let params = ParamSet::new(&cfg, set.planets.len(), set.sun.teeth, set.ring.teeth);
    let mut runs = Vec::new();
    for k in 0..2 {
        // The same directory name: it is part of the bag's metadata.
        let out = tmp.path().join(format!("run{k}")).join("predictions");
        let report = replay::replay(&sim, None, &cfg, &tables, &params, &out, |_| {}, |_| {})
            .expect("replays");
        assert_eq!(report.namespace, "/");
        assert_eq!(report.operating_points, 501);
        assert_eq!(report.error_sets, 1);
        assert!(report.rejected.is_empty(), "{:?}", report.rejected);
        assert_eq!(report.windows, 5);
        assert_eq!(report.steps, 500);
        runs.push(out);
    }
    assert!(
        mcap_bytes(&runs[0]) == mcap_bytes(&runs[1]),
        "two replays of one bag must write the same bytes"
    );
    assert_eq!(
        std::fs::read(runs[0].join("metadata.yaml")).unwrap(),
        std::fs::read(runs[1].join("metadata.yaml")).unwrap()
    );

    let rep = BagReader::open(&runs[0]).unwrap();
    let rep_loads = rep.decode_topic::<BearingLoads>("/bearing_loads").unwrap();
    common::assert_same_windows(&sim_loads, &rep_loads);
    // Planet 1 carries the most (paper §3.2): the error set reached the replayed model.
    let last = &rep_loads.last().unwrap().1;
    assert!(last.load_sharing[0] > 0.25, "{:?}", last.load_sharing);
    let unflag = |mut c: CriticalStress| {
        c.window.flags = 0;
        c
    };
    let sim_stress = sim
        .decode_topic::<CriticalStress>("/critical_stress")
        .unwrap();
    let rep_stress = rep
        .decode_topic::<CriticalStress>("/critical_stress")
        .unwrap();
    assert_eq!(
        sim_stress
            .into_iter()
            .map(|(_, c)| unflag(c))
            .collect::<Vec<_>>(),
        rep_stress
            .into_iter()
            .map(|(_, c)| unflag(c))
            .collect::<Vec<_>>()
    );
    let unflag = |mut w: BearingLoadWaveform| {
        w.window.flags = 0;
        w
    };
    let sim_wave = sim
        .decode_topic::<BearingLoadWaveform>("/bearing_load_waveform")
        .unwrap();
    let rep_wave = rep
        .decode_topic::<BearingLoadWaveform>("/bearing_load_waveform")
        .unwrap();
    assert_eq!(
        sim_wave
            .into_iter()
            .map(|(_, w)| unflag(w))
            .collect::<Vec<_>>(),
        rep_wave
            .into_iter()
            .map(|(_, w)| unflag(w))
            .collect::<Vec<_>>()
    );

    // Independent readers decode both bags to our values.
    assert_eq!(
        bag_common::assert_independent_readers_agree(&sim_bag),
        502 + 15
    );
    let n = bag_common::assert_independent_readers_agree(&runs[0]);
    assert_eq!(n, 502 + 20, "inputs, 3 outputs and the status per window");
}
