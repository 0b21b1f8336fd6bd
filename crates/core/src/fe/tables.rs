//! Influence tables of one gear and of the whole set: the API the `contact` and `model`
//! modules call.
//!
//! For a unit normal line load on tooth 0 at each sampled roll position of either flank, the
//! FE solution gives
//! - the normal displacement (along the inward flank normal, i.e. in the direction a contact
//!   load pushes) at every sampled roll position of both flanks of teeth −2…+2, read at the
//!   depth `h` under the surface (`fe.contact_depth`), where the FE is converged;
//! - the tangential stress at sampled fillet points of both fillets of teeth −2…+2 (the fillet
//!   is traction-free, so it is a principal stress), tension positive.
//!
//! The near-contact part is analytical: on the loaded tooth's loaded flank the surface
//! displacement is the FE value at depth `h` plus the half-plane approach between the surface
//! and depth `h` — Weber–Banaschek under the Hertz strip at the load point, Flamant's line load
//! elsewhere. The FE point load is spread over an element edge, which changes the solution
//! only within about an element of the surface, so the result does not depend on element size.
//!
//! Frames and signs: tooth k's axis is at angle 2πk/z in the gear frame (positive = input
//! rotation direction); [`Flank::Positive`] is the flank at positive angles from the tooth
//! axis. Roll positions are roll lengths ρ = √(r² − r_b²) [m]. A tooth offset is the response
//! tooth minus the loaded tooth. Every tooth has the same tables (rotational periodicity).
//!
//! Units of the API: forces are total forces [N] on the face width `b` (uniform across it);
//! compliances [m/N]; stresses per unit force [Pa/N]. Internally 2D (per unit thickness).

use super::FeError;
use super::element::{self, PlaneMaterial};
use super::halfplane;
use super::mesher::{GearMesh, mesh_gear};
use super::system::System;
use crate::config::{FeSettings, GearboxConfig, PlaneModel};
use crate::geometry::{Gear, GearKind, GearSet};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How a contact force is spread over the flank, for the near-contact part of the compliance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadSpread {
    /// A Hertz (elliptic) pressure of this half-width [m] (real-time tier): Weber–Banaschek
    /// within the strip, Flamant's line load outside.
    Hertz { half_width: f64 },
    /// A uniform pressure on a strip of this width [m] centred on the load point (reference
    /// tier: one of several strips across the contact band). Over a Hertz pressure the strips
    /// add up to Weber–Banaschek's approach.
    Strip { width: f64 },
}

/// Which flank of a tooth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Flank {
    /// At positive angles from the tooth axis.
    Positive,
    /// At negative angles (the mirror image).
    Negative,
}

impl Flank {
    pub const BOTH: [Flank; 2] = [Flank::Positive, Flank::Negative];
    fn index(self) -> usize {
        match self {
            Flank::Positive => 0,
            Flank::Negative => 1,
        }
    }
    fn sign(self) -> f64 {
        match self {
            Flank::Positive => 1.0,
            Flank::Negative => -1.0,
        }
    }
}

/// Which gear of the set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GearId {
    Sun,
    Planet,
    Ring,
}

impl GearId {
    pub const ALL: [GearId; 3] = [GearId::Sun, GearId::Planet, GearId::Ring];
    pub fn name(self) -> &'static str {
        match self {
            GearId::Sun => "sun",
            GearId::Planet => "planet",
            GearId::Ring => "ring",
        }
    }
    pub fn gear(self, set: &GearSet) -> &Gear {
        match self {
            GearId::Sun => &set.sun,
            GearId::Planet => &set.planet,
            GearId::Ring => &set.ring,
        }
    }
}

/// Neighbouring teeth on each side of the loaded one that the tables cover.
pub const NEIGHBOURS: i64 = 2;
const TEETH: usize = (2 * NEIGHBOURS + 1) as usize;

/// The 2D material of a configuration.
pub fn plane_material(cfg: &GearboxConfig) -> PlaneMaterial {
    PlaneMaterial {
        youngs_modulus: cfg.material.youngs_modulus.si(),
        poissons_ratio: cfg.material.poissons_ratio,
        plane: match cfg.fe.plane {
            PlaneModel::Strain => element::Plane::Strain,
            PlaneModel::Stress => element::Plane::Stress,
        },
    }
}

