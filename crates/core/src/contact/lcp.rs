//! Linear complementarity problems with a symmetric positive-definite matrix:
//! find λ ≥ 0 with w = W λ + q ≥ 0 and λᵀ w = 0 (contact loads λ, gaps w).
//!
//! Solver: block principal pivoting (Júdice & Pires 1994, "A block principal pivoting algorithm
//! for large-scale strictly monotone LCPs"), warm-started from the previous step's active set.
//! For a P-matrix (SPD is one) its single-exchange fallback, Murty's least-index rule, is finite,
//! so the loop always terminates; an iteration cap guards against round-off and reports.
//! All memory is owned by the solver and sized once: `solve` does not allocate.

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LcpStatus {
    /// Complementarity holds to the tolerance.
    Solved,
    /// The pivoting cap was reached; the last iterate is returned (λ ≥ 0, possibly small
    /// violations of w ≥ 0). The caller reports it on diagnostics.
    IterationLimit,
    /// A principal block was not positive definite (W not SPD, or round-off).
    NotPositiveDefinite,
}

/// Statistics of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LcpReport {
    pub status: LcpStatus,
    /// Number of pivoting iterations (linear solves).
    pub iterations: usize,
    /// Largest violation of λ ≥ 0, w ≥ 0 or λ_i w_i = 0, in units of w.
    pub residual: f64,
    /// Number of unknowns with λ > 0.
    pub active: usize,
}

/// A reusable solver for LCPs of up to `capacity` unknowns.
#[derive(Debug, Clone)]
pub struct LcpSolver {
    capacity: usize,
    /// Free set of the last solution (warm start): true where λ > 0.
    free: Vec<bool>,
    index: Vec<usize>,
    chol: Vec<f64>,
    rhs: Vec<f64>,
    lambda: Vec<f64>,
    w: Vec<f64>,
    /// Pivoting rounds before single-exchange; Júdice–Pires use 3 to 10.
    max_block_rounds: usize,
    max_iterations: usize,
}

