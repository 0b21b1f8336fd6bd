//! The dynamic model (DESIGN.md §3): rigid-body degrees of freedom of sun,
//! carrier and planets relative to their nominal motion, linear bearings, Rayleigh damping,
//! HHT-α / Newmark time integration with one contact LCP per step, elastic teeth through the FE
//! influence tables, and per-step outputs (bearing forces, load sharing, fillet stresses).
//!
//! Degrees of freedom (global frame, SI): sun x, y, θ; carrier x, y (rotation constrained;
//! with `bearings.carrier: fixed` its x, y are eliminated too and it reports its support's
//! reaction);
//! planet i x, y, θ, its translation measured from its nominal (error-free) pin position. The
//! ring is held at its outer circle. Nominal motion follows the measured sun speed
//! (kinematics of `geometry`); its accelerations enter as inertial loads.
//!
//! Step (`solver.scheme`): HHT-α (α ∈ [−1/3, 0], β = (1−α)²/4, γ = 1/2 − α) with bearing,
//! damping, inertial and external forces HHT-averaged and the contact loads λ implicit at the
//! end of the step (the averaged form, weight 1 + α on λ_{n+1}, gains energy when tooth
//! contacts switch within a step and diverges at light load, docs/model.md); or a stiffly
//! accurate L-stable SDIRK scheme (`scheme`), one solve and one contact LCP at each stage's
//! instant, the loads and the nominal motion evaluated there. Either way each solve is
//! K_eff q = rhs + G λ with a constant K_eff; with the gaps linearised about the predicted
//! state q̃, q = q_free + K_eff⁻¹ G λ, and the LCP
//! w = g(q̃) + Gᵀ(q_free − q̃) + (Gᵀ K_eff⁻¹ G + C_el) λ ≥ 0, λ ≥ 0, λᵀw = 0.
//! K_eff⁻¹ is computed once; `step` does not allocate.
//!
//! Tiers (`solver.tier`): the real-time tier has one unknown per tooth pair, at its point on
//! the line of action, with the near field of a Hertz strip linearised about the load the
//! pair carried last step (`Model::with_spread`). The
//! reference tier replaces each pair by `solver.reference.contact_points` pressure strips
//! across its contact band (± `band` nominal Hertz half-widths along the common tangent): each
//! strip's rigid gap adds the separation of the two flanks' osculating circles at its offset,
//! its roll positions move along the involutes, and strips couple through the FE tables and
//! the half-plane solution between them, so that pressure distribution and contact width are
//! solved for, not assumed. The strips of a pair share its gradient (the normals turn by
//! offset / radius of curvature, a few degrees at most: Hertz's own approximation).

mod kernels;
pub mod scheme;

use crate::config::{GearboxConfig, Tier};
use crate::contact::{
    Flanks, LcpReport, LcpSolver, LcpStatus, MeshPose, PairSeparation, Side, mesh_pairs,
};
use crate::fe::halfplane;
use crate::fe::tables::{
    Flank, FlankPoint, GearId, LoadSpread, TablePoint, Tables, plane_material,
};
use crate::geometry::{GearSet, GeometryError};
use crate::manufacturing::{ErrorSetError, ManufacturingErrors};
use std::f64::consts::PI;
use std::time::{Duration, Instant};

/// Why a model could not be built or a step not taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(
        "the FE tables were computed for other inputs (key {tables}, configuration {config}); recompute them"
    )]
    StaleTables { tables: String, config: String },
    #[error("step input `{field}` = {value}: valid range is {range}")]
    Input {
        field: &'static str,
        value: f64,
        range: &'static str,
    },
    #[error(transparent)]
    Errors(#[from] ErrorSetError),
    #[error(
        "the state of {body} became non-finite at t = {time} s; the step was rejected and the state kept"
    )]
    NonFinite { body: String, time: f64 },
    #[error("the effective stiffness matrix is singular (check masses and time step)")]
    Singular,
}

/// Inputs of one step: the measured operating point at the end of the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInput {
    /// Sun (input) speed [rad/s], ≥ 0.
    pub sun_speed: f64,
    /// Torque on the sun [N·m].
    pub sun_torque: f64,
}

/// A bearing's force on its member [N].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BearingForce {
    pub vector: [f64; 2],
    pub magnitude: f64,
}

/// An extreme fillet principal stress and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressExtreme {
    /// [Pa]; tension positive.
    pub value: f64,
    pub tooth: usize,
    pub flank: Flank,
}

/// Largest tensile and largest compressive fillet stress of a gear in one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearStress {
    pub max_tensile: StressExtreme,
    pub max_compressive: StressExtreme,
}

impl Default for GearStress {
    fn default() -> Self {
        let none = StressExtreme {
            value: 0.0,
            tooth: 0,
            flank: Flank::Positive,
        };
        GearStress {
            max_tensile: none,
            max_compressive: none,
        }
    }
}

/// One tooth pair of the last step's LCP: where it is, what it carries, how far it is pressed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// Planet index (0-based) of the mesh.
    pub planet: usize,
    /// True for the planet–ring mesh, false for the sun–planet mesh.
    pub ring: bool,
    pub side: Side,
    /// Tooth of the sun or ring (A) and of the planet (B).
    pub a_tooth: usize,
    pub b_tooth: usize,
    /// Normal load [N] (≥ 0).
    pub load: f64,
    /// Rigid separation at the end-of-step state [m], linearised about the predicted state:
    /// negative where the rigid flanks overlap, i.e. minus the elastic approach of a loaded pair.
    pub rigid_gap: f64,
    /// Roll lengths of the contact point on A's and B's flank [m].
    pub a_roll: f64,
    pub b_roll: f64,
    /// Reference tier: offset of the strip from the pair's point on the line of action, along
    /// the common tangent toward A's larger radii [m], and the strip's width [m]. The real-time
    /// tier's single point has offset 0 and width 0.
    pub offset: f64,
    pub strip_width: f64,
}

/// Wall time of each stage of the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    pub contact_search: Duration,
    pub lcp: Duration,
    pub integration: Duration,
    pub outputs: Duration,
}

/// Everything one step produces.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOutput {
    /// Model time at the end of the step [s].
    pub time: f64,
    pub sun: BearingForce,
    pub carrier: BearingForce,
    pub planets: Vec<BearingForce>,
    /// LS_i = F_i / Σ F_j (paper eq. 5).
    pub load_sharing: Vec<f64>,
    /// Total normal load of each planet's sun mesh and ring mesh (drive + coast) [N].
    pub sun_mesh_load: Vec<f64>,
    pub ring_mesh_load: Vec<f64>,
    /// Loaded tooth pairs of each planet's sun mesh and ring mesh.
    pub sun_mesh_pairs: Vec<usize>,
    pub ring_mesh_pairs: Vec<usize>,
    /// Tooth pairs carrying load.
    pub pairs_in_contact: usize,
    /// Reference tier: loaded strips at either edge of their pair's band (0 when the band is
    /// wide enough for the contact; the real-time tier has none).
    pub band_edge_loads: usize,
    /// Coast-side pairs carrying load (back-side contact).
    pub coast_pairs_in_contact: usize,
    /// Candidate tooth pairs (both sides, every mesh), the LCP's unknowns among them, and
    /// the solves it took (more than one when a pair left out turned out to touch).
    pub contact_candidates: usize,
    /// True when this step left a candidate pair out: the search or the LCP reached the
    /// model's maximum of contact unknowns ([`Model::max_contact_unknowns`]), or a mesh's
    /// centres came too close for its base circles to have a common tangent. The loads of such
    /// a step may be wrong; the twin and `simulate` count these steps.
    pub contact_incomplete: bool,
    pub lcp_unknowns: usize,
    pub lcp_rounds: usize,
    pub sun_stress: GearStress,
    pub ring_stress: GearStress,
    pub planet_stress: Vec<GearStress>,
    pub lcp: LcpReport,
    pub times: StageTimes,
    /// Nominal sun and carrier angles [rad].
    pub sun_angle: f64,
    pub carrier_angle: f64,
    /// Sun rotational deflection (static transmission error at the sun) [rad].
    pub sun_twist: f64,
}

/// One unknown of the contact problem: a tooth pair (real-time tier) or one pressure strip of
/// a tooth pair (reference tier). `sep` is the pair's, with the gap and roll lengths of the
/// strip; `sep.point` stays the pair's point on the line of action.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ContactPair {
    planet: usize,
    ring: bool,
    sep: PairSeparation,
    /// How its load spreads over the flanks (the near field): a strip of the reference
    /// tier, or (real-time tier) a Hertz strip at the load the pair carried last step.
    spread: LoadSpread,
    /// Real-time tier: the load [N] the Hertz near field is linearised about (see
    /// `Model::with_spread`); 0 for the reference tier's strips.
    load_guess: f64,
    /// Index of the strip across its band (0 in the real-time tier).
    point: u8,
    /// The strip's offset along the common tangent [m] (0 in the real-time tier).
    offset: f64,
}

impl ContactPair {
    fn flanks(&self) -> (Flank, Flank) {
        // Drive: sun and planet upper flanks; ring upper with planet lower (contact::separation).
        match (self.ring, self.sep.side) {
            (false, Side::Drive) => (Flank::Positive, Flank::Positive),
            (false, Side::Coast) => (Flank::Negative, Flank::Negative),
            (true, Side::Drive) => (Flank::Positive, Flank::Negative),
            (true, Side::Coast) => (Flank::Negative, Flank::Positive),
        }
    }
    fn a_gear(&self) -> GearId {
        if self.ring { GearId::Ring } else { GearId::Sun }
    }

    /// Its flank points on gear A (sun or ring) and on the planet, located in their FE tables
    /// (every compliance read uses them; [`Model::pair_compliance`]).
    fn locate(&self, tables: &Tables) -> [TablePoint; 2] {
        let (fa, fb) = self.flanks();
        [
            tables.locate(
                self.a_gear(),
                FlankPoint {
                    flank: fa,
                    roll: self.sep.a_roll,
                },
            ),
            tables.locate(
                GearId::Planet,
                FlankPoint {
                    flank: fb,
                    roll: self.sep.b_roll,
                },
            ),
        ]
    }

    /// The degrees of freedom the pair's gap depends on and its gradient with respect to them
    /// (G is sparse: six entries for a sun pair, three for a ring pair).
    fn dofs(&self) -> ([usize; 6], [f64; 6], usize) {
        let p = planet_dof(self.planet);
        let gr = &self.sep.gradient;
        if self.ring {
            (
                [p, p + 1, p + 2, 0, 0, 0],
                [gr[3], gr[4], gr[5], 0.0, 0.0, 0.0],
                3,
            )
        } else {
            ([SUN, SUN + 1, SUN + 2, p, p + 1, p + 2], *gr, 6)
        }
    }

    /// What identifies a contact point from one step to the next: planet, mesh, side, the
    /// tooth of A and the strip, packed into one word (compared for every candidate against
    /// every pair loaded last step).
    fn key(&self) -> PairKey {
        debug_assert!(self.planet < 1 << 16 && self.sep.a_tooth < 1 << 38);
        (self.planet as u64) << 48
            | u64::from(self.ring) << 47
            | u64::from(self.sep.side == Side::Coast) << 46
            | (self.sep.a_tooth as u64) << 8
            | u64::from(self.point)
    }

