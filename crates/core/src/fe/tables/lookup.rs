//! Reading one gear's tables ([`GearTables`]): interpolation in roll position (a cubic
//! stencil located once per point), the structural and near-field parts of a flank compliance,
//! and the fillet stresses per unit load.

use super::{Flank, FlankPoint, GearTables, LoadSpread, NEIGHBOURS, TEETH, TablePoint};
use crate::fe::element::{self, PlaneMaterial};
use crate::fe::halfplane;

impl GearTables {
    /// Mass of the gear body [kg] for density `rho` [kg/m³] over the face width.
    pub fn mass(&self, rho: f64) -> f64 {
        rho * self.face_width * self.area
    }

    /// Polar moment of inertia about the gear axis [kg·m²] for density `rho` [kg/m³].
    pub fn polar_moment_of_inertia(&self, rho: f64) -> f64 {
        rho * self.face_width * self.polar_area_moment
    }

    fn material(&self) -> PlaneMaterial {
        PlaneMaterial {
            youngs_modulus: self.youngs_modulus,
            poissons_ratio: self.poissons_ratio,
            plane: if self.plane_strain {
                element::Plane::Strain
            } else {
                element::Plane::Stress
            },
        }
    }

    fn n_roll(&self) -> usize {
        self.roll.len()
    }

    fn dc(&self, lf: usize, li: usize, k: usize, rf: usize, ri: usize) -> f64 {
        let n = self.n_roll();
        self.depth_compliance[(((lf * n + li) * TEETH + k) * 2 + rf) * n + ri]
    }

    fn fs(&self, lf: usize, li: usize, k: usize, side: usize, m: usize) -> f64 {
        let (n, nf) = (self.n_roll(), self.fillet_t.len());
        self.fillet_stress[(((lf * n + li) * TEETH + k) * 2 + side) * nf + m]
    }

    /// Interpolation index and weight of roll ρ (clamped to the sampled range).
    fn roll_weight(&self, rho: f64) -> (usize, f64) {
        let n = self.n_roll();
        let (r0, r1) = (self.roll[0], self.roll[n - 1]);
        let s = ((rho - r0) / (r1 - r0)).clamp(0.0, 1.0) * (n - 1) as f64;
        // s ≥ 0, so truncation is the floor (and needs no libm call on baseline x86-64).
        let i = (s as usize).min(n - 2);
        (i, s - i as f64)
    }

    /// Radius at roll length ρ [m].
    pub fn radius_at_roll(&self, rho: f64) -> f64 {
        (self.base_radius * self.base_radius + rho * rho).sqrt()
    }

    /// Position of roll ρ in sample units, clamped to [0, n − 1].
    fn roll_position(&self, rho: f64) -> f64 {
        let n = self.n_roll();
        let (r0, r1) = (self.roll[0], self.roll[n - 1]);
        ((rho - r0) / (r1 - r0)).clamp(0.0, 1.0) * (n - 1) as f64
    }

    /// Four-point Lagrange (cubic) stencil at sample position `s` ∈ [0, n − 1]: the first
    /// sample and the four weights; the stencil shifts inward at the ends (needs n ≥ 4).
    fn cubic_stencil(&self, s: f64) -> (usize, [f64; 4]) {
        let n = self.n_roll();
        // s ≥ 0, so truncation is the floor (and needs no libm call on baseline x86-64); the
        // conversions go through i64, one instruction each way on x86-64 (usize's take
        // several), exact for these small values.
        let i0 = ((s as i64) as usize).saturating_sub(1).min(n - 4);
        let x = s - i0 as i64 as f64;
        let (a, b, c, d) = (x, x - 1.0, x - 2.0, x - 3.0);
        (
            i0,
            [
                -b * c * d / 6.0,
                a * c * d / 2.0,
                -a * b * d / 2.0,
                a * b * c / 6.0,
            ],
        )
    }

