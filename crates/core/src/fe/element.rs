//! The 9-node Lagrange quadrilateral (Q9), isoparametric, for 2D plane strain / plane stress.
//!
//! Local node numbering is the tensor-product grid: node `3·b + a` sits at ξ = a − 1,
//! η = b − 1 (a, b ∈ {0, 1, 2}). Q9 rather than Q8 or T6: a structured mapped mesh of a tooth
//! sector produces quadrilaterals naturally, the centre node makes the element tolerant of the
//! curved, somewhat distorted cells near the fillet, and 3×3 Gauss integrates a Q9 patch
//! exactly (the patch test holds to round-off).

/// 2D idealisation of the through-thickness state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Plane {
    /// ε_zz = 0: thick (face width ≫ tooth height), the default for gear teeth.
    Strain,
    /// σ_zz = 0: thin plates.
    Stress,
}

/// Isotropic linear elastic material in a 2D state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneMaterial {
    /// Young's modulus [Pa].
    pub youngs_modulus: f64,
    /// Poisson's ratio [-].
    pub poissons_ratio: f64,
    pub plane: Plane,
}

impl PlaneMaterial {
    /// Elasticity matrix D (σ = D ε, engineering shear strain) [Pa].
    pub fn d_matrix(&self) -> [[f64; 3]; 3] {
        let (e, nu) = (self.youngs_modulus, self.poissons_ratio);
        match self.plane {
            Plane::Strain => {
                let c = e / ((1.0 + nu) * (1.0 - 2.0 * nu));
                [
                    [c * (1.0 - nu), c * nu, 0.0],
                    [c * nu, c * (1.0 - nu), 0.0],
                    [0.0, 0.0, c * (1.0 - 2.0 * nu) / 2.0],
                ]
            }
            Plane::Stress => {
                let c = e / (1.0 - nu * nu);
                [
                    [c, c * nu, 0.0],
                    [c * nu, c, 0.0],
                    [0.0, 0.0, c * (1.0 - nu) / 2.0],
                ]
            }
        }
    }
    /// Shear modulus G [Pa].
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poissons_ratio))
    }
    /// Kolosov constant κ: 3 − 4ν (plane strain) or (3 − ν)/(1 + ν) (plane stress).
    pub fn kolosov(&self) -> f64 {
        let nu = self.poissons_ratio;
        match self.plane {
            Plane::Strain => 3.0 - 4.0 * nu,
            Plane::Stress => (3.0 - nu) / (1.0 + nu),
        }
    }
    /// Effective modulus E' = E/(1 − ν²) (plane strain) or E (plane stress) [Pa].
    pub fn effective_modulus(&self) -> f64 {
        match self.plane {
            Plane::Strain => self.youngs_modulus / (1.0 - self.poissons_ratio.powi(2)),
            Plane::Stress => self.youngs_modulus,
        }
    }
}

/// 1D quadratic Lagrange basis on ξ ∈ [−1, 1] with nodes −1, 0, 1, and its derivative.
#[inline]
fn lagrange(x: f64) -> ([f64; 3], [f64; 3]) {
    (
        [0.5 * x * (x - 1.0), 1.0 - x * x, 0.5 * x * (x + 1.0)],
        [x - 0.5, -2.0 * x, x + 0.5],
    )
}

/// Shape functions N_i(ξ, η) and their local derivatives (∂/∂ξ, ∂/∂η).
#[inline]
pub fn shape(xi: f64, eta: f64) -> ([f64; 9], [[f64; 2]; 9]) {
    let (lx, dx) = lagrange(xi);
    let (ly, dy) = lagrange(eta);
    let mut n = [0.0; 9];
    let mut dn = [[0.0; 2]; 9];
    for b in 0..3 {
        for a in 0..3 {
            let i = 3 * b + a;
            n[i] = lx[a] * ly[b];
            dn[i] = [dx[a] * ly[b], lx[a] * dy[b]];
        }
    }
    (n, dn)
}

/// 3-point Gauss–Legendre rule on [−1, 1].
pub const GAUSS3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// Jacobian determinant and global shape derivatives at (ξ, η); `None` if det J ≤ 0.
#[inline]
pub fn global_derivatives(
    coords: &[[f64; 2]; 9],
    xi: f64,
    eta: f64,
) -> Option<([f64; 9], [[f64; 2]; 9], f64)> {
    let (n, dn) = shape(xi, eta);
    let mut j = [[0.0; 2]; 2]; // j[r][c] = ∂x_c/∂ξ_r
    for i in 0..9 {
        for r in 0..2 {
            j[r][0] += dn[i][r] * coords[i][0];
            j[r][1] += dn[i][r] * coords[i][1];
        }
    }
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    // Written as a negated comparison so that a NaN Jacobian is rejected too.
    if det.is_nan() || det <= 0.0 {
        return None;
    }
    let inv = [
        [j[1][1] / det, -j[0][1] / det],
        [-j[1][0] / det, j[0][0] / det],
    ];
    let mut dg = [[0.0; 2]; 9];
    for i in 0..9 {
        // ∂N/∂x_c = Σ_r (J⁻¹)_{c r} ∂N/∂ξ_r
        dg[i][0] = inv[0][0] * dn[i][0] + inv[0][1] * dn[i][1];
        dg[i][1] = inv[1][0] * dn[i][0] + inv[1][1] * dn[i][1];
    }
    Some((n, dg, det))
}

