//! TEST GOAL: the uncertain parameters the paper does not give (the carrier's mass where it has
//! one, the bearing stiffnesses, Rayleigh damping) are estimated where the measured loads
//! carry them, and reported as not identifiable, with the evidence (sensitivity against the
//! noise floor, or the estimated error they cannot be told from), where they do not; the
//! presets' held carrier has no mass in the model and is said to have none.
//!
//! Data: SYNTHETIC reference-tier measurements (committed, made once by
//! scripts/make-identify-data: the reference tier, 15 contact strips per tooth pair, with the
//! preset's scheme and step (SDIRK3, 1e-4 s); `measure` with 2% noise per sample); identify
//! uses the real-time tier.
//! - bags/identify/p4_sun_runout_25um: the 4-planet preset (carrier held in translation) at
//!   1400 rpm, sun runout 25 µm, every parameter as configured, recorded from 0.2 s for 2.1 s.
//!   (The data's integrator must be identify's: on bags/identify/sun_runout_25um made with
//!   HHT-α at 5e-5 s the planet bearing stiffness came out −13.9 ± 2.0%, docs/identify.md.)
//! - bags/identify/cb_sun_runout_25um: the preset with its carrier on the bearing the preset's
//!   comment gives (87.6e6 N/m), sun runout 25 µm, and TRUE parameters other than this test
//!   configures: a carrier of 4 kg (configured 3 kg, +33%) and planet bearings of 109.5e6 N/m
//!   (configured 87.6e6 N/m, +25%). Reference: those true values.
//!
//! Tolerances: the sun runout named within ±3 µm and 15° (issue 17's single-error tolerance);
//! the planet bearing stiffness estimated within 20% of its true value (the issue's
//! calibration tolerance); the carrier mass (whose translational mode, about 850 Hz, lies far
//! above the 45 Hz the window means resolve) reported as not identifiable with a σ above the
//! 5% resolution, never as a number; with the parameters as configured, none estimated (each
//! within 3σ of its configured value, or not identifiable with its evidence).

mod identify_common;

use gearbox_twin::bag::BagReader;
use gearbox_twin::config::{GearboxConfig, OH58_4PLANET_YAML};
use gearbox_twin::monitor::identify::report::{CalibrationEstimate, calibration, estimates};
use gearbox_twin::monitor::identify::solve::Status;
use gearbox_twin::monitor::identify::{IdentifyOptions, data, identify};
use identify_common::{Case, check, start_phases};

/// The preset with its carrier on a bearing (87.6e6 N/m) of 3 kg: what the test configures.
fn carrier_on_a_bearing() -> GearboxConfig {
    let from = "  carrier: fixed\n";
    assert_eq!(OH58_4PLANET_YAML.matches(from).count(), 1);
    let yaml = OH58_4PLANET_YAML.replace(
        from,
        "  carrier: {translational_stiffness: 87.6e6 N/m, rotational_stiffness: 0 N*m/rad}\n",
    ) + "\ncarrier:\n  mass: 3.0 kg\n  polar_moment_of_inertia: 0.02 kg*m^2\n";
    GearboxConfig::from_yaml_str(&yaml).unwrap()
}

/// Identifies the bag with the calibration unknowns (identify's defaults, one thread: the two
/// tests run side by side); checks the sun runout; returns the calibration verdicts.
fn run(cfg: &GearboxConfig, bag: &str) -> Vec<CalibrationEstimate> {
    let tables = gearbox_twin::node::tables(cfg, &gearbox_twin::fe::cache::default_dir()).unwrap();
    let options = IdentifyOptions::default();
    assert!(
        options.calibrate,
        "identify estimates the calibration unknowns by default"
    );
    let path = format!("bags/identify/{bag}");
    let measured = data::read(&BagReader::open(&path).unwrap(), None, 4).unwrap();
    assert!(
        measured
            .provenance
            .iter()
            .any(|(k, v)| k == "gearbox_twin.tier" && v == "reference"),
        "{path}: not reference-tier data"
    );
    let (id, _) = identify(cfg, &tables, &measured, &options, None).unwrap();
    let est = estimates(&id, options.resolution);
    let case = Case {
        bag: "",
        truth: &[("sun_runout", 25e-6)],
    };
    let line = check(
        &case,
        &est,
        options.resolution,
        3e-6,
        start_phases(cfg, &measured),
    )
    .unwrap_or_else(|e| panic!("{bag}: {e}"));
    eprintln!("{bag}: {line} ({} model runs)", id.runs);
    let cal = calibration(&id, cfg, options.relative_resolution);
    for c in &cal {
        eprintln!("  {}: {}", c.name, c.verdict);
    }
    assert_eq!(cal.len(), 6, "every calibration unknown is reported");
    cal
}

