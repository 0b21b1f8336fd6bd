//! Shared helpers of the `identify` acceptance tests on the committed reference-tier bags of
//! bags/identify/ (scripts/make-identify-data): the acceptance check of one case (issue 17's
//! tolerances), the runout phase a record starts at, and the planets-only view of a bag.
#![allow(dead_code)]

use gearbox_twin::bag::{BagReader, BagWriter, QosProfile};
use gearbox_twin::config::GearboxConfig;
use gearbox_twin::monitor::identify::report::{ErrorEstimate, estimates};
use gearbox_twin::monitor::identify::solve::Status;
use gearbox_twin::monitor::identify::{IdentifyOptions, Sensitivity, data, identify};
use gearbox_twin::msgs::{BearingLoads, OperatingPoint};

/// One committed bag and its truth.
pub struct Case {
    pub bag: &'static str,
    /// The true errors' names and values [m] (a runout: its signed amplitude along tooth 0);
    /// empty for the error-free gearbox.
    pub truth: &'static [(&'static str, f64)],
}

pub fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// Where the gears' tooth-0 axes are at the record's first operating point, as `identify`
/// measures phases (the sun's angle relative to the carrier, each planet's angle relative to
/// the carrier), from model time 0 (the assembly pose) at a constant speed: (sun, planet) [deg].
/// Independent of the code under test: closed-form kinematics of the tooth counts (the carrier
/// turns zs/(zs+zr) per sun turn; a planet turns −zs/zp per turn of the sun relative to the
/// carrier). Asserts that the carrier has turned whole revolutions (then the meshes are as in
/// the assembly pose and a runout along tooth 0 is one at this phase).
pub fn start_phases(cfg: &GearboxConfig, measured: &data::Measured) -> (f64, f64) {
    let (zs, zp, zr) = (
        cfg.gears.sun.teeth as f64,
        cfg.gears.planet.teeth as f64,
        cfg.gears.ring.teeth as f64,
    );
    let (_, first) = &measured.operating_points[0];
    // Model time 0's ROS time: the `simulate --start-time` the bag's provenance names
    // (scripts/make-identify-data), else 0 (bags made before simulate had the option).
    let origin = measured
        .provenance
        .iter()
        .find(|(k, _)| k == "gearbox_twin.made_by")
        .and_then(|(_, v)| v.split("--start-time ").nth(1))
        .map_or(0, |rest| {
            let time = rest.split([' ', ';']).next().unwrap_or_default();
            gearbox_twin::drivers::simulate::parse_start_time(time)
                .unwrap_or_else(|e| panic!("the provenance's --start-time {time}: {e}"))
        });
    let t = (first.header.stamp.to_nanos() - origin) as f64 * 1e-9;
    for (_, op) in &measured.operating_points {
        assert_eq!(op.input_speed, first.input_speed, "a constant speed");
    }
    let sun = first.input_speed * t;
    let carrier = sun * zs / (zs + zr);
    let turns = carrier / std::f64::consts::TAU;
    assert!(
        (turns - turns.round()).abs() < 1e-6,
        "the record starts after {turns} carrier revolutions, not a whole number"
    );
    let relative = sun - carrier;
    let planet = -relative * zs / zp;
    (
        relative.to_degrees().rem_euclid(360.0),
        planet.to_degrees().rem_euclid(360.0),
    )
}

/// The true phase [deg] of a runout named `name` with signed amplitude `value`, in a record
/// that starts at `phases` (see [`start_phases`]).
pub fn runout_phase(name: &str, value: f64, phases: (f64, f64)) -> Option<f64> {
    let base = if name == "sun_runout" {
        phases.0
    } else if name.starts_with("planet_runout") {
        phases.1
    } else {
        return None;
    };
    Some((base + if value < 0.0 { 180.0 } else { 0.0 }).rem_euclid(360.0))
}

