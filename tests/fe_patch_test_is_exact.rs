//! TEST GOAL: the Q9 element passes the displacement patch test (Irons; Zienkiewicz & Taylor,
//! The Finite Element Method vol. 1, §9.3) on a patch of distorted, curved-edge elements:
//! with a linear displacement field prescribed on the boundary nodes, every interior node
//! takes the exact linear value and the stress is the exact constant, to round-off
//! (tolerance 1e-10 relative).

use gearbox_twin::fe::element::stress_at;
use gearbox_twin::fe::{Dof, DofMap, Mesh, Plane, PlaneMaterial, System};

fn exact(p: [f64; 2]) -> [f64; 2] {
    [
        1e-3 * p[0] + 4e-4 * p[1] + 2e-5,
        -3e-4 * p[0] + 2e-3 * p[1] - 1e-5,
    ]
}

#[test]
fn distorted_q9_patch_reproduces_a_linear_field_exactly() {
    // 3×3 elements on a distorted square: a smooth non-affine map, so element edges are curved
    // and interior nodes are irregular.
    let mesh = Mesh::mapped(3, 3, |u, v| {
        let x = u + 0.08 * (3.0 * v).sin() * u * (1.0 - u);
        let y = v + 0.1 * (2.0 * u + 0.3).cos() * v * (1.0 - v) + 0.05 * u * v;
        [0.2 * x, 0.15 * y]
    });
    for plane in [Plane::Strain, Plane::Stress] {
        let material = PlaneMaterial {
            youngs_modulus: 207e9,
            poissons_ratio: 0.3,
            plane,
        };
        let mut map = DofMap::all_free(mesh.nodes.len());
        let on_boundary = |p: [f64; 2], i: usize| {
            let (ni, _) = (7usize, 7usize);
            let (ix, iy) = (i % ni, i / ni);
            let _ = p;
            ix == 0 || iy == 0 || ix == 6 || iy == 6
        };
        for (i, p) in mesh.nodes.iter().enumerate() {
            if on_boundary(*p, i) {
                let u = exact(*p);
                map.dofs[2 * i] = Dof::Prescribed(u[0]);
                map.dofs[2 * i + 1] = Dof::Prescribed(u[1]);
            }
        }
        let mut sys = System::new("patch", &mesh, &map).unwrap();
        sys.assemble_into(&mesh, &material).unwrap();
        sys.factorize().unwrap();
        let mut rhs = sys.prescribed_load().to_vec();
        sys.solve_in_place(&mut rhs, 1);
        let mut u = vec![[0.0; 2]; mesh.nodes.len()];
        sys.expand_into(&rhs, &mut u);
        for (p, ui) in mesh.nodes.iter().zip(&u) {
            let e = exact(*p);
            for d in 0..2 {
                assert!(
                    (ui[d] - e[d]).abs() < 1e-10 * 2e-3,
                    "{plane:?} node {p:?}: {ui:?} vs {e:?}"
                );
            }
        }
        // Constant strain ε = (1e-3, 2e-3, 1e-4) → σ = D ε everywhere.
        let d = material.d_matrix();
        let eps = [1e-3, 2e-3, 4e-4 - 3e-4];
        let sigma: Vec<f64> = (0..3)
            .map(|r| (0..3).map(|c| d[r][c] * eps[c]).sum())
            .collect();
        for e in 0..mesh.elements.len() {
            let c = mesh.element_coords(e);
            let mut ue = [[0.0; 2]; 9];
            for k in 0..9 {
                ue[k] = u[mesh.elements[e][k]];
            }
            for (xi, eta) in [(-1.0, -1.0), (0.3, -0.2), (1.0, 0.7)] {
                let s = stress_at(&c, &ue, &d, xi, eta).unwrap();
                for r in 0..3 {
                    assert!(
                        (s[r] - sigma[r]).abs() < 1e-9 * 1e9,
                        "{plane:?}: {s:?} vs {sigma:?}"
                    );
                }
            }
        }
    }
}