    /// Whether two contact points belong to the same tooth pair.
    fn same_pair(&self, other: &ContactPair) -> bool {
        self.planet == other.planet
            && self.ring == other.ring
            && self.sep.side == other.sep.side
            && self.sep.a_tooth == other.sep.a_tooth
            && self.sep.b_tooth == other.sep.b_tooth
    }

    /// Whether the point is one strip of several (reference tier).
    fn is_strip(&self) -> bool {
        matches!(self.spread, LoadSpread::Strip { .. })
    }
}

type PairKey = u64;

/// Tooth offsets of one contact pair from another on the gear A (sun or ring) and on the
/// planet, where the two share the gear and the tables reach (|offset| ≤
/// [`crate::fe::tables::NEIGHBOURS`]); [`Shared::NONE`] elsewhere. Two bytes: the contact
/// solve finds and keeps these for many pairs of pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Shared([i8; 2]);

impl Shared {
    const NONE: i8 = i8::MIN;
    /// No gear shared within the tables' reach.
    const NOTHING: Shared = Shared([Shared::NONE; 2]);
    /// A pair and itself.
    const ITSELF: Shared = Shared([0, 0]);

    fn near(offset: i64) -> i8 {
        if offset.abs() <= crate::fe::tables::NEIGHBOURS {
            offset as i8
        } else {
            Shared::NONE
        }
    }
    fn a(self) -> Option<i64> {
        (self.0[0] != Shared::NONE).then_some(i64::from(self.0[0]))
    }
    fn b(self) -> Option<i64> {
        (self.0[1] != Shared::NONE).then_some(i64::from(self.0[1]))
    }
    fn any(self) -> bool {
        self != Shared::NOTHING
    }
}

/// The nominal (rigid, error-free) motion at one instant of a step, and the loads it makes.
#[derive(Debug, Clone, Copy)]
struct NominalPose {
    sun_angle: f64,
    carrier_angle: f64,
    planet_spin: f64,
    carrier_speed: f64,
    sun_accel: f64,
    carrier_accel: f64,
    /// Planet spin and carrier speed per unit sun speed.
    spin_ratio: f64,
    carrier_ratio: f64,
    sun_torque: f64,
}

/// What the contact solves of one step report: the last solve's LCP, counts and the time
/// of every stage's search and LCP.
#[derive(Debug, Clone, Copy)]
struct ContactSolve {
    report: LcpReport,
    candidates: usize,
    unknowns: usize,
    rounds: usize,
    complete: bool,
    search: Duration,
    lcp: Duration,
}

impl Default for ContactSolve {
    fn default() -> Self {
        ContactSolve {
            report: LcpReport {
                status: LcpStatus::Solved,
                iterations: 0,
                residual: 0.0,
                active: 0,
            },
            candidates: 0,
            unknowns: 0,
            rounds: 0,
            complete: true,
            search: Duration::ZERO,
            lcp: Duration::ZERO,
        }
    }
}

/// Appends the contact points of one tooth pair to `out`, until it holds `max` (false if some
/// did not fit): the pair itself, or (`band` = Some((strips, half-band [m]))) its strips,
/// those whose roll positions stay on both active flanks.
fn push_contact_points(
    out: &mut Vec<ContactPair>,
    max: usize,
    pair: ContactPair,
    band: Option<(usize, f64)>,
    a: &Flanks,
    b: &Flanks,
) -> bool {
    let Some((strips, half)) = band else {
        if out.len() >= max {
            return false;
        }
        out.push(pair);
        return true;
    };
    let internal = pair.ring;
    let width = 2.0 * half / strips as f64;
    let (la, lb) = (pair.sep.a_roll, pair.sep.b_roll);
    // Sag of a circle of radius r at offset s from its apex.
    let sag = |r: f64, s: f64| r - (r * r - s * s).max(0.0).sqrt();
    let on = |l: f64, range: (f64, f64)| l >= range.0 && l <= range.1;
    for j in 0..strips {
        // Offset along the common tangent, positive toward A's larger radii. An involute's arc
        // from its base is L²/(2 r_b), so the strip's roll is √(L² ± 2 r_b s); the planet's
        // roll falls on an external mesh and rises on the internal one.
        let s = -half + (j as f64 + 0.5) * width;
        let b_sign = if internal { 1.0 } else { -1.0 };
        let la2 = la * la + 2.0 * a.base_radius * s;
        let lb2 = lb * lb + b_sign * 2.0 * b.base_radius * s;
        if la2 <= 0.0 || lb2 <= 0.0 || s.abs() >= la.min(lb) {
            continue;
        }
        let (a_roll, b_roll) = (la2.sqrt(), lb2.sqrt());
        if !on(a_roll, a.roll_range) || !on(b_roll, b.roll_range) {
            continue;
        }
        // Rigid gap: the flanks' osculating circles (radii L_A, L_B) part as the sum of their
        // sags (external), or the planet's sag less the concave ring's (internal).
        let separation = if internal {
            sag(lb, s) - sag(la, s)
        } else {
            sag(la, s) + sag(lb, s)
        };
        if out.len() >= max {
            return false;
        }
        let mut sep = pair.sep;
        sep.gap += separation;
        sep.a_roll = a_roll;
        sep.b_roll = b_roll;
        out.push(ContactPair {
            sep,
            spread: LoadSpread::Strip { width },
            load_guess: 0.0,
            point: j as u8,
            offset: s,
            ..pair
        });
    }
    true
}

/// Candidates whose estimated gap is below this enter the LCP at once [m]; the rest are
/// checked exactly after the solve. A margin over zero saves re-solves when the estimate
/// (the last step's contact displacement) misses a pair that comes into contact.
const SCREEN_GAP: f64 = 5e-6;

/// Lightest load, as a fraction of the mesh's nominal load, whose Hertz half-width the
/// real-time tier's near field assumes (see `Model::with_spread`).
const LIGHTEST_SPREAD: f64 = 0.1;

/// Offset of tooth `a` from tooth `b` on a gear of `z` teeth, in (−z/2, z/2].
/// Both teeth are indices in 0..z (as the contact search gives them), so one conditional add
/// replaces the remainder: this runs for every pair of pairs in the LCP, twice, every step,
/// and a 64-bit division costs tens of cycles.
fn tooth_offset(a: usize, b: usize, z: usize) -> i64 {
    debug_assert!(a < z && b < z, "teeth {a}, {b} of {z}");
    let (a, b, z) = (a as i64, b as i64, z as i64);
    let d = if a >= b { a - b } else { a - b + z };
    if d > z / 2 { d - z } else { d }
}

/// Most candidate tooth pairs (both flanks) of one mesh the search keeps. A mesh of contact
/// ratio ε has at most ⌈ε⌉ + 1 pairs on each flank's roll range; 16 leaves room for
/// ε ≈ 7 on both flanks, far beyond any spur mesh.
const MAX_PAIRS_PER_MESH: usize = 16;
/// Most contact unknowns per planet (its two meshes, both flanks, each reference-tier strip
/// counted): 12 holds ε ≤ 2 on both flanks of both meshes with margin (the OH-58's meshes have
/// ε ≈ 1.5–1.9, backlash keeps the coast flanks mostly open).
const MAX_PAIRS_PER_PLANET: usize = 12;

/// A dof's bit in a 64-bit mask; every bit beyond (more than 64 dofs: 19 planets), so that
/// a mask test can only say "may overlap" there.
fn dof_bit(d: usize) -> u64 {
    if d < 64 { 1 << d } else { u64::MAX }
}

const SUN: usize = 0;
const CARRIER: usize = 3;
fn planet_dof(i: usize) -> usize {
    5 + 3 * i
}

/// Mass [kg] and polar moment of inertia about the body's own axis [kg·m²].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MassProperties {
    pub mass: f64,
    pub polar_moment_of_inertia: f64,
}

/// The bodies' mass properties as the model uses them.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BodyMasses {
    pub sun: MassProperties,
    /// Each planet.
    pub planet: MassProperties,
    /// From the configuration (not derivable from gear data) when the carrier sits on a
    /// bearing; `None` when it is held (`bearings.carrier: fixed`). The model uses only its mass.
    pub carrier: Option<MassProperties>,
    /// The ring is held in the model; `modes` uses these when it floats the ring.
    pub ring: MassProperties,
}

/// Masses and inertias of the meshed bodies from the FE geometry and the density (DESIGN.md
/// §3); the carrier's from the configuration. One source for `Model::new` and `modes`.
pub fn body_masses(cfg: &GearboxConfig, tables: &Tables) -> BodyMasses {
    let rho = cfg.material.density.si();
    let of = |t: &crate::fe::tables::GearTables| MassProperties {
        mass: t.mass(rho),
        polar_moment_of_inertia: t.polar_moment_of_inertia(rho),
    };
    BodyMasses {
        sun: of(&tables.sun),
        planet: of(&tables.planet),
        carrier: cfg.carrier.map(|c| MassProperties {
            mass: c.mass.si(),
            polar_moment_of_inertia: c.polar_moment_of_inertia.si(),
        }),
        ring: of(&tables.ring),
    }
}

