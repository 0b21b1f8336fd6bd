//! Mesh of a whole gear body from the geometry's tooth profile.
//!
//! One tooth sector (angles −π/z … π/z about the tooth axis, from the body circle — bore of
//! an external gear, fixed rim circle of the ring — to the tip) is one logical rectangle of
//! Q9 elements:
//!
//! - its two sides climb the sector boundary: the radial cut through the rim (shared with the
//!   neighbouring sector), the half root land, the trochoidal fillet and the involute flank,
//!   every node evaluated exactly on the profile (`involute_point`, `fillet_point`);
//! - its bottom is the body arc, its top the tip land;
//! - the interior is an elliptic (Winslow) grid, which cannot fold in the continuum limit and
//!   smooths the two 90° turns where the cuts meet the root land.
//!
//! Element rows along the flank and fillet are set by `fe.elements_along_*`, so the mesh is
//! graded toward the flanks and fillets where the tables are read. The teeth near tooth 0 (the
//! loaded tooth of the influence tables) use the full density, the others about half; sectors
//! share only their radial cuts, whose nodes are identical in both densities. Every sector is
//! the same template rotated by 2πk/z, so all teeth of the same density are meshed identically
//! (rotational periodicity: tooth 0's tables serve every tooth).

use super::FeError;
use super::mesh::{Mesh, Quality};
use super::system::{Dof, DofMap, RigidBody};
use crate::config::FeSettings;
use crate::geometry::{Gear, GearKind};
use std::f64::consts::PI;

/// Element counts of one sector template.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Density {
    pub across: usize,
    pub flank: usize,
    pub fillet: usize,
    pub land: usize,
    pub rim: usize,
}

impl Density {
    pub fn fine(s: &FeSettings) -> Density {
        Density {
            across: s.elements_across_tooth.max(1) as usize,
            flank: s.elements_along_flank.max(1) as usize,
            fillet: s.elements_along_fillet.max(1) as usize,
            land: s.elements_on_root_land.max(1) as usize,
            rim: s.elements_in_rim.max(1) as usize,
        }
    }
    /// About half the density; the rim count (shared cut) is unchanged.
    pub fn coarse(self) -> Density {
        Density {
            across: self.across.div_ceil(2).max(2),
            flank: self.flank.div_ceil(2).max(2),
            fillet: self.fillet.div_ceil(2).max(1),
            land: self.land.div_ceil(2).max(1),
            rim: self.rim,
        }
    }
    fn rows(&self) -> usize {
        self.rim + self.land + self.fillet + self.flank
    }
}

/// Where a point of the sector side lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SidePart {
    Cut,
    Land,
    Fillet,
    Flank,
}

/// One tooth sector in the gear mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Sector {
    /// Tooth index k; its axis is at angle 2πk/z.
    pub tooth: usize,
    pub first_element: usize,
    pub elements: usize,
    pub fine: bool,
}

/// A meshed gear body with its supports.
#[derive(Debug, Clone)]
pub struct GearMesh {
    pub gear: &'static str,
    pub kind: GearKind,
    pub teeth: usize,
    pub mesh: Mesh,
    /// Supports: bore nodes tied to a held rigid body at the gear centre (sun, planet), or the
    /// rim circle fixed (ring).
    pub map: DofMap,
    pub sectors: Vec<Sector>,
    pub quality: Quality,
    pub fine: Density,
    pub coarse: Density,
}

impl GearMesh {
    /// Elements of the sector of tooth `k` (mod z).
    pub fn sector_elements(&self, k: i64) -> std::ops::Range<usize> {
        let s = &self.sectors[k.rem_euclid(self.teeth as i64) as usize];
        s.first_element..s.first_element + s.elements
    }
}

