//! TEST GOAL: the real-time tier (the presets: SDIRK3, dt = 1e-4 s) stays stable and accurate at light load, where
//! tooth pairs come in and out of contact within a step (issue 7 found the model diverging at
//! 10% torque with α = −0.05 and HHT-averaged contact loads). Reference: the same model at
//! dt = 2.5e-5 s (a finer model). Tolerances: planet 1's mean bearing force within 1%, its
//! peak within 5%, at 1%, 5%, 10% and 30% of the rated torque with 4 and 3 planets; and a
//! torque ramp from zero to rated over 0.1 s never exceeds 1.2 × the rated planet force.

mod common;

use common::*;
use gearbox_twin::config::GearboxConfig;
use gearbox_twin::model::{Model, StepInput};

fn model(cfg: &GearboxConfig) -> Model {
    Model::new(cfg, &tables(cfg)).unwrap()
}

/// Mean and peak of planet 1's bearing force over 0.05 s after 0.05 s at `torque`.
fn planet_force(cfg: &GearboxConfig, torque: f64) -> (f64, f64) {
    let mut m = model(cfg);
    let input = StepInput {
        sun_speed: cfg.operating_point.input_speed.si(),
        sun_torque: torque,
    };
    let dt = m.time_step();
    for _ in 0..(0.05 / dt).round() as usize {
        m.step(&input).unwrap();
    }
    let steps = (0.05 / dt).round() as usize;
    let (mut mean, mut peak) = (0.0, 0.0_f64);
    for _ in 0..steps {
        let f = m.step(&input).unwrap().planets[0].magnitude;
        mean += f / steps as f64;
        peak = peak.max(f);
    }
    (mean, peak)
}

#[test]
fn light_load_matches_the_finer_time_step() {
    for (name, yaml) in [("4 planets", four_planet()), ("3 planets", three_planet())] {
        let rated = yaml.operating_point.input_torque.si();
        let fine = {
            let mut c = yaml.clone();
            c.solver.time_step = gearbox_twin::units::Time::parse("2.5e-5 s").unwrap();
            c
        };
        for share in [0.01, 0.05, 0.1, 0.3] {
            let (m1, p1) = planet_force(&yaml, share * rated);
            let (m2, p2) = planet_force(&fine, share * rated);
            eprintln!(
                "{name}, {:.0}% torque: planet 1 mean {m1:.1} / {m2:.1} N, peak {p1:.1} / {p2:.1} N",
                100.0 * share
            );
            assert!(
                (m1 - m2).abs() <= 0.01 * m2,
                "{name} {share}: mean {m1} vs {m2}"
            );
            assert!(
                (p1 - p2).abs() <= 0.05 * p2,
                "{name} {share}: peak {p1} vs {p2}"
            );
        }
    }
}

#[test]
fn a_torque_ramp_from_zero_stays_bounded() {
    let cfg = four_planet();
    let mut m = model(&cfg);
    let rated = cfg.operating_point.input_torque.si();
    let speed = cfg.operating_point.input_speed.si();
    let dt = m.time_step();
    let ramp = (0.1 / dt).round() as usize;
    let mut peak = 0.0_f64;
    for k in 0..ramp + 500 {
        let torque = rated * (k as f64 / ramp as f64).min(1.0);
        let o = m
            .step(&StepInput {
                sun_speed: speed,
                sun_torque: torque,
            })
            .unwrap();
        peak = o.planets.iter().map(|p| p.magnitude).fold(peak, f64::max);
    }
    // Rated: about 18.5 kN per planet (tests/model_balances_torque_and_shares_load.rs).
    assert!(
        peak < 1.2 * 18.6e3,
        "peak planet force {peak} N during the ramp"
    );
}
