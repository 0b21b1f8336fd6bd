//! TEST GOAL: the analytic tooth-pair separation of `contact::separation` (roll lengths on the
//! line of action) agrees with the drawn profiles and with the mesh geometry. References: the
//! signed distance between the sampled tooth outlines (an independent computation, 0.5 µm);
//! the contact ratio of `geometry` (time-average number of pairs in contact over a mesh cycle,
//! ±0.01); finite differences of the exact gap for its gradient (1e-5 relative).

mod common;

use common::*;
use gearbox_twin::contact::{Flanks, MeshPose, PairSeparation, Side, mesh_pairs};
use gearbox_twin::geometry::GearSet;

/// Pose of planet 1's mesh with A = sun (ring=false) or ring, seen from the carrier, after the
/// sun has turned by `sun_turn` relative to it: the planet turns −zs/zp as much, the ring −zs/zr.
fn pose(set: &GearSet, ring: bool, sun_turn: f64) -> MeshPose {
    let p = &set.planets[0];
    let zs = set.sun.teeth as f64;
    let planet_turn = -sun_turn * zs / set.planet.teeth as f64;
    let b_centre = [
        set.centre_distance * p.angle.cos(),
        set.centre_distance * p.angle.sin(),
    ];
    let b_angle = p.tooth_axis_angle + planet_turn;
    if ring {
        let ring_angle = set.ring_space_axis_angle + set.ring.angular_pitch() / 2.0
            - sun_turn * zs / set.ring.teeth as f64;
        MeshPose {
            a_centre: [0.0, 0.0],
            a_angle: ring_angle,
            b_centre,
            b_angle,
        }
    } else {
        MeshPose {
            a_centre: [0.0, 0.0],
            a_angle: sun_turn,
            b_centre,
            b_angle,
        }
    }
}

fn pairs(set: &GearSet, ring: bool, pose: &MeshPose) -> Vec<PairSeparation> {
    let a = Flanks::of(if ring { &set.ring } else { &set.sun });
    let b = Flanks::of(&set.planet);
    let mut out = Vec::with_capacity(16);
    assert!(mesh_pairs(&a, &b, pose, &[], &[], &mut out, 16));
    out
}

#[test]
fn assembled_tight_meshes_have_zero_gap_on_both_sides() {
    let set = gear_set(&zero_backlash());
    for ring in [false, true] {
        let found = pairs(&set, ring, &pose(&set, ring, 0.0));
        assert!(
            found.iter().any(|p| p.side == Side::Drive)
                && found.iter().any(|p| p.side == Side::Coast)
        );
        for p in &found {
            assert!(p.gap.abs() < 1e-9, "ring={ring}: {p:?}");
        }
    }
}

#[test]
fn gaps_agree_with_the_drawn_outlines_under_backlash_and_rotation() {
    // The preset: 0.1 mm backlash in both meshes.
    let set = gear_set(&four_planet());
    // The sun turned by a fraction of a pitch, with the planet rotated so the drive side
    // closes by 20 µm less than the kinematic motion: an asymmetric case.
    let sun_turn = 0.3 * set.sun.angular_pitch();
    for ring in [false, true] {
        let mut pose = pose(&set, ring, sun_turn);
        pose.b_angle += 20e-6 / set.planet.base_radius;
        let mate_gear = if ring { &set.ring } else { &set.sun };
        let mate = placed_outline(mate_gear, pose.a_centre, pose.a_angle, 400);
        let planet = placed_outline(&set.planet, pose.b_centre, pose.b_angle, 400);
        let found = pairs(&set, ring, &pose);
        // Count guard: both flanks of this mesh are compared (the loop cannot pass empty).
        assert!(
            found.iter().any(|p| p.side == Side::Drive)
                && found.iter().any(|p| p.side == Side::Coast),
            "ring={ring}: drive and coast pairs expected, found {found:?}"
        );
        for p in &found {
            // The outline distance near the analytic contact point.
            let near = |q: &[f64; 2]| (q[0] - p.point[0]).hypot(q[1] - p.point[1]) < 1.0e-3;
            let edges = edges_where(&mate, |q| {
                (q[0] - p.point[0]).hypot(q[1] - p.point[1]) < 2.0e-3
            });
            let drawn: Vec<f64> = planet
                .iter()
                .filter(|q| near(q))
                .map(|q| signed_distance(*q, &edges, !ring))
                .collect();
            assert!(
                !drawn.is_empty() && !edges.is_empty(),
                "ring={ring}: no drawn outline near the contact point {:?}",
                p.point
            );
            let drawn = drawn.into_iter().fold(f64::INFINITY, f64::min);
            assert!(
                (drawn - p.gap).abs() < 0.5e-6,
                "ring={ring} {:?} pair {}/{}: analytic {:e} m, drawn {drawn:e} m",
                p.side,
                p.a_tooth,
                p.b_tooth,
                p.gap
            );
        }
    }
    let mut pose = pose(&set, false, sun_turn);
    pose.b_angle += 20e-6 / set.planet.base_radius;
    let found = pairs(&set, false, &pose);
    // Backlash conservation: drive + coast gap = normal backlash j·cos α.
    let drive = found
        .iter()
        .filter(|p| p.side == Side::Drive)
        .map(|p| p.gap)
        .fold(f64::INFINITY, f64::min);
    let coast = found
        .iter()
        .filter(|p| p.side == Side::Coast)
        .map(|p| p.gap)
        .fold(f64::INFINITY, f64::min);
    let normal = 0.1e-3 * set.sun_planet.pressure_angle.cos();
    assert!(
        (drive + coast - normal).abs() < 1e-9,
        "{drive:e} + {coast:e} vs {normal:e}"
    );
    assert!(
        (coast - drive - 2.0 * 20e-6).abs() < 1e-9,
        "the planet's extra turn moves 20 µm from one side to the other"
    );
}