    /// Structural (FE, read at depth h) part of the compliance [m/N]: displacement of `at` on
    /// tooth `tooth_offset` along its inward normal per unit total force at `load` on tooth 0.
    /// Zero beyond ±2 teeth.
    ///
    /// Interpolation (issue 15, item 8): the response of a flank to a load on it has a ridge
    /// along load = probe, about as wide as the depth h, which bilinear interpolation between
    /// the roll samples cuts (1.2% low midway between samples on the sun). So the table is
    /// read along its diagonals: cubic (4-point Lagrange) in the load position over rows at a
    /// fixed load-to-probe offset, each row read by a cubic in the probe position; on the
    /// diagonal itself every row value is a sample. Where the offset would take a row outside
    /// the sampled range, a tensor-product cubic is used. 16 table reads, no allocation.
    pub fn structural_compliance(
        &self,
        load: FlankPoint,
        at: FlankPoint,
        tooth_offset: i64,
    ) -> f64 {
        self.structural_compliance_at(&self.locate(load), &self.locate(at), tooth_offset)
    }

    /// `p` located in these tables (see [`TablePoint`]).
    pub fn locate(&self, p: FlankPoint) -> TablePoint {
        let position = self.roll_position(p.roll);
        let stencil = if self.n_roll() >= 4 {
            self.cubic_stencil(position)
        } else {
            (0, [0.0; 4])
        };
        TablePoint {
            point: p,
            position,
            stencil,
        }
    }

    /// [`GearTables::structural_compliance`] between two located points: the same figure to
    /// the bit, without locating them again (the contact solve reads each pair's points
    /// against every pair it couples with).
    pub fn structural_compliance_at(
        &self,
        load: &TablePoint,
        at: &TablePoint,
        tooth_offset: i64,
    ) -> f64 {
        if tooth_offset.abs() > NEIGHBOURS {
            return 0.0;
        }
        let k = (tooth_offset + NEIGHBOURS) as usize;
        let (lf, rf) = (load.point.flank.index(), at.point.flank.index());
        let n = self.n_roll();
        if n < 4 {
            let (li, lw) = self.roll_weight(load.point.roll);
            let (ri, rw) = self.roll_weight(at.point.roll);
            let v = (1.0 - lw)
                * ((1.0 - rw) * self.dc(lf, li, k, rf, ri) + rw * self.dc(lf, li, k, rf, ri + 1))
                + lw * ((1.0 - rw) * self.dc(lf, li + 1, k, rf, ri)
                    + rw * self.dc(lf, li + 1, k, rf, ri + 1));
            return v / self.face_width;
        }
        let (sl, sa) = (load.position, at.position);
        let (i0, wl) = load.stencil;
        let offset = sa - sl;
        let last = (n - 1) as f64;
        // Row a's probe position is (i0 + a) + offset; they increase with a (rounding is
        // monotone), so all four are in the table when the first and the last are.
        let x0 = i0 as i64 as f64 + offset;
        let x3 = (i0 + 3) as i64 as f64 + offset;
        let sheared = x0 >= 0.0 && x3 <= last;
        // Index of sample (lf, i, k, rf, j) is base + i·stride + j (see `dc`): the row's four
        // samples are contiguous, so each row is one slice (one bounds check, no index
        // arithmetic per read). Runs for every coupled pair of pairs of every contact solve.
        let stride = TEETH * 2 * n;
        let base = (lf * n * TEETH + k) * 2 * n + rf * n;
        let row_at = |i: usize, j0: usize, wr: &[f64; 4]| {
            let start = base + i * stride + j0;
            let s: &[f64; 4] = self.depth_compliance[start..start + 4]
                .try_into()
                .expect("four samples");
            // The sum in the order of a sequential fold (−0.0 + x is x to the bit).
            wr[0] * s[0] + wr[1] * s[1] + wr[2] * s[2] + wr[3] * s[3]
        };
        let mut v = 0.0;
        if offset == 0.0 {
            // On the diagonal every row's stencil sits on a sample (its weights are exactly
            // 1 and ±0), so each row is that sample: the same figure as the general read.
            let start = base + i0 * stride + i0;
            for (a, &w) in wl.iter().enumerate() {
                v += w * self.depth_compliance[start + a * (stride + 1)];
            }
            return v / self.face_width;
        }
        if !sheared {
            // The rows' stencils would leave the table: each row is read at `at` itself.
            let (j0, wr) = at.stencil;
            for (a, &w) in wl.iter().enumerate() {
                v += w * row_at(i0 + a, j0, &wr);
            }
            return v / self.face_width;
        }
        // Read along the diagonal, row a's stencil sits at i0 + a + offset: the same weights
        // shifted by a, unless it is clamped at an end of the table (then each row its own).
        let first = self.cubic_stencil(x0);
        let shifted = first.0 + 1 == x0 as i64 as usize && (x3 as i64 as usize) < n - 2;
        for (a, &w) in wl.iter().enumerate() {
            let i = i0 + a;
            let (j0, wr) = if shifted {
                (first.0 + a, first.1)
            } else {
                self.cubic_stencil(i as i64 as f64 + offset)
            };
            v += w * row_at(i, j0, &wr);
        }
        v / self.face_width
    }

