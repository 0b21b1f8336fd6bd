//! The dynamic model (real-time tier, DESIGN.md §3): rigid-body degrees of freedom of sun,
//! carrier and planets relative to their nominal motion, linear bearings, Rayleigh damping,
//! HHT-α / Newmark time integration with one contact LCP per step, elastic teeth through the FE
//! influence tables, and per-step outputs (bearing forces, load sharing, fillet stresses).
//!
//! Degrees of freedom (global frame, SI): sun x, y, θ; carrier x, y (rotation constrained);
//! planet i x, y, θ, its translation measured from its nominal (error-free) pin position. The
//! ring is held at its outer circle. Nominal motion follows the measured sun speed
//! (kinematics of `geometry`); its accelerations enter as inertial loads.
//!
//! Step (HHT-α, α ∈ [−1/3, 0], β = (1−α)²/4, γ = 1/2 − α): with the gaps linearised about the
//! predicted state, q = q_free + K_eff⁻¹ G μ, μ = (1+α) λ, and the LCP
//! w = g(q̃) + Gᵀ(q_free − q̃) + (Gᵀ K_eff⁻¹ G + C_el/(1+α)) μ ≥ 0, μ ≥ 0, μᵀw = 0.
//! K_eff is constant, so its inverse is computed once; `step` does not allocate.

use crate::config::GearboxConfig;
use crate::contact::{
    Flanks, LcpReport, LcpSolver, LcpStatus, MeshPose, PairSeparation, Side, mesh_pairs,
};
use crate::errors::{ErrorSetError, ManufacturingErrors};
use crate::fe::halfplane;
use crate::fe::tables::{Flank, FlankPoint, GearId, Tables, plane_material};
use crate::geometry::{GearSet, GeometryError};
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
    /// Tooth pairs carrying load.
    pub pairs_in_contact: usize,
    /// Coast-side pairs carrying load (back-side contact).
    pub coast_pairs_in_contact: usize,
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

/// Which gears a contact pair touches.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ContactPair {
    planet: usize,
    ring: bool,
    sep: PairSeparation,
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
}

/// Offset of tooth `a` from tooth `b` on a gear of `z` teeth, in (−z/2, z/2].
fn tooth_offset(a: usize, b: usize, z: usize) -> i64 {
    let d = (a as i64 - b as i64).rem_euclid(z as i64);
    if d > z as i64 / 2 { d - z as i64 } else { d }
}