/// Tables of one gear.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GearTables {
    pub gear: String,
    pub teeth: usize,
    pub internal: bool,
    pub base_radius: f64,
    /// Face width b [m] that the 3D API divides by.
    pub face_width: f64,
    pub youngs_modulus: f64,
    pub poissons_ratio: f64,
    pub plane_strain: bool,
    /// Depth h under the flank where the FE displacement is read [m].
    pub depth: f64,
    /// Sampled roll lengths ρ [m], increasing (form radius → tip for external gears).
    pub roll: Vec<f64>,
    /// Radii of the roll samples [m].
    pub radius: Vec<f64>,
    /// Angle from the tooth axis of the first roll sample [rad].
    pub flank_angle0: f64,
    /// Fillet parameters t ∈ [0, 1] (flank junction → root) of the fillet samples.
    pub fillet_t: Vec<f64>,
    /// Fillet sample positions on tooth 0's positive side [m] (mirror for the negative side).
    pub fillet_position: Vec<[f64; 2]>,
    /// FE displacement at depth per unit line load [m²/N]:
    /// index [[load flank][load roll][tooth offset + 2][response flank][response roll]].
    depth_compliance: Vec<f64>,
    /// Fillet tangential stress per unit line load [1/m]:
    /// [[load flank][load roll][tooth offset + 2][fillet side][fillet point]].
    fillet_stress: Vec<f64>,
    /// Area of the meshed gear body [m²] and its polar second moment about the gear axis
    /// ∫ r² dA [m⁴]: mass = ρ·b·area and polar moment of inertia = ρ·b·polar_area_moment
    /// for the dynamic model (DESIGN.md §3: masses and inertias come from the FE geometry).
    pub area: f64,
    pub polar_area_moment: f64,
    /// Mesh statistics (for reports).
    pub nodes: usize,
    pub elements: usize,
    pub equations: usize,
    pub factor_nonzeros: usize,
    pub worst_jacobian_ratio: f64,
}

/// Sampled flank position: a flank and a roll length ρ [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlankPoint {
    pub flank: Flank,
    pub roll: f64,
}

/// A flank point located in one gear's tables ([`GearTables::locate`]): its position in
/// sample units and the cubic stencil there, worked out once per contact pair and solve
/// rather than at every read of a compliance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TablePoint {
    pub point: FlankPoint,
    position: f64,
    stencil: (usize, [f64; 4]),
}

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

/// A meshed, supported and factorised gear: computes unit-load solutions.
pub struct GearModel {
    pub mesh: GearMesh,
    pub system: System,
    pub material: PlaneMaterial,
    pub settings: FeSettings,
    gear: Gear,
}

/// A linear functional of the solution: Σ coefficient · solution[equation].
#[derive(Debug, Clone, Default)]
struct Probe {
    terms: Vec<(usize, f64)>,
}

impl Probe {
    fn eval(&self, sol: &[f64]) -> f64 {
        self.terms.iter().map(|&(e, c)| c * sol[e]).sum()
    }
}

impl GearModel {
    /// Meshes, assembles and factorises `gear`.
    pub fn new(
        gear: &Gear,
        settings: &FeSettings,
        material: PlaneMaterial,
    ) -> Result<GearModel, FeError> {
        let mesh = mesh_gear(gear, settings)?;
        let mut system = System::new(gear.name, &mesh.mesh, &mesh.map)?;
        system.assemble_into(&mesh.mesh, &material)?;
        system.factorize()?;
        Ok(GearModel {
            mesh,
            system,
            material,
            settings: settings.clone(),
            gear: gear.clone(),
        })
    }

    fn candidates(&self, tooth: i64) -> Vec<usize> {
        let mut c = Vec::new();
        for k in tooth - 1..=tooth + 1 {
            c.extend(self.mesh.sector_elements(k));
        }
        c
    }