    /// The largest magnitude of the structural compliance samples [m/N] (per unit total
    /// force, over the face width): with the interpolation's weights it bounds
    /// [`GearTables::structural_compliance`].
    pub fn largest_structural_compliance(&self) -> f64 {
        self.depth_compliance
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()))
            / self.face_width
    }

    /// The largest magnitude of the structural compliance samples at tooth offset
    /// `tooth_offset` [m/N] (0 beyond the tables' reach): with the interpolation's weights it
    /// bounds [`GearTables::structural_compliance`] at that offset.
    pub fn largest_structural_compliance_at(&self, tooth_offset: i64) -> f64 {
        if tooth_offset.abs() > NEIGHBOURS {
            return 0.0;
        }
        let (k, n) = ((tooth_offset + NEIGHBOURS) as usize, self.n_roll());
        let mut largest = 0.0_f64;
        for lf in 0..2 {
            for li in 0..n {
                for rf in 0..2 {
                    for ri in 0..n {
                        largest = largest.max(self.dc(lf, li, k, rf, ri).abs());
                    }
                }
            }
        }
        largest / self.face_width
    }

    /// Half-plane approach between the surface and depth h [m/N] at flank distance `d` [m]
    /// from a unit total force spread as `spread` (see [`LoadSpread`]).
    pub fn near_field(&self, d: f64, spread: LoadSpread) -> f64 {
        let m = self.material();
        let w = 1.0 / self.face_width;
        match spread {
            LoadSpread::Hertz { half_width } if d <= half_width => {
                halfplane::weber_approach(&m, w, half_width, self.depth)
            }
            LoadSpread::Hertz { .. } => halfplane::flamant_approach(&m, w, d, self.depth),
            LoadSpread::Strip { width } => {
                halfplane::strip_surface_displacement(&m, w / width, 0.5 * width, d)
                    - halfplane::strip_normal(&m, w / width, 0.5 * width, d, self.depth)
            }
        }
    }

    /// [`GearTables::near_field`] at the load point (distance 0) of a Hertz strip, its
    /// constants worked out once: `weber_at_load().approach(a)` is `near_field(0, Hertz { a })`
    /// for a ≥ 0, to the bit.
    pub fn weber_at_load(&self) -> halfplane::Weber {
        halfplane::Weber::new(&self.material(), 1.0 / self.face_width, self.depth)
    }

    /// Flank compliance [m/N]: normal displacement of `at` on tooth `tooth_offset` per unit
    /// total normal force at `load` on tooth 0, structural part plus, on the loaded flank of
    /// the loaded tooth, the near-contact half-plane part of the load spread as `spread`.
    pub fn flank_compliance(
        &self,
        load: FlankPoint,
        at: FlankPoint,
        tooth_offset: i64,
        spread: LoadSpread,
    ) -> f64 {
        self.flank_compliance_at(&self.locate(load), &self.locate(at), tooth_offset, spread)
    }

    /// [`GearTables::flank_compliance`] between two located points.
    pub fn flank_compliance_at(
        &self,
        load: &TablePoint,
        at: &TablePoint,
        tooth_offset: i64,
        spread: LoadSpread,
    ) -> f64 {
        let mut c = self.structural_compliance_at(load, at, tooth_offset);
        let (load, at) = (load.point, at.point);
        if tooth_offset == 0 && load.flank == at.flank {
            // The load point itself (the model's diagonal) needs no flank geometry.
            let d = if load.roll == at.roll {
                0.0
            } else {
                let (a, b) = (self.flank_position(load), self.flank_position(at));
                (a[0] - b[0]).hypot(a[1] - b[1])
            };
            c += self.near_field(d, spread);
        }
        c
    }

    /// Tangential (principal) stress [Pa/N] at fillet point `point` (index into
    /// [`GearTables::fillet_t`]) on side `side` of tooth `tooth_offset`, per unit total normal
    /// force at `load` on tooth 0. Tension positive. Linear in the load roll position.
    pub fn fillet_stress(
        &self,
        load: FlankPoint,
        tooth_offset: i64,
        side: Flank,
        point: usize,
    ) -> f64 {
        if tooth_offset.abs() > NEIGHBOURS || point >= self.fillet_t.len() {
            return 0.0;
        }
        let k = (tooth_offset + NEIGHBOURS) as usize;
        let (li, lw) = self.roll_weight(load.roll);
        let lf = load.flank.index();
        let s = side.index();
        ((1.0 - lw) * self.fs(lf, li, k, s, point) + lw * self.fs(lf, li + 1, k, s, point))
            / self.face_width
    }

    /// The fillet stresses of one loaded position as two table blocks and a weight, for
    /// callers that need every point (the model, each step): block[(k·2 + s)·nf + m] with
    /// k = tooth offset + 2 (teeth −2..=2), s the side ([`Flank::BOTH`] order) and m the
    /// fillet point; the stress [Pa/N] is ((1 − w)·lo + w·hi) / b, what
    /// [`GearTables::fillet_stress`] gives point by point.
    pub fn fillet_stress_block(&self, load: FlankPoint) -> (&[f64], &[f64], f64) {
        let (block, lw) = self.fillet_stress_block_index(load);
        (
            self.fillet_stress_block_at(block),
            self.fillet_stress_block_at(block + 1),
            lw,
        )
    }

    /// Which blocks [`GearTables::fillet_stress_block`] blends: the index of `lo`
    /// ([`GearTables::fillet_stress_block_at`]; `hi` is the next) and the weight of `hi`.
    pub fn fillet_stress_block_index(&self, load: FlankPoint) -> (usize, f64) {
        let (li, lw) = self.roll_weight(load.roll);
        (load.flank.index() * self.n_roll() + li, lw)
    }

    /// Number of fillet stress blocks (one per load flank and roll sample).
    pub fn fillet_stress_blocks(&self) -> usize {
        2 * self.n_roll()
    }

    /// Fillet stress block `block` (layout of [`GearTables::fillet_stress_block`]).
    pub fn fillet_stress_block_at(&self, block: usize) -> &[f64] {
        let len = TEETH * 2 * self.fillet_t.len();
        &self.fillet_stress[block * len..(block + 1) * len]
    }

    /// Position of a flank point on tooth 0 [m] (gear frame).
    pub fn flank_position(&self, p: FlankPoint) -> [f64; 2] {
        let r = self.radius_at_roll(p.roll);
        let theta = self.flank_angle(r);
        [r * theta.cos(), p.flank.sign() * r * theta.sin()]
    }

    /// Angle of the positive flank at radius r, interpolated from the samples (exact at them).
    fn flank_angle(&self, r: f64) -> f64 {
        // The involute angle is θ(r) = θ_b ∓ inv α(r); recover θ_b from the first sample.
        let inv = |r: f64| {
            let a = (self.base_radius / r).min(1.0).acos();
            a.tan() - a
        };
        let r0 = self.radius[0];
        let th0 = self.flank_angle0;
        if self.internal {
            th0 + inv(r) - inv(r0)
        } else {
            th0 - inv(r) + inv(r0)
        }
    }
}
