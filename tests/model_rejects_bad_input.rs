//! TEST GOAL: bad input to the dynamic model is a clear error that names the field and its
//! valid range, or a quarantined step that names the body; never a panic, and the model's
//! state is untouched (issue 4). Reference for "untouched": a second model that never saw the
//! bad input, stepped with the same valid inputs; bearing forces equal within 1e-9 relative
//! (the LCP's warm start may differ, which changes round-off only).

mod common;

use common::*;
use gearbox_twin::fe::cache;
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::model::{Model, ModelError, StepInput};
use std::path::Path;

fn models() -> (Model, Model, StepInput) {
    let cfg = four_planet();
    let set = gear_set(&cfg);
    let (tables, _) =
        cache::load_or_compute(&cfg, &set, Path::new(env!("CARGO_TARGET_TMPDIR"))).unwrap();
    let input = StepInput {
        sun_speed: cfg.operating_point.input_speed.si(),
        sun_torque: cfg.operating_point.input_torque.si(),
    };
    let mut a = Model::new(&cfg, &tables).unwrap();
    let mut b = Model::new(&cfg, &tables).unwrap();
    for _ in 0..50 {
        a.step(&input).unwrap();
        b.step(&input).unwrap();
    }
    (a, b, input)
}

/// Steps both models 20 times with `input` and checks they agree.
fn assert_same_course(a: &mut Model, b: &mut Model, input: &StepInput) {
    for _ in 0..20 {
        let x = a.step(input).unwrap().clone();
        let y = b.step(input).unwrap();
        assert_eq!(x.time, y.time);
        for (p, q) in x.planets.iter().zip(&y.planets) {
            assert!(
                (p.magnitude - q.magnitude).abs() <= 1e-9 * q.magnitude,
                "{} against {}",
                p.magnitude,
                q.magnitude
            );
        }
    }
}

#[test]
fn non_finite_or_negative_speed_and_torque_are_rejected_by_name() {
    let (mut model, mut reference, input) = models();
    let cases = [
        (
            f64::NAN,
            input.sun_torque,
            "step input `sun_speed` = NaN: valid range is a finite speed ≥ 0 rad/s",
        ),
        (
            f64::INFINITY,
            input.sun_torque,
            "step input `sun_speed` = inf: valid range is a finite speed ≥ 0 rad/s",
        ),
        (
            -1.0,
            input.sun_torque,
            "step input `sun_speed` = -1: valid range is a finite speed ≥ 0 rad/s",
        ),
        (
            input.sun_speed,
            f64::NAN,
            "step input `sun_torque` = NaN: valid range is a finite torque [N·m]",
        ),
        (
            input.sun_speed,
            f64::NEG_INFINITY,
            "step input `sun_torque` = -inf: valid range is a finite torque [N·m]",
        ),
    ];
    for (speed, torque, message) in cases {
        let bad = StepInput {
            sun_speed: speed,
            sun_torque: torque,
        };
        let err = model.step(&bad).unwrap_err();
        assert!(matches!(err, ModelError::Input { .. }), "{err:?}");
        assert_eq!(err.to_string(), message);
    }
    assert_same_course(&mut model, &mut reference, &input);
}

#[test]
fn an_error_beyond_the_bound_is_rejected_and_the_last_set_stays() {
    let (mut model, mut reference, input) = models();
    let good = ManufacturingErrors {
        planet_tangential: vec![25e-6],
        ..Default::default()
    };
    model.set_errors(&good).unwrap();
    reference.set_errors(&good).unwrap();
    // The bound is 0.2 mm (errors::MAX_ERROR): under a third of the smallest tip clearance.
    let too_large = ManufacturingErrors {
        planet_runout: vec![0.0, 0.25e-3],
        ..Default::default()
    };
    let err = model.set_errors(&too_large).unwrap_err();
    assert_eq!(
        err.to_string(),
        "manufacturing error `planet_runout[1]` = 0.00025 m: valid range is a finite value with |value| ≤ 200 µm"
    );
    let five_planets = ManufacturingErrors {
        planet_radial: vec![1e-6; 5],
        ..Default::default()
    };
    let err = model.set_errors(&five_planets).unwrap_err();
    assert_eq!(
        err.to_string(),
        "manufacturing error `planet_radial` = 5 entries: valid range is at most one entry per planet (4)"
    );
    assert_eq!(model.errors(), &good);
    assert_same_course(&mut model, &mut reference, &input);
}

#[test]
fn a_state_that_goes_non_finite_is_quarantined_naming_the_body() {
    let (mut model, mut reference, input) = models();
    // A finite but absurd torque overflows the state: the step must be rejected, not taken.
    let absurd = StepInput {
        sun_speed: input.sun_speed,
        sun_torque: 1e308,
    };
    let err = model.step(&absurd).unwrap_err();
    match &err {
        ModelError::NonFinite { body, time } => {
            assert_eq!(body, "the sun", "{err}");
            assert!((time - 51.0 * model.time_step()).abs() < 1e-12, "{err}");
        }
        other => panic!("expected a quarantined step, got {other:?}"),
    }
    assert!(
        err.to_string()
            .ends_with("the step was rejected and the state kept"),
        "{err}"
    );
    assert_same_course(&mut model, &mut reference, &input);
}
