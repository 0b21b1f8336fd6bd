//! TEST GOAL: the model's SDIRK stage algebra (`model::scheme::Stages`, the code `Model::step`
//! runs) integrates a linear oscillator as its Runge–Kutta tableau says, and the tableaus
//! keep the period and damping they are chosen for (issue 16).
//!
//! Reference: the closed forms. The exact oscillator q̈ + 2ζΩq̇ + Ω²q = 0 advances a step h by
//! the eigenvalues exp((−ζ ± i√(1−ζ²))Ωh); a Runge–Kutta scheme advances it by its stability
//! function R(z) = 1 + z bᵀ(I − zA)⁻¹1 at those z/h (computed here by complex forward
//! substitution, independent of `Stages`). Tolerances: the one-step amplification of
//! `Stages` equals R to 1e-12 (round-off of a few dozen operations); the period error and the
//! numerical damping ratio at Ωh = 0.5, 1, 2 stay below bounds stated per scheme (the closed
//! form's values rounded up: e.g. SDIRK3 +0.087%, +1.06%, +8.4% period error); L-stability:
//! |R| below 0.1 at Ωh = 100.

use gearbox_twin::config::Scheme;
use gearbox_twin::model::scheme::{Stages, Tableau};
use nalgebra::{Complex, Matrix2};

/// One step of `Stages` on m q̈ + c q̇ + k q = 0 (m = 1) from (q, v): each stage solves
/// K_eff Q = M P/(γh)² + C Q̂/(γh) as `Model::step` does, with n = 1.
fn step(stages: &mut Stages, c: f64, k: f64, q: f64, v: f64) -> (f64, f64) {
    let (cm, cc) = stages.k_eff_coefficients();
    let k_eff = cm + cc * c + k;
    let s = stages.tableau.stages;
    let (mut q_hat, mut v_hat, mut p) = ([0.0], [0.0], [0.0]);
    let mut last = 0.0;
    for i in 0..s {
        stages.start(i, &[q], &[v], &mut q_hat, &mut v_hat, &mut p);
        let stage_q = (cm * p[0] + cc * c * q_hat[0]) / k_eff;
        stages.finish(i, &[stage_q], &v_hat, &p);
        last = stage_q;
    }
    (last, stages.velocity(s - 1)[0])
}

/// Eigenvalue with the positive imaginary part of the one-step amplification matrix.
fn amplification(scheme: Scheme, omega_h: f64, zeta: f64) -> Complex<f64> {
    let h = 1e-4;
    let omega = omega_h / h;
    let mut stages = Stages::new(Tableau::of(scheme).unwrap(), 1, h);
    let (c, k) = (2.0 * zeta * omega, omega * omega);
    // Columns: the step's image of (q, v) = (1, 0) and (0, 1), velocity scaled by 1/Ω.
    let (q1, v1) = step(&mut stages, c, k, 1.0, 0.0);
    let (q2, v2) = step(&mut stages, c, k, 0.0, omega);
    let m = Matrix2::new(q1, q2, v1 / omega, v2 / omega);
    let ev = m.complex_eigenvalues();
    if ev[0].im >= ev[1].im { ev[0] } else { ev[1] }
}

/// R(z) = 1 + z bᵀ(I − zA)⁻¹1, with b the last row (stiffly accurate).
fn stability_function(t: &Tableau, z: Complex<f64>) -> Complex<f64> {
    let s = t.stages;
    let mut y = [Complex::new(0.0, 0.0); 3];
    for i in 0..s {
        let r = Complex::new(1.0, 0.0) + (0..i).map(|j| z * t.a[i][j] * y[j]).sum::<Complex<f64>>();
        y[i] = r / (Complex::new(1.0, 0.0) - z * t.a[i][i]);
    }
    let b = &t.a[s - 1];
    Complex::new(1.0, 0.0) + z * (0..s).map(|i| b[i] * y[i]).sum::<Complex<f64>>()
}

#[test]
fn stages_advance_an_oscillator_by_the_tableaus_stability_function() {
    let mut checked = 0;
    for scheme in [Scheme::Sdirk2, Scheme::Sdirk3] {
        let t = Tableau::of(scheme).unwrap();
        for omega_h in [0.5, 1.0, 2.0, 10.0, 100.0] {
            for zeta in [0.0, 0.02, 0.3] {
                let got = amplification(scheme, omega_h, zeta);
                let z = Complex::new(-zeta, (1.0 - zeta * zeta).sqrt()) * omega_h;
                // The amplification matrix is real: its eigenvalues are R(z) and its conjugate.
                let r = stability_function(&t, z);
                let want = if r.im >= 0.0 { r } else { r.conj() };
                assert!(
                    (got - want).norm() < 1e-12,
                    "{scheme:?} at Ωh = {omega_h}, ζ = {zeta}: {got} against R = {want}"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 30);
}

#[test]
fn period_error_and_damping_stay_within_each_schemes_bounds() {
    // (scheme, [(Ωh, largest period error [%], largest numerical damping ratio)]): the closed
    // form's values rounded up (docs/model.md, "Time integration").
    let bounds = [
        (
            Scheme::Sdirk2,
            [(0.5, 1.01, 0.0005), (1.0, 3.9, 0.0032), (2.0, 14.2, 0.017)],
        ),
        (
            Scheme::Sdirk3,
            [(0.5, 0.087, 0.0030), (1.0, 1.06, 0.018), (2.0, 8.38, 0.067)],
        ),
    ];
    for (scheme, rows) in bounds {
        for (omega_h, period_bound, damping_bound) in rows {
            let r = amplification(scheme, omega_h, 0.0);
            // Period error: exact phase per step over the scheme's; damping from |R|.
            let period_error = 100.0 * (omega_h / r.arg() - 1.0);
            let damping = -r.norm().ln() / omega_h;
            println!(
                "{scheme:?} Ωh = {omega_h}: period error {period_error:+.4}%, damping ratio {damping:.5}"
            );
            // Every scheme here lengthens the period (never shortens it) and never amplifies.
            assert!(
                (0.0..period_bound).contains(&period_error),
                "{scheme:?} at Ωh = {omega_h}: period error {period_error}%"
            );
            assert!(
                (0.0..damping_bound).contains(&damping),
                "{scheme:?} at Ωh = {omega_h}: damping ratio {damping}"
            );
        }
        // L-stable: the unresolved modes die out.
        let far = amplification(scheme, 100.0, 0.0).norm();
        assert!(far < 0.1, "{scheme:?}: |R| = {far} at Ωh = 100");
    }
}