#[test]
fn pairs_in_contact_average_the_contact_ratio_over_a_mesh_cycle() {
    let set = gear_set(&four_planet());
    for (ring, ratio) in [
        (false, set.sun_planet.contact_ratio),
        (true, set.ring_planet.contact_ratio),
    ] {
        let samples = 2000;
        let mut total = 0usize;
        for i in 0..samples {
            let turn = set.sun.angular_pitch() * i as f64 / samples as f64;
            let pose = pose(&set, ring, turn);
            total += pairs(&set, ring, &pose)
                .iter()
                .filter(|p| p.side == Side::Drive)
                .count();
        }
        let mean = total as f64 / samples as f64;
        assert!(
            (mean - ratio).abs() < 0.01,
            "ring={ring}: mean pairs {mean} vs contact ratio {ratio}"
        );
    }
}

#[test]
fn gradient_matches_finite_differences_of_the_exact_gap() {
    let set = gear_set(&four_planet());
    for ring in [false, true] {
        let base = pose(&set, ring, 0.17 * set.sun.angular_pitch());
        let reference = pairs(&set, ring, &base);
        assert!(
            reference.iter().any(|p| p.side == Side::Drive)
                && reference.iter().any(|p| p.side == Side::Coast),
            "ring={ring}: both flanks' gradients are checked: {reference:?}"
        );
        for p in &reference {
            let gap_at = |q: &MeshPose| {
                pairs(&set, ring, q)
                    .into_iter()
                    .find(|c| c.side == p.side && c.a_tooth == p.a_tooth && c.b_tooth == p.b_tooth)
                    .map(|c| c.gap)
                    .expect("same pair")
            };
            let h = 1e-7;
            for dof in 0..6 {
                let mut plus = base;
                let mut minus = base;
                let (pp, mm): (&mut f64, &mut f64) = match dof {
                    0 => (&mut plus.a_centre[0], &mut minus.a_centre[0]),
                    1 => (&mut plus.a_centre[1], &mut minus.a_centre[1]),
                    2 => (&mut plus.a_angle, &mut minus.a_angle),
                    3 => (&mut plus.b_centre[0], &mut minus.b_centre[0]),
                    4 => (&mut plus.b_centre[1], &mut minus.b_centre[1]),
                    _ => (&mut plus.b_angle, &mut minus.b_angle),
                };
                let step = if dof == 2 || dof == 5 { h / 0.05 } else { h };
                *pp += step;
                *mm -= step;
                let fd = (gap_at(&plus) - gap_at(&minus)) / (2.0 * step);
                let scale = if dof == 2 || dof == 5 {
                    set.ring.base_radius
                } else {
                    1.0
                };
                assert!(
                    (fd - p.gradient[dof]).abs() < 1e-5 * scale,
                    "ring={ring} {:?} dof {dof}: fd {fd} vs {}",
                    p.side,
                    p.gradient[dof]
                );
            }
        }
    }
}

#[test]
fn thickness_error_moves_the_flank_along_the_line_of_action() {
    // A tooth Δs thicker at the reference circle turns each flank by Δs/(2r): its gap falls by
    // r_b·Δs/(2r) on both sides.
    let set = gear_set(&four_planet());
    let nominal = pairs(&set, false, &pose(&set, false, 0.0));
    let planet_thickness = vec![25e-6; set.planet.teeth];
    let a = Flanks::of(&set.sun);
    let b = Flanks::of(&set.planet);
    let mut thick = Vec::with_capacity(16);
    assert!(mesh_pairs(
        &a,
        &b,
        &pose(&set, false, 0.0),
        &[],
        &planet_thickness,
        &mut thick,
        16,
    ));
    assert_eq!(thick.len(), nominal.len());
    assert!(!thick.is_empty());
    let expected = set.planet.base_radius * 25e-6 / (2.0 * set.planet.reference_radius);
    assert!(
        thick.iter().any(|p| p.side == Side::Drive) && thick.iter().any(|p| p.side == Side::Coast),
        "both flanks move: {thick:?}"
    );
    for (n, t) in nominal.iter().zip(&thick) {
        // The same pair, nominal and thick.
        assert_eq!(
            (n.side, n.a_tooth, n.b_tooth),
            (t.side, t.a_tooth, t.b_tooth)
        );
        assert!((n.gap - t.gap - expected).abs() < 1e-12, "{n:?} vs {t:?}");
    }
}