    fn locate(&self, p: [f64; 2], tooth: i64, what: &str) -> Result<(usize, f64, f64), FeError> {
        self.mesh
            .mesh
            .locate(p, &self.candidates(tooth))
            .ok_or_else(|| FeError::Input {
                gear: self.gear.name.to_string(),
                message: format!(
                    "{what} at ({:.4}, {:.4}) mm lies outside the mesh",
                    p[0] * 1e3,
                    p[1] * 1e3
                ),
            })
    }

    /// Flank point of tooth `tooth` at radius r: position and outward normal.
    pub fn flank_point(&self, tooth: i64, flank: Flank, r: f64) -> ([f64; 2], [f64; 2]) {
        let q = self.gear.profile.involute_point(r);
        self.place(tooth, flank, q.position, q.normal)
    }

    fn place(&self, tooth: i64, flank: Flank, p: [f64; 2], n: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        let s = flank.sign();
        let a = 2.0 * PI * tooth as f64 / self.gear.teeth as f64;
        let rot = |v: [f64; 2]| {
            let (sn, c) = a.sin_cos();
            [c * v[0] - sn * v[1], sn * v[0] + c * v[1]]
        };
        (rot([p[0], s * p[1]]), rot([n[0], s * n[1]]))
    }

    /// Probe of the displacement at `p` along `dir`.
    fn displacement_probe(&self, p: [f64; 2], dir: [f64; 2], tooth: i64) -> Result<Probe, FeError> {
        let (e, xi, eta) = self.locate(p, tooth, "a flank probe point")?;
        let (n, _) = element::shape(xi, eta);
        let mut probe = Probe::default();
        for (i, &node) in self.mesh.mesh.elements[e].iter().enumerate() {
            for (d, &dd) in dir.iter().enumerate() {
                for &(eq, c) in self.system.dof_terms(2 * node + d) {
                    probe.terms.push((eq as usize, c * n[i] * dd));
                }
            }
        }
        Ok(probe)
    }

    /// Probe of the tangential stress at boundary point `p` with outward normal `normal`,
    /// averaged over the elements that share the point (a node or an edge).
    fn tangential_stress_probe(
        &self,
        p: [f64; 2],
        normal: [f64; 2],
        tooth: i64,
    ) -> Result<Probe, FeError> {
        let found = self.mesh.mesh.locate_all(p, &self.candidates(tooth), 1e-9);
        if found.is_empty() {
            return Err(FeError::Input {
                gear: self.gear.name.to_string(),
                message: format!(
                    "a fillet point at ({:.4}, {:.4}) mm lies outside the mesh",
                    p[0] * 1e3,
                    p[1] * 1e3
                ),
            });
        }
        let d = self.material.d_matrix();
        let t = [-normal[1], normal[0]];
        // σ_tt = t·σ·t = w·(D ε), w = (t_x², t_y², 2 t_x t_y).
        let w = [t[0] * t[0], t[1] * t[1], 2.0 * t[0] * t[1]];
        let wd: Vec<f64> = (0..3)
            .map(|c| (0..3).map(|r| w[r] * d[r][c]).sum())
            .collect();
        let share = 1.0 / found.len() as f64;
        let mut probe = Probe::default();
        for &(e, xi, eta) in &found {
            let c = self.mesh.mesh.element_coords(e);
            let Some((_, dg, _)) = element::global_derivatives(&c, xi, eta) else {
                return Err(FeError::DegenerateElement {
                    gear: self.gear.name.to_string(),
                    element: e,
                    ratio: -1.0,
                    limit: super::mesh::MIN_JACOBIAN_RATIO,
                    x_mm: p[0] * 1e3,
                    y_mm: p[1] * 1e3,
                });
            };
            for (i, &node) in self.mesh.mesh.elements[e].iter().enumerate() {
                // ε = (∂u_x/∂x, ∂u_y/∂y, ∂u_x/∂y + ∂u_y/∂x)
                let gx = wd[0] * dg[i][0] + wd[2] * dg[i][1];
                let gy = wd[1] * dg[i][1] + wd[2] * dg[i][0];
                for (dir, g) in [(0, gx), (1, gy)] {
                    for &(eq, cf) in self.system.dof_terms(2 * node + dir) {
                        probe.terms.push((eq as usize, share * cf * g));
                    }
                }
            }
        }
        Ok(probe)
    }