fn find<'a>(cal: &'a [CalibrationEstimate], name: &str) -> &'a CalibrationEstimate {
    cal.iter().find(|c| c.name == name).expect(name)
}

/// Not identifiable, with its evidence: no value, a σ (alone or beside an estimated error)
/// above the resolution, and the sensitivity it comes from.
fn not_identifiable_with_evidence(c: &CalibrationEstimate, resolution: f64) {
    assert_eq!(
        c.status,
        Status::NotIdentifiable,
        "{}: {}",
        c.name,
        c.verdict
    );
    assert!(
        c.value.is_none() && c.relative.is_none(),
        "{}: a number",
        c.name
    );
    let sigma_alone = c.sigma_alone.expect("its σ alone");
    assert!(
        sigma_alone > resolution || c.confounded_with.is_some(),
        "{}: σ alone {sigma_alone} is within the resolution and nothing confounds it",
        c.name
    );
    assert!(c.sensitivity_per_percent.is_some(), "{}", c.name);
    assert!(c.verdict.contains("noise σ"), "{}", c.verdict);
}

#[test]
fn a_held_carrier_has_no_mass_and_parameters_as_configured_are_not_estimated() {
    let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).unwrap();
    let res = IdentifyOptions::default().relative_resolution;
    let cal = run(&cfg, "p4_sun_runout_25um");
    for name in ["carrier_mass", "carrier_bearing_stiffness"] {
        let c = find(&cal, name);
        assert_eq!(c.status, Status::NotIdentifiable);
        assert!(c.configured.is_none() && c.value.is_none());
        assert!(c.verdict.contains("held in translation"), "{}", c.verdict);
    }
    for c in cal.iter().filter(|c| c.configured.is_some()) {
        match c.status {
            Status::Estimated => panic!(
                "{} estimated, but it is as configured: {}",
                c.name, c.verdict
            ),
            Status::ConsistentWithZero => {
                let (v, s) = (c.relative.unwrap(), c.relative_sigma.unwrap());
                assert!(v.abs() <= (3.0 * s).max(res), "{}: {}", c.name, c.verdict);
            }
            Status::NotIdentifiable => not_identifiable_with_evidence(c, res),
        }
    }
}

#[test]
fn a_floating_carriers_mass_is_not_identifiable_and_the_planet_bearing_stiffness_is_recovered() {
    let cfg = carrier_on_a_bearing();
    let res = IdentifyOptions::default().relative_resolution;
    let cal = run(&cfg, "cb_sun_runout_25um");
    let stiffness = find(&cal, "planet_bearing_stiffness");
    assert_eq!(stiffness.status, Status::Estimated, "{}", stiffness.verdict);
    let k = stiffness.value.unwrap();
    assert!(
        (k / 109.5e6 - 1.0).abs() <= 0.2,
        "planet bearing stiffness {k:.4e} N/m not within 20% of the true 109.5e6 N/m"
    );
    let mass = find(&cal, "carrier_mass");
    assert_eq!(mass.configured, Some(3.0));
    not_identifiable_with_evidence(mass, res);
    for name in ["damping_mass_coefficient", "damping_stiffness_coefficient"] {
        let c = find(&cal, name);
        assert_ne!(c.status, Status::Estimated, "{}: {}", name, c.verdict);
    }
}
