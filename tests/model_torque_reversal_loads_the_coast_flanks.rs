//! TEST GOAL: a torque reversal through the backlash (issue 15, item 7). The 4-planet OH-58
//! preset (backlash 0.1 mm) at 1620 rpm runs at +1412 N·m, then the sun torque steps to
//! −1412 N·m (braking). Checked through the library API (no DDS):
//! - at +1412 N·m every loaded tooth pair is on the drive flanks (`Side::Drive`, the loaded side
//!   when the sun drives, crates/core/src/contact/separation.rs); after the reversal and a settling time
//!   every loaded pair is on the coast flanks (`Side::Coast`), on both the sun and the ring
//!   meshes of every planet; every LCP is solved and every load finite.
//! - the loads settle to the same magnitudes as at +1412 N·m. Reference: mirror symmetry of
//!   the involute flanks (drive and coast flanks are mirror images of one another, with the
//!   same FE compliance; they differ in where the backlash sits and in the mirrored order of the
//!   unequally spaced planets, which changes the meshes' relative phases). Tolerances: each
//!   planet's mean bearing force and each mesh's mean load within 0.2%, the sum of the planet
//!   bearing forces within 0.1%, each planet's peak within 2%, the mean sun twist
//!   θ(−T) = −θ(+T) within 0.5% (measured on 2026-12-17, dt = 1e-4 s: means within 0.03%,
//!   peaks within 0.4%; the tolerances leave room for the phase change and another time step).
//! - the transient stays bounded. Bound: the energy balance of a one-degree-of-freedom model of
//!   the load path (undamped, linear on either flank, a gap between them): the sun, held at a
//!   static deflection θ_s on its drive flanks, is driven by −T through the angular backlash
//!   θ_g onto its coast flanks and overshoots there to at most θ_s(1 + √(4 + 2θ_g/θ_s)) (3θ_s
//!   without backlash: a linear oscillator stepped from +T to −T). So no planet bearing force
//!   exceeds (1 + √(4 + 2θ_g/θ_s)) × its static mean. θ_s and θ_g come from the model's own
//!   mean sun twist at +T, +T/2 and −T (linear in the torque; θ_g ≈ 5.3 mrad, which the two
//!   0.1 mm circumferential backlashes give at the sun's 38.7 mm operating pitch radius,
//!   θ_s ≈ 12 mrad, mostly the soft planet bearings: factor ≈ 3.2; measured ≈ 2.7 with the
//!   model's damping).

mod common;

use common::*;
use gearbox_twin::contact::separation::Side;
use gearbox_twin::model::{Model, StepInput};

/// Per-planet mean and peak bearing force, mean sun and ring mesh loads over `steps` steps.
struct Window {
    mean: Vec<f64>,
    peak: Vec<f64>,
    sun_mesh: Vec<f64>,
    ring_mesh: Vec<f64>,
    /// Mean sun rotational deflection [rad].
    twist: f64,
}

/// Steps `model` `steps` times at `input`, checking that every loaded pair is on `side`, every
/// LCP solved and every force finite; returns the window's statistics.
fn window(model: &mut Model, n: usize, input: &StepInput, steps: usize, side: Side) -> Window {
    let mut w = Window {
        mean: vec![0.0; n],
        peak: vec![0.0; n],
        sun_mesh: vec![0.0; n],
        ring_mesh: vec![0.0; n],
        twist: 0.0,
    };
    let mut loaded_sides = [[false; 2]; 8];
    for _ in 0..steps {
        let o = model.step(input).expect("step");
        assert_eq!(
            o.lcp.status,
            gearbox_twin::contact::lcp::LcpStatus::Solved,
            "t = {}",
            o.time
        );
        for (i, p) in o.planets.iter().enumerate() {
            assert!(p.magnitude.is_finite(), "planet {i} at t = {}", o.time);
            w.mean[i] += p.magnitude / steps as f64;
            w.peak[i] = w.peak[i].max(p.magnitude);
            w.sun_mesh[i] += o.sun_mesh_load[i] / steps as f64;
            w.ring_mesh[i] += o.ring_mesh_load[i] / steps as f64;
        }
        w.twist += o.sun_twist / steps as f64;
        let t = o.time;
        for c in model.contacts().filter(|c| c.load > 0.0) {
            assert_eq!(
                c.side,
                side,
                "t = {t}: planet {} {} mesh, teeth {}/{}, load {} N",
                c.planet,
                if c.ring { "ring" } else { "sun" },
                c.a_tooth,
                c.b_tooth,
                c.load
            );
            loaded_sides[c.planet][usize::from(c.ring)] = true;
        }
    }
    for (i, meshes) in loaded_sides.iter().take(n).enumerate() {
        assert_eq!(
            *meshes,
            [true, true],
            "planet {i}: both its meshes carry load"
        );
    }
    w
}

