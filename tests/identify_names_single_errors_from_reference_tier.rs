//! TEST GOAL: `identify` names each single manufacturing error of a 4-planet OH-58 set and
//! sizes it, from SYNTHETIC measurements made by a DIFFERENT, finer model: the reference tier
//! (15 contact strips per tooth pair) with one error at 25 µm, 2 s of data after 0.1 s of
//! settling, seen through `measure` (500 Hz sensor, white noise of 2% of the mean planet load
//! per component and sample). The bags are committed (bags/identify/, made once by
//! scripts/make-identify-data; this test never runs the reference tier); identify uses the
//! real-time tier, so the two models differ as a real gearbox and its twin would (in
//! contact model and time step: same FE tables and kinematics).
//!
//! Tolerances (issue 17's acceptance, tests/identify_common): the error named correctly (the
//! estimated error is the true one, or the true one is listed as indistinguishable from it: a
//! fixed ring's runout and its position error are the same geometry, as are a planet's
//! tangential pin error and twice its tooth thickness error), no other error estimated, its
//! size within ±3 µm of 25 µm and a runout's phase within 15°; OR the true error reported as
//! not identifiable (any error estimated in its place listing it as indistinguishable, with its
//! size within ±3 µm), which counts only with its evidence (its σ, alone or beside the
//! estimated errors, above the 1 µm resolution, so ±3 µm cannot be promised). The error-free
//! gearbox: nothing estimated and every resolvable error consistent with zero (within 3σ, or
//! under the 1 µm resolution). Measured numbers: docs/identify.md.
//! Two passes: the loads of every bearing, and the planets' alone (the same bags with the sun
//! and carrier sensors removed; the sensitivity's planet rows, no new model run).

mod identify_common;

use gearbox_twin::config::{GearboxConfig, OH58_4PLANET_YAML};
use identify_common::{Case, Sensors, options, run_cases};

const CASES: &[Case] = &[
    Case {
        bag: "nominal",
        truth: &[],
    },
    Case {
        bag: "planet1_tangential_25um",
        truth: &[("planet_tangential[0]", 25e-6)],
    },
    Case {
        bag: "planet2_radial_25um",
        truth: &[("planet_radial[1]", 25e-6)],
    },
    // −25 µm along tooth 0 is 25 µm at 180°.
    Case {
        bag: "planet3_runout_minus25um",
        truth: &[("planet_runout[2]", -25e-6)],
    },
    Case {
        bag: "planet4_thickness_25um",
        truth: &[("planet_thickness[3]", 25e-6)],
    },
    Case {
        bag: "sun_position_25um",
        truth: &[("sun_position_x", 25e-6)],
    },
    Case {
        bag: "ring_position_25um",
        truth: &[("ring_position_x", 25e-6)],
    },
    Case {
        bag: "sun_runout_25um",
        truth: &[("sun_runout", 25e-6)],
    },
    Case {
        bag: "ring_runout_25um",
        truth: &[("ring_runout", 25e-6)],
    },
    Case {
        bag: "sun_thickness_25um",
        truth: &[("sun_thickness", 25e-6)],
    },
    Case {
        bag: "ring_thickness_25um",
        truth: &[("ring_thickness", 25e-6)],
    },
];

#[test]
fn each_single_error_is_named_and_sized_from_reference_tier_data() {
    let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).unwrap();
    // One sensitivity for every bag (they share their inputs), its planet rows for the second
    // pass.
    let options = options();
    let mut sens = None;
    let mut failures = run_cases(&cfg, CASES, Sensors::All, 3e-6, &options, &mut sens);
    failures.extend(run_cases(
        &cfg,
        CASES,
        Sensors::Planets,
        3e-6,
        &options,
        &mut sens,
    ));
    assert!(failures.is_empty(), "{failures:#?}");
}
