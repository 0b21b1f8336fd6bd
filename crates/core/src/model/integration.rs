//! The integration stage of each solve of a step (HHT-α's one, or each SDIRK stage's): the
//! predicted state and the free (contact-less) solution q_free = K_eff⁻¹ rhs before the
//! contact stages, the constrained position q_free + K_eff⁻¹ G λ after them, the quarantine
//! that rejects a non-finite position naming its body, and the update of the state.

use super::ModelError;
use super::integrator::Integrator;
use super::loads::Loads;
use super::scheme::Stages;
use super::state::State;

/// The integration's scratch, sized once.
pub(super) struct Integration {
    /// The SDIRK scheme's stage record (`None` for HHT-α).
    stages: Option<Stages>,
    /// The predicted state q̃ the contact gaps are linearised about.
    pub(super) q_pred: Vec<f64>,
    /// The free solution K_eff⁻¹ rhs.
    pub(super) q_free: Vec<f64>,
    rhs: Vec<f64>,
    damping_velocity: Vec<f64>,
    /// SDIRK: a stage's V̂ and P (see `scheme`).
    q_hat_v: Vec<f64>,
    p_stage: Vec<f64>,
    /// The solve's constrained position (HHT-α: first q̂).
    tmp: Vec<f64>,
}

impl Integration {
    pub(super) fn new(k: &Integrator) -> Integration {
        let n = k.n;
        Integration {
            stages: k.tableau.map(|t| Stages::new(t, n, k.dt)),
            q_pred: vec![0.0; n],
            q_free: vec![0.0; n],
            rhs: vec![0.0; n],
            damping_velocity: vec![0.0; n],
            q_hat_v: vec![0.0; n],
            p_stage: vec![0.0; n],
            tmp: vec![0.0; n],
        }
    }

    /// Solve `i` of the step ([`Integrator::solves`]) up to the contact problem, with the loads
    /// of its instant: the predicted state `q_pred` and the free solution `q_free`.
    /// HHT-α (α ∈ [−1/3, 0], β = (1−α)²/4, γ = 1/2 − α): one solve at the end of the step.
    /// SDIRK (see `scheme`): stage `i`; q, v stay those of the step's start until the last.
    #[allow(clippy::needless_range_loop)]
    pub(super) fn predict(&mut self, i: usize, k: &Integrator, state: &State, loads: &Loads) {
        let (n, dt) = (k.n, k.dt);
        let (q, v, a, force) = (&state.q, &state.v, &state.a, &loads.force);
        match &self.stages {
            None => {
                let (alpha, beta, gamma) = (k.alpha, k.beta, k.gamma);
                // Predicted state and the free (contact-less) solution.
                for i in 0..n {
                    self.q_pred[i] = q[i] + dt * v[i] + 0.5 * dt * dt * a[i];
                }
                // rhs = M q̂/(β dt²) + (1+α) C (γ/(β dt) q̂ − v̂) + α (C v_n + K q_n) + (1+α) f − α f_n
                for i in 0..n {
                    let q_hat = q[i] + dt * v[i] + dt * dt * (0.5 - beta) * a[i];
                    self.tmp[i] = q_hat;
                    self.rhs[i] = k.mass[i] * q_hat / (beta * dt * dt) + (1.0 + alpha) * force[i]
                        - alpha * state.force_prev[i];
                }
                // The damping term's velocity, u = (1+α)(γ/(β dt) q̂ − v̂) + α v_n,
                // v̂ = v_n + dt(1−γ) a_n.
                for j in 0..n {
                    let v_hat = v[j] + dt * (1.0 - gamma) * a[j];
                    self.damping_velocity[j] =
                        (1.0 + alpha) * (gamma / (beta * dt) * self.tmp[j] - v_hat) + alpha * v[j];
                }
                for i in 0..n {
                    self.rhs[i] += k.damping.row_dot(i, &self.damping_velocity)
                        + alpha * k.stiffness.row_dot(i, q);
                }
            }
            Some(stages) => {
                let gh = stages.gamma_h();
                stages.start(
                    i,
                    q,
                    v,
                    &mut self.damping_velocity,
                    &mut self.q_hat_v,
                    &mut self.p_stage,
                );
                // rhs = f_i + M P_i/(γh)² + C Q̂_i/(γh); the contact search linearises about
                // P_i + (γh)² a, a the latest stage acceleration (the last step's for the
                // first stage).
                let latest = if i == 0 {
                    a
                } else {
                    stages.acceleration(i - 1)
                };
                for d in 0..n {
                    self.rhs[d] = force[d]
                        + k.mass[d] * self.p_stage[d] / (gh * gh)
                        + k.damping.row_dot(d, &self.damping_velocity) / gh;
                    self.q_pred[d] = self.p_stage[d] + gh * gh * latest[d];
                }
            }
        }
        // q_free = K_eff⁻¹ rhs, over K_eff⁻¹'s non-zeros in the dense order (each product left
        // out is ±0).
        for i in 0..n {
            self.q_free[i] = k.k_eff_inv_rows.row_dot(i, &self.rhs);
        }
    }

    /// The solve's position q_free + K_eff⁻¹ G λ, `contact_disp` = K_eff⁻¹ G λ.
    pub(super) fn position(&mut self, contact_disp: &[f64]) {
        for ((x, free), disp) in self.tmp.iter_mut().zip(&self.q_free).zip(contact_disp) {
            *x = free + disp;
        }
    }

    /// The quarantine: a non-finite position is rejected naming the first body it holds, at
    /// `time` (the step's end); the caller keeps the state.
    pub(super) fn quarantine(&self, time: f64) -> Result<(), ModelError> {
        match self.tmp.iter().position(|x| !x.is_finite()) {
            None => Ok(()),
            Some(i) => Err(ModelError::NonFinite {
                body: match i {
                    0..=2 => "the sun".to_string(),
                    3 | 4 => "the carrier".to_string(),
                    _ => format!("planet {}", (i - 5) / 3 + 1),
                },
                time,
            }),
        }
    }

    /// Solve `i`'s position taken: HHT-α's end-of-step state into q, v, a; an SDIRK stage's
    /// velocity and acceleration into the stage record, and after the last stage the state.
    #[allow(clippy::needless_range_loop)]
    pub(super) fn finish(&mut self, i: usize, k: &Integrator, state: &mut State, loads: &Loads) {
        let (n, dt) = (k.n, k.dt);
        match &mut self.stages {
            None => {
                let (beta, gamma) = (k.beta, k.gamma);
                for i in 0..n {
                    let q_hat = state.q[i] + dt * state.v[i] + dt * dt * (0.5 - beta) * state.a[i];
                    let a_new = (self.tmp[i] - q_hat) / (beta * dt * dt);
                    state.v[i] += dt * ((1.0 - gamma) * state.a[i] + gamma * a_new);
                    state.a[i] = a_new;
                    state.q[i] = self.tmp[i];
                }
                state.force_prev.copy_from_slice(&loads.force);
            }
            Some(stages) => {
                stages.finish(i, &self.tmp, &self.q_hat_v, &self.p_stage);
                let last = stages.tableau.stages - 1;
                if i == last {
                    state.v.copy_from_slice(stages.velocity(last));
                    state.a.copy_from_slice(stages.acceleration(last));
                    state.q.copy_from_slice(&self.tmp);
                }
            }
        }
    }
}
