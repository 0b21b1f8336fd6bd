//! TEST GOAL: the reference tier solves for each tooth pair's pressure distribution (several
//! strips across the contact band, half-plane near field between them) instead of assuming
//! it, and what it finds is Hertz's line contact; and the real-time tier, which assumes a
//! Hertz strip, has the same mesh stiffness. The runs are quasi-static (sun at 10 rad/s, mesh
//! frequency 34 Hz, far below the model's modes, > 900 Hz), nominal torque, 4 planets, no
//! errors. References and tolerances:
//! - Hertz (reference/formulas.md): two cylinders with the flanks' radii of curvature at the
//!   contact point (the roll lengths L_A, L_B), pressed with the pair's load P over the face
//!   width b, touch over a half-width a = √(4 P R / (π b E*)), 1/R = 1/L_A ± 1/L_B, with the
//!   peak pressure p₀ = 2P / (π a b). The strips' second moment gives a: for Hertz's
//!   elliptic pressure ⟨s²⟩ = a²/4, and a strip of width Δ adds Δ²/12. Tolerance 5% on a and
//!   on p₀: the strips (Δ ≈ a/4 at nominal load) resolve the ellipse to about 1%, and the FE
//!   part of the compliance, which Hertz leaves out, varies across the band by a few percent
//!   of the near field;
//! - the real-time tier's mesh stiffness (load / approach of planet 1's sun mesh) within 1% of
//!   the reference tier's: both have the same FE far field, and Weber–Banaschek's approach,
//!   which the real-time tier uses, is the closed form of the strips' sum over a Hertz
//!   pressure (`fe::halfplane` tests); what remains is that the real-time tier takes the
//!   half-width at last step's load.

mod common;

use common::*;
use gearbox_twin::config::{GearboxConfig, Tier};
use gearbox_twin::fe::{halfplane, tables::plane_material};
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::model::{ContactState, Model, StepInput};

const SPEED: f64 = 10.0;

fn run(cfg: &GearboxConfig, tier: Tier, observe: impl FnMut(&Model)) {
    let mut cfg = cfg.clone();
    cfg.solver.tier = tier;
    let set = gear_set(&cfg);
    let mut model = Model::new(&cfg, &tables(&cfg)).unwrap();
    model.set_errors(&ManufacturingErrors::default()).unwrap();
    let input = StepInput {
        sun_speed: SPEED,
        sun_torque: cfg.operating_point.input_torque.si(),
    };
    let dt = model.time_step();
    for _ in 0..(0.03 / dt) as usize {
        model.step(&input).unwrap();
    }
    let mesh_period = 1.0 / set.kinematics_at(SPEED).mesh_frequency;
    let mut observe = observe;
    for _ in 0..(mesh_period / dt).round() as usize {
        model.step(&input).unwrap();
        observe(&model);
    }
}

/// The loaded contact points of planet 1's sun mesh, grouped by tooth pair.
fn sun_mesh_pairs(model: &Model) -> Vec<Vec<ContactState>> {
    let mut pairs: Vec<Vec<ContactState>> = Vec::new();
    for c in model.contacts().filter(|c| c.planet == 0 && !c.ring) {
        match pairs
            .iter_mut()
            .find(|p| p[0].a_tooth == c.a_tooth && p[0].side == c.side)
        {
            Some(p) => p.push(c),
            None => pairs.push(vec![c]),
        }
    }
    pairs.retain(|p| p.iter().any(|c| c.load > 0.0));
    pairs
}

