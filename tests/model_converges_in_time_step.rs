//! TEST GOAL: what each time step of HHT-α gets right, against the convergence reference of a
//! sweep (issue 15, decision 3), never against one other coarse step. (The presets' SDIRK
//! scheme is held to the same reference in tests/model_default_scheme_meets_the_real_time_floor.rs;
//! this file pins `solver.scheme: hht`, the scheme of the sweep and of the study.)
//!
//! Reference: `tests/data/dt_sweep.json`, made by `scripts/dt-sweep`: `simulate` (real-time
//! tier, the presets with the carrier held) over one carrier revolution after 0.03 s, at 12
//! steps from 1e-4 s down to 1e-6 s, for six cases (4 planets: nominal, planet 1 tangential
//! 25 µm, sun position 50 µm, every error type at 25 µm; 3 planets: nominal, sun position
//! 25 µm). The reference of each case is its finest step, 1e-6 s (below the 5e-6 s the
//! decision asks for): at 1e-6 s the fastest rigid-body modes (≈ 14 kHz) have Ωh < 0.09,
//! where HHT-α's period error is below 0.1% and its numerical damping nil.
//!
//! The tests:
//! 1. The committed sweep is this model's: HHT-α's former preset step (5e-5 s, still the study's)
//!    and 1e-4 s, rerun here,
//!    reproduce their rows of the sweep to 1e-6 (relative, plus 1 mN; bit-identical on the machine
//!    that made them, the margin is for another CPU's rounding in the FE solve), so the
//!    numbers below and in docs/model.md are the code's.
//! 2. Planets (the decision's tolerances): at every step of the sweep each planet's mean force
//!    is within 1% of the reference (measured ≤ 0.02%); at HHT-α's 5e-5 s (the study's step)
//!    each planet's peak is within 5% (measured ≤ 4.1%, 3 planets).
//! 3. Sun and carrier: their force is the small resultant of nearly balanced mesh and pin
//!    forces. Where an error makes it a load (sun position, every error, 3 planets with a sun
//!    error) it converges: at 5e-5 s the sun and carrier means are within 3% of the
//!    reference (measured ≤ 2.6%). Where the set is nominal or nearly so its mean |F| is mostly
//!    vibration of lightly damped high modes that a coarse step damps numerically and the fine
//!    steps resolve: it is *not* converged even between 1.5625e-6 and 1e-6 s (nominal 4
//!    planets: 425 → 531 N). For those cases the test holds the error the docs state at
//!    5e-5 s to ± 3 percentage points, so that it cannot change unnoticed.
//! 4. The sun force's third-mesh-harmonic amplitude (seen from the carrier) converges in the
//!    sweep: within 5% of the reference from 1e-5 s down (measured ≤ 2.5%) in the 4-planet
//!    cases; at 5e-5 s it is 33% low (held to ± 3 points), at 1e-4 s 86% high.
//!
//! Measured at 5e-5 s: planet means ≤ 0.02%, planet peaks ≤ 2.2% (4 planets) and 4.1% (3);
//! sun mean −2.6% (sun position 50 µm), −1.6% (every error), −0.9% (3 planets, sun position).

mod common;

use gearbox_twin::config::{GearboxConfig, OH58_3PLANET_YAML, OH58_4PLANET_YAML, Scheme};
use gearbox_twin::drivers::simulate::Summary;
use gearbox_twin::units::Time;
use serde_json::Value;

const SWEEP: &str = include_str!("data/dt_sweep.json");
/// HHT-α's step in the presets before the SDIRK scheme (and the study's step): the rows the
/// sun and carrier statements below are about.
const HHT_STEP: f64 = 5e-5;
/// The study's other error kinds (`scripts/dt-sweep study-cases`, 5e-5 … 1e-6 s): the
/// accuracy budget's per-case errors (src/drivers/study/budget.rs).
const STUDY_CASES_SWEEP: &str = include_str!("data/dt_sweep_study_cases.json");

fn sweep() -> Value {
    serde_json::from_str(SWEEP).expect("tests/data/dt_sweep.json")
}

fn cases(sweep: &Value) -> Vec<(&String, &Value)> {
    let cases: Vec<_> = sweep["cases"].as_object().expect("cases").iter().collect();
    assert_eq!(cases.len(), 6, "the sweep's six cases");
    cases
}

