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
//! pair carried last step (`Params::with_spread`, `lcp`). The
//! reference tier replaces each pair by `solver.reference.contact_points` pressure strips
//! across its contact band (± `band` nominal Hertz half-widths along the common tangent): each
//! strip's rigid gap adds the separation of the two flanks' osculating circles at its offset,
//! its roll positions move along the involutes, and strips couple through the FE tables and
//! the half-plane solution between them, so that pressure distribution and contact width are
//! solved for, not assumed. The strips of a pair share its gradient (the normals turn by
//! offset / radius of curvature, a few degrees at most: Hertz's own approximation).
//!
//! Stages (`Model::step`, a short sequence of timed stage calls over owned scratch, each
//! stage's wall time in [`StageTimes`]): for each solve of the step (HHT-α's one, or one per
//! SDIRK stage) the loads at its instant (`loads`), the predicted state and the free solution
//! (`integration`, over the constants the `integrator` fixed once: M, K, C, K_eff⁻¹ and the
//! scheme's coefficients), the contact search (`search`), the contact LCP (`lcp`), the
//! constrained position and the quarantine that rejects a non-finite one naming its body
//! (`integration`); then the state advances (`state`) and the outputs are filled (`outputs`,
//! with the fillet stresses of `fillet`). `Model`'s fields are those stages' parameters,
//! state and scratch.

mod fillet;
mod integration;
mod integrator;
mod kernels;
mod lcp;
mod loads;
mod outputs;
pub mod scheme;
mod search;
mod state;
#[cfg(test)]
mod tests;

pub use integrator::{BodyMasses, MassProperties, body_masses};
pub use outputs::{BearingForce, ContactState, GearStress, StepOutput, StressExtreme};

use crate::config::{GearboxConfig, Tier};
use crate::contact::Flanks;
use crate::fe::halfplane;
use crate::fe::tables::{LoadSpread, Tables, plane_material};
use crate::geometry::{GearSet, GeometryError};
use crate::manufacturing::{ErrorSetError, ManufacturingErrors};
use integration::Integration;
use integrator::Integrator;
use lcp::{ContactLcp, ContactSolve};
use loads::Loads;
use outputs::Outputs;
use search::{MAX_PAIRS_PER_PLANET, Search};
use state::State;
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

/// Wall time of each stage of the last step, summed over its solves.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    pub contact_search: Duration,
    pub lcp: Duration,
    /// The loads, the predicted state and free solution, the constrained position, and the
    /// update of the state.
    pub integration: Duration,
    /// The check of every solve's position for non-finite values.
    pub quarantine: Duration,
    pub outputs: Duration,
}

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

/// What the configuration and the FE tables fix for the contact stages and the outputs.
struct Params {
    set: GearSet,
    tables: Tables,
    sun_flanks: Flanks,
    planet_flanks: Flanks,
    ring_flanks: Flanks,
    planets: usize,
    /// E* of the two flanks' material [Pa].
    contact_modulus: f64,
    /// The input torque's line load on each planet's sun mesh, at least 1 N·m's [N/m].
    nominal_line_load: f64,
    /// Reference tier: strips per pair and the band's half-width in nominal Hertz half-widths.
    band: Option<(usize, f64)>,
    /// Most contact unknowns (candidates of the search, and LCP unknowns) a step takes; the
    /// scratch is sized for it. A step that has to leave a candidate out flags
    /// `StepOutput::contact_incomplete`.
    max_unknowns: usize,
    /// 3 × the largest structural compliance sample of the sun, the ring and the planet at
    /// each tooth offset −2…2 [m/N] (see `Params::coupling_bound`).
    structural_bound: [[f64; 5]; 3],
    /// [`crate::fe::tables::GearTables::weber_at_load`] of the sun, the ring and the planet.
    weber: [halfplane::Weber; 3],
    /// Sine and cosine of the ring's tooth-space axis.
    ring_sin_cos: (f64, f64),
}