#[test]
fn reference_tier_pressure_is_hertzian() {
    let cfg = four_planet();
    let set = gear_set(&cfg);
    let strips = cfg.solver.reference.contact_points as usize;
    let b = set.face_width;
    let material = plane_material(&cfg);
    let e_star = halfplane::contact_modulus(&material, &material);
    let (mut checked, mut worst_a, mut worst_p) = (0, 0.0_f64, 0.0_f64);
    run(&cfg, Tier::Reference, |model| {
        for pair in sun_mesh_pairs(model) {
            let p_total: f64 = pair.iter().map(|c| c.load).sum();
            // Only pairs with their whole band on the flanks and carrying at least a third of
            // the mesh load (lighter contacts are a strip or two wide).
            let edges_free = pair
                .iter()
                .filter(|c| (c.offset.abs() - pair_half_band(&pair)).abs() < 1e-9)
                .all(|c| c.load == 0.0);
            if pair.len() != strips || !edges_free || p_total < 0.3 * nominal_mesh_load(&cfg) {
                continue;
            }
            let width = pair[0].strip_width;
            // The pair's roll lengths at its point on the line of action (offset 0).
            let centre = pair.iter().find(|c| c.offset.abs() < 0.25 * width).unwrap();
            let r = 1.0 / (1.0 / centre.a_roll + 1.0 / centre.b_roll);
            let a_hertz = (4.0 * p_total / b * r / (std::f64::consts::PI * e_star)).sqrt();
            let p0_hertz = 2.0 * p_total / (std::f64::consts::PI * a_hertz * b);
            let centroid = pair.iter().map(|c| c.load * c.offset).sum::<f64>() / p_total;
            let second = pair
                .iter()
                .map(|c| c.load * (c.offset - centroid).powi(2))
                .sum::<f64>()
                / p_total
                + width * width / 12.0;
            let a_strips = 2.0 * second.sqrt();
            let p0_strips = pair.iter().map(|c| c.load).fold(0.0, f64::max) / (width * b);
            worst_a = worst_a.max((a_strips / a_hertz - 1.0).abs());
            worst_p = worst_p.max((p0_strips / p0_hertz - 1.0).abs());
            checked += 1;
        }
    });
    eprintln!(
        "{checked} pair states: half-width within {:.2}%, peak pressure within {:.2}% of Hertz",
        100.0 * worst_a,
        100.0 * worst_p
    );
    assert!(checked > 20, "only {checked} pair states checked");
    assert!(
        worst_a < 0.05,
        "half-width off Hertz by {:.2}%",
        100.0 * worst_a
    );
    assert!(
        worst_p < 0.05,
        "peak pressure off Hertz by {:.2}%",
        100.0 * worst_p
    );
}

/// Half the band of a pair: the outermost strip centre plus half a strip.
fn pair_half_band(pair: &[ContactState]) -> f64 {
    pair.iter().map(|c| c.offset.abs()).fold(0.0, f64::max)
}

/// The mesh's nominal load: input torque / (sun base radius × planets) [N].
fn nominal_mesh_load(cfg: &GearboxConfig) -> f64 {
    let set = gear_set(cfg);
    cfg.operating_point.input_torque.si() / (set.sun.base_radius * set.planets.len() as f64)
}

#[test]
fn real_time_tier_has_the_reference_mesh_stiffness() {
    let cfg = four_planet();
    let stiffness = |tier: Tier| {
        let mut k = Vec::new();
        run(&cfg, tier, |model| {
            let pairs = sun_mesh_pairs(model);
            let load: f64 = pairs.iter().flatten().map(|c| c.load).sum();
            // The pairs' approach at their line-of-action point: the real-time point, or the
            // reference strip at offset 0 (an odd number of strips has one there).
            let approach = -pairs
                .iter()
                .flatten()
                .filter(|c| c.offset == 0.0 || c.offset.abs() < 0.25 * c.strip_width)
                .map(|c| c.rigid_gap)
                .fold(f64::INFINITY, f64::min);
            k.push(load / approach);
        });
        k.iter().sum::<f64>() / k.len() as f64
    };
    let (realtime, reference) = (stiffness(Tier::Realtime), stiffness(Tier::Reference));
    eprintln!(
        "mean sun-mesh stiffness of planet 1: real-time {realtime:.4e} N/m, reference \
         {reference:.4e} N/m ({:+.3}%)",
        100.0 * (realtime / reference - 1.0)
    );
    assert!(
        (realtime / reference - 1.0).abs() < 0.01,
        "real-time {realtime:e} vs reference {reference:e} N/m"
    );
}
