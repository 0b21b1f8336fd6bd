//! TEST GOAL: `identify` gives a runout's phase, not only 0° or 180°, and separates two errors
//! at once, on a 4-planet OH-58 set, from SYNTHETIC reference-tier measurements (committed in
//! bags/identify/p4_*, made once by scripts/make-identify-data: the reference tier, 15 contact
//! strips per tooth pair, at 1400 rpm; `measure` with 2% noise, recorded from 0.2 s for 2.1 s).
//! identify uses the real-time tier.
//!
//! Why the phases are not 0°: the model puts a runout along its gear's tooth-0 axis. At
//! 1400 rpm the carrier turns once in 0.2 s exactly, so at the record's first operating point
//! the meshes are as in the assembly pose while the sun has turned 18 of its 27 pitches
//! relative to the carrier (240°) and each planet −99 of its 35 (61.7°): from where identify
//! measures phases (the gears' angles integrated from the first operating point) the runout
//! lies at those angles. Reference: that closed-form kinematics (tests/identify_common,
//! `start_phases`, from the tooth counts alone; it also checks the whole carrier revolution).
//!
//! Tolerances (issue 17's acceptance): a single 25 µm runout named, its amplitude within
//! ±3 µm and its phase within 15° of the kinematic one, nothing else estimated; two errors
//! (planet 1 tangential 25 µm, planet 3 runout 15 µm) both estimated within ±5 µm, the
//! runout's phase within 15°, nothing else. With the loads of every bearing; the two errors
//! also from the planets' alone (the same sensitivity's planet rows; single errors from the
//! planets alone: tests/identify_names_single_errors_from_reference_tier.rs and
//! tests/identify_three_planets_reference_tier.rs).

mod identify_common;

use gearbox_twin::config::{GearboxConfig, OH58_4PLANET_YAML};
use identify_common::{Case, Sensors, options, run_cases};

const SINGLE: &[Case] = &[
    Case {
        bag: "p4_sun_runout_25um",
        truth: &[("sun_runout", 25e-6)],
    },
    Case {
        bag: "p4_planet2_runout_25um",
        truth: &[("planet_runout[1]", 25e-6)],
    },
];

const TWO: &[Case] = &[Case {
    bag: "p4_two_errors",
    truth: &[("planet_tangential[0]", 25e-6), ("planet_runout[2]", 15e-6)],
}];

#[test]
fn runout_phases_and_two_errors_at_once_from_reference_tier_data() {
    let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).unwrap();
    let options = options();
    let mut sens = None;
    let mut failures = Vec::new();
    failures.extend(run_cases(
        &cfg,
        SINGLE,
        Sensors::All,
        3e-6,
        &options,
        &mut sens,
    ));
    for sensors in [Sensors::All, Sensors::Planets] {
        failures.extend(run_cases(&cfg, TWO, sensors, 5e-6, &options, &mut sens));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