impl LcpSolver {
    pub fn new(capacity: usize) -> LcpSolver {
        LcpSolver {
            capacity,
            free: vec![false; capacity],
            index: vec![0; capacity],
            chol: vec![0.0; capacity * capacity],
            rhs: vec![0.0; capacity],
            lambda: vec![0.0; capacity],
            w: vec![0.0; capacity],
            max_block_rounds: 5,
            max_iterations: 50 + 10 * capacity,
        }
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Forgets the warm start (all unknowns start at λ = 0).
    pub fn reset(&mut self) {
        self.free.iter_mut().for_each(|f| *f = false);
    }

    /// Sets the warm start of unknown `i`: free (expected λ > 0) or at its bound. The caller
    /// uses it when the unknowns of consecutive solves are not in the same order.
    pub fn set_warm_start(&mut self, i: usize, free: bool) {
        self.free[i] = free;
    }

    /// Solution of the last solve.
    pub fn lambda(&self, n: usize) -> &[f64] {
        &self.lambda[..n]
    }

    /// Gaps w = W λ + q of the last solve.
    pub fn gaps(&self, n: usize) -> &[f64] {
        &self.w[..n]
    }

    /// Solves the LCP of size n = q.len() with W given row-major (`w_matrix[i * n + j]`).
    /// `tolerance` is the accepted violation in units of w (e.g. 1e-12 m for gaps).
    pub fn solve(&mut self, w_matrix: &[f64], q: &[f64], tolerance: f64) -> LcpReport {
        let n = q.len();
        assert!(
            n <= self.capacity,
            "LCP of {n} unknowns exceeds the solver capacity {}",
            self.capacity
        );
        assert_eq!(w_matrix.len(), n * n, "W must be n×n");
        let mut best_infeasible = n + 1;
        let mut block_rounds_left = self.max_block_rounds;
        for iteration in 1..=self.max_iterations {
            if !self.evaluate(w_matrix, q, n) {
                return self.finish(w_matrix, q, n, LcpStatus::NotPositiveDefinite, iteration);
            }
            // Infeasible unknowns: free with λ < 0, or bound with w < 0.
            let mut infeasible = 0;
            let mut largest = None;
            for i in 0..n {
                let bad = self.infeasible(w_matrix, n, i, tolerance);
                if bad {
                    infeasible += 1;
                    largest = Some(i);
                }
            }
            let Some(largest) = largest else {
                return self.finish(w_matrix, q, n, LcpStatus::Solved, iteration);
            };
            if infeasible < best_infeasible {
                best_infeasible = infeasible;
                block_rounds_left = self.max_block_rounds;
                self.exchange_all(w_matrix, n, tolerance);
            } else if block_rounds_left > 0 {
                block_rounds_left -= 1;
                self.exchange_all(w_matrix, n, tolerance);
            } else {
                // Murty's rule: exchange only the infeasible unknown of largest index.
                self.free[largest] = !self.free[largest];
            }
        }
        self.finish(
            w_matrix,
            q,
            n,
            LcpStatus::IterationLimit,
            self.max_iterations,
        )
    }

    fn exchange_all(&mut self, w_matrix: &[f64], n: usize, tolerance: f64) {
        for i in 0..n {
            let bad = self.infeasible(w_matrix, n, i, tolerance);
            if bad {
                self.free[i] = !self.free[i];
            }
        }
    }

    /// Whether unknown i violates its bound: free with λ < 0, or at zero with w < 0.
    /// The tolerance on λ corresponds to `tolerance` on w through the diagonal of W.
    fn infeasible(&self, w_matrix: &[f64], n: usize, i: usize, tolerance: f64) -> bool {
        if self.free[i] {
            self.lambda[i] < -tolerance / w_matrix[i * n + i]
        } else {
            self.w[i] < -tolerance
        }
    }

    /// w = W λ + q.
    fn update_gaps(&mut self, w_matrix: &[f64], q: &[f64], n: usize) {
        for i in 0..n {
            let row = &w_matrix[i * n..(i + 1) * n];
            self.w[i] = q[i]
                + row
                    .iter()
                    .zip(&self.lambda[..n])
                    .map(|(a, b)| a * b)
                    .sum::<f64>();
        }
    }

    /// λ_F from W_FF λ_F = −q_F (dense Cholesky in scratch), λ_G = 0, w = W λ + q.
    /// Returns false if W_FF is not positive definite.
    fn evaluate(&mut self, w_matrix: &[f64], q: &[f64], n: usize) -> bool {
        let mut m = 0;
        for i in 0..n {
            if self.free[i] {
                self.index[m] = i;
                m += 1;
            }
        }
        // Cholesky W_FF = L Lᵀ, L stored row-major in chol[..m*m]. The dot products run over
        // row slices (no index arithmetic or bounds check per term), in the same order.
        let index = &self.index[..m];
        let chol = &mut self.chol[..m * m];
        for a in 0..m {
            let w_row = &w_matrix[index[a] * n..(index[a] + 1) * n];
            for b in 0..=a {
                let mut sum = w_row[index[b]];
                for (x, y) in chol[a * m..a * m + b].iter().zip(&chol[b * m..b * m + b]) {
                    sum -= x * y;
                }
                if a == b {
                    // Not positive, or not finite (NaN fails both comparisons).
                    if !(sum > 0.0 && sum < f64::INFINITY) {
                        return false;
                    }
                    chol[a * m + a] = sum.sqrt();
                } else {
                    chol[a * m + b] = sum / chol[b * m + b];
                }
            }
        }
        // Forward and back substitution for L Lᵀ x = −q_F.
        let rhs = &mut self.rhs[..m];
        for a in 0..m {
            let mut sum = -q[index[a]];
            for (x, y) in chol[a * m..a * m + a].iter().zip(&rhs[..a]) {
                sum -= x * y;
            }
            rhs[a] = sum / chol[a * m + a];
        }
        for a in (0..m).rev() {
            let mut sum = rhs[a];
            for k in a + 1..m {
                sum -= chol[k * m + a] * rhs[k];
            }
            rhs[a] = sum / chol[a * m + a];
        }
        self.lambda[..n].iter_mut().for_each(|l| *l = 0.0);
        for a in 0..m {
            self.lambda[self.index[a]] = self.rhs[a];
        }
        self.update_gaps(w_matrix, q, n);
        true
    }

    fn finish(
        &mut self,
        w_matrix: &[f64],
        q: &[f64],
        n: usize,
        status: LcpStatus,
        iterations: usize,
    ) -> LcpReport {
        if status != LcpStatus::Solved {
            // Keep the iterate physical: no tensile contact loads.
            for i in 0..n {
                if self.lambda[i] < 0.0 {
                    self.lambda[i] = 0.0;
                    self.free[i] = false;
                }
            }
            self.update_gaps(w_matrix, q, n);
        }
        let mut residual: f64 = 0.0;
        let mut active = 0;
        for i in 0..n {
            let (l, w) = (self.lambda[i], self.w[i]);
            // Complementarity in units of w: λ_i scaled by the diagonal compliance.
            let scale = w_matrix[i * n + i];
            let complementarity = if l > 0.0 {
                (l * scale).min(w.abs())
            } else {
                0.0
            };
            residual = residual
                .max((-w).max(0.0))
                .max((-l * scale).max(0.0))
                .max(complementarity);
            if l > 0.0 {
                active += 1;
            }
        }
        LcpReport {
            status,
            iterations,
            residual,
            active,
        }
    }
}

#[cfg(test)]
mod tests {
    //! TEST GOAL: the pivoting solver returns the unique solution of SPD LCPs. References:
    //! exhaustive enumeration of all 2^n complementary bases (n ≤ 10, an independent nalgebra
    //! solve per basis) and projected Gauss–Seidel iterated to convergence (n up to 64, an
    //! independent algorithm); tolerance 1e-9 relative to the largest λ.
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// Deterministic xorshift generator (no test may depend on a random seed it cannot replay).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    /// A random SPD matrix: AᵀA/n + δI, or a contact-like one (positive coupling, dominant diagonal).
    fn problem(rng: &mut Rng, n: usize, contact_like: bool) -> (Vec<f64>, Vec<f64>) {
        let mut w = vec![0.0; n * n];
        if contact_like {
            for i in 0..n {
                for j in 0..n {
                    let d = (i as f64 - j as f64).abs();
                    w[i * n + j] = (-d / 2.0).exp() * (1.0 + 0.1 * rng.next().abs()) * 1e-9;
                }
            }
            for i in 0..n {
                for j in 0..i {
                    let v = 0.5 * (w[i * n + j] + w[j * n + i]);
                    w[i * n + j] = v;
                    w[j * n + i] = v;
                }
                w[i * n + i] += 2e-9;
            }
        } else {
            let a: Vec<f64> = (0..n * n).map(|_| rng.next()).collect();
            for i in 0..n {
                for j in 0..n {
                    w[i * n + j] =
                        (0..n).map(|k| a[k * n + i] * a[k * n + j]).sum::<f64>() / n as f64;
                }
                w[i * n + i] += 0.05;
            }
        }
        let scale = if contact_like { 1e-5 } else { 1.0 };
        let q = (0..n).map(|_| rng.next() * scale).collect();
        (w, q)
    }