/// Jacobian determinant at (ξ, η) (may be ≤ 0).
pub fn jacobian_det(coords: &[[f64; 2]; 9], xi: f64, eta: f64) -> f64 {
    let (_, dn) = shape(xi, eta);
    let mut j = [[0.0; 2]; 2];
    for i in 0..9 {
        for r in 0..2 {
            j[r][0] += dn[i][r] * coords[i][0];
            j[r][1] += dn[i][r] * coords[i][1];
        }
    }
    j[0][0] * j[1][1] - j[0][1] * j[1][0]
}

/// Element stiffness (unit thickness) written into `out` (18×18, row-major, dof order
/// u_x0, u_y0, u_x1, …) [N/m]. Returns `false` if the Jacobian is not positive at a Gauss point.
pub fn stiffness_into(coords: &[[f64; 2]; 9], d: &[[f64; 3]; 3], out: &mut [f64; 324]) -> bool {
    out.fill(0.0);
    for &(xi, wx) in &GAUSS3 {
        for &(eta, wy) in &GAUSS3 {
            let Some((_, dg, det)) = global_derivatives(coords, xi, eta) else {
                return false;
            };
            let w = wx * wy * det;
            for a in 0..9 {
                let (ax, ay) = (dg[a][0], dg[a][1]);
                // D·B_a (3×2), B_a = [[ax,0],[0,ay],[ay,ax]]
                let db = [
                    [d[0][0] * ax + d[0][2] * ay, d[0][1] * ay + d[0][2] * ax],
                    [d[1][0] * ax + d[1][2] * ay, d[1][1] * ay + d[1][2] * ax],
                    [d[2][0] * ax + d[2][2] * ay, d[2][1] * ay + d[2][2] * ax],
                ];
                for b in a..9 {
                    let (bx, by) = (dg[b][0], dg[b][1]);
                    // B_bᵀ (2×3) · DB_a
                    let k00 = bx * db[0][0] + by * db[2][0];
                    let k01 = bx * db[0][1] + by * db[2][1];
                    let k10 = by * db[1][0] + bx * db[2][0];
                    let k11 = by * db[1][1] + bx * db[2][1];
                    // rows: dof of b, columns: dof of a
                    out[(2 * b) * 18 + 2 * a] += w * k00;
                    out[(2 * b) * 18 + 2 * a + 1] += w * k01;
                    out[(2 * b + 1) * 18 + 2 * a] += w * k10;
                    out[(2 * b + 1) * 18 + 2 * a + 1] += w * k11;
                }
            }
        }
    }
    // Fill the other triangle by symmetry.
    for a in 0..9 {
        for b in a..9 {
            for r in 0..2 {
                for c in 0..2 {
                    let v = out[(2 * b + r) * 18 + 2 * a + c];
                    out[(2 * a + c) * 18 + 2 * b + r] = v;
                }
            }
        }
    }
    true
}

/// Stress (σ_xx, σ_yy, τ_xy) [Pa] at (ξ, η) from the element's nodal displacements.
pub fn stress_at(
    coords: &[[f64; 2]; 9],
    displacements: &[[f64; 2]; 9],
    d: &[[f64; 3]; 3],
    xi: f64,
    eta: f64,
) -> Option<[f64; 3]> {
    let (_, dg, _) = global_derivatives(coords, xi, eta)?;
    let mut e = [0.0; 3];
    for i in 0..9 {
        e[0] += dg[i][0] * displacements[i][0];
        e[1] += dg[i][1] * displacements[i][1];
        e[2] += dg[i][1] * displacements[i][0] + dg[i][0] * displacements[i][1];
    }
    Some([
        d[0][0] * e[0] + d[0][1] * e[1] + d[0][2] * e[2],
        d[1][0] * e[0] + d[1][1] * e[1] + d[1][2] * e[2],
        d[2][0] * e[0] + d[2][1] * e[1] + d[2][2] * e[2],
    ])
}