/// The dynamic model of one gear set.
pub struct Model {
    set: GearSet,
    tables: Tables,
    sun_flanks: Flanks,
    planet_flanks: Flanks,
    ring_flanks: Flanks,
    n: usize,
    planets: usize,
    dt: f64,
    alpha: f64,
    beta: f64,
    gamma: f64,
    mass: Vec<f64>,
    stiffness: SparseRows,
    damping: SparseRows,
    /// The non-zeros of K_eff⁻¹ by row.
    k_eff_inv_rows: SparseRows,
    /// The non-zeros of K_eff⁻¹ by column: row j holds (i, K_eff⁻¹[i][j]).
    k_eff_inv_columns: SparseRows,
    /// 3 × the largest structural compliance sample of the sun, the ring and the planet at
    /// each tooth offset −2…2 [m/N] (see `coupling_bound`).
    structural_bound: [[f64; 5]; 3],
    /// For each dof j, the rows i with K_eff⁻¹[i][j] ≠ 0 ([`dof_bit`] mask).
    inverse_reach: Vec<u64>,
    bearing: [f64; 3],
    /// The carrier is held in translation (`bearings.carrier: fixed`): its x, y stay zero.
    carrier_held: bool,
    contact_modulus: f64,
    nominal_line_load: f64,
    // Errors and what they make of the geometry.
    errors: ManufacturingErrors,
    sun_thickness: Vec<f64>,
    ring_thickness: Vec<f64>,
    planet_thickness: Vec<Vec<f64>>,
    // State.
    time: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    force_prev: Vec<f64>,
    sun_angle: f64,
    carrier_angle: f64,
    planet_spin: f64,
    speed_prev: Option<f64>,
    torque_prev: Option<f64>,
    /// The SDIRK scheme's stage record (`None` for HHT-α).
    stages: Option<scheme::Stages>,
    // Scratch, sized once.
    /// Every candidate pair of the step.
    pairs: Vec<ContactPair>,
    /// Free gap of each candidate and whether it is in the LCP.
    free_gap: Vec<f64>,
    selected: Vec<bool>,
    /// The pairs of the LCP and their free gaps.
    active: Vec<ContactPair>,
    /// The flank points of `active`'s pairs in the FE tables ([`ContactPair::locate`]).
    active_points: Vec<[TablePoint; 2]>,
    active_gap: Vec<f64>,
    /// Pairs that carried load last step (warm start) and the displacement K_eff⁻¹ G μ.
    loaded_prev: Vec<(PairKey, f64)>,
    /// `loaded_prev` at the start of the step, restored when the step is rejected.
    loaded_at_start: Vec<(PairKey, f64)>,
    contact_disp: Vec<f64>,
    /// [`SCREEN_GAP`]; a test sets it to infinity (every candidate in the LCP).
    screen_gap: f64,
    /// Most contact unknowns (candidates of the search, and LCP unknowns) a step takes; the
    /// scratch is sized for it. A step that has to leave a candidate out flags
    /// `StepOutput::contact_incomplete`.
    max_unknowns: usize,
    /// Reference tier: strips per pair and the band's half-width in nominal Hertz half-widths.
    band: Option<(usize, f64)>,
    /// Reference tier: the tooth pairs counted in this step's outputs (a pair has several
    /// strips; a real-time pair is one point and needs no record).
    counted: Vec<ContactPair>,
    separations: Vec<PairSeparation>,
    kg: Vec<f64>,
    /// Per LCP pair: [`dof_bit`] masks of its dofs and of the rows its column of K_eff⁻¹ G
    /// can reach (`assemble_lcp`).
    active_masks: Vec<(u64, u64)>,
    /// The LCP pairs loaded in this round, and those of them that share a tooth with the
    /// candidate being checked (`solve_contact`).
    loaded_now: Vec<usize>,
    coupled: Vec<(usize, Shared)>,
    /// [`GearTables::weber_at_load`] of the sun, the ring and the planet.
    weber: [crate::fe::halfplane::Weber; 3],
    /// Sine and cosine of each planet's pin angle at the instant of the last `load_at`, and
    /// of the ring's tooth-space axis (constant).
    pin_angles: Vec<(f64, f64)>,
    ring_sin_cos: (f64, f64),
    w: Vec<f64>,
    rhs_lcp: Vec<f64>,
    q_pred: Vec<f64>,
    q_free: Vec<f64>,
    rhs: Vec<f64>,
    damping_velocity: Vec<f64>,
    /// SDIRK: a stage's V̂ and P (see `scheme`).
    q_hat_v: Vec<f64>,
    p_stage: Vec<f64>,
    force: Vec<f64>,
    tmp: Vec<f64>,
    stress_sun: FilletField,
    stress_ring: FilletField,
    stress_planet: Vec<FilletField>,
    lcp: LcpSolver,
    output: StepOutput,
}