/// Issue 17's acceptance on one case: the true error named correctly (estimated, or listed as
/// indistinguishable from the one estimated: a fixed ring's runout and its position error are
/// the same geometry, as are a planet's tangential pin error and twice its tooth thickness
/// error), no other error estimated, its size within ±`tol` and a runout's phase within 15°;
/// OR the true error reported as not identifiable (any error estimated in its place listing
/// it as indistinguishable, with its size within ±`tol`), which counts only with its evidence
/// (its σ, alone or beside the estimated errors, above the resolution). With several true
/// errors each must be estimated itself. The error-free gearbox: nothing estimated and every
/// resolvable error consistent with zero (within 3σ, or under the resolution).
pub fn check(
    case: &Case,
    est: &[ErrorEstimate],
    resolution: f64,
    tol: f64,
    phases: (f64, f64),
) -> Result<String, String> {
    let estimated: Vec<&ErrorEstimate> = est
        .iter()
        .filter(|e| e.status == Status::Estimated)
        .collect();
    let line = |e: &ErrorEstimate| format!("{}: {}", e.name, e.verdict);
    let all: Vec<String> = estimated.iter().map(|e| line(e)).collect();
    if case.truth.is_empty() {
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
    }
    let phase_ok = |e: &ErrorEstimate, name: &str, value: f64| -> Result<(), String> {
        if let Some(ph) = runout_phase(name, value, phases) {
            let got = e
                .phase
                .ok_or_else(|| format!("{name}: no phase: {}", e.verdict))?;
            if angle_diff(got.to_degrees(), ph) > 15.0 {
                return Err(format!(
                    "{name}: phase {} is not within 15° of {ph:.1}°",
                    e.verdict
                ));
            }
        }
        Ok(())
    };
    if case.truth.len() > 1 {
        if estimated.len() != case.truth.len() {
            return Err(format!(
                "expected {} estimated errors {:?}, got {all:?}",
                case.truth.len(),
                case.truth
            ));
        }
        for &(name, value) in case.truth {
            let e = estimated
                .iter()
                .find(|e| e.name == name)
                .ok_or_else(|| format!("{name} not estimated: {all:?}"))?;
            let v = e.value.unwrap();
            let size_ok = if runout_phase(name, value, phases).is_some() {
                (v - value.abs()).abs() <= tol
            } else {
                (v - value).abs() <= tol
            };
            if !size_ok {
                return Err(format!(
                    "{name}: {} is not within ±{} µm of {} µm",
                    e.verdict,
                    tol * 1e6,
                    value * 1e6
                ));
            }
            phase_ok(e, name, value)?;
        }
        return Ok(all.join("; "));
    }
    let (name, value) = case.truth[0];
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
                Some((_, _, v)) if (v.abs() - value.abs()).abs() <= tol => {}
                _ => {
                    return Err(format!(
                        "{name} not identifiable, but {} is claimed in its place without listing it (within ±{} µm) as indistinguishable",
                        line(e),
                        tol * 1e6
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
    let runout = runout_phase(name, value, phases).is_some();
    // Named: estimated, or listed as indistinguishable from the estimated one (then its
    // size is the one it would have in the estimate's place).
    let v = if e.name == name {
        e.value.unwrap()
    } else if let Some((_, _, v)) = e.alternatives.iter().find(|(n, _, _)| n == name) {
        *v
    } else {
        return Err(format!("expected {name}, estimated {all:?}"));
    };
    let want = if runout { value.abs() } else { value };
    if (v.abs() - want.abs()).abs() > tol || (!runout && v.signum() != want.signum()) {
        return Err(format!(
            "{name}: {} is not within ±{} µm of {} µm",
            e.verdict,
            tol * 1e6,
            want * 1e6
        ));
    }
    if runout {
        if e.name != name {
            return Err(format!(
                "{name}: a runout must be estimated itself (its phase), estimated {all:?}"
            ));
        }
        phase_ok(e, name, value)?;
    }
    Ok(line(e))
}

/// The bag `path` as measured on the planets only: a copy in `dir` with the sun's and the
/// carrier's mean force NaN in every window (bearings without a sensor), read back.
pub fn planets_only(path: &str, dir: &std::path::Path, planets: usize) -> data::Measured {
    let src = BagReader::open(path).unwrap();
    let ops = src
        .decode_topic::<OperatingPoint>("/operating_point")
        .unwrap();
    let ms = src
        .decode_topic::<BearingLoads>("/measured/bearing_loads")
        .unwrap();
    let out = dir.join(path.replace('/', "_"));
    let mut bag = BagWriter::create(&out).unwrap();
    let qos = QosProfile::reliable(10);
    let t_op = bag
        .add_topic::<OperatingPoint>("/operating_point", &qos)
        .unwrap();
    let t_m = bag
        .add_topic::<BearingLoads>("/measured/bearing_loads", &qos)
        .unwrap();
    for (t, op) in &ops {
        bag.write(&t_op, *t, op).unwrap();
    }
    for (t, mut m) in ms {
        for b in [&mut m.sun, &mut m.carrier] {
            b.mean_force.x = f64::NAN;
            b.mean_force.y = f64::NAN;
        }
        bag.write(&t_m, t, &m).unwrap();
    }
    bag.finish().unwrap();
    let bag = BagReader::open(&out).unwrap();
    let m = data::read(&bag, None, planets).unwrap();
    assert_eq!(
        m.channels.len(),
        2 * planets,
        "planets only: {:?}",
        m.channels
    );
    m
}

/// Which bearings' loads a run uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sensors {
    /// Every bearing the bag measured (planets, sun and carrier).
    All,
    /// The planets' only.
    Planets,
}

/// The options of the error acceptance tests: `identify`'s defaults on 2 threads, without the
/// calibration unknowns (one model run each per sensitivity and per estimate: the CI budget;
/// tests/identify_calibration_unknowns_reference_tier.rs is theirs).
pub fn options() -> IdentifyOptions {
    IdentifyOptions {
        threads: 2,
        calibrate: false,
        ..IdentifyOptions::default()
    }
}

/// Runs `identify` with `options` on every case (bags/identify/NAME) and checks each; one
/// sensitivity for all (the cases of one set share their inputs), restricted to the planets'
/// rows for `Sensors::Planets`. Prints a line per case; returns the failures.
pub fn run_cases(
    cfg: &GearboxConfig,
    cases: &[Case],
    sensors: Sensors,
    tol: f64,
    options: &IdentifyOptions,
    sens: &mut Option<Sensitivity>,
) -> Vec<String> {
    let tables = gearbox_twin::node::tables(cfg, &gearbox_twin::fe::cache::default_dir()).unwrap();
    let planets = cfg.layout.planet_angles.len();
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for case in cases {
        let path = format!("bags/identify/{}", case.bag);
        let bag = BagReader::open(&path).unwrap();
        let full = data::read(&bag, None, planets).unwrap();
        assert!(
            full.provenance
                .iter()
                .any(|(k, v)| k == "gearbox_twin.tier" && v == "reference"),
            "{path}: not reference-tier data: {:?}",
            full.provenance
        );
        // The phases from the whole bag (its provenance names model time 0's ROS time).
        let phases = start_phases(cfg, &full);
        let measured = match sensors {
            Sensors::All => full,
            Sensors::Planets => planets_only(&path, dir.path(), planets),
        };
        // Keep the sensitivity of every channel for the next case (identify returns the one
        // it used, restricted for the planets only): replaced only when it did not serve.
        let served = sens
            .as_ref()
            .is_some_and(|s| s.restricted(&measured, options).is_some());
        let (id, used) = identify(cfg, &tables, &measured, options, sens.clone()).unwrap();
        if !served {
            *sens = Some(used);
        }
        let est = estimates(&id, options.resolution);
        match check(case, &est, options.resolution, tol, phases) {
            Ok(msg) => eprintln!(
                "{} ({sensors:?}): ok: {msg} (χ² {:.0} → {:.0}, scale {:.2}; {} model runs)",
                case.bag, id.solution.chi2_nominal, id.solution.chi2, id.solution.scale, id.runs
            ),
            Err(msg) => {
                eprintln!("{} ({sensors:?}): FAILED: {msg}", case.bag);
                for e in &est {
                    eprintln!("    {}: {}", e.name, e.verdict);
                }
                failures.push(format!("{} ({sensors:?}): {msg}", case.bag));
            }
        }
    }
    failures
}
