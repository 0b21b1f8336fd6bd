//! What `simulate` reports of a run: per-quantity [`Stats`], the [`Summary`] (with the
//! zero-phase low-pass and whirl amplitude behind its resolved loads) and its printed table.

use serde::Serialize;
use std::fmt::Write as _;

/// Mean, extremes and peak-to-peak of one recorded quantity.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Stats {
    pub mean: f64,
    pub min: f64,
    pub max: f64,
    pub peak_to_peak: f64,
}

impl Stats {
    pub(super) fn of(values: impl Iterator<Item = f64>) -> Stats {
        let (mut sum, mut n, mut min, mut max) = (0.0, 0usize, f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            sum += v;
            n += 1;
            min = min.min(v);
            max = max.max(v);
        }
        Stats {
            mean: sum / n.max(1) as f64,
            min,
            max,
            peak_to_peak: max - min,
        }
    }
}

/// The summary of a run (`summary.json`). Forces [N], stresses [Pa], LS dimensionless.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub planets: usize,
    /// The contact model the run used.
    pub tier: crate::config::Tier,
    pub time_step: f64,
    pub settle: f64,
    pub duration: f64,
    pub steps: usize,
    pub sun_bearing: Stats,
    /// Semi-major axis [N] of the ellipse the sun bearing force vector traces at three times
    /// the mesh frequency, seen from the carrier (its forward plus backward whirl amplitude at
    /// 3 f_m over the recorded window; the meshes excite it at multiples of f_m in the carrier
    /// frame, at 3 f_m ± the carrier speed in the fixed one): the harmonic next to the sun's
    /// translational modes (docs/model.md).
    pub sun_bearing_third_mesh_harmonic: f64,
    pub carrier_bearing: Stats,
    /// The sun and carrier bearing forces resolved to [`RESOLVED_BAND`] Hz: magnitude of the
    /// force vector through a zero-phase low-pass ([`low_pass_zero_phase`]). In a balanced set
    /// the full-band mean |F| is set by the ~11 kHz sun translational modes resonating with a
    /// high mesh harmonic (19 f_m for the OH-58), lightly damped (ζ ≈ 0.35%) and converged at
    /// no real-time step; this band is what the twin resolves (docs/model.md).
    pub sun_bearing_resolved: Stats,
    pub carrier_bearing_resolved: Stats,
    pub planet_bearing: Vec<Stats>,
    pub load_sharing: Vec<Stats>,
    /// Peak LS over 1/N (paper §2).
    pub overload_sharing: f64,
    /// Sun fillet: largest tensile and largest compressive principal stress (the paper's
    /// maximum and minimum critical stress).
    pub sun_max_tensile_stress: Stats,
    pub sun_max_compressive_stress: Stats,
    /// The same for the ring and each planet.
    pub ring_max_tensile_stress: Stats,
    pub ring_max_compressive_stress: Stats,
    pub planet_max_tensile_stress: Vec<Stats>,
    pub planet_max_compressive_stress: Vec<Stats>,
    /// Steps whose LCP did not report `Solved`.
    pub unsolved_steps: usize,
    /// Steps that left a contact candidate out (`StepOutput::contact_incomplete`).
    pub contact_incomplete_steps: usize,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
}

/// The band [Hz] of [`Summary::sun_bearing_resolved`]: below the OH-58's planet modes
/// (6.8–8.2 kHz) and sun translational modes (11 kHz), above 5 f_m (2.9 kHz), and below the
/// Nyquist frequency of the coarsest step that gets it right (1e-4 s: 5 kHz).
pub const RESOLVED_BAND: f64 = 4000.0;

/// Zero-phase low-pass of a signal sampled every `dt` [s]: a second-order Butterworth biquad
/// (bilinear transform, pre-warped to `cutoff` [Hz]) run forward and then backward, so that
/// the response is |H|² (−6 dB at the cutoff, 4th-order roll-off) with no delay. Starts from
/// the first (last) sample as a steady state, so a constant passes unchanged. A cutoff at or
/// above the Nyquist frequency returns the signal.
pub fn low_pass_zero_phase(signal: &[f64], dt: f64, cutoff: f64) -> Vec<f64> {
    let nyquist = 0.5 / dt;
    if signal.is_empty() || cutoff >= nyquist {
        return signal.to_vec();
    }
    let k = (std::f64::consts::PI * cutoff * dt).tan();
    let q = std::f64::consts::FRAC_1_SQRT_2;
    let norm = 1.0 / (1.0 + k / q + k * k);
    let b0 = k * k * norm;
    let (b1, b2) = (2.0 * b0, b0);
    let a1 = 2.0 * (k * k - 1.0) * norm;
    let a2 = (1.0 - k / q + k * k) * norm;
    let pass = |x: &mut Vec<f64>| {
        // Direct form II transposed, its state at rest for the first sample's constant.
        let x0 = x[0];
        let (mut z1, mut z2) = (x0 * (1.0 - b0), x0 * (b2 - a2));
        for v in x.iter_mut() {
            let input = *v;
            let y = b0 * input + z1;
            z1 = b1 * input - a1 * y + z2;
            z2 = b2 * input - a2 * y;
            *v = y;
        }
    };
    let mut y = signal.to_vec();
    pass(&mut y);
    y.reverse();
    pass(&mut y);
    y.reverse();
    y
}