    /// Adds a unit line load [N/m] at boundary point `p` along `dir` into `load` (equation
    /// space), as consistent nodal forces of the element edge that contains it.
    fn add_point_load(
        &self,
        p: [f64; 2],
        dir: [f64; 2],
        tooth: i64,
        load: &mut [f64],
    ) -> Result<(), FeError> {
        let (e, xi, eta) = self.locate(p, tooth, "a load point")?;
        let (n, _) = element::shape(xi, eta);
        for (i, &node) in self.mesh.mesh.elements[e].iter().enumerate() {
            for (d, &dd) in dir.iter().enumerate() {
                self.system.add_nodal_force(2 * node + d, n[i] * dd, load);
            }
        }
        Ok(())
    }

    /// Roll samples: uniform in roll length over the involute flank, slightly inside its ends
    /// so the sample points lie on the involute. Returns (roll lengths [m], radii [m]).
    pub fn roll_samples(&self) -> (Vec<f64>, Vec<f64>) {
        let g = &self.gear;
        let n = self.settings.roll_samples.max(3) as usize;
        let rho = |r: f64| (r * r - g.base_radius * g.base_radius).max(0.0).sqrt();
        let (lo, hi) = {
            let (a, b) = (rho(g.form_radius), rho(g.tip_radius));
            (a.min(b), a.max(b))
        };
        let margin = 1e-6 * (hi - lo);
        let roll: Vec<f64> = (0..n)
            .map(|i| lo + margin + (hi - lo - 2.0 * margin) * i as f64 / (n - 1) as f64)
            .collect();
        let radius = roll
            .iter()
            .map(|r| (g.base_radius.powi(2) + r * r).sqrt())
            .collect();
        (roll, radius)
    }

    /// Solves the unit load at (flank, radius) on tooth 0 and returns nodal displacements [m]
    /// per unit line load [N/m].
    pub fn unit_load_solution(
        &mut self,
        flank: Flank,
        radius: f64,
    ) -> Result<Vec<[f64; 2]>, FeError> {
        let (p, n) = self.flank_point(0, flank, radius);
        let mut load = vec![0.0; self.system.equations()];
        self.add_point_load(p, [-n[0], -n[1]], 0, &mut load)?;
        self.system.solve_in_place(&mut load, 1);
        let mut u = vec![[0.0; 2]; self.mesh.mesh.nodes.len()];
        self.system.expand_into(&load, &mut u);
        Ok(u)
    }

    /// Direct solve (no table, no interpolation): the fillet tangential stress [Pa per N/m of
    /// line load] at fillet parameters `ts` on side `side` of tooth 0 for a unit normal line
    /// load on tooth 0's `flank` at radius `load_radius` [m]. For checks of the tables.
    pub fn fillet_stress_direct(
        &mut self,
        flank: Flank,
        load_radius: f64,
        side: Flank,
        ts: &[f64],
    ) -> Result<Vec<f64>, FeError> {
        let mut probes = Vec::with_capacity(ts.len());
        for &t in ts {
            let q = self
                .gear
                .profile
                .fillet_point(t)
                .ok_or_else(|| FeError::Input {
                    gear: self.gear.name.to_string(),
                    message: format!("fillet point t = {t:.3} cannot be evaluated"),
                })?;
            let (p, nn) = self.place(0, side, q.position, q.normal);
            probes.push(self.tangential_stress_probe(p, nn, 0)?);
        }
        let sol = self.unit_load_equations(flank, load_radius)?;
        Ok(probes.iter().map(|p| p.eval(&sol)).collect())
    }