const SUN: usize = 0;
const CARRIER: usize = 3;
fn planet_dof(i: usize) -> usize {
    5 + 3 * i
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
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    k_eff_inv: Vec<f64>,
    bearing: [f64; 3],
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
    contact_force_prev: Vec<f64>,
    sun_angle: f64,
    carrier_angle: f64,
    planet_spin: f64,
    speed_prev: Option<f64>,
    // Scratch, sized once.
    pairs: Vec<ContactPair>,
    separations: Vec<PairSeparation>,
    g: Vec<f64>,
    kg: Vec<f64>,
    w: Vec<f64>,
    rhs_lcp: Vec<f64>,
    q_pred: Vec<f64>,
    q_free: Vec<f64>,
    rhs: Vec<f64>,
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
        let rho = cfg.material.density.si();
        let b = set.face_width;
        // Masses and inertias of the meshed bodies (the FE geometry, DESIGN.md §3).
        let (ms, js) = (
            tables.sun.mass(rho),
            tables.sun.polar_moment_of_inertia(rho),
        );
        let (mp, jp) = (
            tables.planet.mass(rho),
            tables.planet.polar_moment_of_inertia(rho),
        );
        let mc = cfg.carrier.mass.si();
        let mut mass = vec![0.0; n];
        mass[..3].copy_from_slice(&[ms, ms, js]);
        mass[3..5].copy_from_slice(&[mc, mc]);
        for i in 0..planets {
            mass[planet_dof(i)..planet_dof(i) + 3].copy_from_slice(&[mp, mp, jp]);
        }
        let bs = cfg.bearings.sun.translational_stiffness.si();
        let bc = cfg.bearings.carrier.translational_stiffness.si();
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
        let k_eff = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let m = if i == j { mass[i] } else { 0.0 };
            m / (beta * dt * dt)
                + (1.0 + alpha) * (stiffness[i * n + j] + gamma / (beta * dt) * damping[i * n + j])
        });
        let inv = k_eff.try_inverse().ok_or(ModelError::Singular)?;
        let k_eff_inv: Vec<f64> = (0..n * n).map(|k| inv[(k / n, k % n)]).collect();
        let material = plane_material(cfg);
        let contact_modulus = halfplane::contact_modulus(&material, &material);
        let torque = cfg.operating_point.input_torque.si().max(1.0);
        let nominal_line_load = torque / (set.sun.base_radius * planets as f64 * b);
        let capacity = 12 * planets;
        let nf = tables.sun.fillet_t.len();
        let output = StepOutput {
            time: 0.0,
            sun: BearingForce::default(),
            carrier: BearingForce::default(),
            planets: vec![BearingForce::default(); planets],
            load_sharing: vec![0.0; planets],
            sun_mesh_load: vec![0.0; planets],
            ring_mesh_load: vec![0.0; planets],
            pairs_in_contact: 0,
            coast_pairs_in_contact: 0,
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
            stress_sun: FilletField::new(GearId::Sun, set.sun.teeth, nf),
            stress_ring: FilletField::new(GearId::Ring, set.ring.teeth, tables.ring.fillet_t.len()),
            stress_planet: vec![
                FilletField::new(
                    GearId::Planet,
                    set.planet.teeth,
                    tables.planet.fillet_t.len()
                );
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
            stiffness,
            damping,
            k_eff_inv,
            bearing: [bs, bc, bp],
            contact_modulus,
            nominal_line_load,
            errors: ManufacturingErrors::default(),
            time: 0.0,
            q: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            force_prev: vec![0.0; n],
            contact_force_prev: vec![0.0; n],
            sun_angle: 0.0,
            carrier_angle: 0.0,
            planet_spin: 0.0,
            speed_prev: None,
            pairs: Vec::with_capacity(capacity),
            separations: Vec::with_capacity(16),
            g: vec![0.0; n * capacity],
            kg: vec![0.0; n * capacity],
            w: vec![0.0; capacity * capacity],
            rhs_lcp: vec![0.0; capacity],
            q_pred: vec![0.0; n],
            q_free: vec![0.0; n],
            rhs: vec![0.0; n],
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

    /// The current error set.
    pub fn errors(&self) -> &ManufacturingErrors {
        &self.errors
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
        let (n, dt) = (self.n, self.dt);
        let (alpha, beta, gamma) = (self.alpha, self.beta, self.gamma);
        let set = &self.set;
        let (zs, zp, zr) = (
            set.sun.teeth as f64,
            set.planet.teeth as f64,
            set.ring.teeth as f64,
        );

        // Nominal motion: trapezoidal integration of the measured speed.
        let w0 = self.speed_prev.unwrap_or(input.sun_speed);
        let w1 = input.sun_speed;
        let sun_accel = (w1 - w0) / dt;
        let carrier_ratio = zs / (zs + zr);
        let spin_ratio = -(1.0 - carrier_ratio) * zs / zp;
        let sun_angle = self.sun_angle + 0.5 * dt * (w0 + w1);
        let carrier_angle = self.carrier_angle + 0.5 * dt * (w0 + w1) * carrier_ratio;
        let planet_spin = self.planet_spin + 0.5 * dt * (w0 + w1) * spin_ratio;
        let carrier_speed = w1 * carrier_ratio;
        let carrier_accel = sun_accel * carrier_ratio;

        // External and inertial loads at the end of the step.
        self.force.iter_mut().for_each(|f| *f = 0.0);
        self.force[SUN + 2] = input.sun_torque - self.mass[SUN + 2] * sun_accel;
        let (mp, jp, kp) = (
            self.mass[planet_dof(0)],
            self.mass[planet_dof(0) + 2],
            self.bearing[2],
        );
        for (i, planet) in set.planets.iter().enumerate() {
            let p = planet_dof(i);
            let phi = carrier_angle + planet.angle;
            let (s, c) = phi.sin_cos();
            let a = set.centre_distance;
            // Centrifugal and Euler loads of the nominal pin motion.
            self.force[p] += mp * (carrier_speed.powi(2) * a * c + carrier_accel * a * s);
            self.force[p + 1] += mp * (carrier_speed.powi(2) * a * s - carrier_accel * a * c);
            self.force[p + 2] = -jp * carrier_accel * (1.0 + spin_ratio / carrier_ratio);
            // Pin position error: the bearing's unstretched position moves with the carrier.
            let e = pin_offset(&self.errors, i, phi);
            for d in 0..2 {
                self.force[p + d] += kp * e[d];
                self.force[CARRIER + d] -= kp * e[d];
            }
        }

        // Predicted state and the free (contact-less) solution.
        for i in 0..n {
            self.q_pred[i] = self.q[i] + dt * self.v[i] + 0.5 * dt * dt * self.a[i];
        }
        // rhs = M q̂/(β dt²) + (1+α) C (γ/(β dt) q̂ − v̂) + α (C v_n + K q_n) + (1+α) f − α f_n − α G_n λ_n
        for i in 0..n {
            let q_hat = self.q[i] + dt * self.v[i] + dt * dt * (0.5 - beta) * self.a[i];
            self.tmp[i] = q_hat;
            self.rhs[i] = self.mass[i] * q_hat / (beta * dt * dt) + (1.0 + alpha) * self.force[i]
                - alpha * self.force_prev[i]
                - alpha * self.contact_force_prev[i];
        }
        for i in 0..n {
            let mut cv = 0.0;
            for j in 0..n {
                let v_hat = self.v[j] + dt * (1.0 - gamma) * self.a[j];
                let c = self.damping[i * n + j];
                cv += (1.0 + alpha) * c * (gamma / (beta * dt) * self.tmp[j] - v_hat)
                    + alpha * (c * self.v[j] + self.stiffness[i * n + j] * self.q[j]);
            }
            self.rhs[i] += cv;
        }
        for i in 0..n {
            self.q_free[i] = (0..n)
                .map(|j| self.k_eff_inv[i * n + j] * self.rhs[j])
                .sum();
        }

        // Contact search at the predicted state.
        self.pairs.clear();
        let e = &self.errors;
        let sun_phi = sun_angle + self.q_pred[SUN + 2];
        let sun_centre = [
            self.q_pred[SUN] + e.sun_position_x + e.sun_runout * sun_phi.cos(),
            self.q_pred[SUN + 1] + e.sun_runout * sun_phi.sin(),
        ];
        let ring_phi = set.ring_space_axis_angle + PI / zr;
        let ring_centre = [
            e.ring_position_x + e.ring_runout * ring_phi.cos(),
            e.ring_runout * ring_phi.sin(),
        ];
        let mut complete = true;
        for (i, planet) in set.planets.iter().enumerate() {
            let p = planet_dof(i);
            let phi = carrier_angle + planet.angle;
            let b_angle =
                carrier_angle + planet.tooth_axis_angle + planet_spin + self.q_pred[p + 2];
            let ro = ManufacturingErrors::of(&e.planet_runout, i);
            let b_centre = [
                set.centre_distance * phi.cos() + self.q_pred[p] + ro * b_angle.cos(),
                set.centre_distance * phi.sin() + self.q_pred[p + 1] + ro * b_angle.sin(),
            ];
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
                );
                for sep in &self.separations {
                    if self.pairs.len() < self.pairs.capacity() {
                        let mut sep = *sep;
                        // Runout: the centre of the teeth turns with the gear.
                        let (ra, rb) = (if ring { e.ring_runout } else { e.sun_runout }, ro);
                        sep.gradient[2] += sep.gradient[0] * (-ra * a_angle.sin())
                            + sep.gradient[1] * (ra * a_angle.cos());
                        sep.gradient[5] += sep.gradient[3] * (-rb * b_angle.sin())
                            + sep.gradient[4] * (rb * b_angle.cos());
                        self.pairs.push(ContactPair {
                            planet: i,
                            ring,
                            sep,
                        });
                    } else {
                        complete = false;
                    }
                }
            }
        }
        let _ = complete;
        let m = self.pairs.len();
        let t1 = Instant::now();

        // G (n × m): gap gradients mapped to the model's degrees of freedom.
        self.g[..n * m].iter_mut().for_each(|x| *x = 0.0);
        for (k, pair) in self.pairs.iter().enumerate() {
            let gr = &pair.sep.gradient;
            if !pair.ring {
                for d in 0..3 {
                    self.g[(SUN + d) * m + k] = gr[d];
                }
            }
            let p = planet_dof(pair.planet);
            for d in 0..3 {
                self.g[(p + d) * m + k] = gr[3 + d];
            }
        }
        // K_eff⁻¹ G.
        for i in 0..n {
            for k in 0..m {
                self.kg[i * m + k] = (0..n)
                    .map(|j| self.k_eff_inv[i * n + j] * self.g[j * m + k])
                    .sum();
            }
        }
        // W = Gᵀ K_eff⁻¹ G + C_el/(1+α); rhs = g(q̃) + Gᵀ(q_free − q̃).
        for r in 0..m {
            for c in 0..m {
                let mut v = 0.0;
                for i in 0..n {
                    v += self.g[i * m + r] * self.kg[i * m + c];
                }
                self.w[r * m + c] = v;
            }
            let pr = self.pairs[r];
            let mut rhs = pr.sep.gap;
            for i in 0..n {
                rhs += self.g[i * m + r] * (self.q_free[i] - self.q_pred[i]);
            }
            self.rhs_lcp[r] = rhs;
        }
        let b = set.face_width;
        for r in 0..m {
            let pr = self.pairs[r];
            for c in 0..m {
                let pc = self.pairs[c];
                let elastic = self.pair_compliance(&pr, &pc, b);
                self.w[r * m + c] += elastic / (1.0 + alpha);
            }
        }
        for r in 0..m {
            for c in 0..r {
                let s = 0.5 * (self.w[r * m + c] + self.w[c * m + r]);
                self.w[r * m + c] = s;
                self.w[c * m + r] = s;
            }
        }
        let t2 = Instant::now();
        let tolerance = 1e-13;
        let report = self
            .lcp
            .solve(&self.w[..m * m], &self.rhs_lcp[..m], tolerance);
        let t3 = Instant::now();

        // Integrate: q = q_free + K_eff⁻¹ G μ; λ = μ/(1+α).
        let mu = self.lcp.lambda(m);
        for i in 0..n {
            let mut q = self.q_free[i];
            for k in 0..m {
                q += self.kg[i * m + k] * mu[k];
            }
            self.tmp[i] = q;
        }
        // Quarantine: reject a non-finite state and say which body.
        if let Some(i) = self.tmp.iter().position(|x| !x.is_finite()) {
            let body = match i {
                0..=2 => "the sun".to_string(),
                3 | 4 => "the carrier".to_string(),
                _ => format!("planet {}", (i - 5) / 3 + 1),
            };
            return Err(ModelError::NonFinite {
                body,
                time: self.time + dt,
            });
        }
        for i in 0..n {
            let q_hat = self.q[i] + dt * self.v[i] + dt * dt * (0.5 - beta) * self.a[i];
            let a_new = (self.tmp[i] - q_hat) / (beta * dt * dt);
            self.v[i] += dt * ((1.0 - gamma) * self.a[i] + gamma * a_new);
            self.a[i] = a_new;
            self.q[i] = self.tmp[i];
        }
        // Contact forces G λ of this step, for the next step's HHT weighting.
        self.contact_force_prev.iter_mut().for_each(|f| *f = 0.0);
        for i in 0..n {
            for k in 0..m {
                self.contact_force_prev[i] += self.g[i * m + k] * mu[k] / (1.0 + alpha);
            }
        }
        self.force_prev.copy_from_slice(&self.force);
        self.time += dt;
        self.sun_angle = sun_angle;
        self.carrier_angle = carrier_angle;
        self.planet_spin = planet_spin;
        self.speed_prev = Some(w1);
        let t4 = Instant::now();

        self.fill_outputs(report, carrier_angle);
        let t5 = Instant::now();
        self.output.times = StageTimes {
            contact_search: t1 - t0,
            lcp: t3 - t2 + (t2 - t1),
            integration: t4 - t3,
            outputs: t5 - t4,
        };
        Ok(&self.output)
    }

    /// Elastic compliance [m/N] of pair `at` under a unit load on pair `load`: the sum over
    /// the gears the two pairs share.
    fn pair_compliance(&self, at: &ContactPair, load: &ContactPair, b: f64) -> f64 {
        if at.ring != load.ring && at.planet != load.planet {
            return 0.0;
        }
        let (at_a, at_b) = at.flanks();
        let (load_a, load_b) = load.flanks();
        let half_width = self.half_width(load, b);
        let mut c = 0.0;
        if at.ring == load.ring {
            let id = at.a_gear();
            let z = if at.ring {
                self.set.ring.teeth
            } else {
                self.set.sun.teeth
            };
            let offset = tooth_offset(at.sep.a_tooth, load.sep.a_tooth, z);
            c += self.tables.flank_compliance(
                id,
                FlankPoint {
                    flank: load_a,
                    roll: load.sep.a_roll,
                },
                FlankPoint {
                    flank: at_a,
                    roll: at.sep.a_roll,
                },
                offset,
                half_width,
            );
        }
        if at.planet == load.planet {
            let offset = tooth_offset(at.sep.b_tooth, load.sep.b_tooth, self.set.planet.teeth);
            c += self.tables.flank_compliance(
                GearId::Planet,
                FlankPoint {
                    flank: load_b,
                    roll: load.sep.b_roll,
                },
                FlankPoint {
                    flank: at_b,
                    roll: at.sep.b_roll,
                },
                offset,
                half_width,
            );
        }
        c
    }

    /// Hertz half-width [m] of a pair's contact at the load it is likely to carry: the mesh's
    /// nominal line load (the near-field term depends on it only logarithmically).
    fn half_width(&self, pair: &ContactPair, _b: f64) -> f64 {
        let (la, lb) = (pair.sep.a_roll.max(1e-4), pair.sep.b_roll.max(1e-4));
        let inv_r = if pair.ring {
            1.0 / lb - 1.0 / la
        } else {
            1.0 / la + 1.0 / lb
        };
        halfplane::hertz_half_width(
            self.nominal_line_load,
            1.0 / inv_r.max(1e-9),
            self.contact_modulus,
        )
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
        out.carrier = force([-bc * q[CARRIER], -bc * q[CARRIER + 1]]);
        let mut total = 0.0;
        for (i, planet) in self.set.planets.iter().enumerate() {
            let p = planet_dof(i);
            let phi = carrier_angle + planet.angle;
            let e = pin_offset(&self.errors, i, phi);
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
        }
        let m = self.pairs.len();
        let scale = 1.0 / (1.0 + self.alpha);
        let lambda = self.lcp.lambda(m);
        out.pairs_in_contact = 0;
        out.coast_pairs_in_contact = 0;
        self.stress_sun.clear();
        self.stress_ring.clear();
        self.stress_planet.iter_mut().for_each(FilletField::clear);
        for (k, pair) in self.pairs.iter().enumerate() {
            let load = lambda[k] * scale;
            if load <= 0.0 {
                continue;
            }
            out.pairs_in_contact += 1;
            if pair.sep.side == Side::Coast {
                out.coast_pairs_in_contact += 1;
            }
            if pair.ring {
                out.ring_mesh_load[pair.planet] += load;
            } else {
                out.sun_mesh_load[pair.planet] += load;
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
        out.sun_stress = self.stress_sun.extremes();
        out.ring_stress = self.stress_ring.extremes();
        for (o, field) in out.planet_stress.iter_mut().zip(&self.stress_planet) {
            *o = field.extremes();
        }
        out.lcp = report;
        out.sun_angle = self.sun_angle;
        out.carrier_angle = self.carrier_angle;
        out.sun_twist = q[SUN + 2];
    }
}

/// Displacement of planet `i`'s pin from its nominal position [m], global frame, for a pin at
/// angle `phi`: radial outward, tangential positive against the carrier's rotation, so that a
/// positive error makes the planet meet the sun's driving flanks first ("pushed ahead" in the
/// paper's words) and carry the highest load.
fn pin_offset(errors: &ManufacturingErrors, i: usize, phi: f64) -> [f64; 2] {
    let er = ManufacturingErrors::of(&errors.planet_radial, i);
    let et = ManufacturingErrors::of(&errors.planet_tangential, i);
    let (s, c) = phi.sin_cos();
    [er * c + et * s, er * s - et * c]
}

/// Fillet principal stress of one gear at every sampled fillet point of the teeth loaded in a
/// step (layout [tooth][side][point]). Only the rows of touched teeth are cleared and scanned.
#[derive(Debug, Clone)]
struct FilletField {
    gear: GearId,
    teeth: usize,
    points: usize,
    values: Vec<f64>,
    dirty: Vec<bool>,
    touched: Vec<usize>,
}

impl FilletField {
    fn new(gear: GearId, teeth: usize, points: usize) -> FilletField {
        FilletField {
            gear,
            teeth,
            points,
            values: vec![0.0; teeth * 2 * points],
            dirty: vec![false; teeth],
            touched: Vec::with_capacity(teeth),
        }
    }

    fn clear(&mut self) {
        for &t in &self.touched {
            self.values[t * 2 * self.points..(t + 1) * 2 * self.points]
                .iter_mut()
                .for_each(|v| *v = 0.0);
            self.dirty[t] = false;
        }
        self.touched.clear();
    }

    /// Adds the stresses of `force` [N] at `load` on `tooth` to that tooth and its neighbours.
    fn add(&mut self, tables: &Tables, tooth: usize, load: FlankPoint, force: f64) {
        let gear = tables.gear(self.gear);
        let scale = force / gear.face_width;
        let nf = self.points;
        for offset in -crate::fe::tables::NEIGHBOURS..=crate::fe::tables::NEIGHBOURS {
            let t = (tooth as i64 + offset).rem_euclid(self.teeth as i64) as usize;
            if !self.dirty[t] {
                self.dirty[t] = true;
                self.touched.push(t);
            }
            for (s, side) in Flank::BOTH.into_iter().enumerate() {
                let Some((lo, hi, w)) = gear.fillet_stress_rows(load, offset, side) else {
                    continue;
                };
                let out = &mut self.values[(t * 2 + s) * nf..(t * 2 + s + 1) * nf];
                for ((o, l), h) in out.iter_mut().zip(lo).zip(hi) {
                    *o += scale * ((1.0 - w) * l + w * h);
                }
            }
        }
    }

    fn extremes(&self) -> GearStress {
        let mut out = GearStress::default();
        for &tooth in &self.touched {
            for (s, flank) in Flank::BOTH.into_iter().enumerate() {
                let row =
                    &self.values[(tooth * 2 + s) * self.points..(tooth * 2 + s + 1) * self.points];
                let (max, min) = row
                    .iter()
                    .fold((f64::MIN, f64::MAX), |(a, b), &v| (a.max(v), b.min(v)));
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
