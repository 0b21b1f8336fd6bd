//! Features of the window-mean force series: the projection of each channel's series onto an
//! orthonormal basis of a constant and the harmonics of the gear set's rotations (carrier
//! orders, sun and planet orders relative to the carrier, sun and planet absolute orders).
//!
//! The regressors are functions of the gears' angles, integrated from the measured input
//! speed, so they follow a varying speed. With A the window × regressor matrix and A = QR, the
//! feature vector of a series y is z = Qᵀy: white noise of standard deviation σ on each window
//! mean gives features with independent noise of the same σ, so z/σ is already whitened, and
//! σ is estimated from what the basis leaves over (|y − QQᵀy|² / (n − m)).

use nalgebra::{DMatrix, DVector};

/// One harmonic regressor: angle = c·θ_c + s·θ_sr + p·θ_pr, where θ_c is the carrier angle,
/// θ_sr the sun's angle relative to the carrier and θ_pr the planets' angle relative to the
/// carrier (signed: negative for a planet turning against the sun).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Regressor {
    pub label: String,
    pub coefficients: [f64; 3],
    /// At the mean operating point [Hz].
    pub frequency: f64,
}

/// The candidate harmonics, in order of preference (a later one too close to an earlier one
/// in frequency is dropped).
pub fn candidates() -> Vec<(String, [f64; 3])> {
    let mut v = Vec::new();
    for k in 1..=4 {
        v.push((format!("carrier order {k}"), [k as f64, 0.0, 0.0]));
    }
    v.push((
        "sun order 1 (relative to the carrier)".into(),
        [0.0, 1.0, 0.0],
    ));
    v.push((
        "planet order 1 (relative to the carrier)".into(),
        [0.0, 0.0, 1.0],
    ));
    v.push(("sun order 1 (absolute)".into(), [1.0, 1.0, 0.0]));
    v.push(("planet order 1 (absolute)".into(), [1.0, 0.0, 1.0]));
    v.push((
        "carrier order 1 − planet order 1 (relative)".into(),
        [1.0, 0.0, -1.0],
    ));
    v.push((
        "sun order 2 (relative to the carrier)".into(),
        [0.0, 2.0, 0.0],
    ));
    v.push((
        "planet order 2 (relative to the carrier)".into(),
        [0.0, 0.0, 2.0],
    ));
    v
}

/// The basis of one analysis: regressors, the orthonormal Q and the triangular R of A = QR.
#[derive(Debug, Clone)]
pub struct Basis {
    pub regressors: Vec<Regressor>,
    pub q: DMatrix<f64>,
    pub r: DMatrix<f64>,
}

impl Basis {
    /// `angles[k]` = (θ_c, θ_sr, θ_pr) at the centre of window k; `rates` their mean rates
    /// [rad/s]; `span` the analysed time [s]; `window_rate` windows per second [Hz].
    pub fn new(angles: &[[f64; 3]], rates: [f64; 3], span: f64, window_rate: f64) -> Basis {
        let mut kept: Vec<Regressor> = Vec::new();
        // Resolvable: 1.5 frequency bins apart, below 0.45 of the window rate (the windows
        // are means, so above that the harmonics alias and are averaged away).
        let min_sep = 1.5 / span.max(1e-9);
        for (label, c) in candidates() {
            let w = c[0] * rates[0] + c[1] * rates[1] + c[2] * rates[2];
            let f = w.abs() / std::f64::consts::TAU;
            if f < min_sep || f > 0.45 * window_rate {
                continue;
            }
            if kept.iter().any(|r| (r.frequency - f).abs() < min_sep) {
                continue;
            }
            kept.push(Regressor {
                label,
                coefficients: c,
                frequency: f,
            });
        }
        Basis::with_regressors(angles, kept)
    }