impl Model {
    /// Builds the model of `cfg` with its FE tables (which must have been computed for it).
    pub fn new(cfg: &GearboxConfig, tables: &Tables) -> Result<Model, ModelError> {
        let set = GearSet::new(cfg)?;
        let key = crate::fe::cache::key(cfg, &set);
        if key != tables.key {
            return Err(ModelError::StaleTables {
                tables: tables.key.clone(),
                config: key,
            });
        }
        let planets = set.planets.len();
        let n = 5 + 3 * planets;
        let b = set.face_width;
        let bodies = body_masses(cfg, tables);
        let (ms, js) = (bodies.sun.mass, bodies.sun.polar_moment_of_inertia);
        let (mp, jp) = (bodies.planet.mass, bodies.planet.polar_moment_of_inertia);
        // A held carrier's x, y are eliminated below; its unit "mass" only keeps K_eff regular.
        let carrier_held = cfg.bearings.carrier.bearing().is_none();
        let mc = bodies.carrier.map_or(1.0, |c| c.mass);
        let mut mass = vec![0.0; n];
        mass[..3].copy_from_slice(&[ms, ms, js]);
        mass[3..5].copy_from_slice(&[mc, mc]);
        for i in 0..planets {
            mass[planet_dof(i)..planet_dof(i) + 3].copy_from_slice(&[mp, mp, jp]);
        }
        let bs = cfg.bearings.sun.translational_stiffness.si();
        let bc = cfg
            .bearings
            .carrier
            .bearing()
            .map_or(0.0, |b| b.translational_stiffness.si());
        let bp = cfg.bearings.planet.translational_stiffness.si();
        let mut stiffness = vec![0.0; n * n];
        let mut add = |i: usize, j: usize, v: f64| stiffness[i * n + j] += v;
        for d in 0..2 {
            add(SUN + d, SUN + d, bs);
            add(CARRIER + d, CARRIER + d, bc);
        }
        add(SUN + 2, SUN + 2, cfg.bearings.sun.rotational_stiffness.si());
        for i in 0..planets {
            let p = planet_dof(i);
            for d in 0..2 {
                add(p + d, p + d, bp);
                add(CARRIER + d, CARRIER + d, bp);
                add(p + d, CARRIER + d, -bp);
                add(CARRIER + d, p + d, -bp);
            }
            add(p + 2, p + 2, cfg.bearings.planet.rotational_stiffness.si());
        }
        let (mu, eta) = (
            cfg.damping.mass_coefficient.si(),
            cfg.damping.stiffness_coefficient.si(),
        );
        let damping: Vec<f64> = (0..n * n)
            .map(|k| {
                eta * stiffness[k]
                    + if k / n == k % n {
                        mu * mass[k / n]
                    } else {
                        0.0
                    }
            })
            .collect();
        let dt = cfg.solver.time_step.si();
        let alpha = cfg.solver.hht_alpha;
        let beta = (1.0 - alpha).powi(2) / 4.0;
        let gamma = 0.5 - alpha;
        let stages = scheme::Tableau::of(cfg.solver.scheme).map(|t| scheme::Stages::new(t, n, dt));
        let k_eff = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let m = if i == j { mass[i] } else { 0.0 };
            match &stages {
                None => {
                    m / (beta * dt * dt)
                        + (1.0 + alpha)
                            * (stiffness[i * n + j] + gamma / (beta * dt) * damping[i * n + j])
                }
                Some(stages) => {
                    let (cm, cc) = stages.k_eff_coefficients();
                    cm * m + cc * damping[i * n + j] + stiffness[i * n + j]
                }
            }
        });
        let held: &[usize] = if carrier_held {
            &[CARRIER, CARRIER + 1]
        } else {
            &[]
        };
        let k_eff_inv = constrained_inverse(k_eff, held)?;
        let material = plane_material(cfg);
        let contact_modulus = halfplane::contact_modulus(&material, &material);
        let torque = cfg.operating_point.input_torque.si().abs().max(1.0);
        let nominal_line_load = torque / (set.sun.base_radius * planets as f64 * b);
        let band = match cfg.solver.tier {
            Tier::Realtime => None,
            Tier::Reference => Some((
                cfg.solver.reference.contact_points.clamp(1, 255) as usize,
                cfg.solver.reference.band,
            )),
        };
        let capacity = MAX_PAIRS_PER_PLANET * planets * band.map_or(1, |(m, _)| m);
        let ring_sin_cos = (set.ring_space_axis_angle + PI / set.ring.teeth as f64).sin_cos();
        let output = StepOutput {
            time: 0.0,
            sun: BearingForce::default(),
            carrier: BearingForce::default(),
            planets: vec![BearingForce::default(); planets],
            load_sharing: vec![0.0; planets],
            sun_mesh_load: vec![0.0; planets],
            ring_mesh_load: vec![0.0; planets],
            sun_mesh_pairs: vec![0; planets],
            ring_mesh_pairs: vec![0; planets],
            pairs_in_contact: 0,
            band_edge_loads: 0,
            coast_pairs_in_contact: 0,
            contact_candidates: 0,
            contact_incomplete: false,
            lcp_unknowns: 0,
            lcp_rounds: 0,
            sun_stress: GearStress::default(),
            ring_stress: GearStress::default(),
            planet_stress: vec![GearStress::default(); planets],
            lcp: LcpReport {
                status: LcpStatus::Solved,
                iterations: 0,
                residual: 0.0,
                active: 0,
            },
            times: StageTimes::default(),
            sun_angle: 0.0,
            carrier_angle: 0.0,
            sun_twist: 0.0,
        };
        Ok(Model {
            sun_flanks: Flanks::of(&set.sun),
            planet_flanks: Flanks::of(&set.planet),
            ring_flanks: Flanks::of(&set.ring),
            sun_thickness: vec![0.0; set.sun.teeth],
            ring_thickness: vec![0.0; set.ring.teeth],
            planet_thickness: vec![vec![0.0; set.planet.teeth]; planets],
            stress_sun: FilletField::new(GearId::Sun, tables, set.sun.teeth, capacity),
            stress_ring: FilletField::new(GearId::Ring, tables, set.ring.teeth, capacity),
            stress_planet: vec![
                FilletField::new(GearId::Planet, tables, set.planet.teeth, capacity);
                planets
            ],
            tables: tables.clone(),
            set,
            n,
            planets,
            dt,
            alpha,
            beta,
            gamma,
            mass,
            stiffness: SparseRows::of(&stiffness, n),
            damping: SparseRows::of(&damping, n),
            structural_bound: [&tables.sun, &tables.ring, &tables.planet]
                .map(|t| [-2, -1, 0, 1, 2].map(|k| 3.0 * t.largest_structural_compliance_at(k))),
            inverse_reach: (0..n)
                .map(|j| {
                    (0..n)
                        .filter(|&i| k_eff_inv[i * n + j] != 0.0)
                        .fold(0, |m, i| m | dof_bit(i))
                })
                .collect(),
            k_eff_inv_columns: SparseRows::of(
                &(0..n * n)
                    .map(|k| k_eff_inv[(k % n) * n + k / n])
                    .collect::<Vec<_>>(),
                n,
            ),
            k_eff_inv_rows: SparseRows::of(&k_eff_inv, n),
            bearing: [bs, bc, bp],
            carrier_held,
            contact_modulus,
            nominal_line_load,
            errors: ManufacturingErrors::default(),
            time: 0.0,
            q: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            force_prev: vec![0.0; n],
            sun_angle: 0.0,
            carrier_angle: 0.0,
            planet_spin: 0.0,
            speed_prev: None,
            torque_prev: None,
            stages,
            pairs: Vec::with_capacity(capacity),
            free_gap: vec![0.0; capacity],
            selected: vec![false; capacity],
            active: Vec::with_capacity(capacity),
            active_points: Vec::with_capacity(capacity),
            active_gap: vec![0.0; capacity],
            loaded_prev: Vec::with_capacity(capacity),
            loaded_at_start: Vec::with_capacity(capacity),
            contact_disp: vec![0.0; n],
            screen_gap: SCREEN_GAP,
            max_unknowns: capacity,
            band,
            // At most one per LCP unknown: it never grows in `step`.
            counted: Vec::with_capacity(capacity),
            separations: Vec::with_capacity(MAX_PAIRS_PER_MESH),
            kg: vec![0.0; n * capacity],
            active_masks: vec![(0, 0); capacity],
            loaded_now: Vec::with_capacity(capacity),
            coupled: Vec::with_capacity(capacity),
            weber: [&tables.sun, &tables.ring, &tables.planet].map(|t| t.weber_at_load()),
            pin_angles: vec![(0.0, 1.0); planets],
            ring_sin_cos,
            w: vec![0.0; capacity * capacity],
            rhs_lcp: vec![0.0; capacity],
            q_pred: vec![0.0; n],
            q_free: vec![0.0; n],
            rhs: vec![0.0; n],
            damping_velocity: vec![0.0; n],
            q_hat_v: vec![0.0; n],
            p_stage: vec![0.0; n],
            force: vec![0.0; n],
            tmp: vec![0.0; n],
            lcp: LcpSolver::new(capacity),
            output,
        })
    }

    /// The derived geometry the model runs on.
    pub fn gear_set(&self) -> &GearSet {
        &self.set
    }

    /// Time step [s].
    pub fn time_step(&self) -> f64 {
        self.dt
    }

    /// Most contact unknowns a step takes (see [`StepOutput::contact_incomplete`]).
    pub fn max_contact_unknowns(&self) -> usize {
        self.max_unknowns
    }

    /// The current error set.
    pub fn errors(&self) -> &ManufacturingErrors {
        &self.errors
    }

    /// The tooth pairs of the last step's LCP (every pair that could touch; the loaded ones
    /// have `load > 0`).
    pub fn contacts(&self) -> impl Iterator<Item = ContactState> + '_ {
        let lambda = self.lcp.lambda(self.active.len());
        self.active.iter().zip(lambda).map(move |(pair, &mu)| {
            let (dofs, gr, nd) = pair.dofs();
            let rigid_gap = pair.sep.gap
                + (0..nd)
                    .map(|d| gr[d] * (self.q[dofs[d]] - self.q_pred[dofs[d]]))
                    .sum::<f64>();
            ContactState {
                planet: pair.planet,
                ring: pair.ring,
                side: pair.sep.side,
                a_tooth: pair.sep.a_tooth,
                b_tooth: pair.sep.b_tooth,
                load: mu.max(0.0),
                rigid_gap,
                a_roll: pair.sep.a_roll,
                b_roll: pair.sep.b_roll,
                offset: pair.offset,
                strip_width: match pair.spread {
                    LoadSpread::Strip { width } => width,
                    LoadSpread::Hertz { .. } => 0.0,
                },
            }
        })
    }

    /// Applies an error set from the next step on.
    pub fn set_errors(&mut self, errors: &ManufacturingErrors) -> Result<(), ModelError> {
        errors.validate(self.planets, self.set.sun.teeth, self.set.ring.teeth)?;
        self.errors = errors.clone();
        for (k, t) in self.sun_thickness.iter_mut().enumerate() {
            *t = ManufacturingErrors::run_thickness(&errors.sun_thickness, self.set.sun.teeth, k);
        }
        for (k, t) in self.ring_thickness.iter_mut().enumerate() {
            *t = ManufacturingErrors::run_thickness(&errors.ring_thickness, self.set.ring.teeth, k);
        }
        for (i, teeth) in self.planet_thickness.iter_mut().enumerate() {
            teeth
                .iter_mut()
                .for_each(|t| *t = ManufacturingErrors::of(&errors.planet_thickness, i));
        }
        Ok(())
    }

    /// Advances the model by one time step to the measured input at the end of the step.
    // The dense algebra indexes several arrays with the same dof / pair index; index loops
    // say that more plainly than zipped iterators.
    #[allow(clippy::needless_range_loop)]
    pub fn step(&mut self, input: &StepInput) -> Result<&StepOutput, ModelError> {
        if !input.sun_speed.is_finite() || input.sun_speed < 0.0 {
            return Err(ModelError::Input {
                field: "sun_speed",
                value: input.sun_speed,
                range: "a finite speed ≥ 0 rad/s",
            });
        }
        if !input.sun_torque.is_finite() {
            return Err(ModelError::Input {
                field: "sun_torque",
                value: input.sun_torque,
                range: "a finite torque [N·m]",
            });
        }
        let t0 = Instant::now();
        let dt = self.dt;
        let set = &self.set;
        let (zs, zp, zr) = (
            set.sun.teeth as f64,
            set.planet.teeth as f64,
            set.ring.teeth as f64,
        );
        // Nominal motion: the measured speed varies linearly over the step (trapezoidal angles).
        let w0 = self.speed_prev.unwrap_or(input.sun_speed);
        let w1 = input.sun_speed;
        let torque0 = self.torque_prev.unwrap_or(input.sun_torque);
        let carrier_ratio = zs / (zs + zr);
        let spin_ratio = -(1.0 - carrier_ratio) * zs / zp;
        let start = (self.sun_angle, self.carrier_angle, self.planet_spin);
        // The pose at instant c ∈ (0, 1] of the step; at c = 1 every figure is the one the
        // HHT step has always used, to the bit.
        let pose_at = |c: f64| {
            let accel = (w1 - w0) / dt;
            let speed = (1.0 - c) * w0 + c * w1;
            let sun_turn = 0.5 * (c * dt) * (w0 + speed);
            NominalPose {
                sun_angle: start.0 + sun_turn,
                carrier_angle: start.1 + sun_turn * carrier_ratio,
                planet_spin: start.2 + sun_turn * spin_ratio,
                carrier_speed: speed * carrier_ratio,
                sun_accel: accel,
                carrier_accel: accel * carrier_ratio,
                spin_ratio,
                carrier_ratio,
                sun_torque: (1.0 - c) * torque0 + c * input.sun_torque,
            }
        };
        let end = pose_at(1.0);
        let mut solve = ContactSolve::default();
        // A rejected step keeps the state, and with it the loads the next step's contact
        // linearises about (the stages update them as they go).
        self.loaded_at_start.clear();
        self.loaded_at_start.extend_from_slice(&self.loaded_prev);
        let integrated = match self.stages.as_ref().map(|s| s.tableau) {
            None => self.hht_step(&end, &mut solve),
            Some(tableau) => (0..tableau.stages)
                .try_for_each(|i| self.sdirk_stage(i, &pose_at(tableau.c[i]), &mut solve))
                .map(|()| {
                    let stages = self.stages.as_ref().expect("an SDIRK scheme");
                    let last = tableau.stages - 1;
                    self.v.copy_from_slice(stages.velocity(last));
                    self.a.copy_from_slice(stages.acceleration(last));
                    self.q.copy_from_slice(&self.tmp);
                }),
        };
        if let Err(e) = integrated {
            self.loaded_prev.clear();
            self.loaded_prev.extend_from_slice(&self.loaded_at_start);
            return Err(e);
        }
        self.time += dt;
        self.sun_angle = end.sun_angle;
        self.carrier_angle = end.carrier_angle;
        self.planet_spin = end.planet_spin;
        self.speed_prev = Some(w1);
        self.torque_prev = Some(input.sun_torque);
        let t4 = Instant::now();

        self.fill_outputs(solve.report, end.carrier_angle);
        self.output.contact_candidates = solve.candidates;
        self.output.contact_incomplete = !solve.complete;
        self.output.lcp_unknowns = solve.unknowns;
        self.output.lcp_rounds = solve.rounds;
        let t5 = Instant::now();
        let contact = solve.search + solve.lcp;
        self.output.times = StageTimes {
            contact_search: solve.search,
            lcp: solve.lcp,
            integration: (t4 - t0).saturating_sub(contact),
            outputs: t5 - t4,
        };
        Ok(&self.output)
    }

    /// External and inertial loads at `pose` into `self.force`.
    #[allow(clippy::needless_range_loop)]
    fn load_at(&mut self, pose: &NominalPose) {
        let set = &self.set;
        self.force.iter_mut().for_each(|f| *f = 0.0);
        self.force[SUN + 2] = pose.sun_torque - self.mass[SUN + 2] * pose.sun_accel;
        let (mp, jp, kp) = (
            self.mass[planet_dof(0)],
            self.mass[planet_dof(0) + 2],
            self.bearing[2],
        );
        let (w, dw) = (pose.carrier_speed, pose.carrier_accel);
        for (i, planet) in set.planets.iter().enumerate() {
            let p = planet_dof(i);
            let phi = pose.carrier_angle + planet.angle;
            // The contact search of this instant (and the outputs after the last) use them too.
            let (s, c) = phi.sin_cos();
            self.pin_angles[i] = (s, c);
            let a = set.centre_distance;
            // Centrifugal and Euler loads of the nominal pin motion.
            self.force[p] += mp * (w * w * a * c + dw * a * s);
            self.force[p + 1] += mp * (w * w * a * s - dw * a * c);
            self.force[p + 2] = -jp * dw * (1.0 + pose.spin_ratio / pose.carrier_ratio);
            // Pin position error: the bearing's unstretched position moves with the carrier.
            let e = pin_offset(&self.errors, i, (s, c));
            for d in 0..2 {
                self.force[p + d] += kp * e[d];
                self.force[CARRIER + d] -= kp * e[d];
            }
        }
    }

    /// One HHT-α step (α ∈ [−1/3, 0], β = (1−α)²/4, γ = 1/2 − α): the state at the end of
    /// the step into q, v, a.
    #[allow(clippy::needless_range_loop)]
    fn hht_step(&mut self, end: &NominalPose, solve: &mut ContactSolve) -> Result<(), ModelError> {
        let (n, dt) = (self.n, self.dt);
        let (alpha, beta, gamma) = (self.alpha, self.beta, self.gamma);
        self.load_at(end);
        // Predicted state and the free (contact-less) solution.
        for i in 0..n {
            self.q_pred[i] = self.q[i] + dt * self.v[i] + 0.5 * dt * dt * self.a[i];
        }
        // rhs = M q̂/(β dt²) + (1+α) C (γ/(β dt) q̂ − v̂) + α (C v_n + K q_n) + (1+α) f − α f_n
        for i in 0..n {
            let q_hat = self.q[i] + dt * self.v[i] + dt * dt * (0.5 - beta) * self.a[i];
            self.tmp[i] = q_hat;
            self.rhs[i] = self.mass[i] * q_hat / (beta * dt * dt) + (1.0 + alpha) * self.force[i]
                - alpha * self.force_prev[i];
        }
        // The damping term's velocity, u = (1+α)(γ/(β dt) q̂ − v̂) + α v_n, v̂ = v_n + dt(1−γ) a_n.
        for j in 0..n {
            let v_hat = self.v[j] + dt * (1.0 - gamma) * self.a[j];
            self.damping_velocity[j] =
                (1.0 + alpha) * (gamma / (beta * dt) * self.tmp[j] - v_hat) + alpha * self.v[j];
        }
        for i in 0..n {
            self.rhs[i] += self.damping.row_dot(i, &self.damping_velocity)
                + alpha * self.stiffness.row_dot(i, &self.q);
        }
        self.free_solution();
        self.solve_contact(end, solve);
        // q = q_free + K_eff⁻¹ G λ.
        self.constrained_position()?;
        for i in 0..n {
            let q_hat = self.q[i] + dt * self.v[i] + dt * dt * (0.5 - beta) * self.a[i];
            let a_new = (self.tmp[i] - q_hat) / (beta * dt * dt);
            self.v[i] += dt * ((1.0 - gamma) * self.a[i] + gamma * a_new);
            self.a[i] = a_new;
            self.q[i] = self.tmp[i];
        }
        self.force_prev.copy_from_slice(&self.force);
        Ok(())
    }

    /// Stage `i` of an SDIRK step (see `scheme`): its position into `tmp`, its velocity and
    /// acceleration into the stage record; q, v stay those of the step's start.
    #[allow(clippy::needless_range_loop)]
    fn sdirk_stage(
        &mut self,
        i: usize,
        pose: &NominalPose,
        solve: &mut ContactSolve,
    ) -> Result<(), ModelError> {
        let n = self.n;
        self.load_at(pose);
        let stages = self.stages.as_ref().expect("an SDIRK scheme");
        let gh = stages.gamma_h();
        stages.start(
            i,
            &self.q,
            &self.v,
            &mut self.damping_velocity,
            &mut self.q_hat_v,
            &mut self.p_stage,
        );
        // rhs = f_i + M P_i/(γh)² + C Q̂_i/(γh); the contact search linearises about
        // P_i + (γh)² a, a the latest stage acceleration (the last step's for the first stage).
        let latest = if i == 0 {
            &self.a
        } else {
            stages.acceleration(i - 1)
        };
        for d in 0..n {
            self.rhs[d] = self.force[d]
                + self.mass[d] * self.p_stage[d] / (gh * gh)
                + self.damping.row_dot(d, &self.damping_velocity) / gh;
            self.q_pred[d] = self.p_stage[d] + gh * gh * latest[d];
        }
        self.free_solution();
        self.solve_contact(pose, solve);
        self.constrained_position()?;
        let stages = self.stages.as_mut().expect("an SDIRK scheme");
        stages.finish(i, &self.tmp, &self.q_hat_v, &self.p_stage);
        Ok(())
    }

    /// q_free = K_eff⁻¹ rhs, over K_eff⁻¹'s non-zeros in the dense order (each product left
    /// out is ±0).
    fn free_solution(&mut self) {
        for i in 0..self.n {
            self.q_free[i] = self.k_eff_inv_rows.row_dot(i, &self.rhs);
        }
    }

    /// tmp = q_free + K_eff⁻¹ G λ; a non-finite result is rejected naming the body (the
    /// state is kept).
    fn constrained_position(&mut self) -> Result<(), ModelError> {
        for i in 0..self.n {
            self.tmp[i] = self.q_free[i] + self.contact_disp[i];
        }
        if let Some(i) = self.tmp.iter().position(|x| !x.is_finite()) {
            let body = match i {
                0..=2 => "the sun".to_string(),
                3 | 4 => "the carrier".to_string(),
                _ => format!("planet {}", (i - 5) / 3 + 1),
            };
            self.contact_disp.iter_mut().for_each(|x| *x = 0.0);
            return Err(ModelError::NonFinite {
                body,
                time: self.time + self.dt,
            });
        }
        Ok(())
    }

    /// The contact problem at `pose` about the predicted state `q_pred`, with the free
    /// solution `q_free`: the candidate pairs, the LCP, K_eff⁻¹ G λ into `contact_disp` and
    /// the loaded pairs for the next solve's warm start; counts and times into `solve`.
    #[allow(clippy::needless_range_loop)]
    fn solve_contact(&mut self, pose: &NominalPose, solve: &mut ContactSolve) {
        let t0 = Instant::now();
        let n = self.n;
        let set = &self.set;
        let zr = set.ring.teeth as f64;
        // Contact search at the predicted state.
        self.pairs.clear();
        let e = &self.errors;
        let sun_phi = pose.sun_angle + self.q_pred[SUN + 2];
        let sun_centre = [
            self.q_pred[SUN] + e.sun_position_x + e.sun_runout * sun_phi.cos(),
            self.q_pred[SUN + 1] + e.sun_runout * sun_phi.sin(),
        ];
        let ring_phi = set.ring_space_axis_angle + PI / zr;
        let (ring_sin, ring_cos) = self.ring_sin_cos;
        let ring_centre = [
            e.ring_position_x + e.ring_runout * ring_cos,
            e.ring_runout * ring_sin,
        ];
        let mut complete = true;
        let carrier_angle = pose.carrier_angle;
        // Runout: the centre of the teeth turns with the gear (see below).
        let (sun_sin, sun_cos) = sun_phi.sin_cos();
        let sun_turn = [-e.sun_runout * sun_sin, e.sun_runout * sun_cos];
        let ring_turn = [-e.ring_runout * ring_sin, e.ring_runout * ring_cos];
        for (i, planet) in set.planets.iter().enumerate() {
            let p = planet_dof(i);
            // `load_at` worked out the pin angle's sine and cosine at this instant.
            let (phi_sin, phi_cos) = self.pin_angles[i];
            debug_assert_eq!((phi_sin, phi_cos), (carrier_angle + planet.angle).sin_cos());
            let b_angle =
                carrier_angle + planet.tooth_axis_angle + pose.planet_spin + self.q_pred[p + 2];
            let ro = ManufacturingErrors::of(&e.planet_runout, i);
            let (b_sin, b_cos) = b_angle.sin_cos();
            let b_centre = [
                set.centre_distance * phi_cos + self.q_pred[p] + ro * b_cos,
                set.centre_distance * phi_sin + self.q_pred[p + 1] + ro * b_sin,
            ];
            let b_turn = [-ro * b_sin, ro * b_cos];
            for ring in [false, true] {
                let (a_flanks, a_centre, a_angle, a_thick) = if ring {
                    (
                        &self.ring_flanks,
                        ring_centre,
                        ring_phi,
                        &self.ring_thickness,
                    )
                } else {
                    (&self.sun_flanks, sun_centre, sun_phi, &self.sun_thickness)
                };
                let pose = MeshPose {
                    a_centre,
                    a_angle,
                    b_centre,
                    b_angle,
                };
                self.separations.clear();
                complete &= mesh_pairs(
                    a_flanks,
                    &self.planet_flanks,
                    &pose,
                    a_thick,
                    &self.planet_thickness[i],
                    &mut self.separations,
                    MAX_PAIRS_PER_MESH,
                );
                // Runout: the centre of the teeth turns with the gear.
                let a_turn = if ring { ring_turn } else { sun_turn };
                for sep in &self.separations {
                    let mut sep = *sep;
                    sep.gradient[2] += sep.gradient[0] * a_turn[0] + sep.gradient[1] * a_turn[1];
                    sep.gradient[5] += sep.gradient[3] * b_turn[0] + sep.gradient[4] * b_turn[1];
                    let pair = ContactPair {
                        planet: i,
                        ring,
                        sep,
                        // Set when the pair enters the LCP (it needs last step's load).
                        spread: LoadSpread::Hertz { half_width: 0.0 },
                        load_guess: 0.0,
                        point: 0,
                        offset: 0.0,
                    };
                    let band = self.band.map(|(strips, band)| {
                        let hertz =
                            hertz_half_width(&pair, self.nominal_line_load, self.contact_modulus);
                        (strips, band * hertz)
                    });
                    complete &= push_contact_points(
                        &mut self.pairs,
                        self.max_unknowns,
                        pair,
                        band,
                        a_flanks,
                        &self.planet_flanks,
                    );
                }
            }
        }
        let m_all = self.pairs.len();
        let t1 = Instant::now();

        // Which candidates enter the LCP. Each candidate's free gap r_k = g(q̃) + g_kᵀ(q_free − q̃)
        // is cheap; the estimate r_k + g_kᵀ δq_prev (δq_prev: the displacement the contact
        // loads caused last step) says which pairs can touch. Pairs loaded last step always
        // enter; the rest are checked exactly after the solve and added if they would
        // penetrate, so pruning never changes the solution (it only keeps W small).
        self.active.clear();
        self.active_points.clear();
        let mut cursor = 0;
        for k in 0..m_all {
            let pair = &self.pairs[k];
            let (dofs, gr, nd) = pair.dofs();
            let (mut free_gap, mut estimate) = (pair.sep.gap, 0.0);
            for d in 0..nd {
                free_gap += gr[d] * (self.q_free[dofs[d]] - self.q_pred[dofs[d]]);
                estimate += gr[d] * self.contact_disp[dofs[d]];
            }
            self.free_gap[k] = free_gap;
            // Keys are unique and the candidates come in nearly the order of last solve's
            // loaded pairs: the search starts after the last match.
            let key = pair.key();
            let (head, tail) = self
                .loaded_prev
                .split_at(cursor.min(self.loaded_prev.len()));
            let found = tail
                .iter()
                .position(|(k, _)| *k == key)
                .map(|j| j + head.len())
                .or_else(|| head.iter().position(|(k, _)| *k == key));
            if let Some(j) = found {
                cursor = j + 1;
            }
            let prev = found.map(|j| &self.loaded_prev[j]);
            let loaded_before = prev.is_some();
            self.selected[k] = loaded_before || free_gap + estimate < self.screen_gap;
            if self.selected[k] {
                self.lcp.set_warm_start(self.active.len(), loaded_before);
                let pair = self.with_spread(*pair, prev.map_or(0.0, |p| p.1));
                self.active_points.push(pair.locate(&self.tables));
                self.active.push(pair);
                self.active_gap[self.active.len() - 1] = free_gap;
            }
        }
        let tolerance = 1e-13;
        let mut rounds = 0;
        let (report, s) = loop {
            rounds += 1;
            let s = self.active.len();
            self.assemble_lcp(s);
            let report = self
                .lcp
                .solve(&self.w[..s * s], &self.rhs_lcp[..s], tolerance);
            // δq = K_eff⁻¹ G μ, then the exact gaps of the pairs left out.
            let mu = self.lcp.lambda(s);
            for i in 0..n {
                let row = &self.kg[i * s..(i + 1) * s];
                self.contact_disp[i] = row.iter().zip(mu).map(|(k, m)| k * m).sum();
            }
            let before = s;
            self.loaded_now.clear();
            self.loaded_now.extend((0..before).filter(|&c| mu[c] > 0.0));
            for k in 0..m_all {
                if self.selected[k] {
                    continue;
                }
                let pair = &self.pairs[k];
                let (dofs, gr, nd) = pair.dofs();
                let mut w = self.free_gap[k];
                for d in 0..nd {
                    w += gr[d] * self.contact_disp[dofs[d]];
                }
                // The elastic coupling to the loaded pairs is at least −bound (see
                // `coupling_bound`): a candidate open by more than that cannot touch, and
                // its coupling need not be read from the tables (most candidates are the
                // open coast flanks). The test is exact: it skips only candidates that the
                // full sum would leave out. The loaded pairs that share a tooth with the
                // candidate within the tables' reach are kept for the read.
                self.coupled.clear();
                let mut bound = 0.0;
                for &c in &self.loaded_now {
                    let other = &self.active[c];
                    let shared = self.shared_teeth(pair, other);
                    if shared.any() {
                        self.coupled.push((c, shared));
                        bound += mu[c] * self.coupling_bound(pair, other, shared);
                    }
                }
                if w - bound >= -tolerance {
                    continue;
                }
                let points = pair.locate(&self.tables);
                for &(c, shared) in &self.coupled {
                    // (Pairs that share no tooth within the tables' reach add nothing.)
                    let (other, at_other) = (&self.active[c], &self.active_points[c]);
                    w += self.pair_compliance(pair, &points, other, at_other, shared) * mu[c];
                }
                if w < -tolerance {
                    if self.active.len() >= self.max_unknowns {
                        complete = false;
                        continue;
                    }
                    self.selected[k] = true;
                    let pair = self.with_spread(*pair, 0.0);
                    self.active_points.push(points);
                    self.active.push(pair);
                    self.active_gap[self.active.len() - 1] = self.free_gap[k];
                }
            }
            if self.active.len() == before {
                break (report, s);
            }
            for a in before..self.active.len() {
                self.lcp.set_warm_start(a, false);
            }
        };
        let t3 = Instant::now();
        // The pairs that carry load, for the next solve's warm start.
        let mu = self.lcp.lambda(s);
        self.loaded_prev.clear();
        for (c, pair) in self.active.iter().enumerate() {
            if mu[c] > 0.0 {
                self.loaded_prev.push((pair.key(), mu[c]));
            }
        }
        solve.report = report;
        solve.candidates = m_all;
        solve.unknowns = s;
        solve.rounds += rounds;
        solve.complete &= complete;
        solve.search += t1 - t0;
        solve.lcp += t3 - t1;
    }

    /// The LCP of the `s` active pairs: K_eff⁻¹ G (n × s, in `kg`),
    /// W = Gᵀ K_eff⁻¹ G + C_el (symmetrised) and rhs = the free gaps.
    #[allow(clippy::needless_range_loop)]
    fn assemble_lcp(&mut self, s: usize) {
        let n = self.n;
        // K_eff⁻¹ couples only the bodies a bearing path joins (with the carrier held, none:
        // it is block-diagonal per body), so each column of K_eff⁻¹ G has a few non-zeros; the
        // sum runs over the non-zeros of K_eff⁻¹'s columns in the same order as the dense sum.
        // Each pair also records its dofs and the rows its column can reach (bit masks).
        self.kg[..n * s].fill(0.0);
        for c in 0..s {
            let (dofs, gr, nd) = self.active[c].dofs();
            let (mut own, mut reach) = (0, 0);
            for d in 0..nd {
                own |= dof_bit(dofs[d]);
                reach |= self.inverse_reach[dofs[d]];
                for &(i, v) in self.k_eff_inv_columns.row(dofs[d]) {
                    self.kg[i * s + c] += v * gr[d];
                }
            }
            self.active_masks[c] = (own, reach);
        }
        for r in 0..s {
            let (dofs, gr, nd) = self.active[r].dofs();
            let own = self.active_masks[r].0;
            let mut tangent_drop = 0.0;
            for c in 0..=r {
                // Where column c of K_eff⁻¹ G is zero at every dof of pair r (pairs on bodies
                // no bearing path joins), each product is ±0 and the rigid part nothing.
                let rigid: f64 = if own & self.active_masks[c].1 != 0 {
                    (0..nd).map(|d| gr[d] * self.kg[dofs[d] * s + c]).sum()
                } else {
                    0.0
                };
                let (pr, pc) = (&self.active[r], &self.active[c]);
                let (pr_points, pc_points) = (&self.active_points[r], &self.active_points[c]);
                let elastic = if r == c {
                    let secant = self.own_compliance(pr, pr_points);
                    // Real-time pairs: the tangent (see `with_spread`), kept to at least half
                    // the secant so that W stays positive definite whatever the load and the
                    // read depth. The reference tier's strips (no load guess) keep the secant.
                    if pr.load_guess > 0.0 {
                        tangent_drop = self.hertz_tangent().min(0.5 * secant);
                    }
                    secant - tangent_drop
                } else {
                    // Most pairs of pairs share no tooth within the tables' reach.
                    let forth = self.shared_teeth(pr, pc);
                    if !forth.any() {
                        0.0
                    } else {
                        let back = self.shared_teeth(pc, pr);
                        0.5 * (self.pair_compliance(pr, pr_points, pc, pc_points, forth)
                            + self.pair_compliance(pc, pc_points, pr, pr_points, back))
                    }
                };
                self.w[r * s + c] = rigid + elastic;
            }
            // The tangent's offset δ(P₀) − δ'(P₀)P₀.
            self.rhs_lcp[r] = self.active_gap[r] + self.active[r].load_guess * tangent_drop;
        }
        // W is symmetric: its upper triangle from the lower.
        for r in 0..s {
            for c in 0..r {
                self.w[c * s + r] = self.w[r * s + c];
            }
        }
    }

    /// The pair with its load spread for the LCP. Real-time tier: Hertz's approach
    /// δ(P) = 2P/(π E' b)·[ln(2h/a(P)) − ν/(2(1 − ν))] per body, a ∝ √P, is not linear in the
    /// load, so the LCP takes its tangent about the load P₀ the pair carried last step (at
    /// least [`LIGHTEST_SPREAD`] of the mesh's nominal load): δ ≈ δ(P₀) + δ'(P₀)(P − P₀) with
    /// δ' = δ(P₀)/P₀ − 1/(π E* b) for both bodies. The secant δ(P₀)/P₀ alone would lag the
    /// load by a step; the tangent's error is second order in the step's load change. A pair
    /// coming into contact takes the tangent at the lightest load too: δ(P) is concave with an
    /// infinite slope at P = 0, and the tangent (which needs an approach of δ(P₀) − δ'P₀,
    /// 0.15 µm for the OH-58, before the pair carries load) stays closer to it than the
    /// secant through the origin: against the reference tier the sun bearing force differs by
    /// 4.95% rms with it and 5.24% with the secant (4 planets, nominal, docs/verify.md). The
    /// reference tier's strips are linear and keep theirs.
    fn with_spread(&self, mut pair: ContactPair, prev_load: f64) -> ContactPair {
        if !pair.is_strip() {
            let line_load =
                (prev_load / self.set.face_width).max(LIGHTEST_SPREAD * self.nominal_line_load);
            pair.spread = LoadSpread::Hertz {
                half_width: hertz_half_width(&pair, line_load, self.contact_modulus),
            };
            pair.load_guess = line_load * self.set.face_width;
        }
        pair
    }

    /// The tangent's correction of a real-time pair's own compliance, 1/(π E* b) [m/N]
    /// (see [`Model::with_spread`]).
    fn hertz_tangent(&self) -> f64 {
        1.0 / (PI * self.contact_modulus * self.set.face_width)
    }

    /// An upper bound of |`pair_compliance(at, load)`| [m/N] without reading the tables, from
    /// their tooth offsets `shared` ([`Model::shared_teeth`]): for each shared gear the
    /// largest structural sample at that offset times 3 (the two nested four-point Lagrange
    /// stencils sum their weights' magnitudes to at most 1.63² = 2.7), and no bound (infinity)
    /// where the near field could enter (same tooth and flank of a shared gear: the reference
    /// tier's strips of one pair).
    fn coupling_bound(&self, at: &ContactPair, load: &ContactPair, shared: Shared) -> f64 {
        let (at_a, at_b) = at.flanks();
        let (load_a, load_b) = load.flanks();
        let k = |offset: i64| (offset + crate::fe::tables::NEIGHBOURS) as usize;
        let mut bound = 0.0;
        if let Some(offset) = shared.a() {
            if offset == 0 && at_a == load_a {
                return f64::INFINITY;
            }
            bound += self.structural_bound[usize::from(at.ring)][k(offset)];
        }
        if let Some(offset) = shared.b() {
            if offset == 0 && at_b == load_b {
                return f64::INFINITY;
            }
            bound += self.structural_bound[2][k(offset)];
        }
        bound
    }

    /// Tooth offsets of `at` from `load` on the gear A and on the planet they share, where
    /// the tables reach them (None: not shared, or more than
    /// [`crate::fe::tables::NEIGHBOURS`] teeth apart).
    fn shared_teeth(&self, at: &ContactPair, load: &ContactPair) -> Shared {
        let a = if at.ring == load.ring {
            let z = if at.ring {
                self.set.ring.teeth
            } else {
                self.set.sun.teeth
            };
            Shared::near(tooth_offset(at.sep.a_tooth, load.sep.a_tooth, z))
        } else {
            Shared::NONE
        };
        let b = if at.planet == load.planet {
            let z = self.set.planet.teeth;
            Shared::near(tooth_offset(at.sep.b_tooth, load.sep.b_tooth, z))
        } else {
            Shared::NONE
        };
        Shared([a, b])
    }

    /// [`Model::pair_compliance`] of a pair under its own load (W's diagonal), with the
    /// near field of a Hertz strip from the gears' Weber constants: the same figure.
    fn own_compliance(&self, pair: &ContactPair, points: &[TablePoint; 2]) -> f64 {
        let half_width = match pair.spread {
            LoadSpread::Hertz { half_width } if half_width >= 0.0 => half_width,
            _ => return self.pair_compliance(pair, points, pair, points, Shared::ITSELF),
        };
        let a_gear = self.tables.gear(pair.a_gear());
        let a_weber = &self.weber[usize::from(pair.ring)];
        let planet = &self.tables.planet;
        let mut c = 0.0;
        c += a_gear.structural_compliance_at(&points[0], &points[0], 0)
            + a_weber.approach(half_width);
        c += planet.structural_compliance_at(&points[1], &points[1], 0)
            + self.weber[2].approach(half_width);
        c
    }

    /// Elastic compliance [m/N] of pair `at` under a unit load on pair `load`: the sum over
    /// the gears the two pairs share within the tables' reach, at their tooth offsets
    /// `shared` ([`Model::shared_teeth`] of the two).
    fn pair_compliance(
        &self,
        at: &ContactPair,
        at_points: &[TablePoint; 2],
        load: &ContactPair,
        load_points: &[TablePoint; 2],
        shared: Shared,
    ) -> f64 {
        let spread = load.spread;
        let mut c = 0.0;
        if let Some(offset) = shared.a() {
            c += self.tables.flank_compliance_at(
                at.a_gear(),
                &load_points[0],
                &at_points[0],
                offset,
                spread,
            );
        }
        if let Some(offset) = shared.b() {
            c += self.tables.flank_compliance_at(
                GearId::Planet,
                &load_points[1],
                &at_points[1],
                offset,
                spread,
            );
        }
        c
    }

    fn fill_outputs(&mut self, report: LcpReport, carrier_angle: f64) {
        let [bs, bc, bp] = self.bearing;
        let q = &self.q;
        let force = |v: [f64; 2]| BearingForce {
            vector: v,
            magnitude: v[0].hypot(v[1]),
        };
        let out = &mut self.output;
        out.time = self.time;
        out.sun = force([-bs * q[SUN], -bs * q[SUN + 1]]);
        out.carrier = if self.carrier_held {
            // The support's reaction, the constraint force of the eliminated carrier rows:
            // R = (K q − f)_carrier (its acceleration and velocity are zero), which is minus the
            // sum of the pins' spring forces on the carrier.
            force([0, 1].map(|d| self.stiffness.row_dot(CARRIER + d, q) - self.force[CARRIER + d]))
        } else {
            force([-bc * q[CARRIER], -bc * q[CARRIER + 1]])
        };
        let mut total = 0.0;
        for (i, planet) in self.set.planets.iter().enumerate() {
            let p = planet_dof(i);
            let phi = carrier_angle + planet.angle;
            let e = pin_offset(&self.errors, i, self.pin_angles[i]);
            // The last load_at was at the end of the step: exactly for HHT-α; for SDIRK at the
            // last stage's instant, whose c (the tableau's row sum) is 1 within an ulp.
            debug_assert!(
                {
                    let (s, c) = phi.sin_cos();
                    let (ls, lc) = self.pin_angles[i];
                    (ls - s).abs() <= 1e-14 && (lc - c).abs() <= 1e-14
                },
                "the last load_at was at the end: {:?} against {:?}",
                self.pin_angles[i],
                phi.sin_cos()
            );
            let stretch = [q[p] - q[CARRIER] - e[0], q[p + 1] - q[CARRIER + 1] - e[1]];
            out.planets[i] = force([-bp * stretch[0], -bp * stretch[1]]);
            total += out.planets[i].magnitude;
        }
        for i in 0..self.planets {
            out.load_sharing[i] = if total > 0.0 {
                out.planets[i].magnitude / total
            } else {
                0.0
            };
            out.sun_mesh_load[i] = 0.0;
            out.ring_mesh_load[i] = 0.0;
            out.sun_mesh_pairs[i] = 0;
            out.ring_mesh_pairs[i] = 0;
        }
        let m = self.active.len();
        let lambda = self.lcp.lambda(m);
        out.pairs_in_contact = 0;
        out.band_edge_loads = 0;
        out.coast_pairs_in_contact = 0;
        self.counted.clear();
        self.stress_sun.clear();
        self.stress_ring.clear();
        self.stress_planet.iter_mut().for_each(FilletField::clear);
        for (k, pair) in self.active.iter().enumerate() {
            let load = lambda[k];
            if load <= 0.0 {
                continue;
            }
            // A strip at either end of its band (present only when on both flanks).
            if let Some((strips, _)) = self.band
                && (pair.point == 0 || usize::from(pair.point) + 1 == strips)
            {
                out.band_edge_loads += 1;
            }
            // A tooth pair counts once, however many of its strips carry load.
            let new_pair = !pair.is_strip() || !self.counted.iter().any(|c| c.same_pair(pair));
            if new_pair {
                if pair.is_strip() {
                    // Bounded by the active pairs (≤ max_unknowns, its capacity): no pair
                    // is left out of the record, and none counted twice.
                    debug_assert!(self.counted.len() < self.counted.capacity());
                    self.counted.push(*pair);
                }
                out.pairs_in_contact += 1;
                if pair.sep.side == Side::Coast {
                    out.coast_pairs_in_contact += 1;
                }
            }
            let count = usize::from(new_pair);
            if pair.ring {
                out.ring_mesh_load[pair.planet] += load;
                out.ring_mesh_pairs[pair.planet] += count;
            } else {
                out.sun_mesh_load[pair.planet] += load;
                out.sun_mesh_pairs[pair.planet] += count;
            }
            let (fa, fb) = pair.flanks();
            let a_field = if pair.ring {
                &mut self.stress_ring
            } else {
                &mut self.stress_sun
            };
            a_field.add(
                &self.tables,
                pair.sep.a_tooth,
                FlankPoint {
                    flank: fa,
                    roll: pair.sep.a_roll,
                },
                load,
            );
            self.stress_planet[pair.planet].add(
                &self.tables,
                pair.sep.b_tooth,
                FlankPoint {
                    flank: fb,
                    roll: pair.sep.b_roll,
                },
                load,
            );
        }
        out.sun_stress = self.stress_sun.extremes(&self.tables);
        out.ring_stress = self.stress_ring.extremes(&self.tables);
        for (o, field) in out.planet_stress.iter_mut().zip(&mut self.stress_planet) {
            *o = field.extremes(&self.tables);
        }
        out.lcp = report;
        out.sun_angle = self.sun_angle;
        out.carrier_angle = self.carrier_angle;
        out.sun_twist = q[SUN + 2];
    }
}

