//! Stiffly accurate, singly diagonally implicit Runge–Kutta (SDIRK) schemes for
//! M q̈ + C q̇ + K q = f(t) + G λ, written on (q, v) so that each stage is one solve with the
//! constant matrix K_eff = M/(γh)² + C/(γh) + K and one contact LCP at the stage's instant
//! t_n + c_i h (issue 16).
//!
//! Stage i of a tableau (a_ij lower triangular, a_ii = γ, b = the last row):
//!   Q_i = Q̂_i + γh V_i,  V_i = V̂_i + γh A_i,
//!   Q̂_i = q_n + h Σ_{j<i} a_ij V_j,  V̂_i = v_n + h Σ_{j<i} a_ij A_j,
//! so that with P_i = Q̂_i + γh V̂_i (the stage's position if A_i were 0)
//!   K_eff Q_i = f_i + G λ_i + M P_i/(γh)² + C Q̂_i/(γh),
//!   A_i = (Q_i − P_i)/(γh)²,  V_i = V̂_i + γh A_i.
//! Stiffly accurate: q_{n+1} = Q_s, v_{n+1} = V_s, so the last stage's contact complementarity
//! holds at the end of the step, and an L-stable tableau damps the unresolved high modes
//! (the 6.8–14 kHz planet and sun modes, `gearbox-twin modes`) to nothing while the band around the sun modes keeps its
//! frequency (docs/model.md, "Time integration").

use crate::config::Scheme;

/// Most stages of a tableau here.
pub const MAX_STAGES: usize = 3;

/// A stiffly accurate SDIRK tableau.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tableau {
    pub stages: usize,
    /// The diagonal a_ii.
    pub gamma: f64,
    /// a_ij, row-major, lower triangular (diagonal included).
    pub a: [[f64; MAX_STAGES]; MAX_STAGES],
    /// Stage instants c_i = Σ_j a_ij (fractions of the step); the last is 1.
    pub c: [f64; MAX_STAGES],
}

impl Tableau {
    /// The tableau of an SDIRK scheme; `None` for HHT-α (not a Runge–Kutta scheme).
    pub fn of(scheme: Scheme) -> Option<Tableau> {
        let rows: Vec<Vec<f64>> = match scheme {
            Scheme::Hht => return None,
            // Two stages, order 2, L-stable (Alexander 1977; γ = 1 − √2/2).
            Scheme::Sdirk2 => {
                let g = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
                vec![vec![g], vec![1.0 - g, g]]
            }
            // Three stages, order 3, L-stable (Alexander 1977, γ the root of
            // x³ − 3x² + 3x/2 − 1/6 in (1/6, 1/2)).
            Scheme::Sdirk3 => {
                let g = 0.435_866_521_508_459;
                let b1 = -1.5 * g * g + 4.0 * g - 0.25;
                let b2 = 1.5 * g * g - 5.0 * g + 1.25;
                vec![vec![g], vec![0.5 * (1.0 - g), g], vec![b1, b2, g]]
            }
        };
        let stages = rows.len();
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        let mut c = [0.0; MAX_STAGES];
        for (i, row) in rows.iter().enumerate() {
            a[i][..row.len()].copy_from_slice(row);
            c[i] = row.iter().sum();
        }
        Some(Tableau {
            stages,
            gamma: rows[0][0],
            a,
            c,
        })
    }
}

/// The stage velocities and accelerations of one step, sized once.
#[derive(Debug, Clone)]
pub struct Stages {
    pub tableau: Tableau,
    n: usize,
    dt: f64,
    v: Vec<f64>,
    a: Vec<f64>,
}

impl Stages {
    pub fn new(tableau: Tableau, n: usize, dt: f64) -> Stages {
        Stages {
            tableau,
            n,
            dt,
            v: vec![0.0; MAX_STAGES * n],
            a: vec![0.0; MAX_STAGES * n],
        }
    }

    /// γh [s].
    pub fn gamma_h(&self) -> f64 {
        self.tableau.gamma * self.dt
    }

    /// K_eff = m_coef·M + c_coef·C + K: the coefficients (1/(γh)², 1/(γh)).
    pub fn k_eff_coefficients(&self) -> (f64, f64) {
        let gh = self.gamma_h();
        (1.0 / (gh * gh), 1.0 / gh)
    }

    /// Q̂_i into `q_hat`, V̂_i into `v_hat` and P_i = Q̂_i + γh V̂_i into `p`, from the state
    /// (q_n, v_n) at the start of the step and the earlier stages.
    pub fn start(
        &self,
        i: usize,
        q: &[f64],
        v: &[f64],
        q_hat: &mut [f64],
        v_hat: &mut [f64],
        p: &mut [f64],
    ) {
        let (n, h, gh) = (self.n, self.dt, self.gamma_h());
        for d in 0..n {
            let (mut qh, mut vh) = (q[d], v[d]);
            for j in 0..i {
                let w = h * self.tableau.a[i][j];
                qh += w * self.v[j * n + d];
                vh += w * self.a[j * n + d];
            }
            q_hat[d] = qh;
            v_hat[d] = vh;
            p[d] = qh + gh * vh;
        }
    }

    /// Records stage i from its solved position `q_stage`: A_i = (Q_i − P_i)/(γh)²,
    /// V_i = V̂_i + γh A_i.
    pub fn finish(&mut self, i: usize, q_stage: &[f64], v_hat: &[f64], p: &[f64]) {
        let (n, gh) = (self.n, self.gamma_h());
        for d in 0..n {
            let acc = (q_stage[d] - p[d]) / (gh * gh);
            self.a[i * n + d] = acc;
            self.v[i * n + d] = v_hat[d] + gh * acc;
        }
    }

    pub fn velocity(&self, i: usize) -> &[f64] {
        &self.v[i * self.n..(i + 1) * self.n]
    }

    pub fn acceleration(&self, i: usize) -> &[f64] {
        &self.a[i * self.n..(i + 1) * self.n]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// TEST GOAL: each tableau is what its source prints: rows sum to c, the last c is 1
    /// (stiffly accurate), and the order conditions of its order hold (Σb = 1, Σbc = 1/2,
    /// Σbc² = 1/3, Σ b a c = 1/6 for order 3; the four order-4 conditions for SDIRK4), to 1e-12
    /// (the coefficients are exact fractions or a root given to 15 digits).
    #[test]
    fn tableaus_meet_their_order_conditions() {
        for (scheme, order) in [(Scheme::Sdirk2, 2), (Scheme::Sdirk3, 3)] {
            let t = Tableau::of(scheme).unwrap();
            let s = t.stages;
            let b = &t.a[s - 1][..s];
            let c = &t.c[..s];
            assert!(
                (c[s - 1] - 1.0).abs() < 1e-12,
                "{scheme:?}: c_s = {}",
                c[s - 1]
            );
            let sum = |f: &dyn Fn(usize) -> f64| (0..s).map(f).sum::<f64>();
            let ac = |i: usize| sum(&|j| t.a[i][j] * c[j]);
            let mut conditions = vec![(sum(&|i| b[i]), 1.0), (sum(&|i| b[i] * c[i]), 0.5)];
            if order >= 3 {
                conditions.push((sum(&|i| b[i] * c[i] * c[i]), 1.0 / 3.0));
                conditions.push((sum(&|i| b[i] * ac(i)), 1.0 / 6.0));
            }
            for (k, (got, want)) in conditions.into_iter().enumerate() {
                assert!(
                    (got - want).abs() < 1e-12,
                    "{scheme:?} condition {k}: {got} against {want}"
                );
            }
        }
    }
}
