//! TEST GOAL: a slender plane-stress cantilever under a tip shear force reproduces Timoshenko
//! beam theory at the converged mesh: tip deflection δ = PL³/(3EI) + PL/(κGA), κ = 5/6, within
//! 1%; bending stress σ = M c / I at the root section within 1%. The root section is taken one
//! beam depth from the clamp (Saint-Venant: the fully clamped end disturbs the stress within
//! about a depth; beam theory does not model that end). Reference: Timoshenko & Gere,
//! Mechanics of Materials; Timoshenko & Goodier, Theory of Elasticity §21.

use gearbox_twin::fe::element::{edge_nodal_forces, stress_at};
use gearbox_twin::fe::{Dof, DofMap, Mesh, Plane, PlaneMaterial, System};

struct Result {
    tip: f64,
    root_stress: f64,
}

fn solve(nx: usize, ny: usize) -> Result {
    let (l, h, p) = (0.2, 0.02, 1000.0); // L/h = 10, P per unit thickness [N/m]
    let mesh = Mesh::mapped(nx, ny, |u, v| [u * l, (v - 0.5) * h]);
    let material = PlaneMaterial {
        youngs_modulus: 200e9,
        poissons_ratio: 0.3,
        plane: Plane::Stress,
    };
    let ni = 2 * nx + 1;
    let mut map = DofMap::all_free(mesh.nodes.len());
    for (i, q) in mesh.nodes.iter().enumerate() {
        if q[0].abs() < 1e-12 {
            map.dofs[2 * i] = Dof::Prescribed(0.0);
            map.dofs[2 * i + 1] = Dof::Prescribed(0.0);
        }
    }
    let mut sys = System::new("cantilever", &mesh, &map).unwrap();
    sys.assemble_into(&mesh, &material).unwrap();
    sys.factorize().unwrap();
    let mut f = vec![0.0; sys.equations()];
    // Parabolic shear traction τ(y) = 3P/(2h)(1 − 4y²/h²) on the tip (downward −y).
    for j in 0..ny {
        let ids = [
            (2 * j) * ni + ni - 1,
            (2 * j + 1) * ni + ni - 1,
            (2 * j + 2) * ni + ni - 1,
        ];
        let edge = [mesh.nodes[ids[0]], mesh.nodes[ids[1]], mesh.nodes[ids[2]]];
        let fe = edge_nodal_forces(&edge, |q| {
            [0.0, -1.5 * p / h * (1.0 - 4.0 * q[1] * q[1] / (h * h))]
        });
        for k in 0..3 {
            sys.add_nodal_force(2 * ids[k] + 1, fe[k][1], &mut f);
        }
    }
    sys.solve_in_place(&mut f, 1);
    let mut u = vec![[0.0; 2]; mesh.nodes.len()];
    sys.expand_into(&f, &mut u);
    let tip_node = ny * ni + ni - 1; // centre line, x = L
    // Bending stress at the top fibre of the section x = h (one depth from the clamp).
    let d = material.d_matrix();
    let x_sec = h;
    let mut root_stress = f64::NAN;
    for e in 0..mesh.elements.len() {
        let c = mesh.element_coords(e);
        if let Some((xi, eta)) = gearbox_twin::fe::element::inverse_map(&c, [x_sec, h / 2.0], 1e-9)
        {
            let mut ue = [[0.0; 2]; 9];
            for k in 0..9 {
                ue[k] = u[mesh.elements[e][k]];
            }
            root_stress = stress_at(&c, &ue, &d, xi, eta).unwrap()[0];
            break;
        }
    }
    Result {
        tip: -u[tip_node][1],
        root_stress,
    }
}

#[test]
fn cantilever_tip_deflection_and_root_stress_match_timoshenko() {
    let (l, h, p, e, nu) = (0.2f64, 0.02f64, 1000.0, 200e9, 0.3);
    let i = h.powi(3) / 12.0;
    let g = e / (2.0 * (1.0 + nu));
    let delta = p * l.powi(3) / (3.0 * e * i) + p * l / (5.0 / 6.0 * g * h);
    let sigma = p * (l - h) * (h / 2.0) / i;
    let coarse = solve(20, 4);
    let fine = solve(40, 8);
    let tip_err = (fine.tip - delta) / delta;
    let stress_err = (fine.root_stress - sigma) / sigma;
    println!(
        "tip {:.6e} vs {delta:.6e} ({:+.3}%), coarse {:.6e}; stress {:.5e} vs {sigma:.5e} ({:+.3}%)",
        fine.tip,
        tip_err * 100.0,
        coarse.tip,
        fine.root_stress,
        stress_err * 100.0
    );
    // Converged: the two meshes agree far better than the 1% tolerance.
    assert!((fine.tip - coarse.tip).abs() / fine.tip < 1e-3);
    assert!(tip_err.abs() < 0.01, "tip deflection error {tip_err}");
    assert!(stress_err.abs() < 0.01, "root stress error {stress_err}");
}