    fn enumerate(w: &[f64], q: &[f64]) -> Vec<f64> {
        let n = q.len();
        let wm = DMatrix::from_row_slice(n, n, w);
        for mask in 0u32..(1 << n) {
            let f: Vec<usize> = (0..n).filter(|i| mask & (1 << i) != 0).collect();
            let wff = DMatrix::from_fn(f.len(), f.len(), |a, b| wm[(f[a], f[b])]);
            let rhs = DVector::from_fn(f.len(), |a, _| -q[f[a]]);
            let Some(lf) = wff.cholesky().map(|c| c.solve(&rhs)) else {
                continue;
            };
            let mut lambda = vec![0.0; n];
            for (a, &i) in f.iter().enumerate() {
                lambda[i] = lf[a];
            }
            let gaps = &wm * DVector::from_column_slice(&lambda) + DVector::from_column_slice(q);
            if lambda.iter().all(|&l| l >= -1e-12)
                && gaps
                    .iter()
                    .all(|&g| g >= -1e-12 * q.iter().fold(0.0f64, |m, v| m.max(v.abs())))
            {
                return lambda;
            }
        }
        panic!("no complementary basis solves the LCP");
    }

    fn projected_gauss_seidel(w: &[f64], q: &[f64]) -> Vec<f64> {
        let n = q.len();
        let mut l = vec![0.0; n];
        for _ in 0..200_000 {
            let mut change: f64 = 0.0;
            for i in 0..n {
                let r: f64 = q[i] + (0..n).map(|j| w[i * n + j] * l[j]).sum::<f64>();
                let new = (l[i] - r / w[i * n + i]).max(0.0);
                change = change.max((new - l[i]).abs());
                l[i] = new;
            }
            if change < 1e-16 * l.iter().fold(1e-300f64, |m, v| m.max(v.abs())) {
                break;
            }
        }
        l
    }