    /// The basis of the regressors `kept` (e.g. those another analysis kept) at `angles`.
    pub fn with_regressors(angles: &[[f64; 3]], kept: Vec<Regressor>) -> Basis {
        let n = angles.len();
        let m = 1 + 2 * kept.len();
        let mut a = DMatrix::zeros(n, m);
        for (k, th) in angles.iter().enumerate() {
            a[(k, 0)] = 1.0;
            for (j, r) in kept.iter().enumerate() {
                let c = &r.coefficients;
                let phi = c[0] * th[0] + c[1] * th[1] + c[2] * th[2];
                a[(k, 1 + 2 * j)] = phi.cos();
                a[(k, 2 + 2 * j)] = phi.sin();
            }
        }
        let qr = a.qr();
        Basis {
            regressors: kept,
            q: qr.q(),
            r: qr.r(),
        }
    }

    /// Number of features per channel.
    pub fn len(&self) -> usize {
        self.q.ncols()
    }

    /// Whether the basis is empty (never: it always has the constant).
    pub fn is_empty(&self) -> bool {
        self.q.ncols() == 0
    }

    /// The features z = Qᵀy of a series.
    pub fn project(&self, y: &DVector<f64>) -> DVector<f64> {
        self.q.transpose() * y
    }

    /// The standard deviation of what the basis leaves over of y (n − m degrees of freedom).
    pub fn residual_sigma(&self, y: &DVector<f64>) -> f64 {
        let z = self.project(y);
        let rest = y - &self.q * &z;
        let dof = (self.q.nrows() as f64 - self.q.ncols() as f64).max(1.0);
        (rest.norm_squared() / dof).sqrt()
    }

    /// Features of a series whose dependence on one gear's angle is advanced by `delta` [rad]:
    /// the regressors with coefficient `which` (0 carrier, 1 sun, 2 planet) shift by
    /// coefficient × delta, the others (and the constant) are zero. This is how a runout at
    /// phase 90° is obtained from the response to one at 0°: to first order the runout's
    /// effect is a function of the direction of its eccentricity, i.e. of the gear's angle
    /// plus the phase.
    pub fn shifted(&self, z: &DVector<f64>, which: usize, delta: f64) -> DVector<f64> {
        let beta = self
            .r
            .clone()
            .solve_upper_triangular(z)
            .unwrap_or_else(|| DVector::zeros(z.len()));
        let mut out = DVector::zeros(beta.len());
        for (j, reg) in self.regressors.iter().enumerate() {
            let k = reg.coefficients[which];
            if k == 0.0 {
                continue;
            }
            let d = k * delta;
            let (a, b) = (beta[1 + 2 * j], beta[2 + 2 * j]);
            // a cos(α + d) + b sin(α + d) = (a cos d + b sin d) cos α + (b cos d − a sin d) sin α
            out[1 + 2 * j] = a * d.cos() + b * d.sin();
            out[2 + 2 * j] = b * d.cos() - a * d.sin();
        }
        &self.r * out
    }
}

/// The angles (θ_c, θ_sr, θ_pr) at clock times `times` [ns], integrated from the operating
/// points' speed (held between stamps, as the twin holds them) from the first stamp.
/// `carrier_per_sun` = ω_c/ω_s, `planet_per_relative_sun` = ω_pr/(ω_s − ω_c).
pub fn angles(
    stamps_speeds: &[(i64, f64)],
    times: &[i64],
    carrier_per_sun: f64,
    planet_per_relative_sun: f64,
) -> Vec<[f64; 3]> {
    let sun_angle = |t: i64| -> f64 {
        let mut th = 0.0;
        for (k, &(s, w)) in stamps_speeds.iter().enumerate() {
            if s >= t {
                break;
            }
            let end = stamps_speeds.get(k + 1).map_or(t, |n| n.0.min(t));
            th += w * (end - s) as f64 * 1e-9;
        }
        th
    };
    times
        .iter()
        .map(|&t| {
            let ts = sun_angle(t);
            let tc = ts * carrier_per_sun;
            let tsr = ts - tc;
            [tc, tsr, tsr * planet_per_relative_sun]
        })
        .collect()
}
