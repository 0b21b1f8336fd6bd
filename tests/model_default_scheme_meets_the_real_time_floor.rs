//! TEST GOAL: the presets' integration scheme and step (issue 16) get the loads a twin needs
//! right against the convergence reference, with the floor's tolerances.
//!
//! Reference: the finest step (1e-6 s, HHT-α) of `tests/data/dt_sweep.json` (scripts/dt-sweep:
//! `simulate`, real-time tier, one carrier revolution after 0.03 s, 12 steps from 1e-4 s; at
//! 1e-6 s the fastest modes, ≈ 14 kHz, have Ωh < 0.09). The presets' rows come from
//! `tests/data/scheme_sweep.json` (scripts/scheme-sweep, the same runs per scheme and step),
//! and the first test reruns them here, so the numbers are the code's.
//!
//! Tolerances (the floor): for every 4-planet case (nominal, planet 1 tangential
//! 25 µm, sun position 50 µm, every error type at 25 µm) and the 3-planet sun position case,
//! - the sun force's mean |F| resolved to 4 kHz (`Summary::sun_bearing_resolved`) within 5%,
//!   and (4 planets) its third-mesh-harmonic amplitude in the carrier frame within 5%;
//! - the carrier's resolved mean and every planet's mean within 1%, every planet's peak
//!   within 5%.
//!
//! One exception, stated rather than passed: the 4-planet nominal carrier, whose resolved mean
//! |F| (452 N, 2.4% of a planet's load: the vibration of a force whose mean vector is zero) is
//! +1.9% at 1e-4 s (8.6 N, 0.05% of a planet's load); the test holds it to ±1 point so it cannot
//! grow unnoticed.
//!
//! The full-band sun and carrier mean |F| of a balanced set is not a floor quantity: above
//! 4 kHz it is the ~11 kHz sun translational modes resonating with the 19th mesh harmonic
//! (ζ ≈ 0.35%), which grows at every step down to 1e-6 s (4 planets nominal: 257 N at 1e-5 s,
//! 531 N at 1e-6 s, while the resolved mean stays at 233–234 N from 1.25e-5 s down).
//! 3 equally spaced planets without errors: sun and carrier zero by symmetry (below 1e-9 of a
//! planet's load).

mod common;

use gearbox_twin::config::{GearboxConfig, OH58_3PLANET_YAML, OH58_4PLANET_YAML};
use serde_json::Value;

const REFERENCE: &str = include_str!("data/dt_sweep.json");
const SCHEMES: &str = include_str!("data/scheme_sweep.json");

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

fn preset(name: &str) -> GearboxConfig {
    let text = match name {
        "oh58-4planet" => OH58_4PLANET_YAML,
        "oh58-3planet" => OH58_3PLANET_YAML,
        other => panic!("unknown preset {other}"),
    };
    GearboxConfig::from_yaml_str(text).expect("preset")
}

/// The presets' row of `case` in the scheme sweep.
fn presets_row<'a>(schemes: &'a Value, name: &str, cfg: &GearboxConfig) -> &'a Value {
    schemes["cases"][name]["runs"]
        .as_array()
        .expect("runs")
        .iter()
        .find(|r| {
            r["scheme"].as_str() == Some(cfg.solver.scheme.name())
                && (f(&r["time_step"]) / cfg.solver.time_step.si() - 1.0).abs() < 1e-9
        })
        .unwrap_or_else(|| {
            panic!(
                "{name}: no run of {} at {} s in tests/data/scheme_sweep.json: rerun scripts/scheme-sweep",
                cfg.solver.scheme.name(),
                cfg.solver.time_step.si()
            )
        })
}