/// Magnitudes of force vectors after [`low_pass_zero_phase`] of each component.
pub(super) fn resolved_magnitudes(
    vectors: impl Iterator<Item = [f64; 2]> + Clone,
    dt: f64,
) -> Vec<f64> {
    let x: Vec<f64> = vectors.clone().map(|v| v[0]).collect();
    let y: Vec<f64> = vectors.map(|v| v[1]).collect();
    let (x, y) = (
        low_pass_zero_phase(&x, dt, RESOLVED_BAND),
        low_pass_zero_phase(&y, dt, RESOLVED_BAND),
    );
    x.iter().zip(&y).map(|(a, b)| a.hypot(*b)).collect()
}

/// The semi-major axis of the ellipse a force vector sampled every `dt` traces at
/// `frequency` [Hz]: |c₊| + |c₋|, the amplitudes of its forward and backward whirl,
/// c± = mean of (F_x + i F_y) e^{∓iωt}. Exact for a whole number of periods in the samples;
/// with N samples the leakage of the other harmonics is of order 1/N. 0 for no samples.
pub fn whirl_amplitude(vectors: &[[f64; 2]], dt: f64, frequency: f64) -> f64 {
    let n = vectors.len();
    if n == 0 {
        return 0.0;
    }
    let w = 2.0 * std::f64::consts::PI * frequency;
    let (mut fwd, mut bwd) = ([0.0; 2], [0.0; 2]);
    for (k, v) in vectors.iter().enumerate() {
        let (s, c) = (w * k as f64 * dt).sin_cos();
        // (x + iy)(c ∓ is)
        fwd[0] += v[0] * c + v[1] * s;
        fwd[1] += v[1] * c - v[0] * s;
        bwd[0] += v[0] * c - v[1] * s;
        bwd[1] += v[1] * c + v[0] * s;
    }
    (fwd[0].hypot(fwd[1]) + bwd[0].hypot(bwd[1])) / n as f64
}
/// The summary as the table `simulate` prints.
pub fn table(s: &Summary) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} planets, {} tier, dt = {} s, {} steps recorded over {:.4} s after {:.4} s settling",
        s.planets,
        s.tier.name(),
        s.time_step,
        s.steps,
        s.duration,
        s.settle
    );
    let _ = writeln!(
        t,
        "{:<24} {:>11} {:>11} {:>11} {:>11}",
        "", "mean", "min", "max", "peak-peak"
    );
    let mut line = |name: &str, st: &Stats, scale: f64| {
        let _ = writeln!(
            t,
            "{name:<24} {:>11.2} {:>11.2} {:>11.2} {:>11.2}",
            st.mean * scale,
            st.min * scale,
            st.max * scale,
            st.peak_to_peak * scale
        );
    };
    line("sun bearing [N]", &s.sun_bearing, 1.0);
    line("carrier bearing [N]", &s.carrier_bearing, 1.0);
    for (i, p) in s.planet_bearing.iter().enumerate() {
        line(&format!("planet {} bearing [N]", i + 1), p, 1.0);
    }
    for (i, p) in s.load_sharing.iter().enumerate() {
        line(&format!("planet {} LS [%]", i + 1), p, 100.0);
    }
    line("sun max tensile [MPa]", &s.sun_max_tensile_stress, 1e-6);
    line("sun max compr. [MPa]", &s.sun_max_compressive_stress, 1e-6);
    line("ring max tensile [MPa]", &s.ring_max_tensile_stress, 1e-6);
    line(
        "ring max compr. [MPa]",
        &s.ring_max_compressive_stress,
        1e-6,
    );
    for (i, (t, c)) in s
        .planet_max_tensile_stress
        .iter()
        .zip(&s.planet_max_compressive_stress)
        .enumerate()
    {
        line(&format!("planet {} max tens. [MPa]", i + 1), t, 1e-6);
        line(&format!("planet {} max compr. [MPa]", i + 1), c, 1e-6);
    }
    let _ = writeln!(
        t,
        "overload sharing {:.4}; unsolved LCP steps {}; steps with a contact candidate left out {}; real-time factor {:.3}",
        s.overload_sharing, s.unsolved_steps, s.contact_incomplete_steps, s.real_time_factor
    );
    t
}
