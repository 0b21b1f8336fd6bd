//! The output stage: what a step reports (bearing forces, load sharing, mesh loads and pair
//! counts, fillet stresses) from the end-of-step state and the last solve's contact loads.

use super::fillet::FilletField;
use super::integrator::Integrator;
use super::lcp::{ContactLcp, ContactSolve};
use super::loads::Loads;
use super::search::ContactPair;
use super::state::State;
use super::{CARRIER, Params, SUN, StageTimes, planet_dof};
use crate::contact::{LcpReport, LcpStatus, Side};
use crate::fe::tables::{Flank, FlankPoint, GearId};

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
    /// model's maximum of contact unknowns ([`super::Model::max_contact_unknowns`]), or a mesh's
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

impl StepOutput {
    /// The output of a model with `planets` planets before its first step.
    fn zero(planets: usize) -> StepOutput {
        StepOutput {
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
        }
    }
}

/// The output stage's scratch and its product, sized once.
pub(super) struct Outputs {
    /// Reference tier: the tooth pairs counted in this step's outputs (a pair has several
    /// strips; a real-time pair is one point and needs no record).
    counted: Vec<ContactPair>,
    stress_sun: FilletField,
    stress_ring: FilletField,
    stress_planet: Vec<FilletField>,
    pub(super) output: StepOutput,
}

impl Outputs {
    /// For `capacity` contact unknowns at most ([`Params::max_unknowns`]).
    pub(super) fn new(p: &Params, capacity: usize) -> Outputs {
        let (set, tables) = (&p.set, &p.tables);
        Outputs {
            // At most one per LCP unknown: it never grows in `step`.
            counted: Vec::with_capacity(capacity),
            stress_sun: FilletField::new(GearId::Sun, tables, set.sun.teeth, capacity),
            stress_ring: FilletField::new(GearId::Ring, tables, set.ring.teeth, capacity),
            // Each built, not cloned: a clone's vectors have no spare capacity, and the
            // first steps would grow them.
            stress_planet: (0..p.planets)
                .map(|_| FilletField::new(GearId::Planet, tables, set.planet.teeth, capacity))
                .collect(),
            output: StepOutput::zero(p.planets),
        }
    }

    /// The step's outputs from the end-of-step state, the loads of the last solve's instant
    /// (the end of the step) and its contact loads; `solve`'s counts and report.
    pub(super) fn fill(
        &mut self,
        p: &Params,
        k: &Integrator,
        state: &State,
        loads: &Loads,
        lcp: &ContactLcp,
        solve: &ContactSolve,
    ) {
        let [bs, bc, bp] = k.bearing;
        let q = &state.q;
        let force = |v: [f64; 2]| BearingForce {
            vector: v,
            magnitude: v[0].hypot(v[1]),
        };
        let out = &mut self.output;
        out.time = state.time;
        out.sun = force([-bs * q[SUN], -bs * q[SUN + 1]]);
        out.carrier = if k.carrier_held {
            // The support's reaction, the constraint force of the eliminated carrier rows:
            // R = (K q − f)_carrier (its acceleration and velocity are zero), which is minus the
            // sum of the pins' spring forces on the carrier.
            force([0, 1].map(|d| k.stiffness.row_dot(CARRIER + d, q) - loads.force[CARRIER + d]))
        } else {
            force([-bc * q[CARRIER], -bc * q[CARRIER + 1]])
        };
        let mut total = 0.0;
        for (i, planet) in p.set.planets.iter().enumerate() {
            let pd = planet_dof(i);
            let phi = state.carrier_angle + planet.angle;
            let e = loads.pin_offsets[i];
            // The last `Loads::at` was at the end of the step: exactly for HHT-α; for SDIRK at the
            // last stage's instant, whose c (the tableau's row sum) is 1 within an ulp.
            debug_assert!(
                {
                    let (s, c) = phi.sin_cos();
                    let (ls, lc) = loads.pin_angles[i];
                    (ls - s).abs() <= 1e-14 && (lc - c).abs() <= 1e-14
                },
                "the last Loads::at was at the end: {:?} against {:?}",
                loads.pin_angles[i],
                phi.sin_cos()
            );
            let stretch = [q[pd] - q[CARRIER] - e[0], q[pd + 1] - q[CARRIER + 1] - e[1]];
            out.planets[i] = force([-bp * stretch[0], -bp * stretch[1]]);
            total += out.planets[i].magnitude;
        }
        for i in 0..p.planets {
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
        let m = lcp.active.len();
        let lambda = lcp.solver.lambda(m);
        out.pairs_in_contact = 0;
        out.band_edge_loads = 0;
        out.coast_pairs_in_contact = 0;
        self.counted.clear();
        self.stress_sun.clear();
        self.stress_ring.clear();
        self.stress_planet.iter_mut().for_each(FilletField::clear);
        for (j, pair) in lcp.active.iter().enumerate() {
            let load = lambda[j];
            if load <= 0.0 {
                continue;
            }
            // A strip at either end of its band (present only when on both flanks).
            if let Some((strips, _)) = p.band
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
                &p.tables,
                pair.sep.a_tooth,
                FlankPoint {
                    flank: fa,
                    roll: pair.sep.a_roll,
                },
                load,
            );
            self.stress_planet[pair.planet].add(
                &p.tables,
                pair.sep.b_tooth,
                FlankPoint {
                    flank: fb,
                    roll: pair.sep.b_roll,
                },
                load,
            );
        }
        out.sun_stress = self.stress_sun.extremes(&p.tables);
        out.ring_stress = self.stress_ring.extremes(&p.tables);
        for (o, field) in out.planet_stress.iter_mut().zip(&mut self.stress_planet) {
            *o = field.extremes(&p.tables);
        }
        out.lcp = solve.report;
        out.sun_angle = state.sun_angle;
        out.carrier_angle = state.carrier_angle;
        out.sun_twist = q[SUN + 2];
        out.contact_candidates = solve.candidates;
        out.contact_incomplete = !solve.complete;
        out.lcp_unknowns = solve.unknowns;
        out.lcp_rounds = solve.rounds;
    }
}