    /// Direct solve (no table, no interpolation): the structural compliance [m²/N, per unit
    /// line load] read as the tables read it — displacement along the inward normal at depth h
    /// under tooth `tooth`'s `at_flank` at radius `at_radius` for a unit normal line load on
    /// tooth 0's `flank` at `load_radius`. For checks of the tables' interpolation.
    pub fn structural_compliance_direct(
        &mut self,
        flank: Flank,
        load_radius: f64,
        tooth: i64,
        at_flank: Flank,
        at_radius: f64,
    ) -> Result<f64, FeError> {
        let h = self.settings.contact_depth.si();
        let (p, nn) = self.flank_point(tooth, at_flank, at_radius);
        let probe = self.displacement_probe(
            [p[0] - h * nn[0], p[1] - h * nn[1]],
            [-nn[0], -nn[1]],
            tooth,
        )?;
        let sol = self.unit_load_equations(flank, load_radius)?;
        Ok(probe.eval(&sol))
    }

    fn unit_load_equations(&mut self, flank: Flank, radius: f64) -> Result<Vec<f64>, FeError> {
        let (p, n) = self.flank_point(0, flank, radius);
        let mut load = vec![0.0; self.system.equations()];
        self.add_point_load(p, [-n[0], -n[1]], 0, &mut load)?;
        self.system.solve_in_place(&mut load, 1);
        Ok(load)
    }

    /// Major principal stress at each element centre [Pa] for nodal displacements `u`.
    pub fn element_principal_stress(&self, u: &[[f64; 2]]) -> Vec<f64> {
        let d = self.material.d_matrix();
        (0..self.mesh.mesh.elements.len())
            .map(|e| {
                let c = self.mesh.mesh.element_coords(e);
                let ue: [[f64; 2]; 9] = std::array::from_fn(|i| u[self.mesh.mesh.elements[e][i]]);
                let s = element::stress_at(&c, &ue, &d, 0.0, 0.0).unwrap_or([0.0; 3]);
                let (m, r) = (
                    0.5 * (s[0] + s[1]),
                    (0.25 * (s[0] - s[1]).powi(2) + s[2] * s[2]).sqrt(),
                );
                // The larger in magnitude, signed: tension and compression both show.
                if (m + r).abs() >= (m - r).abs() {
                    m + r
                } else {
                    m - r
                }
            })
            .collect()
    }

    /// Computes the influence tables (all load cases solved together).
    pub fn tables(&mut self, face_width: f64) -> Result<GearTables, FeError> {
        let g = self.gear.clone();
        let h = self.settings.contact_depth.si();
        let (roll, radius) = self.roll_samples();
        let n = roll.len();
        let nf = self.settings.fillet_samples.max(3) as usize;
        let fillet_t: Vec<f64> = (0..nf).map(|m| m as f64 / (nf - 1) as f64).collect();
        let mut fillet_pts = Vec::with_capacity(nf);
        for &t in &fillet_t {
            let q = g.profile.fillet_point(t).ok_or_else(|| FeError::Input {
                gear: g.name.to_string(),
                message: format!("fillet point t = {t:.3} cannot be evaluated"),
            })?;
            fillet_pts.push(q);
        }
        // Probes, in table order [tooth][flank][sample].
        let mut disp = Vec::with_capacity(TEETH * 2 * n);
        let mut stress = Vec::with_capacity(TEETH * 2 * nf);
        for k in -NEIGHBOURS..=NEIGHBOURS {
            for f in Flank::BOTH {
                for &r in &radius {
                    let (p, nn) = self.flank_point(k, f, r);
                    disp.push(self.displacement_probe(
                        [p[0] - h * nn[0], p[1] - h * nn[1]],
                        [-nn[0], -nn[1]],
                        k,
                    )?);
                }
            }
            for f in Flank::BOTH {
                for q in &fillet_pts {
                    let (p, nn) = self.place(k, f, q.position, q.normal);
                    stress.push(self.tangential_stress_probe(p, nn, k)?);
                }
            }
        }
        let neq = self.system.equations();
        let cols = 2 * n;
        let mut rhs = vec![0.0; neq * cols];
        for f in Flank::BOTH {
            for (i, &r) in radius.iter().enumerate() {
                let (p, nn) = self.flank_point(0, f, r);
                let c = f.index() * n + i;
                self.add_point_load(p, [-nn[0], -nn[1]], 0, &mut rhs[c * neq..(c + 1) * neq])?;
            }
        }
        self.system.solve_in_place(&mut rhs, cols);
        let mut depth_compliance = Vec::with_capacity(cols * disp.len());
        let mut fillet_stress = Vec::with_capacity(cols * stress.len());
        for c in 0..cols {
            let sol = &rhs[c * neq..(c + 1) * neq];
            depth_compliance.extend(disp.iter().map(|p| p.eval(sol)));
            fillet_stress.extend(stress.iter().map(|p| p.eval(sol)));
        }
        let q0 = g.profile.involute_point(radius[0]);
        let (area, polar_area_moment) = self.mesh.mesh.area_moments();
        Ok(GearTables {
            gear: g.name.to_string(),
            teeth: g.teeth,
            internal: g.kind == GearKind::Internal,
            base_radius: g.base_radius,
            face_width,
            youngs_modulus: self.material.youngs_modulus,
            poissons_ratio: self.material.poissons_ratio,
            plane_strain: self.material.plane == element::Plane::Strain,
            depth: h,
            roll,
            radius,
            flank_angle0: q0.angle,
            fillet_t,
            fillet_position: fillet_pts.iter().map(|q| q.position).collect(),
            depth_compliance,
            fillet_stress,
            area,
            polar_area_moment,
            nodes: self.mesh.mesh.nodes.len(),
            elements: self.mesh.mesh.elements.len(),
            equations: neq,
            factor_nonzeros: self.system.factor_nonzeros(),
            worst_jacobian_ratio: self.mesh.quality.worst_jacobian_ratio,
        })
    }
}

