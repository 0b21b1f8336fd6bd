//! TEST GOAL: the paper's presets hold the carrier in translation (issue 15, decision 1): its
//! x, y are removed by a constraint, and its "bearing force" is the support's reaction.
//! - The reaction is the constraint force of the eliminated rows, (K q − f) of the carrier;
//!   reference: Newton's third law on the planet pins, i.e. minus the sum of the pin forces on
//!   the carrier, which the model reports separately as the planet bearing forces (spring
//!   stretch of each pin bearing). They agree at every step within 1e-9 of the planet load scale
//!   (Σ|F_planet|), with 4 planets and every error type at once, through a torque reversal.
//! - 3 equally spaced planets in normal conditions: by symmetry the sun and carrier forces are
//!   zero; bounded here by 1e-6 of the mean planet force (round-off of a symmetric state).

mod common;

use gearbox_twin::config::CarrierSupport;
use gearbox_twin::manufacturing::{ManufacturingErrors, ToothRunError};
use gearbox_twin::model::StepInput;

#[test]
fn the_carrier_reaction_is_minus_the_sum_of_the_pin_forces_at_every_step() {
    let cfg = common::four_planet();
    assert_eq!(cfg.bearings.carrier, CarrierSupport::Fixed);
    assert!(cfg.carrier.is_none());
    let errors = ManufacturingErrors {
        sun_position_x: 10e-6,
        ring_position_x: 5e-6,
        planet_radial: vec![5e-6],
        planet_tangential: vec![20e-6, 0.0, -8e-6],
        sun_runout: 7e-6,
        planet_runout: vec![0.0, 6e-6],
        planet_thickness: vec![0.0, 0.0, 10e-6],
        sun_thickness: ToothRunError {
            thickness: 12e-6,
            first_tooth: 0,
            tooth_count: 7,
        },
        ..Default::default()
    };
    let (mut model, input) = common::model_at_operating_point(&cfg, &errors);
    let steps = (0.04 / model.time_step()).round() as usize;
    let mut checked = 0;
    for k in 0..steps {
        // A torque reversal half way: the reaction must follow through the backlash too.
        let torque = if k < steps / 2 {
            input.sun_torque
        } else {
            -input.sun_torque
        };
        let o = model
            .step(&StepInput {
                sun_torque: torque,
                ..input
            })
            .unwrap();
        let scale: f64 = o.planets.iter().map(|p| p.magnitude).sum();
        for d in 0..2 {
            let pins_on_carrier: f64 = o.planets.iter().map(|p| -p.vector[d]).sum();
            let reaction = o.carrier.vector[d];
            assert!(
                (reaction + pins_on_carrier).abs() <= 1e-9 * scale,
                "step {k}, axis {d}: reaction {reaction} N, pin forces {pins_on_carrier} N"
            );
        }
        checked += 1;
    }
    assert_eq!(checked, steps);
    assert!(steps >= 200, "{steps} steps");
}

#[test]
fn three_equally_spaced_planets_leave_sun_and_carrier_unloaded() {
    let cfg = common::three_planet();
    let (mut model, input) =
        common::model_at_operating_point(&cfg, &ManufacturingErrors::default());
    let steps = (0.04 / model.time_step()).round() as usize;
    let (mut worst_sun, mut worst_carrier, mut planet) = (0.0f64, 0.0f64, 0.0);
    for _ in 0..steps {
        let o = model.step(&input).unwrap();
        worst_sun = worst_sun.max(o.sun.magnitude);
        worst_carrier = worst_carrier.max(o.carrier.magnitude);
        planet += o.planets[0].magnitude / steps as f64;
    }
    println!(
        "3 planets: sun ≤ {worst_sun:e} N, carrier ≤ {worst_carrier:e} N, planet mean {planet:.1} N"
    );
    assert!(planet > 1000.0, "the planets carry the load: {planet} N");
    assert!(worst_sun <= 1e-6 * planet, "sun {worst_sun} N");
    assert!(worst_carrier <= 1e-6 * planet, "carrier {worst_carrier} N");
}
