//! TEST GOAL: `identify` separates two errors at once on a 3-planet OH-58 set from the planet
//! loads alone: planet 1 tangential position error 25 µm and planet 3 runout 15 µm (at 0°),
//! each within ±5 µm (issue 17's two-error tolerance), the runout's phase within 15°, and
//! no third error estimated.
//!
//! HONEST NOTE ON THE DATA: the synthetic measurements here are made in the test by the
//! REAL-TIME tier (`simulate` with the same model that identify uses), 2 s after 0.1 s of
//! settling, through `measure` (500 Hz sensor, 2% noise), with the sun and carrier channels
//! then blanked (NaN: bearings without a sensor). Identifying with the model that made the
//! data is a weaker test than with reference-tier data (the model error is zero, only the
//! noise and the nonlinearity are tested); tests/identify_names_single_errors_from_reference_tier.rs
//! is the one with a different model; 3 planets from reference-tier data:
//! tests/identify_three_planets_reference_tier.rs.

mod identify_common;

use gearbox_twin::bag::BagReader;
use gearbox_twin::config::{GearboxConfig, OH58_3PLANET_YAML};
use gearbox_twin::drivers::simulate::{SimulateOptions, run};
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::monitor::identify::report::estimates;
use gearbox_twin::monitor::identify::solve::Status;
use gearbox_twin::monitor::identify::{IdentifyOptions, identify};
use gearbox_twin::record::sensor::{SensorModel, measure};

#[test]
fn two_errors_are_separated_from_the_planet_loads_of_three_planets() {
    let cfg = GearboxConfig::from_yaml_str(OH58_3PLANET_YAML).unwrap();
    let tables = gearbox_twin::node::tables(&cfg, &gearbox_twin::fe::cache::default_dir()).unwrap();
    let truth = ManufacturingErrors {
        planet_tangential: vec![25e-6, 0.0, 0.0],
        planet_runout: vec![0.0, 0.0, 15e-6],
        ..Default::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("sim");
    run(
        &cfg,
        &tables,
        &truth,
        SimulateOptions {
            settle: 0.1,
            duration: 2.0,
            profile: None,
            bag: true,
            start_time_ns: 0,
        },
        &sim,
        |_| {},
    )
    .unwrap();
    let reference = BagReader::open(sim.join("bag")).unwrap();
    let sensor = SensorModel {
        noise: 0.02,
        seed: 7,
        input_rate: 200.0,
        ..SensorModel::default()
    };
    let measured_bag = dir.path().join("measured");
    measure(&reference, None, &sensor, &[], &measured_bag).unwrap();
    // Planets only: the sun and carrier sensors removed (NaN in every window).
    let measured = identify_common::planets_only(measured_bag.to_str().unwrap(), dir.path(), 3);
    let options = IdentifyOptions {
        threads: 2,
        ..IdentifyOptions::default()
    };
    let (id, _) = identify(&cfg, &tables, &measured, &options, None).unwrap();
    let est = estimates(&id, options.resolution);
    let estimated: Vec<_> = est
        .iter()
        .filter(|e| e.status == Status::Estimated)
        .collect();
    for e in &est {
        eprintln!("{}: {}", e.name, e.verdict);
    }
    let names: Vec<&str> = estimated.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names.len(), 2, "two errors expected, estimated {names:?}");
    let tangential = estimated
        .iter()
        .find(|e| e.name == "planet_tangential[0]")
        .unwrap_or_else(|| panic!("planet 1 tangential not estimated: {names:?}"));
    let v = tangential.value.unwrap();
    assert!((v - 25e-6).abs() <= 5e-6, "{}", tangential.verdict);
    let runout = estimated
        .iter()
        .find(|e| e.name == "planet_runout[2]")
        .unwrap_or_else(|| panic!("planet 3 runout not estimated: {names:?}"));
    let a = runout.value.unwrap();
    assert!((a - 15e-6).abs() <= 5e-6, "{}", runout.verdict);
    let ph = runout.phase.expect("a phase").to_degrees();
    let d = ph.rem_euclid(360.0).min(360.0 - ph.rem_euclid(360.0));
    assert!(d <= 15.0, "{}", runout.verdict);
}