/// Hertz half-width [m] of a pair's contact at the load it is likely to carry: the mesh's
/// nominal line load `line_load` [N/m] (the near-field term depends on it only
/// logarithmically; the reference tier sizes its band with it).
fn hertz_half_width(pair: &ContactPair, line_load: f64, contact_modulus: f64) -> f64 {
    let (la, lb) = (pair.sep.a_roll.max(1e-4), pair.sep.b_roll.max(1e-4));
    let inv_r = if pair.ring {
        1.0 / lb - 1.0 / la
    } else {
        1.0 / la + 1.0 / lb
    };
    halfplane::hertz_half_width(line_load, 1.0 / inv_r.max(1e-9), contact_modulus)
}

/// Displacement of planet `i`'s pin from its nominal position [m], global frame, for a pin at
/// angle `phi`: radial outward, tangential positive against the carrier's rotation, so that a
/// positive error makes the planet meet the sun's driving flanks first ("pushed ahead" in the
/// paper's words) and carry the highest load.
/// `(s, c)` = `phi.sin_cos()`.
fn pin_offset(errors: &ManufacturingErrors, i: usize, (s, c): (f64, f64)) -> [f64; 2] {
    let er = ManufacturingErrors::of(&errors.planet_radial, i);
    let et = ManufacturingErrors::of(&errors.planet_tangential, i);
    [er * c + et * s, er * s - et * c]
}