#[test]
fn the_committed_rows_of_the_presets_scheme_are_this_models() {
    let (reference, schemes): (Value, Value) = (
        serde_json::from_str(REFERENCE).unwrap(),
        serde_json::from_str(SCHEMES).unwrap(),
    );
    let mut compared = 0;
    for (name, case) in reference["cases"].as_object().unwrap() {
        let cfg = preset(case["preset"].as_str().unwrap());
        let s = common::simulate_sweep_case(&cfg, case["errors"].as_str().unwrap());
        let r = presets_row(&schemes, name, &cfg);
        let mut pairs = vec![
            (s.sun_bearing_resolved.mean, &r["sun_resolved"]["mean"]),
            (s.sun_bearing.max, &r["sun"]["max"]),
            (
                s.sun_bearing_third_mesh_harmonic,
                &r["sun_third_mesh_harmonic"],
            ),
            (
                s.carrier_bearing_resolved.mean,
                &r["carrier_resolved"]["mean"],
            ),
        ];
        pairs.extend(common::planet_rows(&s, r));
        compared += common::assert_reproduces(&pairs, name, "scripts/scheme-sweep");
    }
    assert!(compared >= 6 * 10, "{compared}");
}

#[test]
fn the_presets_scheme_meets_the_floor_against_the_fine_reference() {
    let (reference, schemes): (Value, Value) = (
        serde_json::from_str(REFERENCE).unwrap(),
        serde_json::from_str(SCHEMES).unwrap(),
    );
    let mut judged = 0;
    for (name, case) in reference["cases"].as_object().unwrap() {
        let cfg = preset(case["preset"].as_str().unwrap());
        let r = presets_row(&schemes, name, &cfg);
        let runs = case["runs"].as_array().unwrap();
        let x = runs.last().unwrap();
        assert!(
            f(&x["time_step"]) <= 1e-6 * (1.0 + 1e-9),
            "{name}: the reference step"
        );
        let planet = f(&x["planets"][0]["mean"]);
        if name == "3p_nominal" {
            for body in ["sun", "carrier"] {
                assert!(f(&r[body]["max"]) <= 1e-9 * planet, "{name}: {body}");
            }
        } else {
            let sun = rel(f(&r["sun_resolved"]["mean"]), f(&x["sun_resolved"]["mean"]));
            let carrier = rel(
                f(&r["carrier_resolved"]["mean"]),
                f(&x["carrier_resolved"]["mean"]),
            );
            eprintln!("{name}: sun resolved mean {sun:+.4}, carrier {carrier:+.4}");
            assert!(sun.abs() <= 0.05, "{name}: sun resolved mean {sun:+.4}");
            if name == "4p_nominal" {
                assert!(
                    (carrier - 0.019).abs() <= 0.01,
                    "{name}: carrier resolved mean {carrier:+.4}, stated +0.019"
                );
            } else {
                assert!(
                    carrier.abs() <= 0.01,
                    "{name}: carrier resolved mean {carrier:+.4}"
                );
            }
            judged += 2;
            if name.starts_with("4p") {
                let h = rel(
                    f(&r["sun_third_mesh_harmonic"]),
                    f(&x["sun_third_mesh_harmonic"]),
                );
                eprintln!("{name}: sun 3 f_m amplitude {h:+.4}");
                assert!(h.abs() <= 0.05, "{name}: sun 3 f_m amplitude {h:+.4}");
                judged += 1;
            }
        }
        for (i, (p, q)) in r["planets"]
            .as_array()
            .unwrap()
            .iter()
            .zip(x["planets"].as_array().unwrap())
            .enumerate()
        {
            let (mean, peak) = (
                rel(f(&p["mean"]), f(&q["mean"])),
                rel(f(&p["max"]), f(&q["max"])),
            );
            eprintln!("{name}, planet {}: mean {mean:+.4}, peak {peak:+.4}", i + 1);
            assert!(
                mean.abs() <= 0.01,
                "{name}, planet {}: mean {mean:+.4}",
                i + 1
            );
            assert!(
                peak.abs() <= 0.05,
                "{name}, planet {}: peak {peak:+.4}",
                i + 1
            );
            judged += 2;
        }
    }
    // 5 loaded cases × 2 + 4 harmonics + 22 planets × 2.
    assert_eq!(judged, 10 + 4 + 44);
}