/// The tables of the whole set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tables {
    /// Hash of the inputs (geometry, mesh settings, material) the tables were computed from.
    pub key: String,
    pub sun: GearTables,
    pub planet: GearTables,
    pub ring: GearTables,
}

impl Tables {
    /// Computes all three gears' tables (sun and planet on one thread, the ring on another).
    pub fn compute(cfg: &GearboxConfig, set: &GearSet) -> Result<Tables, FeError> {
        let material = plane_material(cfg);
        let b = set.face_width;
        let one = |id: GearId| -> Result<GearTables, FeError> {
            GearModel::new(id.gear(set), &cfg.fe, material)?.tables(b)
        };
        let (ring, sp) = std::thread::scope(|s| {
            let ring = s.spawn(|| one(GearId::Ring));
            let sp = (one(GearId::Sun), one(GearId::Planet));
            (ring.join(), sp)
        });
        let ring = ring.map_err(|_| FeError::Input {
            gear: "ring".into(),
            message: "the table computation thread panicked".into(),
        })??;
        Ok(Tables {
            key: super::cache::key(cfg, set),
            sun: sp.0?,
            planet: sp.1?,
            ring,
        })
    }

    pub fn gear(&self, id: GearId) -> &GearTables {
        match id {
            GearId::Sun => &self.sun,
            GearId::Planet => &self.planet,
            GearId::Ring => &self.ring,
        }
    }

    /// See [`GearTables::flank_compliance`] [m/N].
    pub fn flank_compliance(
        &self,
        gear: GearId,
        load: FlankPoint,
        at: FlankPoint,
        tooth_offset: i64,
        spread: LoadSpread,
    ) -> f64 {
        self.gear(gear)
            .flank_compliance(load, at, tooth_offset, spread)
    }

    /// See [`GearTables::flank_compliance_at`] [m/N].
    pub fn flank_compliance_at(
        &self,
        gear: GearId,
        load: &TablePoint,
        at: &TablePoint,
        tooth_offset: i64,
        spread: LoadSpread,
    ) -> f64 {
        self.gear(gear)
            .flank_compliance_at(load, at, tooth_offset, spread)
    }

    /// `p` located in `gear`'s tables.
    pub fn locate(&self, gear: GearId, p: FlankPoint) -> TablePoint {
        self.gear(gear).locate(p)
    }

    /// See [`GearTables::fillet_stress`] [Pa/N].
    pub fn fillet_stress(
        &self,
        gear: GearId,
        load: FlankPoint,
        tooth_offset: i64,
        side: Flank,
        point: usize,
    ) -> f64 {
        self.gear(gear)
            .fillet_stress(load, tooth_offset, side, point)
    }
}
