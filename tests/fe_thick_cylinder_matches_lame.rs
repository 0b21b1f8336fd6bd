//! TEST GOAL: a thick cylinder under internal pressure (plane strain) reproduces Lamé's radial
//! displacement u(r) = (1+ν) p a² / (E (b² − a²)) · [(1 − 2ν) r + b²/r] within 0.5% at the
//! bore and the outer surface. Reference: Timoshenko & Goodier, Theory of Elasticity §28.
//! A quarter ring with symmetry supports, curved edges represented by the Q9 geometry.

use gearbox_twin::fe::element::edge_nodal_forces;
use gearbox_twin::fe::{Dof, DofMap, Mesh, Plane, PlaneMaterial, System};
use std::f64::consts::FRAC_PI_2;

#[test]
fn thick_cylinder_radial_displacement_matches_lame() {
    let (a, b, p, e, nu) = (0.03f64, 0.06f64, 100e6, 207e9, 0.3);
    let (nr, nt) = (4, 8);
    let mesh = Mesh::mapped(nr, nt, |u, v| {
        let r = a + (b - a) * u;
        let t = FRAC_PI_2 * v;
        [r * t.cos(), r * t.sin()]
    });
    let material = PlaneMaterial {
        youngs_modulus: e,
        poissons_ratio: nu,
        plane: Plane::Strain,
    };
    let ni = 2 * nr + 1;
    let mut map = DofMap::all_free(mesh.nodes.len());
    for (i, q) in mesh.nodes.iter().enumerate() {
        if q[1].abs() < 1e-12 {
            map.dofs[2 * i + 1] = Dof::Prescribed(0.0);
        }
        if q[0].abs() < 1e-12 {
            map.dofs[2 * i] = Dof::Prescribed(0.0);
        }
    }
    let mut sys = System::new("cylinder", &mesh, &map).unwrap();
    sys.assemble_into(&mesh, &material).unwrap();
    sys.factorize().unwrap();
    let mut f = vec![0.0; sys.equations()];
    for j in 0..nt {
        let ids = [(2 * j) * ni, (2 * j + 1) * ni, (2 * j + 2) * ni];
        let edge = [mesh.nodes[ids[0]], mesh.nodes[ids[1]], mesh.nodes[ids[2]]];
        let fe = edge_nodal_forces(&edge, |q| {
            let r = q[0].hypot(q[1]);
            [p * q[0] / r, p * q[1] / r]
        });
        for k in 0..3 {
            sys.add_nodal_force(2 * ids[k], fe[k][0], &mut f);
            sys.add_nodal_force(2 * ids[k] + 1, fe[k][1], &mut f);
        }
    }
    sys.solve_in_place(&mut f, 1);
    let mut u = vec![[0.0; 2]; mesh.nodes.len()];
    sys.expand_into(&f, &mut u);
    let lame = |r: f64| {
        (1.0 + nu) * p * a * a / (e * (b * b - a * a)) * ((1.0 - 2.0 * nu) * r + b * b / r)
    };
    for (i, q) in mesh.nodes.iter().enumerate() {
        let r = q[0].hypot(q[1]);
        let ur = (u[i][0] * q[0] + u[i][1] * q[1]) / r;
        let err = (ur - lame(r)) / lame(r);
        assert!(
            err.abs() < 0.005,
            "r = {r}: u_r {ur:.6e} vs Lamé {:.6e} ({:+.4}%)",
            lame(r),
            err * 100.0
        );
    }
}

/// TEST GOAL: the body's mass properties (used by the dynamic model) are exact for an annulus:
/// area π(b² − a²) and polar moment π(b⁴ − a⁴)/2 within 1e-6 (curved Q9 edges approximate the
/// circles quadratically; 64 elements around keep that error near 2e-7).
#[test]
fn annulus_area_and_polar_moment_are_exact() {
    let (a, b) = (0.03f64, 0.06f64);
    let mesh = Mesh::mapped(4, 64, |u, v| {
        let r = a + (b - a) * u;
        let t = 4.0 * FRAC_PI_2 * v;
        [r * t.cos(), r * t.sin()]
    });
    let (area, polar) = mesh.area_moments();
    let pi = std::f64::consts::PI;
    assert!((area / (pi * (b * b - a * a)) - 1.0).abs() < 1e-6, "{area}");
    assert!(
        (polar / (pi * (b.powi(4) - a.powi(4)) / 2.0) - 1.0).abs() < 1e-6,
        "{polar}"
    );
}