fn runs(case: &Value) -> &Vec<Value> {
    let runs = case["runs"].as_array().expect("runs");
    assert!(runs.len() >= 10, "a sweep, not a pair of steps");
    runs
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

/// The run of `case` at `dt`.
fn row(case: &Value, dt: f64) -> &Value {
    runs(case)
        .iter()
        .find(|r| (f(&r["time_step"]) / dt - 1.0).abs() < 1e-9)
        .unwrap_or_else(|| panic!("no run at {dt} s"))
}

/// The reference: the finest step of the case.
fn reference(case: &Value) -> &Value {
    let r = runs(case).last().unwrap();
    assert!(f(&r["time_step"]) <= 5e-6, "the reference step");
    r
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

/// Reruns `simulate` for `case` at `dt` (HHT-α) as scripts/dt-sweep does.
fn simulate_case(case: &Value, dt: f64) -> Summary {
    let text = match case["preset"].as_str().unwrap() {
        "oh58-4planet" => OH58_4PLANET_YAML,
        "oh58-3planet" => OH58_3PLANET_YAML,
        other => panic!("unknown preset {other}"),
    };
    let mut cfg = GearboxConfig::from_yaml_str(text).expect("preset");
    cfg.solver.time_step = Time(dt);
    cfg.solver.scheme = Scheme::Hht;
    common::simulate_sweep_case(&cfg, case["errors"].as_str().unwrap())
}

#[test]
fn the_committed_sweep_is_this_models() {
    let sweep = sweep();
    let mut compared = 0;
    for (name, case) in cases(&sweep) {
        for dt in [HHT_STEP, 1e-4] {
            let s = simulate_case(case, dt);
            let r = row(case, dt);
            let mut pairs = vec![
                (s.sun_bearing.mean, &r["sun"]["mean"]),
                (s.sun_bearing.max, &r["sun"]["max"]),
                (
                    s.sun_bearing_third_mesh_harmonic,
                    &r["sun_third_mesh_harmonic"],
                ),
                (s.carrier_bearing.mean, &r["carrier"]["mean"]),
                (s.carrier_bearing.max, &r["carrier"]["max"]),
            ];
            pairs.extend(common::planet_rows(&s, r));
            compared +=
                common::assert_reproduces(&pairs, &format!("{name} at {dt} s"), "scripts/dt-sweep");
        }
    }
    assert!(compared > 100, "{compared}");
}

#[test]
fn planet_loads_are_within_the_decisions_tolerances() {
    let sweep = sweep();
    for (name, case) in cases(&sweep) {
        let reference = reference(case);
        let planets_of = |r: &Value| -> Vec<(f64, f64)> {
            r["planets"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| (f(&p["mean"]), f(&p["max"])))
                .collect()
        };
        let fine = planets_of(reference);
        assert!(fine.len() == 3 || fine.len() == 4);
        for r in runs(case) {
            let dt = f(&r["time_step"]);
            for (i, (c, x)) in planets_of(r).iter().zip(&fine).enumerate() {
                let mean = rel(c.0, x.0);
                assert!(
                    mean.abs() <= 0.01,
                    "{name}, planet {}, {dt} s: mean {mean:+.4}",
                    i + 1
                );
                if dt == HHT_STEP {
                    let peak = rel(c.1, x.1);
                    eprintln!("{name}, planet {}: mean {mean:+.4}, peak {peak:+.4}", i + 1);
                    assert!(
                        peak.abs() <= 0.05,
                        "{name}, planet {}: peak {peak:+.4}",
                        i + 1
                    );
                }
            }
        }
    }
}

#[test]
fn sun_and_carrier_errors_at_the_presets_step_are_as_stated() {
    let sweep = sweep();
    // Mean |F| of the sun and carrier at 5e-5 s against 1e-6 s: converged (±3%) where an error
    // makes them a load; the error docs/model.md states, held to ±3 points, where the set is
    // nearly balanced; zero by symmetry for 3 equally spaced planets without errors: below
    // 1e-9 of a planet's load at every step down to 1.5625e-6 s (measured ≤ 5e-8 N). At 1e-6 s
    // round-off grows into a broken symmetry (sun peak 170 N, carrier 336 N, means 5 and 14 N):
    // DESIGN.md §3's hazard of a perfectly symmetric set once contact can be lost; that row is
    // left out of this check and reported here.
    enum Stated {
        Converged,
        Error { sun: f64, carrier: f64 },
        Zero,
    }
    let stated = [
        (
            "4p_nominal",
            Stated::Error {
                sun: -0.562,
                carrier: -0.414,
            },
        ),
        (
            "4p_planet1_tangential_25um",
            Stated::Error {
                sun: -0.148,
                carrier: -0.076,
            },
        ),
        ("4p_sun_position_50um", Stated::Converged),
        ("4p_every_error_25um", Stated::Converged),
        ("3p_nominal", Stated::Zero),
        ("3p_sun_position_25um", Stated::Converged),
    ];
    for (name, case) in cases(&sweep) {
        let (_, expected) = stated
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{name} not stated"));
        let (r, x) = (row(case, HHT_STEP), reference(case));
        let mean = |r: &Value, body: &str| f(&r[body]["mean"]);
        let (sun, carrier) = (
            rel(mean(r, "sun"), mean(x, "sun")),
            rel(mean(r, "carrier"), mean(x, "carrier")),
        );
        eprintln!("{name}: sun mean {sun:+.3}, carrier mean {carrier:+.3}");
        match expected {
            Stated::Converged => {
                assert!(sun.abs() <= 0.03, "{name}: sun {sun:+.3}");
                assert!(carrier.abs() <= 0.03, "{name}: carrier {carrier:+.3}");
            }
            Stated::Error { sun: s, carrier: c } => {
                assert!(
                    (sun - s).abs() <= 0.03,
                    "{name}: sun {sun:+.3}, stated {s:+.3}"
                );
                assert!(
                    (carrier - c).abs() <= 0.03,
                    "{name}: carrier {carrier:+.3}, stated {c:+.3}"
                );
            }
            Stated::Zero => {
                for r in runs(case).iter().filter(|r| f(&r["time_step"]) > 1e-6) {
                    let planet = f(&r["planets"][0]["mean"]);
                    for body in ["sun", "carrier"] {
                        assert!(f(&r[body]["max"]) <= 1e-9 * planet, "{name}: {body}");
                    }
                }
            }
        }
    }
}

#[test]
fn the_suns_third_mesh_harmonic_converges_in_the_sweep() {
    let sweep = sweep();
    let mut checked = 0;
    for (name, case) in cases(&sweep)
        .into_iter()
        .filter(|(n, _)| n.starts_with("4p"))
    {
        let x = f(&reference(case)["sun_third_mesh_harmonic"]);
        assert!(x > 100.0, "{name}: {x} N");
        for r in runs(case) {
            let dt = f(&r["time_step"]);
            let e = rel(f(&r["sun_third_mesh_harmonic"]), x);
            if dt <= 1e-5 {
                assert!(e.abs() <= 0.05, "{name} at {dt} s: {e:+.3}");
                checked += 1;
            }
            if dt == HHT_STEP {
                assert!(
                    (e + 0.33).abs() <= 0.03,
                    "{name} at {dt} s: {e:+.3}, stated −0.33"
                );
            }
        }
    }
    assert!(checked >= 20, "{checked}");
}

#[test]
fn the_committed_study_case_sweep_is_this_models_at_the_studys_step() {
    let sweep: Value = serde_json::from_str(STUDY_CASES_SWEEP).unwrap();
    let cases = sweep["cases"].as_object().unwrap();
    assert_eq!(cases.len(), 17, "every other error kind of the study");
    for (name, case) in cases {
        let r = case["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| f(&r["time_step"]) == 5e-5)
            .unwrap_or_else(|| panic!("{name}: no run at 5e-5 s"));
        let s = simulate_case(case, 5e-5);
        common::assert_reproduces(
            &[
                (s.sun_bearing.mean, &r["sun"]["mean"]),
                (s.sun_bearing.max, &r["sun"]["max"]),
                (s.carrier_bearing.mean, &r["carrier"]["mean"]),
                (s.planet_bearing[0].max, &r["planets"][0]["max"]),
            ],
            name,
            "scripts/dt-sweep study-cases",
        );
    }
}
