//! TEST GOAL: with its parameters given in the config, `modes` solves Lin & Parker's lumped
//! eigenproblem. Reference: the stiffness matrix written out here block by block from the
//! appendix of Lin & Parker 1999 (J. Vib. Acoust. 121:316; K_c1, K_c2, K_r1…K_r3, K_s1…K_s3,
//! K_pp), with M = diag(m, m, I/r²), the held coordinates struck out, and nalgebra's symmetric
//! eigensolver on M^-1/2 K M^-1/2 — not the module's assembly, which sums springs along their
//! deflection gradients and treats held coordinates as constraints. Tolerance: 1e-6 relative
//! on every frequency (both are exact to round-off, ~1e-12).
//!
//! Cases: (a) every member on springs (the ring floating), unequally spaced planets, unequal
//! pressure angles, a torsional spring on the planet pins; (b) the dynamic model's supports
//! (ring held, carrier rotation held) with the 4-planet preset's own planet angles and
//! pressure angles from the geometry.

mod common;

use common::*;
use gearbox_twin::drivers::modes;
use nalgebra::{DMatrix, Matrix3, SymmetricEigen};

struct Lumped {
    /// (m, I) of carrier, ring, sun, planet.
    masses: [(f64, f64); 4],
    /// Radii of u = rθ: carrier (centre distance), ring, sun, planet (base radii).
    radii: [f64; 4],
    /// Translational and torsional support stiffness of carrier, ring, sun [N/m, N·m/rad].
    supports: [(f64, f64); 3],
    k_planet: f64,
    /// Planet pin torsional stiffness relative to the carrier [N·m/rad] (not in L&P).
    k_planet_torsion: f64,
    k_sp: f64,
    k_rp: f64,
    alpha_s: f64,
    alpha_r: f64,
    psi: Vec<f64>,
}

