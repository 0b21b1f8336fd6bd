//! The signal measures the findings use: mesh averages, correlations, harmonic shares,
//! spreads, and where the sun's erroneous teeth are.

use crate::drivers::study::CaseResult;

/// The signal averaged over one mesh period (centred moving average): what remains is the
/// modulation at the carrier rotation and slower.
pub fn mesh_average(v: &[f64], dt: f64, mesh_frequency: f64) -> Vec<f64> {
    let w = ((1.0 / mesh_frequency / dt).round() as usize).max(1);
    let half = w / 2;
    let mut prefix = Vec::with_capacity(v.len() + 1);
    prefix.push(0.0);
    for &x in v {
        prefix.push(prefix[prefix.len() - 1] + x);
    }
    (0..v.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + w - half).min(v.len()));
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

/// Pearson correlation of two signals of equal length: the one of `crate::signal`, which
/// compare uses too. A constant signal has none; the findings read that as 0 (uncorrelated)
/// against their thresholds.
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    crate::signal::correlation(a, b).unwrap_or(0.0)
}

/// Share of a signal's variance at the first `harmonics` multiples of `frequency`.
pub fn harmonic_share(v: &[f64], dt: f64, frequency: f64, harmonics: usize) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let variance = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    let mut power = 0.0;
    for k in 1..=harmonics {
        let w = 2.0 * std::f64::consts::PI * frequency * k as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (i, x) in v.iter().enumerate() {
            let (s, c) = (w * i as f64 * dt).sin_cos();
            re += (x - mean) * c;
            im -= (x - mean) * s;
        }
        let amplitude = 2.0 * (re * re + im * im).sqrt() / n;
        power += amplitude * amplitude / 2.0;
    }
    if variance > 0.0 {
        power / variance
    } else {
        0.0
    }
}

pub fn spread(values: &[f64]) -> f64 {
    let max = values.iter().cloned().fold(f64::MIN, f64::max);
    let min = values.iter().cloned().fold(f64::MAX, f64::min);
    (max - min) / (0.5 * (max + min)).abs().max(f64::MIN_POSITIVE)
}

/// The force the error adds: rms over the run of the vector difference between the error
/// case and the normal case of the same planet count (same start, same kinematics, so the
/// signals are in step). The mean of |F| is not additive when the normal case has a
/// fluctuating force of its own; the vector difference is, for a linear response.
pub fn added_force_rms(e: &CaseResult, n: &CaseResult, carrier: bool) -> f64 {
    let (a, b) = if carrier {
        (&e.series.carrier_vector, &n.series.carrier_vector)
    } else {
        (&e.series.sun_vector, &n.series.sun_vector)
    };
    let k = a.len().min(b.len());
    let sum: f64 = (0..k)
        .map(|i| (a[i][0] - b[i][0]).powi(2) + (a[i][1] - b[i][1]).powi(2))
        .sum();
    (sum / k.max(1) as f64).sqrt()
}

pub fn planet_mean_force(r: &CaseResult) -> f64 {
    let p = &r.metrics.planets;
    p.iter().map(|s| s.mean).sum::<f64>() / p.len() as f64
}

pub(crate) fn averaged(r: &CaseResult, i: usize) -> Vec<f64> {
    mesh_average(&r.series.planets[i], r.series.dt, r.series.mesh_frequency)
}

pub(crate) fn averaged_p2p(r: &CaseResult, i: usize) -> f64 {
    let a = averaged(r, i);
    // Half a mesh period at each end is a partial window.
    let trim = ((0.5 / r.series.mesh_frequency / r.series.dt) as usize).min(a.len() / 4);
    let core = &a[trim..a.len() - trim];
    crate::drivers::study::Stat::of(core).peak_to_peak
}

/// The sun's thickness-error run (paper §2: a quarter of the teeth from tooth 0, as
/// [`crate::drivers::study::ErrorKind::errors`] sets it): where it is against planet `i` at step `k`,
/// in tooth pitches: tooth m of the sun faces the planet when this is m, so the run faces it
/// between 0 and `run − 1`; it decreases as the sun turns forward against the carrier.
pub(crate) fn run_offset(r: &CaseResult, k: usize, i: usize) -> f64 {
    let z = r.series.sun_teeth as f64;
    let pitch = 2.0 * std::f64::consts::PI / z;
    ((r.series.planet_angles[i] - r.series.sun_relative_angle[k]) / pitch).rem_euclid(z)
}

pub(crate) fn sun_run_teeth(r: &CaseResult) -> f64 {
    (r.series.sun_teeth as f64 / 4.0).round()
}

/// Planet forces at step k averaged over one mesh period around it.
pub(crate) fn mesh_average_at(series: &[Vec<f64>], r: &CaseResult, k: usize) -> Vec<f64> {
    let w = ((1.0 / r.series.mesh_frequency / r.series.dt).round() as usize).max(1);
    let (a, b) = (
        k.saturating_sub(w / 2),
        (k + w - w / 2).min(series[0].len()),
    );
    series
        .iter()
        .map(|v| v[a..b].iter().sum::<f64>() / (b - a) as f64)
        .collect()
}

/// The largest peak of any planet's bearing force [N].
pub(crate) fn peak_planet(r: &CaseResult) -> f64 {
    r.metrics.planets.iter().map(|p| p.max).fold(0.0, f64::max)
}

/// What rides on the mesh average: the signal minus its mesh-period average (the tooth-mesh
/// ripple, without the carrier-rate modulation).
pub fn ripple(v: &[f64], dt: f64, mesh_frequency: f64) -> Vec<f64> {
    let a = mesh_average(v, dt, mesh_frequency);
    v.iter().zip(&a).map(|(x, m)| x - m).collect()
}

/// The largest rise of a signal's mesh average from the `cycles` mesh cycles before a step to
/// the `cycles` after it (a "rapid increase"), and that average's mean over the run.
pub fn largest_rise(v: &[f64], dt: f64, mesh_frequency: f64, cycles: f64) -> (f64, f64) {
    let a = mesh_average(v, dt, mesh_frequency);
    let w = ((cycles / mesh_frequency / dt).round() as usize).max(1);
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len().max(1) as f64;
    let rise = (w..a.len().saturating_sub(w))
        .map(|k| mean(&a[k..k + w]) - mean(&a[k - w..k]))
        .fold(0.0, f64::max);
    (rise, mean(&a))
}