impl Params {
    fn new(cfg: &GearboxConfig, set: GearSet, tables: &Tables) -> Params {
        let planets = set.planets.len();
        let b = set.face_width;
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
        let ring_sin_cos = (set.ring_space_axis_angle + PI / set.ring.teeth as f64).sin_cos();
        Params {
            sun_flanks: Flanks::of(&set.sun),
            planet_flanks: Flanks::of(&set.planet),
            ring_flanks: Flanks::of(&set.ring),
            tables: tables.clone(),
            planets,
            contact_modulus,
            nominal_line_load,
            max_unknowns: MAX_PAIRS_PER_PLANET * planets * band.map_or(1, |(m, _)| m),
            band,
            structural_bound: [&tables.sun, &tables.ring, &tables.planet]
                .map(|t| [-2, -1, 0, 1, 2].map(|k| 3.0 * t.largest_structural_compliance_at(k))),
            weber: [&tables.sun, &tables.ring, &tables.planet].map(|t| t.weber_at_load()),
            ring_sin_cos,
            set,
        }
    }
}

/// The manufacturing errors (set between steps) and the tooth thicknesses they make.
struct Errors {
    given: ManufacturingErrors,
    sun_thickness: Vec<f64>,
    ring_thickness: Vec<f64>,
    planet_thickness: Vec<Vec<f64>>,
}

impl Errors {
    /// None, on the gears of `set`.
    fn new(set: &GearSet) -> Errors {
        Errors {
            given: ManufacturingErrors::default(),
            sun_thickness: vec![0.0; set.sun.teeth],
            ring_thickness: vec![0.0; set.ring.teeth],
            planet_thickness: vec![vec![0.0; set.planet.teeth]; set.planets.len()],
        }
    }

    fn set(&mut self, errors: &ManufacturingErrors, set: &GearSet) -> Result<(), ModelError> {
        errors.validate(set.planets.len(), set.sun.teeth, set.ring.teeth)?;
        self.given = errors.clone();
        for (k, t) in self.sun_thickness.iter_mut().enumerate() {
            *t = ManufacturingErrors::run_thickness(&errors.sun_thickness, set.sun.teeth, k);
        }
        for (k, t) in self.ring_thickness.iter_mut().enumerate() {
            *t = ManufacturingErrors::run_thickness(&errors.ring_thickness, set.ring.teeth, k);
        }
        for (i, teeth) in self.planet_thickness.iter_mut().enumerate() {
            teeth
                .iter_mut()
                .for_each(|t| *t = ManufacturingErrors::of(&errors.planet_thickness, i));
        }
        Ok(())
    }
}

/// The dynamic model of one gear set.
pub struct Model {
    // Parameters.
    params: Params,
    integrator: Integrator,
    errors: Errors,
    // State.
    state: State,
    // Each stage's scratch (the LCP's also holds its warm start).
    loads: Loads,
    integration: Integration,
    search: Search,
    lcp: ContactLcp,
    outputs: Outputs,
}

impl Model {
    /// Builds the model of `cfg` with its FE tables (which must have been computed for it).
    pub fn new(cfg: &GearboxConfig, tables: &Tables) -> Result<Model, ModelError> {
        let set = GearSet::new(cfg)?;
        let key = crate::fe::key::key(cfg, &set);
        if key != tables.key {
            return Err(ModelError::StaleTables {
                tables: tables.key.clone(),
                config: key,
            });
        }
        let integrator = Integrator::new(cfg, &set, tables)?;
        let params = Params::new(cfg, set, tables);
        let (n, capacity) = (integrator.n, params.max_unknowns);
        Ok(Model {
            errors: Errors::new(&params.set),
            state: State::new(n),
            loads: Loads::new(n, params.planets),
            integration: Integration::new(&integrator),
            search: Search::new(capacity),
            lcp: ContactLcp::new(n, capacity),
            outputs: Outputs::new(&params, capacity),
            integrator,
            params,
        })
    }