/// Natural frequencies [Hz] of L&P's model with the coordinates `held` struck out.
fn frequencies(p: &Lumped, held: &[usize]) -> Vec<f64> {
    let n = p.psi.len();
    let dim = 9 + 3 * n;
    let (sa, ca) = p.alpha_s.sin_cos();
    let (sr, cr) = p.alpha_r.sin_cos();
    let mut k = DMatrix::<f64>::zeros(dim, dim);
    let add = |k: &mut DMatrix<f64>, r: usize, c: usize, b: Matrix3<f64>| {
        for i in 0..3 {
            for j in 0..3 {
                k[(r + i, c + j)] += b[(i, j)];
            }
        }
    };
    let (c, r, s) = (0, 3, 6);
    let kp = p.k_planet;
    for (i, &psi) in p.psi.iter().enumerate() {
        let q = 9 + 3 * i;
        let (sp, cp) = psi.sin_cos();
        let (ss, cs) = (psi - p.alpha_s).sin_cos();
        let (srn, crn) = (psi + p.alpha_r).sin_cos();
        let kc1 = kp * Matrix3::new(1.0, 0.0, -sp, 0.0, 1.0, cp, -sp, cp, 1.0);
        let kc2 = -kp * Matrix3::new(cp, -sp, 0.0, sp, cp, 0.0, 0.0, 1.0, 0.0);
        let kr1 = p.k_rp
            * Matrix3::new(
                srn * srn,
                -srn * crn,
                -srn,
                -srn * crn,
                crn * crn,
                crn,
                -srn,
                crn,
                1.0,
            );
        let kr2 = p.k_rp
            * Matrix3::new(
                -srn * sr,
                srn * cr,
                srn,
                crn * sr,
                -crn * cr,
                -crn,
                sr,
                -cr,
                -1.0,
            );
        let kr3 =
            p.k_rp * Matrix3::new(sr * sr, -sr * cr, -sr, -sr * cr, cr * cr, cr, -sr, cr, 1.0);
        let ks1 =
            p.k_sp * Matrix3::new(ss * ss, -cs * ss, -ss, -cs * ss, cs * cs, cs, -ss, cs, 1.0);
        let ks2 =
            p.k_sp * Matrix3::new(ss * sa, ss * ca, -ss, -cs * sa, -cs * ca, cs, -sa, -ca, 1.0);
        let ks3 =
            p.k_sp * Matrix3::new(sa * sa, sa * ca, -sa, sa * ca, ca * ca, -ca, -sa, -ca, 1.0);
        let kc3 = kp * Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0);
        add(&mut k, c, c, kc1);
        add(&mut k, c, q, kc2);
        add(&mut k, q, c, kc2.transpose());
        add(&mut k, r, r, kr1);
        add(&mut k, r, q, kr2);
        add(&mut k, q, r, kr2.transpose());
        add(&mut k, s, s, ks1);
        add(&mut k, s, q, ks2);
        add(&mut k, q, s, ks2.transpose());
        add(&mut k, q, q, kc3 + kr3 + ks3);
        // Planet pin torsion: k (θ_n − θ_c)², θ_n = u_n/r_p, θ_c = u_c/r_c.
        let (rc, rp) = (p.radii[0], p.radii[3]);
        let kt = p.k_planet_torsion;
        k[(q + 2, q + 2)] += kt / (rp * rp);
        k[(c + 2, c + 2)] += kt / (rc * rc);
        k[(q + 2, c + 2)] -= kt / (rp * rc);
        k[(c + 2, q + 2)] -= kt / (rp * rc);
    }
    let mut m = vec![0.0; dim];
    for (j, base) in [c, r, s].into_iter().enumerate() {
        let (kt, ku) = p.supports[j];
        k[(base, base)] += kt;
        k[(base + 1, base + 1)] += kt;
        k[(base + 2, base + 2)] += ku / (p.radii[j] * p.radii[j]);
        let (mass, inertia) = p.masses[j];
        m[base..base + 3].copy_from_slice(&[mass, mass, inertia / (p.radii[j] * p.radii[j])]);
    }
    for i in 0..n {
        let (mass, inertia) = p.masses[3];
        m[9 + 3 * i..12 + 3 * i].copy_from_slice(&[
            mass,
            mass,
            inertia / (p.radii[3] * p.radii[3]),
        ]);
    }
    let keep: Vec<usize> = (0..dim).filter(|i| !held.contains(i)).collect();
    let a = DMatrix::from_fn(keep.len(), keep.len(), |i, j| {
        k[(keep[i], keep[j])] / (m[keep[i]] * m[keep[j]]).sqrt()
    });
    let mut f: Vec<f64> = SymmetricEigen::new(a)
        .eigenvalues
        .iter()
        .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

fn compare(name: &str, ours: &[f64], reference: &[f64]) {
    assert_eq!(ours.len(), reference.len(), "{name}: mode count");
    let mut worst = 0.0_f64;
    for (a, b) in ours.iter().zip(reference) {
        let e = (a - b).abs() / b;
        worst = worst.max(e);
        assert!(e <= 1e-6, "{name}: {a} Hz against {b} Hz (relative {e:e})");
    }
    eprintln!(
        "{name}: {} frequencies {:.2}…{:.2} Hz, largest relative difference {worst:.1e}",
        ours.len(),
        reference[0],
        reference[reference.len() - 1]
    );
}