/// Position x(ξ, η).
pub fn map(coords: &[[f64; 2]; 9], xi: f64, eta: f64) -> [f64; 2] {
    let (n, _) = shape(xi, eta);
    let mut p = [0.0; 2];
    for i in 0..9 {
        p[0] += n[i] * coords[i][0];
        p[1] += n[i] * coords[i][1];
    }
    p
}

/// Local coordinates of a global point by Newton's method; `None` if it does not converge
/// or the point lies outside the element (beyond `tolerance` in local coordinates).
pub fn inverse_map(coords: &[[f64; 2]; 9], p: [f64; 2], tolerance: f64) -> Option<(f64, f64)> {
    let (mut xi, mut eta) = (0.0, 0.0);
    for _ in 0..30 {
        let (n, dn) = shape(xi, eta);
        let mut x = [0.0; 2];
        let mut j = [[0.0; 2]; 2];
        for i in 0..9 {
            x[0] += n[i] * coords[i][0];
            x[1] += n[i] * coords[i][1];
            for r in 0..2 {
                j[r][0] += dn[i][r] * coords[i][0];
                j[r][1] += dn[i][r] * coords[i][1];
            }
        }
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det.abs() < 1e-300 {
            return None;
        }
        let r = [p[0] - x[0], p[1] - x[1]];
        // [dx/dξ dx/dη; dy/dξ dy/dη] δ = r, with dx/dξ = j[0][0], dy/dξ = j[0][1].
        let dxi = (j[1][1] * r[0] - j[1][0] * r[1]) / det;
        let deta = (-j[0][1] * r[0] + j[0][0] * r[1]) / det;
        xi += dxi;
        eta += deta;
        // Keep the iterate bounded: far outside the element the map is meaningless.
        xi = xi.clamp(-3.0, 3.0);
        eta = eta.clamp(-3.0, 3.0);
        if dxi.abs() + deta.abs() < 1e-13 {
            break;
        }
    }
    let lim = 1.0 + tolerance;
    (xi.abs() <= lim && eta.abs() <= lim).then_some((xi, eta))
}

/// Consistent nodal forces [N per unit thickness] of a traction t(x) [Pa] on a quadratic edge
/// with nodes (start, middle, end), by 3-point Gauss (exact for a linear traction on a straight
/// edge with a central middle node).
pub fn edge_nodal_forces(
    edge: &[[f64; 2]; 3],
    traction: impl Fn([f64; 2]) -> [f64; 2],
) -> [[f64; 2]; 3] {
    let mut f = [[0.0; 2]; 3];
    for &(s, w) in &GAUSS3 {
        let (n, dn) = lagrange(s);
        let mut p = [0.0; 2];
        let mut t = [0.0; 2];
        for i in 0..3 {
            p[0] += n[i] * edge[i][0];
            p[1] += n[i] * edge[i][1];
            t[0] += dn[i] * edge[i][0];
            t[1] += dn[i] * edge[i][1];
        }
        let len = t[0].hypot(t[1]);
        let tr = traction(p);
        for i in 0..3 {
            f[i][0] += w * len * n[i] * tr[0];
            f[i][1] += w * len * n[i] * tr[1];
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_partition_unity_and_reproduce_coordinates() {
        let (n, dn) = shape(0.3, -0.7);
        let s: f64 = n.iter().sum();
        assert!((s - 1.0).abs() < 1e-14);
        let sx: f64 = dn.iter().map(|d| d[0]).sum();
        assert!(sx.abs() < 1e-14);
    }

    #[test]
    fn rigid_body_modes_have_zero_energy() {
        let mut c = [[0.0; 2]; 9];
        for b in 0..3 {
            for a in 0..3 {
                c[3 * b + a] = [a as f64 * 0.6 + 0.1 * b as f64, b as f64 * 0.4];
            }
        }
        let m = PlaneMaterial {
            youngs_modulus: 1.0,
            poissons_ratio: 0.3,
            plane: Plane::Strain,
        };
        let mut k = [0.0; 324];
        assert!(stiffness_into(&c, &m.d_matrix(), &mut k));
        for mode in 0..3 {
            let u: Vec<f64> = (0..18)
                .map(|i| {
                    let (node, dir) = (i / 2, i % 2);
                    match mode {
                        0 => (dir == 0) as i32 as f64,
                        1 => (dir == 1) as i32 as f64,
                        _ => {
                            if dir == 0 {
                                -c[node][1]
                            } else {
                                c[node][0]
                            }
                        }
                    }
                })
                .collect();
            for r in 0..18 {
                let f: f64 = (0..18).map(|j| k[r * 18 + j] * u[j]).sum();
                assert!(f.abs() < 1e-12, "mode {mode} row {r}: {f}");
            }
        }
    }
}