/// A square matrix's non-zeros row by row, in column order. The bearing stiffness and the
/// K_eff⁻¹ with the degrees of freedom `held` eliminated: the inverse of the free block,
/// zero in the held rows and columns, so that a held dof's free solution, contact
/// displacement, and hence displacement, velocity and acceleration stay exactly zero.
fn constrained_inverse(
    mut k_eff: nalgebra::DMatrix<f64>,
    held: &[usize],
) -> Result<Vec<f64>, ModelError> {
    let n = k_eff.nrows();
    for &h in held {
        k_eff.row_mut(h).fill(0.0);
        k_eff.column_mut(h).fill(0.0);
        k_eff[(h, h)] = 1.0;
    }
    let mut inv = k_eff.try_inverse().ok_or(ModelError::Singular)?;
    for &h in held {
        inv[(h, h)] = 0.0;
    }
    Ok((0..n * n).map(|k| inv[(k / n, k % n)]).collect())
}

/// Rayleigh damping couple each dof with a few others only, so their products each step need
/// a fraction of the dense work; the sums run in the dense order with the zeros left out, so
/// they are the same to the bit.
#[derive(Debug, Clone)]
struct SparseRows {
    start: Vec<usize>,
    entries: Vec<(usize, f64)>,
}

impl SparseRows {
    fn of(dense: &[f64], n: usize) -> SparseRows {
        let mut start = vec![0];
        let mut entries = Vec::new();
        for row in dense.chunks_exact(n) {
            entries.extend(
                row.iter()
                    .enumerate()
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(j, v)| (j, *v)),
            );
            start.push(entries.len());
        }
        SparseRows { start, entries }
    }

    /// Row `i`'s non-zeros (column, value).
    fn row(&self, i: usize) -> &[(usize, f64)] {
        &self.entries[self.start[i]..self.start[i + 1]]
    }

    /// Row `i` times `x`.
    fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        self.entries[self.start[i]..self.start[i + 1]]
            .iter()
            .map(|&(j, a)| a * x[j])
            .sum()
    }
}