/// Side curve of the positive-angle half, bottom to tip, with 2·rows + 1 points. The radial
/// cut is spaced from `cut` (the fine density) so that fine and coarse sectors share it node
/// for node.
fn side_curve(
    gear: &Gear,
    d: &Density,
    cut: &Density,
) -> Result<Vec<([f64; 2], SidePart)>, FeError> {
    let z = gear.teeth as f64;
    let half = PI / z;
    let p = &gear.profile;
    let (r_body, r_root, r_form, r_tip) = (
        gear.body_radius,
        gear.root_radius,
        gear.form_radius,
        gear.tip_radius,
    );
    let mut out = Vec::with_capacity(2 * d.rows() + 1);
    let polar = |r: f64, a: f64| [r * a.cos(), r * a.sin()];
    let end = p.fillet_point(1.0).ok_or_else(|| FeError::Input {
        gear: gear.name.to_string(),
        message: "the fillet cannot be evaluated at the root".into(),
    })?;
    let land_start = end.angle;
    // Root land and fillet form one curve, spaced uniformly in arc length so that the element
    // size does not jump where they meet (a short root land would otherwise get tiny cells).
    // Parameter u ∈ [0, 1]: u < u_land on the land, then the fillet from t = 1 down to t = 0.
    let land_len = r_root * (half - land_start).abs();
    let dense = 400;
    let mut fillet_pts = Vec::with_capacity(dense + 1);
    for k in 0..=dense {
        let t = 1.0 - k as f64 / dense as f64;
        let q = p.fillet_point(t).ok_or_else(|| FeError::Input {
            gear: gear.name.to_string(),
            message: format!("the fillet cannot be evaluated at parameter {t:.3}"),
        })?;
        fillet_pts.push(q.position);
    }
    let mut cum = vec![0.0; dense + 1];
    for k in 1..=dense {
        let (a, b) = (fillet_pts[k - 1], fillet_pts[k]);
        cum[k] = cum[k - 1] + (b[0] - a[0]).hypot(b[1] - a[1]);
    }
    let fillet_len = cum[dense];
    let total = land_len + fillet_len;
    let n_lf = 2 * (d.land + d.fillet);
    let first_step = total / (2 * (cut.land + cut.fillet)) as f64;
    // Radial cut: geometric spacing from the body circle, ending with about the land/fillet
    // spacing so that the cells grow smoothly into the rim.
    let cut_len = (r_root - r_body).abs();
    let n_cut = 2 * cut.rim;
    let ratio = geometric_ratio(cut_len, first_step, n_cut);
    let mut acc = 0.0;
    let mut step = first_step * ratio.powi(n_cut as i32 - 1);
    for _ in 0..n_cut {
        let s = acc / cut_len;
        out.push((polar(r_body + (r_root - r_body) * s, half), SidePart::Cut));
        acc += step;
        step /= ratio;
    }
    for k in 0..n_lf {
        let s = total * k as f64 / n_lf as f64;
        if s < land_len {
            out.push((
                polar(r_root, half + (land_start - half) * s / land_len),
                SidePart::Land,
            ));
        } else {
            let target = s - land_len;
            let i = cum.partition_point(|&c| c < target).clamp(1, dense);
            let f = (target - cum[i - 1]) / (cum[i] - cum[i - 1]).max(1e-300);
            let t = 1.0 - (i as f64 - 1.0 + f) / dense as f64;
            let q = p.fillet_point(t).ok_or_else(|| FeError::Input {
                gear: gear.name.to_string(),
                message: format!("the fillet cannot be evaluated at parameter {t:.3}"),
            })?;
            out.push((q.position, SidePart::Fillet));
        }
    }
    // Involute: uniform in arc length (∝ r² − r_b²), form radius to tip.
    let (a0, a1) = (r_form * r_form, r_tip * r_tip);
    for k in 0..=2 * d.flank {
        let s = k as f64 / (2 * d.flank) as f64;
        let r = (a0 + (a1 - a0) * s).sqrt();
        out.push((p.involute_point(r).position, SidePart::Flank));
    }
    Ok(out)
}

/// Ratio q ≥ 1 of a geometric spacing of `n` intervals over `length` whose smallest interval
/// (the last) is `last`; 1 when uniform spacing is already finer than `last`.
fn geometric_ratio(length: f64, last: f64, n: usize) -> f64 {
    if last * n as f64 >= length {
        return 1.0;
    }
    // Σ_{k<n} last·q^k = length, solved by bisection on q ∈ (1, 10].
    let (mut lo, mut hi) = (1.0f64, 10.0f64);
    for _ in 0..100 {
        let q = 0.5 * (lo + hi);
        let sum = last * (q.powi(n as i32) - 1.0) / (q - 1.0);
        if sum > length { hi = q } else { lo = q }
    }
    0.5 * (lo + hi)
}

