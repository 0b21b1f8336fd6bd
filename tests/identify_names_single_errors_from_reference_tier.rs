//! TEST GOAL: `identify` names each single manufacturing error of a 4-planet OH-58 set and
//! sizes it, from SYNTHETIC measurements made by a DIFFERENT, finer model: the reference tier
//! (15 contact strips per tooth pair) with one error at 25 µm, 2 s of data after 0.1 s of
//! settling, seen through `measure` (500 Hz sensor, white noise of 2% of the mean planet load
//! per component and sample). The bags are committed (bags/identify/, made once by
//! scripts/make-identify-data; this test never runs the reference tier); identify uses the
//! real-time tier, so the two models differ as a real gearbox and its twin would (in
//! contact model only: same FE tables, time step and kinematics).
//!
//! Tolerances (issue 17's acceptance): the error named correctly (the estimated error is the
//! true one, or the true one is listed as indistinguishable from it: a fixed ring's runout
//! and its position error are the same geometry, as are a planet's tangential pin error and
//! twice its tooth thickness error), no other error estimated, its size within
//! ±3 µm of 25 µm and a runout's phase within 15°; OR the true error reported as not
//! identifiable (any error estimated in its place listing it as indistinguishable, with its
//! size within ±3 µm), which counts only with its evidence (its σ, alone or beside the estimated
//! errors, above the 1 µm resolution, so ±3 µm cannot be promised). The error-free gearbox: nothing estimated and every
//! resolvable error consistent with zero (within 3σ, or under the 1 µm resolution). Measured
//! numbers: docs/identify.md.

use gearbox_twin::config::{GearboxConfig, OH58_4PLANET_YAML};
use gearbox_twin::identify::report::{ErrorEstimate, estimates};
use gearbox_twin::identify::solve::Status;
use gearbox_twin::identify::{IdentifyOptions, Sensitivity, data, identify};