/// One load on a gear's fillets: the first tooth its table blocks reach (the loaded tooth less
/// [`crate::fe::tables::NEIGHBOURS`]), the block of its lower roll sample (the upper is the
/// next) and the blend's weights, force / face width included.
#[derive(Debug, Clone, Copy)]
struct FilletLoad {
    first: usize,
    block: usize,
    a: f64,
    b: f64,
}

/// Teeth a fillet stress block reaches (the loaded one and its neighbours on each side).
const FILLET_SPAN: usize = (2 * crate::fe::tables::NEIGHBOURS + 1) as usize;

/// Fillet principal stress of one gear in a step, at every sampled fillet point of the loaded
/// teeth and their neighbours (layout [tooth][side][point]): each row (tooth, side) is the sum,
/// in load order, of a·lo + b·hi over the loads that reach the tooth (a, b ≥ 0, the blend of
/// the two roll samples about the load). Each load also adds a·max + b·max of its table rows
/// to an upper bound of the row's values (a·min + b·min to a lower bound), so that
/// [`FilletField::extremes`] sums point by point only the rows that can hold the gear's
/// largest tensile or compressive stress: the same sums, the same extremes, to the bit.
#[derive(Debug, Clone)]
struct FilletField {
    gear: GearId,
    teeth: usize,
    points: usize,
    /// Per table block and block row (tooth offset k and side s at k·2 + s): the largest and
    /// the smallest of its samples [Pa/N over the face width].
    row_extremes: Vec<[f64; 2]>,
    /// The largest magnitude of any sample.
    largest: f64,
    loads: Vec<FilletLoad>,
    /// Σ (a + b) over the loads: every term summed into a row is at most `largest` times it.
    weight: f64,
    /// Per row (tooth·2 + side) of the touched teeth: upper and lower bound of its values.
    bounds: Vec<[f64; 2]>,
    dirty: Vec<bool>,
    touched: Vec<usize>,
    /// Per row (tooth·2 + side): its (max, min) once summed in this step.
    summed: Vec<Option<(f64, f64)>>,
    row: Vec<f64>,
}

impl FilletField {
    fn new(gear: GearId, tables: &Tables, teeth: usize, loads: usize) -> FilletField {
        let t = tables.gear(gear);
        let points = t.fillet_t.len();
        let blocks = t.fillet_stress_blocks();
        let rows = blocks * 2 * FILLET_SPAN;
        let mut row_extremes = Vec::with_capacity(rows);
        let mut largest = 0.0_f64;
        for block in 0..blocks {
            for row in t.fillet_stress_block_at(block).chunks_exact(points) {
                row_extremes.push([
                    row.iter().copied().fold(f64::MIN, f64::max),
                    row.iter().copied().fold(f64::MAX, f64::min),
                ]);
                largest = row.iter().fold(largest, |m, v| m.max(v.abs()));
            }
        }
        FilletField {
            gear,
            teeth,
            points,
            row_extremes,
            largest,
            loads: Vec::with_capacity(loads),
            weight: 0.0,
            bounds: vec![[0.0; 2]; 2 * teeth],
            dirty: vec![false; teeth],
            touched: Vec::with_capacity(teeth),
            summed: vec![None; 2 * teeth],
            row: vec![0.0; points],
        }
    }

    fn clear(&mut self) {
        for &t in &self.touched {
            self.dirty[t] = false;
        }
        self.touched.clear();
        self.loads.clear();
        self.weight = 0.0;
    }

    /// Adds the stresses of `force` [N] at `load` on `tooth` to that tooth and its neighbours.
    fn add(&mut self, tables: &Tables, tooth: usize, load: FlankPoint, force: f64) {
        let gear = tables.gear(self.gear);
        let (block, w) = gear.fillet_stress_block_index(load);
        let scale = force / gear.face_width;
        let (a, b) = (scale * (1.0 - w), scale * w);
        let neighbours = crate::fe::tables::NEIGHBOURS;
        let first = (tooth as i64 - neighbours).rem_euclid(self.teeth as i64) as usize;
        self.loads.push(FilletLoad { first, block, a, b });
        self.weight += a + b;
        // Each row's bounds take the blend of its block rows' extremes.
        let rows = 2 * FILLET_SPAN;
        let (lo, hi) = (
            &self.row_extremes[block * rows..(block + 1) * rows],
            &self.row_extremes[(block + 1) * rows..(block + 2) * rows],
        );
        let mut t = first;
        for k in 0..FILLET_SPAN {
            if !self.dirty[t] {
                self.dirty[t] = true;
                self.touched.push(t);
                self.bounds[2 * t] = [0.0; 2];
                self.bounds[2 * t + 1] = [0.0; 2];
            }
            for s in 0..2 {
                let (l, h, bound) = (lo[2 * k + s], hi[2 * k + s], &mut self.bounds[2 * t + s]);
                bound[0] += a * l[0] + b * h[0];
                bound[1] += a * l[1] + b * h[1];
            }
            t += 1;
            if t == self.teeth {
                t = 0;
            }
        }
    }