#[test]
fn every_member_on_springs_with_unequal_planets_matches_lin_parkers_matrices() {
    let cfg = with_modes(
        "  mesh_stiffness: {sun_planet: 4.2e8 N/m, ring_planet: 6.1e8 N/m}\n\
         \x20 pressure_angles: {sun_planet: 23 deg, ring_planet: 18.5 deg}\n\
         \x20 planet_angles: [10 deg, 95 deg, 188 deg, 281 deg]\n\
         \x20 supports:\n\
         \x20   sun: {translational: 3e7 N/m, torsional: 2e4 N*m/rad}\n\
         \x20   ring: {translational: 2e8 N/m, torsional: 3e7 N*m/rad}\n\
         \x20   carrier: {translational: 1.5e8 N/m, torsional: 4e5 N*m/rad}\n\
         \x20   planet: {translational: 9e7 N/m, torsional: 2e3 N*m/rad}\n\
         \x20 masses:\n\
         \x20   sun: {mass: 0.55 kg, polar_moment_of_inertia: 6e-4 kg*m^2}\n\
         \x20   ring: {mass: 2.9 kg, polar_moment_of_inertia: 6.5e-2 kg*m^2}\n\
         \x20   carrier: {mass: 4.1 kg, polar_moment_of_inertia: 3.3e-2 kg*m^2}\n\
         \x20   planet: {mass: 0.8 kg, polar_moment_of_inertia: 1.4e-3 kg*m^2}\n",
    );
    let set = gear_set(&cfg);
    let a = modes::run(&cfg, None).unwrap();
    let deg = |d: f64| d.to_radians();
    let reference = frequencies(
        &Lumped {
            masses: [(4.1, 3.3e-2), (2.9, 6.5e-2), (0.55, 6e-4), (0.8, 1.4e-3)],
            radii: [
                set.centre_distance,
                set.ring.base_radius,
                set.sun.base_radius,
                set.planet.base_radius,
            ],
            supports: [(1.5e8, 4e5), (2e8, 3e7), (3e7, 2e4)],
            k_planet: 9e7,
            k_planet_torsion: 2e3,
            k_sp: 4.2e8,
            k_rp: 6.1e8,
            alpha_s: deg(23.0),
            alpha_r: deg(18.5),
            psi: [10.0, 95.0, 188.0, 281.0].map(deg).to_vec(),
        },
        &[],
    );
    assert_eq!(a.degrees_of_freedom, 21);
    let ours: Vec<f64> = a.modes.iter().map(|m| m.frequency_hz).collect();
    compare("floating ring, unequal planets", &ours, &reference);
}

#[test]
fn the_dynamic_models_supports_match_lin_parkers_matrices_with_held_coordinates() {
    // Only the mesh stiffness and the masses are given; supports, pressure angles and planet
    // angles are the dynamic model's (bearings 87.6e6 N/m, zero rotational stiffness, ring
    // held, the carrier held in translation and rotation, the preset's 0°, 91.43°, 180°,
    // 271.43°).
    let cfg = with_modes(
        "  mesh_stiffness: {sun_planet: 4.8e8 N/m, ring_planet: 5.6e8 N/m}\n\
         \x20 masses:\n\
         \x20   sun: {mass: 0.62 kg, polar_moment_of_inertia: 6.8e-4 kg*m^2}\n\
         \x20   planet: {mass: 0.93 kg, polar_moment_of_inertia: 1.9e-3 kg*m^2}\n",
    );
    let set = gear_set(&cfg);
    let a = modes::run(&cfg, None).unwrap();
    let k_bearing = cfg.bearings.planet.translational_stiffness.si();
    assert_eq!(k_bearing, 87.6e6);
    let reference = frequencies(
        &Lumped {
            // The ring's and the carrier's masses never enter (held coordinates).
            masses: [(1.0, 1.0), (1.0, 1.0), (0.62, 6.8e-4), (0.93, 1.9e-3)],
            radii: [
                set.centre_distance,
                set.ring.base_radius,
                set.sun.base_radius,
                set.planet.base_radius,
            ],
            supports: [
                (0.0, 0.0),
                (0.0, 0.0),
                (cfg.bearings.sun.translational_stiffness.si(), 0.0),
            ],
            k_planet: k_bearing,
            k_planet_torsion: 0.0,
            k_sp: 4.8e8,
            k_rp: 5.6e8,
            alpha_s: set.sun_planet.pressure_angle,
            alpha_r: set.ring_planet.pressure_angle,
            psi: set.planets.iter().map(|p| p.angle).collect(),
        },
        // Carrier x, y, u, ring x, y, u.
        &[0, 1, 2, 3, 4, 5],
    );
    assert_eq!(a.degrees_of_freedom, 15);
    let ours: Vec<f64> = a.modes.iter().map(|m| m.frequency_hz).collect();
    compare("model supports, preset layout", &ours, &reference);
}