/// Winslow-smoothed point grid of the sector template (2·across+1) × (2·rows+1), `i` fastest.
fn sector_grid(
    gear: &Gear,
    d: &Density,
    cut: &Density,
) -> Result<(Vec<[f64; 2]>, Vec<SidePart>), FeError> {
    let two = sector_grid_layout(gear, d, cut, true)?;
    // A mesh too coarse to follow the rim block's interface (e.g. 2 elements across or 3 in
    // the rim) can fold it: keep the single-block grid there (the fillet tables then converge
    // slower near the root, as before the split).
    if grid_quality(&two.0, 2 * d.across + 1) >= TWO_BLOCK_MIN_JACOBIAN_RATIO {
        Ok(two)
    } else {
        sector_grid_layout(gear, d, cut, false)
    }
}

/// Worst Jacobian ratio of a sector grid below which the single-block layout is used.
const TWO_BLOCK_MIN_JACOBIAN_RATIO: f64 = 0.1;

/// Worst Jacobian ratio of the Q9 elements of a point grid with `ni` columns (orientation
/// free).
fn grid_quality(g: &[[f64; 2]], ni: usize) -> f64 {
    let mut m = Mesh::default();
    let nj = g.len() / ni;
    m.add_grid(g, ni, nj, &vec![None; ni * nj]);
    if let Some(e0) = m.elements.first() {
        let c: [[f64; 2]; 9] = std::array::from_fn(|i| m.nodes[e0[i]]);
        if super::element::jacobian_det(&c, 0.0, 0.0) < 0.0 {
            for el in &mut m.elements {
                for b in 0..3 {
                    el.swap(3 * b, 3 * b + 2);
                }
            }
        }
    }
    m.quality().worst_jacobian_ratio
}