struct Case {
    bag: &'static str,
    /// The true error's name and value [m]; None for the error-free gearbox.
    truth: Option<(&'static str, f64)>,
    /// A runout's true phase [deg].
    phase: Option<f64>,
}

const CASES: &[Case] = &[
    Case {
        bag: "nominal",
        truth: None,
        phase: None,
    },
    Case {
        bag: "planet1_tangential_25um",
        truth: Some(("planet_tangential[0]", 25e-6)),
        phase: None,
    },
    Case {
        bag: "planet2_radial_25um",
        truth: Some(("planet_radial[1]", 25e-6)),
        phase: None,
    },
    // −25 µm along tooth 0 is 25 µm at 180°.
    Case {
        bag: "planet3_runout_minus25um",
        truth: Some(("planet_runout[2]", 25e-6)),
        phase: Some(180.0),
    },
    Case {
        bag: "planet4_thickness_25um",
        truth: Some(("planet_thickness[3]", 25e-6)),
        phase: None,
    },
    Case {
        bag: "sun_position_25um",
        truth: Some(("sun_position_x", 25e-6)),
        phase: None,
    },
    Case {
        bag: "ring_position_25um",
        truth: Some(("ring_position_x", 25e-6)),
        phase: None,
    },
    Case {
        bag: "sun_runout_25um",
        truth: Some(("sun_runout", 25e-6)),
        phase: Some(0.0),
    },
    Case {
        bag: "ring_runout_25um",
        truth: Some(("ring_runout", 25e-6)),
        phase: None,
    },
    Case {
        bag: "sun_thickness_25um",
        truth: Some(("sun_thickness", 25e-6)),
        phase: None,
    },
    Case {
        bag: "ring_thickness_25um",
        truth: Some(("ring_thickness", 25e-6)),
        phase: None,
    },
];

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

fn check(case: &Case, est: &[ErrorEstimate], resolution: f64) -> Result<String, String> {
    let estimated: Vec<&ErrorEstimate> = est
        .iter()
        .filter(|e| e.status == Status::Estimated)
        .collect();
    let line = |e: &ErrorEstimate| format!("{}: {}", e.name, e.verdict);
    let all: Vec<String> = estimated.iter().map(|e| line(e)).collect();
    let Some((name, value)) = case.truth else {
        if !estimated.is_empty() {
            return Err(format!("error-free gearbox, but estimated {all:?}"));
        }
        for e in est
            .iter()
            .filter(|e| e.status == Status::ConsistentWithZero)
        {
            let (v, s) = (e.value.unwrap(), e.sigma.unwrap());
            if v.abs() > (3.0 * s).max(resolution) {
                return Err(format!(
                    "{} not consistent with zero: {}",
                    e.name, e.verdict
                ));
            }
        }
        return Ok("nothing estimated, every resolvable error within 3σ of zero".into());
    };
    let truth = est
        .iter()
        .find(|e| e.name == name)
        .expect("every error is reported");
    if truth.status == Status::NotIdentifiable {
        // Counts only with the evidence, and nothing else may be claimed in its place: an
        // estimated error must list the true one as indistinguishable, with its size.
        if !(truth.evidence_sigma.is_some_and(|s| s > resolution) && truth.value.is_none()) {
            return Err(format!(
                "{name} not identifiable without evidence: {truth:?}"
            ));
        }
        for e in &estimated {
            match e.alternatives.iter().find(|(n, _, _)| n == name) {
                Some((_, _, v)) if (v.abs() - value).abs() <= 3e-6 => {}
                _ => {
                    return Err(format!(
                        "{name} not identifiable, but {} is claimed in its place without listing it (within ±3 µm) as indistinguishable",
                        line(e)
                    ));
                }
            }
        }
        return Ok(format!(
            "not identifiable, with evidence: {}; estimated {all:?}",
            truth.verdict
        ));
    }
    if estimated.len() != 1 {
        return Err(format!(
            "expected one estimated error ({name}), got {all:?}"
        ));
    }
    let e = estimated[0];
    // Named: estimated, or listed as indistinguishable from the estimated one (then its
    // size is the one it would have in the estimate's place).
    let v = if e.name == name {
        e.value.unwrap()
    } else if let Some((_, _, v)) = e.alternatives.iter().find(|(n, _, _)| n == name) {
        *v
    } else {
        return Err(format!("expected {name}, estimated {all:?}"));
    };
    if (v.abs() - value).abs() > 3e-6 || (case.phase.is_none() && v < 0.0) {
        return Err(format!(
            "{name}: {} is not within ±3 µm of {} µm",
            e.verdict,
            value * 1e6
        ));
    }
    if let Some(ph) = case.phase {
        let got = e
            .phase
            .ok_or_else(|| format!("{name}: no phase: {}", e.verdict))?;
        if angle_diff(got.to_degrees(), ph) > 15.0 {
            return Err(format!(
                "{name}: phase {} is not within 15° of {ph}°",
                e.verdict
            ));
        }
    }
    Ok(line(e))
}

#[test]
fn each_single_error_is_named_and_sized_from_reference_tier_data() {
    let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).unwrap();
    let tables = gearbox_twin::node::tables(&cfg, &gearbox_twin::fe::cache::default_dir()).unwrap();
    let options = IdentifyOptions {
        threads: 2,
        ..IdentifyOptions::default()
    };
    // Every bag has the same inputs: the sensitivities are computed once and reused.
    let mut sens: Option<Sensitivity> = None;
    let mut failures = Vec::new();
    for case in CASES {
        let path = format!("bags/identify/{}", case.bag);
        let bag = gearbox_twin::bag::BagReader::open(&path).unwrap();
        let measured = data::read(&bag, None, 4).unwrap();
        assert!(
            measured
                .provenance
                .iter()
                .any(|(k, v)| k == "gearbox_twin.tier" && v == "reference"),
            "{path}: not reference-tier data: {:?}",
            measured.provenance
        );
        let (id, s) = identify(&cfg, &tables, &measured, &options, sens.take()).unwrap();
        sens = Some(s);
        let est = estimates(&id, options.resolution);
        match check(case, &est, options.resolution) {
            Ok(msg) => eprintln!(
                "{}: ok: {msg} (χ² {:.0} → {:.0}, scale {:.2})",
                case.bag, id.solution.chi2_nominal, id.solution.chi2, id.solution.scale
            ),
            Err(msg) => {
                eprintln!("{}: FAILED: {msg}", case.bag);
                failures.push(format!("{}: {msg}", case.bag));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