    fn assert_close(got: &[f64], want: &[f64], what: &str) {
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-9 * scale,
                "{what}: λ[{i}] = {g:e} vs {w:e}"
            );
        }
    }

    #[test]
    fn matches_exhaustive_enumeration_up_to_10_unknowns() {
        let mut rng = Rng(0x9E3779B97F4A7C15);
        let mut solver = LcpSolver::new(10);
        for trial in 0..300 {
            let n = 1 + trial % 10;
            let (w, q) = problem(&mut rng, n, trial % 2 == 0);
            if trial % 3 == 0 {
                solver.reset();
            }
            let report = solver.solve(&w, &q, 1e-14 * q.iter().fold(0.0f64, |m, v| m.max(v.abs())));
            assert_eq!(
                report.status,
                LcpStatus::Solved,
                "trial {trial}: {report:?}"
            );
            assert_close(
                solver.lambda(n),
                &enumerate(&w, &q),
                &format!("trial {trial}, n = {n}"),
            );
        }
    }

    #[test]
    fn matches_projected_gauss_seidel_up_to_64_unknowns() {
        let mut rng = Rng(0xD1B54A32D192ED03);
        let mut solver = LcpSolver::new(64);
        for (trial, n) in [16, 32, 48, 64, 64, 64].into_iter().enumerate() {
            let (w, q) = problem(&mut rng, n, trial % 2 == 0);
            let report = solver.solve(&w, &q, 1e-14 * q.iter().fold(0.0f64, |m, v| m.max(v.abs())));
            assert_eq!(report.status, LcpStatus::Solved, "n = {n}: {report:?}");
            assert!(
                report.active > 0 && report.active < n,
                "a mixed active set is the interesting case"
            );
            assert_close(
                solver.lambda(n),
                &projected_gauss_seidel(&w, &q),
                &format!("n = {n}"),
            );
        }
    }

    #[test]
    fn warm_start_from_the_previous_solution_converges_in_one_solve() {
        let mut rng = Rng(42);
        let (w, q) = problem(&mut rng, 24, true);
        let mut solver = LcpSolver::new(24);
        let cold = solver.solve(&w, &q, 1e-20);
        let warm = solver.solve(&w, &q, 1e-20);
        assert_eq!(warm.status, LcpStatus::Solved);
        assert!(cold.iterations > 1);
        assert_eq!(
            warm.iterations, 1,
            "same problem, same active set: one linear solve"
        );
    }

    #[test]
    fn a_matrix_that_is_not_positive_definite_is_reported_not_panicked() {
        let mut solver = LcpSolver::new(2);
        let report = solver.solve(&[1.0, 2.0, 2.0, 1.0], &[-1.0, -1.0], 1e-12);
        assert_eq!(report.status, LcpStatus::NotPositiveDefinite);
        assert!(solver.lambda(2).iter().all(|&l| l >= 0.0));
    }
}
