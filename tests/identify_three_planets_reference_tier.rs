//! TEST GOAL: issue 17's acceptance on a 3-planet OH-58 set as well as on 4 planets: each single
//! error type at 25 µm named and sized, the error-free gearbox consistent with zero, and two
//! errors at once (planet 1 tangential 25 µm, planet 3 runout 15 µm), from the loads of every
//! bearing and from the planets' alone. SYNTHETIC reference-tier measurements (committed in
//! bags/identify/p3_*, made once by scripts/make-identify-data: the reference tier, 15 contact
//! strips per tooth pair, 1400 rpm, 1412 N·m; `measure` with 2% noise per sample, recorded from
//! 0.2 s for 2.1 s); identify uses the real-time tier.
//!
//! The runouts' phases: at 1400 rpm the record starts after one whole carrier revolution, with
//! the sun's tooth-0 axis at 240° and each planet's at 61.7° from where identify measures
//! phases (closed-form kinematics: tests/identify_common, `start_phases`). There is no sun
//! thickness case: the sun has turned 18 pitches at the record's start, so its run lies off
//! tooth 0, and identify does not estimate where a run lies (4 planets test it from model time 0).
//!
//! Tolerances (tests/identify_common, `check`): as the 4-planet test's (±3 µm, 15°, or not
//! identifiable with the evidence); the two errors within ±5 µm each.

mod identify_common;

use gearbox_twin::config::{GearboxConfig, OH58_3PLANET_YAML};
use identify_common::{Case, Sensors, options, run_cases};

const SINGLE: &[Case] = &[
    Case {
        bag: "p3_nominal",
        truth: &[],
    },
    Case {
        bag: "p3_planet1_tangential_25um",
        truth: &[("planet_tangential[0]", 25e-6)],
    },
    Case {
        bag: "p3_planet2_radial_25um",
        truth: &[("planet_radial[1]", 25e-6)],
    },
    Case {
        bag: "p3_planet3_runout_25um",
        truth: &[("planet_runout[2]", 25e-6)],
    },
    Case {
        bag: "p3_planet2_thickness_25um",
        truth: &[("planet_thickness[1]", 25e-6)],
    },
    Case {
        bag: "p3_sun_position_25um",
        truth: &[("sun_position_x", 25e-6)],
    },
    Case {
        bag: "p3_ring_position_25um",
        truth: &[("ring_position_x", 25e-6)],
    },
    Case {
        bag: "p3_sun_runout_25um",
        truth: &[("sun_runout", 25e-6)],
    },
    Case {
        bag: "p3_ring_runout_25um",
        truth: &[("ring_runout", 25e-6)],
    },
    Case {
        bag: "p3_ring_thickness_25um",
        truth: &[("ring_thickness", 25e-6)],
    },
];

const TWO: &[Case] = &[Case {
    bag: "p3_two_errors",
    truth: &[("planet_tangential[0]", 25e-6), ("planet_runout[2]", 15e-6)],
}];

#[test]
fn three_planets_single_and_two_errors_from_every_bearing_and_from_the_planets() {
    let cfg = GearboxConfig::from_yaml_str(OH58_3PLANET_YAML).unwrap();
    let options = options();
    let mut sens = None;
    let mut failures = Vec::new();
    for sensors in [Sensors::All, Sensors::Planets] {
        failures.extend(run_cases(&cfg, SINGLE, sensors, 3e-6, &options, &mut sens));
        failures.extend(run_cases(&cfg, TWO, sensors, 5e-6, &options, &mut sens));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