/// The sector grid, as two blocks (rim and tooth, `two_block`) or as one.
fn sector_grid_layout(
    gear: &Gear,
    d: &Density,
    cut: &Density,
    two_block: bool,
) -> Result<(Vec<[f64; 2]>, Vec<SidePart>), FeError> {
    let side = side_curve(gear, d, cut)?;
    let (ni, nj) = (2 * d.across + 1, 2 * d.rows() + 1);
    debug_assert_eq!(side.len(), nj);
    let z = gear.teeth as f64;
    let half = PI / z;
    let tip_angle = side[nj - 1].0[1].atan2(side[nj - 1].0[0]);
    let mut g = vec![[0.0; 2]; ni * nj];
    let idx = |i: usize, j: usize| j * ni + i;
    for j in 0..nj {
        let p = side[j].0;
        g[idx(ni - 1, j)] = p;
        g[idx(0, j)] = [p[0], -p[1]];
    }
    for i in 0..ni {
        let s = 2.0 * i as f64 / (ni - 1) as f64 - 1.0;
        let a = half * s;
        g[idx(i, 0)] = [gear.body_radius * a.cos(), gear.body_radius * a.sin()];
        let a = tip_angle * s;
        g[idx(i, nj - 1)] = [gear.tip_radius * a.cos(), gear.tip_radius * a.sin()];
    }
    // The sector is two blocks that share row `jc`, the row of the two junctions where the
    // radial cuts meet the root land: the rim (rows 0..=jc, between the body arc and that row)
    // and the tooth (rows jc.., up to the tip). Without the split the junction is a side point
    // of one logical rectangle (180° logically) on a 90° corner of the sector, and the smooth
    // grid then pushes the first interior column away from the root like √h (measured: the
    // element depth normal to the root land 1.22 mm at the default density, 0.60 mm at ×3,
    // against 0.54 → 0.17 mm mid-fillet), which left the fillet stresses toward the root
    // 11–19% low. As a block corner the junction gets 45° elements on both sides.
    let jc = if two_block { 2 * d.rim } else { 0 };
    if two_block {
        let interface = junction_row(gear, ni, g[idx(0, jc)], g[idx(ni - 1, jc)]);
        for (i, p) in interface.into_iter().enumerate() {
            g[idx(i, jc)] = p;
        }
        // Transfinite (Coons) start in each block.
        for (j0, j1) in [(0, jc), (jc, nj - 1)] {
            coons(&mut g, ni, j0, j1);
        }
    } else {
        coons(&mut g, ni, 0, nj - 1);
    }
    // Winslow: α x_ξξ − 2β x_ξη + γ x_ηη = 0, Gauss–Seidel until the largest move is tiny.
    let scale = gear.tip_radius.max(gear.body_radius);
    for _sweep in 0..20_000 {
        let mut moved: f64 = 0.0;
        for j in 1..nj - 1 {
            if two_block && j == jc {
                continue;
            }
            for i in 1..ni - 1 {
                let (e, w, n, s) = (
                    g[idx(i + 1, j)],
                    g[idx(i - 1, j)],
                    g[idx(i, j + 1)],
                    g[idx(i, j - 1)],
                );
                let (ne, nw, se, sw) = (
                    g[idx(i + 1, j + 1)],
                    g[idx(i - 1, j + 1)],
                    g[idx(i + 1, j - 1)],
                    g[idx(i - 1, j - 1)],
                );
                let xxi = [(e[0] - w[0]) * 0.5, (e[1] - w[1]) * 0.5];
                let xeta = [(n[0] - s[0]) * 0.5, (n[1] - s[1]) * 0.5];
                let alpha = xeta[0] * xeta[0] + xeta[1] * xeta[1];
                let gamma = xxi[0] * xxi[0] + xxi[1] * xxi[1];
                let beta = xxi[0] * xeta[0] + xxi[1] * xeta[1];
                let denom = 2.0 * (alpha + gamma);
                if denom <= 0.0 {
                    continue;
                }
                let mut p = [0.0; 2];
                for c in 0..2 {
                    let cross = ne[c] - se[c] - nw[c] + sw[c];
                    p[c] = (alpha * (e[c] + w[c]) + gamma * (n[c] + s[c]) - 0.5 * beta * cross)
                        / denom;
                }
                let old = g[idx(i, j)];
                moved = moved.max((p[0] - old[0]).abs() + (p[1] - old[1]).abs());
                g[idx(i, j)] = p;
            }
        }
        if moved < 1e-10 * scale {
            break;
        }
    }
    // The sector is symmetric about the tooth axis; Gauss–Seidel sweeps in one direction and
    // stops at a finite tolerance, so enforce the symmetry exactly: both flanks (and the
    // mirror-image load cases of the tables) then see the same mesh.
    for j in 1..nj - 1 {
        for i in 1..ni / 2 {
            let (a, b) = (g[idx(i, j)], g[idx(ni - 1 - i, j)]);
            let m = [0.5 * (a[0] + b[0]), 0.5 * (a[1] - b[1])];
            g[idx(i, j)] = m;
            g[idx(ni - 1 - i, j)] = [m[0], -m[1]];
        }
        if ni % 2 == 1 {
            g[idx(ni / 2, j)][1] = 0.0;
        }
    }
    Ok((g, side.iter().map(|s| s.1).collect()))
}