    /// The derived geometry the model runs on.
    pub fn gear_set(&self) -> &GearSet {
        &self.params.set
    }

    /// Time step [s].
    pub fn time_step(&self) -> f64 {
        self.integrator.dt
    }

    /// Most contact unknowns a step takes (see [`StepOutput::contact_incomplete`]).
    pub fn max_contact_unknowns(&self) -> usize {
        self.params.max_unknowns
    }

    /// The current error set.
    pub fn errors(&self) -> &ManufacturingErrors {
        &self.errors.given
    }

    /// The tooth pairs of the last step's LCP (every pair that could touch; the loaded ones
    /// have `load > 0`).
    pub fn contacts(&self) -> impl Iterator<Item = ContactState> + '_ {
        let (active, q, q_pred) = (&self.lcp.active, &self.state.q, &self.integration.q_pred);
        let lambda = self.lcp.solver.lambda(active.len());
        active.iter().zip(lambda).map(move |(pair, &mu)| {
            let (dofs, gr, nd) = pair.dofs();
            let rigid_gap = pair.sep.gap
                + (0..nd)
                    .map(|d| gr[d] * (q[dofs[d]] - q_pred[dofs[d]]))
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
        self.errors.set(errors, &self.params.set)
    }

    /// Advances the model by one time step to the measured input at the end of the step:
    /// each solve's stages in turn, then the state and the outputs.
    pub fn step(&mut self, input: &StepInput) -> Result<&StepOutput, ModelError> {
        input.check()?;
        let Model {
            params,
            integrator,
            errors,
            state,
            loads,
            integration,
            search,
            lcp,
            outputs,
        } = self;
        let mut laps = Laps(Instant::now());
        let mut times = StageTimes::default();
        let dt = integrator.dt;
        let motion = state.motion(input, &params.set, dt);
        let mut solve = ContactSolve::default();
        lcp.begin_step();
        for i in 0..integrator.solves() {
            let pose = motion.at(integrator.instant(i));
            loads.at(&pose, &params.set, integrator, &errors.given);
            integration.predict(i, integrator, state, loads);
            laps.lap(&mut times.integration);
            let q_pred = &integration.q_pred;
            solve.complete &= search.run(params, errors, &pose, q_pred, &loads.pin_angles);
            laps.lap(&mut times.contact_search);
            lcp.solve(params, integrator, &search.pairs, integration, &mut solve);
            laps.lap(&mut times.lcp);
            integration.position(&lcp.contact_disp);
            laps.lap(&mut times.integration);
            let checked = integration.quarantine(state.time + dt);
            laps.lap(&mut times.quarantine);
            if let Err(e) = checked {
                lcp.reject();
                return Err(e);
            }
            integration.finish(i, integrator, state, loads);
        }
        state.advance(&motion.at(1.0), input, dt);
        laps.lap(&mut times.integration);
        outputs.fill(params, integrator, state, loads, lcp, &solve);
        laps.lap(&mut times.outputs);
        outputs.output.times = times;
        Ok(&outputs.output)
    }
}

impl StepInput {
    /// A clear error for a speed or torque out of range.
    fn check(&self) -> Result<(), ModelError> {
        if !self.sun_speed.is_finite() || self.sun_speed < 0.0 {
            return Err(ModelError::Input {
                field: "sun_speed",
                value: self.sun_speed,
                range: "a finite speed ≥ 0 rad/s",
            });
        }
        if !self.sun_torque.is_finite() {
            return Err(ModelError::Input {
                field: "sun_torque",
                value: self.sun_torque,
                range: "a finite torque [N·m]",
            });
        }
        Ok(())
    }
}

/// The end of the last stage timed.
struct Laps(Instant);

impl Laps {
    /// Adds the time since the last lap to `stage`.
    fn lap(&mut self, stage: &mut Duration) {
        let now = Instant::now();
        *stage += now - self.0;
        self.0 = now;
    }
}