    /// The (max, min) of row `r` (tooth·2 + side), summed point by point once: every load
    /// that reaches the tooth, in load order, as superposing them all would.
    fn summed_row(&mut self, tables: &Tables, r: usize) -> (f64, f64) {
        if let Some(v) = self.summed[r] {
            return v;
        }
        let (tooth, s) = (r / 2, r % 2);
        let gear = tables.gear(self.gear);
        let nf = self.points;
        self.row.fill(0.0);
        for load in &self.loads {
            let d = if tooth >= load.first {
                tooth - load.first
            } else {
                tooth + self.teeth - load.first
            };
            // The tooth is row k = d of the block (and d + z, … on a gear of fewer teeth than
            // the block reaches, where a block wraps onto the same tooth).
            for k in (d..FILLET_SPAN).step_by(self.teeth) {
                let at = (2 * k + s) * nf;
                let lo = &gear.fillet_stress_block_at(load.block)[at..at + nf];
                let hi = &gear.fillet_stress_block_at(load.block + 1)[at..at + nf];
                kernels::add_blend(&mut self.row, lo, hi, load.a, load.b);
            }
        }
        let v = kernels::max_min(&self.row);
        self.summed[r] = Some(v);
        v
    }

    /// The largest tensile and compressive stress and where they are: the first row (in the
    /// order the teeth were touched, positive side first) that holds each, as a scan of
    /// every row would give. A row whose bound (widened by far more than the round-off of the
    /// sums, `margin`) cannot reach the largest value already found is not summed: it cannot
    /// hold it.
    fn extremes(&mut self, tables: &Tables) -> GearStress {
        let mut out = GearStress::default();
        if self.touched.is_empty() {
            return out;
        }
        let margin = 1e-9 * self.largest * self.weight;
        // Seeds: the rows of the largest upper and the smallest lower bound; the extremes
        // are at least as far out as their values.
        let (mut top, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
        let (mut seed_hi, mut seed_lo) = (0, 0);
        for &t in &self.touched {
            for r in 2 * t..2 * t + 2 {
                self.summed[r] = None;
                let [upper, lower] = self.bounds[r];
                if upper > top {
                    (top, seed_hi) = (upper, r);
                }
                if lower < bottom {
                    (bottom, seed_lo) = (lower, r);
                }
            }
        }
        // The default (0 at tooth 0) stands unless a row goes beyond 0.
        let floor = self.summed_row(tables, seed_hi).0.max(0.0) - margin;
        let ceiling = self.summed_row(tables, seed_lo).1.min(0.0) + margin;
        for j in 0..self.touched.len() {
            let tooth = self.touched[j];
            for (s, flank) in Flank::BOTH.into_iter().enumerate() {
                let r = 2 * tooth + s;
                let [upper, lower] = self.bounds[r];
                if upper < floor && lower > ceiling {
                    continue;
                }
                let (max, min) = self.summed_row(tables, r);
                if max > out.max_tensile.value {
                    out.max_tensile = StressExtreme {
                        value: max,
                        tooth,
                        flank,
                    };
                }
                if min < out.max_compressive.value {
                    out.max_compressive = StressExtreme {
                        value: min,
                        tooth,
                        flank,
                    };
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manufacturing::ToothRunError;

    fn every_error() -> ManufacturingErrors {
        let e = 25e-6;
        ManufacturingErrors {
            sun_position_x: e,
            ring_position_x: -e,
            planet_radial: vec![e],
            planet_tangential: vec![e, 0.0, -e],
            sun_runout: e,
            ring_runout: e,
            planet_runout: vec![0.0, e],
            planet_thickness: vec![-e],
            sun_thickness: ToothRunError {
                thickness: e,
                first_tooth: 3,
                tooth_count: 7,
            },
            ring_thickness: ToothRunError {
                thickness: -e,
                first_tooth: 10,
                tooth_count: 25,
            },
        }
    }

    /// TEST GOAL: the fillet field's bounded search finds the same extremes, to the bit and
    /// at the same tooth and flank, as superposing every load on every tooth and scanning every
    /// row (the model's method before the bounds). Reference: that full superposition, written
    /// out here from the tables' blocks; 2000 random load sets on each gear of the 4-planet
    /// preset (1 to 12 loads, any tooth, flank and roll, forces 0–20 kN), exact equality.
    #[test]
    fn fillet_extremes_match_the_full_superposition() {
        let cfg = GearboxConfig::from_yaml_str(crate::config::OH58_4PLANET_YAML).unwrap();
        let set = GearSet::new(&cfg).unwrap();
        let (tables, _) =
            crate::fe::cache::load_or_compute(&cfg, &set, &crate::fe::cache::default_dir())
                .unwrap();
        let mut seed = 0x2545f4914f6cdd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for (gear, teeth) in [
            (GearId::Sun, set.sun.teeth),
            (GearId::Ring, set.ring.teeth),
            (GearId::Planet, set.planet.teeth),
        ] {
            let t = tables.gear(gear);
            let nf = t.fillet_t.len();
            let (r0, r1) = (t.roll[0], t.roll[t.roll.len() - 1]);
            let mut field = FilletField::new(gear, &tables, teeth, 12);
            for _ in 0..2000 {
                field.clear();
                let mut full = vec![0.0; teeth * 2 * nf];
                let mut touched: Vec<usize> = Vec::new();
                let loads = 1 + (next() * 12.0) as usize;
                for _ in 0..loads {
                    let tooth = ((next() * teeth as f64) as usize).min(teeth - 1);
                    let point = FlankPoint {
                        flank: Flank::BOTH[usize::from(next() < 0.5)],
                        roll: r0 + (r1 - r0) * (1.1 * next() - 0.05),
                    };
                    let force = 2e4 * next();
                    field.add(&tables, tooth, point, force);
                    let (lo, hi, w) = t.fillet_stress_block(point);
                    let (a, b) = (force / t.face_width * (1.0 - w), force / t.face_width * w);
                    for k in 0..FILLET_SPAN {
                        let tt = (tooth + teeth + k - 2) % teeth;
                        if !touched.contains(&tt) {
                            touched.push(tt);
                        }
                        for j in 0..2 * nf {
                            full[tt * 2 * nf + j] +=
                                a * lo[k * 2 * nf + j] + b * hi[k * 2 * nf + j];
                        }
                    }
                }
                let mut want = GearStress::default();
                for &tooth in &touched {
                    for (s, flank) in Flank::BOTH.into_iter().enumerate() {
                        for &v in &full[(tooth * 2 + s) * nf..(tooth * 2 + s + 1) * nf] {
                            if v > want.max_tensile.value {
                                want.max_tensile = StressExtreme {
                                    value: v,
                                    tooth,
                                    flank,
                                };
                            }
                        }
                        let row = &full[(tooth * 2 + s) * nf..(tooth * 2 + s + 1) * nf];
                        let min = row.iter().copied().fold(f64::MAX, f64::min);
                        if min < want.max_compressive.value {
                            want.max_compressive = StressExtreme {
                                value: min,
                                tooth,
                                flank,
                            };
                        }
                    }
                }
                let got = field.extremes(&tables);
                assert_eq!(got, want, "{gear:?}, {loads} loads");
            }
        }
    }

    /// TEST GOAL: leaving far pairs out of the LCP (and checking them after the solve) gives
    /// the solution of the LCP over every candidate. Reference: the same model with every
    /// candidate in the LCP; tolerance 1e-9 of the largest bearing force (round-off of a
    /// differently ordered solve), over 0.02 s with every error type active.
    #[test]
    fn pruning_the_lcp_does_not_change_the_solution() {
        let cfg = GearboxConfig::from_yaml_str(crate::config::OH58_4PLANET_YAML).unwrap();
        let set = GearSet::new(&cfg).unwrap();
        let (tables, _) =
            crate::fe::cache::load_or_compute(&cfg, &set, &crate::fe::cache::default_dir())
                .unwrap();
        let mut pruned = Model::new(&cfg, &tables).unwrap();
        let mut full = Model::new(&cfg, &tables).unwrap();
        full.screen_gap = f64::INFINITY;
        pruned.set_errors(&every_error()).unwrap();
        full.set_errors(&every_error()).unwrap();
        let input = StepInput {
            sun_speed: cfg.operating_point.input_speed.si(),
            sun_torque: cfg.operating_point.input_torque.si(),
        };
        let (mut unknowns, mut candidates, mut worst) = (0, 0, 0.0_f64);
        for _ in 0..200 {
            let a = pruned.step(&input).unwrap().clone();
            let b = full.step(&input).unwrap();
            unknowns += a.lcp_unknowns;
            candidates += b.lcp_unknowns;
            let scale = b.planets.iter().map(|p| p.magnitude).fold(1.0, f64::max);
            for (x, y) in a
                .planets
                .iter()
                .chain([&a.sun, &a.carrier])
                .zip(b.planets.iter().chain([&b.sun, &b.carrier]))
            {
                for d in 0..2 {
                    worst = worst.max((x.vector[d] - y.vector[d]).abs() / scale);
                }
            }
            assert_eq!(a.pairs_in_contact, b.pairs_in_contact);
        }
        assert!(
            worst < 1e-9,
            "largest difference {worst:e} of the peak planet force"
        );
        // And the pruning does prune: fewer than two thirds of the candidates are solved for.
        assert!(3 * unknowns < 2 * candidates, "{unknowns} of {candidates}");
    }

    /// TEST GOAL: a step that must leave a candidate out says so (issue 15, decision 5).
    /// Reference: the step's own counts. At the model's own maximum no OH-58 step is
    /// incomplete over 0.01 s with every error; with the maximum forced below the pairs that
    /// carry load, every step is flagged, and no step holds more unknowns than the maximum.
    #[test]
    fn a_step_that_leaves_a_candidate_out_is_flagged() {
        let cfg = GearboxConfig::from_yaml_str(crate::config::OH58_4PLANET_YAML).unwrap();
        let set = GearSet::new(&cfg).unwrap();
        let (tables, _) =
            crate::fe::cache::load_or_compute(&cfg, &set, &crate::fe::cache::default_dir())
                .unwrap();
        let input = StepInput {
            sun_speed: cfg.operating_point.input_speed.si(),
            sun_torque: cfg.operating_point.input_torque.si(),
        };
        let steps = (0.01 / cfg.solver.time_step.si()).round() as usize;
        let mut model = Model::new(&cfg, &tables).unwrap();
        model.set_errors(&every_error()).unwrap();
        assert_eq!(model.max_contact_unknowns(), MAX_PAIRS_PER_PLANET * 4);
        let mut most = 0;
        for _ in 0..steps {
            let o = model.step(&input).unwrap();
            assert!(!o.contact_incomplete, "t = {} s", o.time);
            most = most.max(o.contact_candidates);
        }
        // Each of the 8 meshes has at least one loaded pair: 4 unknowns cannot hold them.
        let mut starved = Model::new(&cfg, &tables).unwrap();
        starved.set_errors(&every_error()).unwrap();
        starved.max_unknowns = 4;
        for _ in 0..steps {
            let o = starved.step(&input).unwrap();
            assert!(o.contact_incomplete, "t = {} s", o.time);
            assert!(o.contact_candidates <= 4 && o.lcp_unknowns <= 4);
        }
        println!(
            "most candidates in a step: {most} of {}",
            MAX_PAIRS_PER_PLANET * 4
        );
    }
}