/// The row between the rim and the tooth blocks, from `left` to `right` (the junctions of the
/// cuts with the root land, mirror images): it leaves each junction at 45° between the cut and
/// the land, dipping towards the body by up to half the sector half-width at the tooth axis
/// (at most 40% of the rim), and its points are graded so that the columns beside the fillets
/// start finer than across the tooth.
fn junction_row(gear: &Gear, ni: usize, left: [f64; 2], right: [f64; 2]) -> Vec<[f64; 2]> {
    let r_j = right[0].hypot(right[1]);
    let half = right[1].atan2(right[0]);
    let toward_body = (gear.body_radius - r_j).signum();
    // r(φ) = r_j + toward_body · D (1 − φ²) for angle φ·half: the slope at φ = ±1 is 45° when
    // 2D = r_j·half.
    let dip = (0.5 * r_j * half).min(0.4 * (gear.body_radius - r_j).abs());
    // φ(u) = (1 + c) u − c u³: φ'(±1) = 1 − 2c (end spacing 0.4 × uniform), monotone for
    // c < 1/2. c = 0.3 was the smoothest of 0.1…0.45 on the default mesh against ×4.
    let c = 0.3; // φ(u) = (1 + c) u − c u³: φ'(±1) = 1 − 2c, monotone for c < 1/2
    (0..ni)
        .map(|i| {
            if i == 0 {
                return left;
            }
            if i == ni - 1 {
                return right;
            }
            let u = 2.0 * i as f64 / (ni - 1) as f64 - 1.0;
            let phi = (1.0 + c) * u - c * u * u * u;
            let r = r_j + toward_body * dip * (1.0 - phi * phi);
            let a = half * phi;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

/// Transfinite (Coons) interior of rows j0..=j1 of a grid with `ni` columns from its four
/// boundary curves (columns 0 and ni − 1, rows j0 and j1).
fn coons(g: &mut [[f64; 2]], ni: usize, j0: usize, j1: usize) {
    let idx = |i: usize, j: usize| j * ni + i;
    for j in j0 + 1..j1 {
        let v = (j - j0) as f64 / (j1 - j0) as f64;
        for i in 1..ni - 1 {
            let u = i as f64 / (ni - 1) as f64;
            let mut p = [0.0; 2];
            for c in 0..2 {
                p[c] = (1.0 - u) * g[idx(0, j)][c]
                    + u * g[idx(ni - 1, j)][c]
                    + (1.0 - v) * g[idx(i, j0)][c]
                    + v * g[idx(i, j1)][c]
                    - (1.0 - u) * (1.0 - v) * g[idx(0, j0)][c]
                    - u * (1.0 - v) * g[idx(ni - 1, j0)][c]
                    - (1.0 - u) * v * g[idx(0, j1)][c]
                    - u * v * g[idx(ni - 1, j1)][c];
            }
            g[idx(i, j)] = p;
        }
    }
}

/// Checks that the sector boundary (both sides and the tip land) is a simple polygon and that
/// the profile stays inside its sector.
fn check_profile(gear: &Gear, side: &[[f64; 2]]) -> Result<(), FeError> {
    let half = PI / gear.teeth as f64;
    let err = |detail: String| FeError::SelfIntersectingProfile {
        gear: gear.name.to_string(),
        detail,
    };
    for p in side {
        let a = p[1].atan2(p[0]);
        if a < -1e-12 {
            return Err(err(format!(
                "the flank crosses the tooth axis at radius {:.4} mm (pointed or overlapping tooth)",
                p[0].hypot(p[1]) * 1e3
            )));
        }
        if a > half * (1.0 + 1e-9) {
            return Err(err(format!(
                "the profile leaves its tooth sector (angle {:.4}° > π/z = {:.4}°) at radius {:.4} mm",
                a.to_degrees(),
                half.to_degrees(),
                p[0].hypot(p[1]) * 1e3
            )));
        }
    }
    // Closed polygon: right side upward, then the left side (mirror) downward.
    let mut poly: Vec<[f64; 2]> = side.to_vec();
    poly.extend(side.iter().rev().map(|p| [p[0], -p[1]]));
    let n = poly.len();
    let seg = |k: usize| (poly[k], poly[(k + 1) % n]);
    for a in 0..n {
        for b in a + 2..n {
            if a == 0 && b == n - 1 {
                continue;
            }
            let ((p1, p2), (q1, q2)) = (seg(a), seg(b));
            if segments_cross(p1, p2, q1, q2) {
                return Err(err(format!(
                    "profile segments near ({:.4}, {:.4}) mm and ({:.4}, {:.4}) mm intersect",
                    p1[0] * 1e3,
                    p1[1] * 1e3,
                    q1[0] * 1e3,
                    q1[1] * 1e3
                )));
            }
        }
    }
    Ok(())
}

fn segments_cross(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let o = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let (d1, d2) = (o(q1, q2, p1), o(q1, q2, p2));
    let (d3, d4) = (o(p1, p2, q1), o(p1, p2, q2));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

fn rotate(p: [f64; 2], a: f64) -> [f64; 2] {
    let (s, c) = a.sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}

/// Meshes `gear` with the density of `settings`.
pub fn mesh_gear(gear: &Gear, settings: &FeSettings) -> Result<GearMesh, FeError> {
    let fine = Density::fine(settings);
    let coarse = fine.coarse();
    let z = gear.teeth;
    let refined = settings.refined_teeth.max(0) as usize;
    // The profile check uses a dense sampling independent of the mesh density.
    let dense = Density {
        across: 1,
        flank: 40,
        fillet: 30,
        land: 4,
        rim: 1,
    };
    let check = side_curve(gear, &dense, &dense)?;
    let pts: Vec<[f64; 2]> = check.iter().map(|c| c.0).collect();
    check_profile(gear, &pts)?;

    let (gf, _) = sector_grid(gear, &fine, &fine)?;
    let (gc, _) = if refined * 2 + 1 < z {
        sector_grid(gear, &coarse, &fine)?
    } else {
        (Vec::new(), Vec::new())
    };
    let mut mesh = Mesh::default();
    let mut sectors = Vec::with_capacity(z);
    let mut first_left: Vec<usize> = Vec::new();
    let mut prev_right: Vec<usize> = Vec::new();
    let mut bottom_nodes: Vec<usize> = Vec::new();
    let pitch = 2.0 * PI / z as f64;
    for k in 0..z {
        let is_fine = k.min(z - k) <= refined || gc.is_empty();
        let (d, grid) = if is_fine {
            (&fine, &gf)
        } else {
            (&coarse, &gc)
        };
        let (ni, nj) = (2 * d.across + 1, 2 * d.rows() + 1);
        let cut = 2 * d.rim + 1;
        let pts: Vec<[f64; 2]> = grid.iter().map(|&p| rotate(p, pitch * k as f64)).collect();
        let mut ids = vec![None; ni * nj];
        if k > 0 {
            for j in 0..cut {
                ids[j * ni] = Some(prev_right[j]);
            }
        }
        if k == z - 1 && k > 0 {
            for j in 0..cut {
                ids[j * ni + ni - 1] = Some(first_left[j]);
            }
        }
        let first_element = mesh.elements.len();
        let got = mesh.add_grid(&pts, ni, nj, &ids);
        if k == 0 {
            first_left = (0..cut).map(|j| got[j * ni]).collect();
        }
        prev_right = (0..cut).map(|j| got[j * ni + ni - 1]).collect();
        bottom_nodes.extend((0..ni).map(|i| got[i]));
        sectors.push(Sector {
            tooth: k,
            first_element,
            elements: mesh.elements.len() - first_element,
            fine: is_fine,
        });
    }
    // The template's (i, j) orientation is clockwise for an external gear: flip the local ξ.
    if let Some(e0) = mesh.elements.first() {
        let c: [[f64; 2]; 9] = std::array::from_fn(|i| mesh.nodes[e0[i]]);
        if super::element::jacobian_det(&c, 0.0, 0.0) < 0.0 {
            for el in &mut mesh.elements {
                for b in 0..3 {
                    el.swap(3 * b, 3 * b + 2);
                }
            }
        }
    }
    let quality = mesh.check(gear.name)?;
    bottom_nodes.sort_unstable();
    bottom_nodes.dedup();
    let mut map = DofMap::all_free(mesh.nodes.len());
    match gear.kind {
        GearKind::External => {
            map.bodies.push(RigidBody {
                centre: [0.0, 0.0],
                held: true,
            });
            for &n in &bottom_nodes {
                map.dofs[2 * n] = Dof::Tied(0);
                map.dofs[2 * n + 1] = Dof::Tied(0);
            }
        }
        GearKind::Internal => {
            for &n in &bottom_nodes {
                map.dofs[2 * n] = Dof::Prescribed(0.0);
                map.dofs[2 * n + 1] = Dof::Prescribed(0.0);
            }
        }
    }
    Ok(GearMesh {
        gear: gear.name,
        kind: gear.kind,
        teeth: z,
        mesh,
        map,
        sectors,
        quality,
        fine,
        coarse,
    })
}