#[test]
fn after_a_reversal_the_coast_flanks_carry_the_same_loads() {
    let cfg = four_planet();
    let mut model = Model::new(&cfg, &tables(&cfg)).expect("model");
    let n = cfg.layout.planet_angles.len();
    let dt = model.time_step();
    let speed = cfg.operating_point.input_speed.si();
    let rated = cfg.operating_point.input_torque.si();
    assert_eq!(rated, 1412.0);
    let drive = StepInput {
        sun_speed: speed,
        sun_torque: rated,
    };
    let coast = StepInput {
        sun_speed: speed,
        sun_torque: -rated,
    };
    let steps = |s: f64| (s / dt).round() as usize;
    // Settle at +1412 N·m (0.05 s, ≥ 10 time constants of the μ = 479 /s mass damping), then
    // 0.1 s of drive (57 mesh cycles).
    for _ in 0..steps(0.05) {
        model.step(&drive).expect("step");
    }
    let before = window(&mut model, n, &drive, steps(0.1), Side::Drive);

    // The reversal: the teeth cross the backlash and land on the coast flanks.
    let mut transient_peak = 0.0_f64;
    for _ in 0..steps(0.05) {
        let o = model.step(&coast).expect("step");
        for p in &o.planets {
            assert!(p.magnitude.is_finite());
            transient_peak = transient_peak.max(p.magnitude);
        }
    }
    let after = window(&mut model, n, &coast, steps(0.1), Side::Coast);
    let half = StepInput {
        sun_speed: speed,
        sun_torque: 0.5 * rated,
    };
    for _ in 0..steps(0.05) {
        model.step(&half).expect("step");
    }
    let half_w = window(&mut model, n, &half, steps(0.1), Side::Drive);

    // The one-degree-of-freedom bound, from the sun's mean twist: θ(+T) = θ_s + θ_g/2,
    // θ(+T/2) = θ_s/2 + θ_g/2, θ(−T) = −θ(+T).
    let theta_s = 2.0 * (before.twist - half_w.twist);
    let theta_g = 2.0 * (before.twist - theta_s);
    let factor = 1.0 + (4.0 + 2.0 * theta_g / theta_s).sqrt();
    let static_planet = before.mean.iter().cloned().fold(0.0, f64::max);
    let bound = factor * static_planet;
    eprintln!(
        "sun twist +T {:.4e}, +T/2 {:.4e}, -T {:.4e} rad: θ_s {theta_s:.4e}, θ_g {theta_g:.4e} rad, \
         factor {factor:.3}; static planet load {static_planet:.0} N, bound {bound:.0} N; \
         transient peak {transient_peak:.0} N ({:.3} × static)",
        before.twist,
        half_w.twist,
        after.twist,
        transient_peak / static_planet
    );
    assert!(
        theta_s > 0.0 && theta_g > 0.0,
        "θ_s {theta_s}, θ_g {theta_g}: the twist is not a backlash plus a linear deflection"
    );
    // Mirror symmetry of the twist itself: θ(−T) = −θ(+T) within 0.5%.
    assert!((after.twist + before.twist).abs() <= 0.005 * before.twist);
    for i in 0..n {
        eprintln!(
            "planet {}: mean {:.1} / {:.1} N ({:+.3}%), peak {:.1} / {:.1} N ({:+.3}%), sun mesh {:.1} / {:.1} N ({:+.3}%), ring mesh {:.1} / {:.1} N ({:+.3}%)",
            i + 1,
            before.mean[i],
            after.mean[i],
            100.0 * (after.mean[i] / before.mean[i] - 1.0),
            before.peak[i],
            after.peak[i],
            100.0 * (after.peak[i] / before.peak[i] - 1.0),
            before.sun_mesh[i],
            after.sun_mesh[i],
            100.0 * (after.sun_mesh[i] / before.sun_mesh[i] - 1.0),
            before.ring_mesh[i],
            after.ring_mesh[i],
            100.0 * (after.ring_mesh[i] / before.ring_mesh[i] - 1.0),
        );
    }
    let total = |w: &Window| w.mean.iter().sum::<f64>();
    eprintln!(
        "sum of planet means {:.1} / {:.1} N ({:+.3}%)",
        total(&before),
        total(&after),
        100.0 * (total(&after) / total(&before) - 1.0)
    );

    let rel = |a: f64, b: f64| (a - b).abs() / b;
    assert!(
        transient_peak <= bound,
        "transient {transient_peak} N > {bound} N"
    );
    for w in [&before, &after] {
        for i in 0..n {
            assert!(w.peak[i] <= bound, "planet {i} peak {} N", w.peak[i]);
        }
    }
    assert!(rel(total(&after), total(&before)) <= 0.001);
    for i in 0..n {
        assert!(
            rel(after.mean[i], before.mean[i]) <= 0.002,
            "planet {i} mean"
        );
        assert!(
            rel(after.peak[i], before.peak[i]) <= 0.02,
            "planet {i} peak"
        );
        assert!(
            rel(after.sun_mesh[i], before.sun_mesh[i]) <= 0.002,
            "planet {i} sun mesh"
        );
        assert!(
            rel(after.ring_mesh[i], before.ring_mesh[i]) <= 0.002,
            "planet {i} ring mesh"
        );
    }
}
