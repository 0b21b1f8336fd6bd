//! TEST GOAL: the dynamic model (FE tables + contact LCP + HHT-α) conserves torque and shares
//! load as statics and symmetry demand. References and tolerances:
//! - torque balance (statics): the mean of Σ sun-mesh normal load × sun base radius equals the
//!   input torque, and the mean carrier torque from the planet pins equals input × ratio
//!   (Zs+Zr)/Zs, both within 0.5% (issue 4);
//! - symmetry: three equally spaced, in-phase planets carry equal loads at every step (0.1%)
//!   and leave the sun and carrier bearings unloaded (< 1% of a planet's force);
//! - four planets at 0°, 91.4°, 180°, 271.4°: each mean LS within 25% ± 2% (paper §3.1);
//! - planet 1 tangential position error (paper §3.2): planet 1 carries the highest mean load,
//!   and 50 µm shifts its mean LS twice as far as 25 µm (2 ± 0.3); a 25 µm radial error
//!   shifts it by less than a fifth of the 25 µm tangential shift (issue 4).

mod common;

use common::*;
use gearbox_twin::config::GearboxConfig;
use gearbox_twin::geometry::GearSet;
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::model::StepOutput;

/// Settles for 30 ms (the transient decays with μ = 479/s in ~5 ms), then records one
/// carrier revolution's worth of steps or `record` steps, whichever is given.
fn run(
    cfg: &GearboxConfig,
    errors: &ManufacturingErrors,
    record: usize,
) -> (GearSet, Vec<StepOutput>) {
    let set = GearSet::new(cfg).unwrap();
    let (mut model, input) = model_at_operating_point(cfg, errors);
    for _ in 0..300 {
        model.step(&input).unwrap();
    }
    let outputs = (0..record)
        .map(|_| model.step(&input).unwrap().clone())
        .collect();
    (set, outputs)
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n as f64
}

#[test]
fn three_equal_planets_share_equally_and_leave_sun_and_carrier_unloaded() {
    let (_, out) = run(&three_planet(), &ManufacturingErrors::default(), 300);
    for o in &out {
        let f = o.planets[0].magnitude;
        for p in &o.planets {
            assert!(
                (p.magnitude - f).abs() <= 1e-3 * f,
                "t = {}: planets {:?}",
                o.time,
                o.planets
            );
        }
        assert!(
            o.sun.magnitude < 0.01 * f && o.carrier.magnitude < 0.01 * f,
            "t = {}: sun {} carrier {}",
            o.time,
            o.sun.magnitude,
            o.carrier.magnitude
        );
    }
}

#[test]
fn torque_balances_on_the_sun_and_the_carrier() {
    let cfg = four_planet();
    let (set, out) = run(&cfg, &ManufacturingErrors::default(), 600);
    let torque = cfg.operating_point.input_torque.si();
    let sun = mean(
        out.iter()
            .map(|o| o.sun_mesh_load.iter().sum::<f64>() * set.sun.base_radius),
    );
    assert!(
        (sun - torque).abs() < 5e-3 * torque,
        "sun mesh torque {sun} vs input {torque}"
    );
    // Carrier: Σ pin force (the planet bearing's force on the pin, −F on the planet) × arm.
    let carrier = mean(out.iter().map(|o| {
        set.planets
            .iter()
            .zip(&o.planets)
            .map(|(p, f)| {
                let phi = o.carrier_angle + p.angle;
                let tangent = [-phi.sin(), phi.cos()];
                -(f.vector[0] * tangent[0] + f.vector[1] * tangent[1]) * set.centre_distance
            })
            .sum::<f64>()
    }));
    let expected = torque * set.kinematics.ratio;
    assert!(
        (carrier.abs() - expected).abs() < 5e-3 * expected,
        "carrier torque {carrier} vs {expected}"
    );
}

#[test]
fn four_unequally_spaced_planets_share_about_a_quarter_each() {
    let (_, out) = run(&four_planet(), &ManufacturingErrors::default(), 600);
    let mut peak: f64 = 0.0;
    for i in 0..4 {
        let ls = mean(out.iter().map(|o| o.load_sharing[i]));
        assert!((ls - 0.25).abs() < 0.02, "planet {}: mean LS {ls}", i + 1);
        peak = peak.max(out.iter().map(|o| o.load_sharing[i]).fold(0.0, f64::max));
    }
    // Overload sharing (peak LS over 1/N) is small: measured 1.03 to 1.05 here.
    assert!(peak / 0.25 < 1.1, "overload sharing {}", peak / 0.25);
}

#[test]
fn planet_tangential_error_loads_planet_one_in_proportion() {
    let cfg = four_planet();
    let (_, nominal) = run(&cfg, &ManufacturingErrors::default(), 600);
    let ls = |out: &[StepOutput], i: usize| mean(out.iter().map(|o| o.load_sharing[i]));
    let shift = |e: f64| {
        let errors = ManufacturingErrors {
            planet_tangential: vec![e],
            ..Default::default()
        };
        let (_, out) = run(&cfg, &errors, 600);
        for i in 1..4 {
            assert!(
                ls(&out, 0) > ls(&out, i),
                "{e}: planet 1 LS {} ≤ planet {} LS {}",
                ls(&out, 0),
                i + 1,
                ls(&out, i)
            );
        }
        ls(&out, 0) - ls(&nominal, 0)
    };
    let (s25, s50) = (shift(25e-6), shift(50e-6));
    eprintln!("planet 1 mean LS shift: {s25:.5} (25 µm), {s50:.5} (50 µm)");
    assert!(
        s25 > 0.0 && (s50 / s25 - 2.0).abs() < 0.3,
        "LS shifts {s25} (25 µm) and {s50} (50 µm)"
    );
    // A radial pin error moves the planet along the line of centres, nearly normal to both
    // lines of action, so it barely changes the load share (paper §3.2: "close to normal").
    let radial = ManufacturingErrors {
        planet_radial: vec![25e-6],
        ..Default::default()
    };
    let (_, out) = run(&cfg, &radial, 600);
    let s_radial = ls(&out, 0) - ls(&nominal, 0);
    eprintln!("planet 1 mean LS shift: {s_radial:.5} (radial 25 µm)");
    assert!(
        s_radial.abs() < s25 / 5.0,
        "radial 25 µm shifts LS by {s_radial}, tangential 25 µm by {s25}"
    );
}
