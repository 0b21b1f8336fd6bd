//! `gearbox-twin identify BAG`: which manufacturing errors, how large and how sure, from a
//! bag's inputs and measured bearing loads (issue 17; method in docs/identify.md).
//!
//! 1. [`data`]: the bag's operating points and measured windows, checked; the measured
//!    channels (each bearing's mean force components, planets in their pin frame).
//! 2. [`predict`]: the twin's own engine and real-time-tier model replays the same operating
//!    points with a trial error set, window for window.
//! 3. [`features`]: each channel's window series projected onto a constant and the harmonics
//!    of the carrier, sun and planet rotations (orthonormal, so white window noise stays white
//!    and the noise floor σ of each channel is measured from the data).
//! 4. [`Sensitivity`]: the features' derivatives by every error (forward differences of the
//!    model, one run per error; a runout's quadrature by shifting its gear's harmonics by 90°).
//! 5. [`solve`]: forward selection of the errors the data demand (each a 5σ improvement),
//!    Gauss–Newton refinement on the model, covariance scaled by the fit's reduced χ², and
//!    for every other error either "consistent with zero" with its σ or "not identifiable"
//!    with its sensitivity against the noise floor.

pub mod cli;
pub mod data;
pub mod features;
pub mod live;
pub mod plots;
pub mod report;
pub mod solve;
pub mod tolerances;

mod params;
mod sensitivities;

pub use params::{Kind, Param, calibrated, parameters, parameters_of};
pub(crate) use sensitivities::ratios;
pub use sensitivities::{ChannelSeries, Sensitivity, sensitivity, sensitivity_paced, weights};
use sensitivities::{channel_series, features_of};

use crate::bag::BagError;
use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::geometry::GearSet;
use crate::manufacturing::{ManufacturingErrors, ToothRunError};
use crate::msgs::{BearingLoads, OperatingPoint};
use crate::record::inputs::InputTopicsError;
use crate::twin::params::TwinSettings;
use crate::twin::{Engine, Progress, TwinError};
use nalgebra::{DMatrix, DVector};

/// Why identification could not run.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error(transparent)]
    Inputs(#[from] InputTopicsError),
    #[error(transparent)]
    Twin(#[from] TwinError),
    /// The bag's data: names the field and the valid range.
    #[error("{0}")]
    Input(String),
    /// Options: names the option and its valid range.
    #[error("{0}")]
    Usage(String),
}

impl IdentifyError {
    /// Exit code: 2 for a usage error, else 1.
    pub fn exit_code(&self) -> u8 {
        match self {
            IdentifyError::Usage(_) => 2,
            _ => 1,
        }
    }
}

/// `f` of every item, spread over `threads` scoped threads; in the items' order.
fn par_map<T: Sync, R: Send>(threads: usize, items: &[T], f: &(dyn Fn(&T) -> R + Sync)) -> Vec<R> {
    let threads = threads.min(items.len()).max(1);
    let mut out: Vec<(usize, R)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                s.spawn(move || {
                    items
                        .iter()
                        .enumerate()
                        .skip(t)
                        .step_by(threads)
                        .map(|(k, x)| (k, f(x)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a sensitivity thread panicked"))
            .collect()
    });
    out.sort_by_key(|(k, _)| *k);
    out.into_iter().map(|(_, r)| r).collect()
}

/// The error set with the in-phase parameters at `values` (quadratures and the torque scale
/// are not errors of the model's set). Thickness runs: a quarter of the teeth from tooth 0.
pub fn error_set(
    params: &[Param],
    values: &[f64],
    planets: usize,
    sun_teeth: usize,
    ring_teeth: usize,
) -> ManufacturingErrors {
    let mut e = ManufacturingErrors {
        planet_radial: vec![0.0; planets],
        planet_tangential: vec![0.0; planets],
        planet_runout: vec![0.0; planets],
        planet_thickness: vec![0.0; planets],
        ..Default::default()
    };
    let run = |t: f64, teeth: usize| ToothRunError {
        thickness: t,
        first_tooth: 0,
        tooth_count: ((teeth as f64) / 4.0).round() as usize,
    };
    for (p, &v) in params.iter().zip(values) {
        if p.quadrature {
            continue;
        }
        let i = p.planet.unwrap_or(0);
        match p.kind {
            Kind::PlanetRadial => e.planet_radial[i] += v,
            Kind::PlanetTangential => e.planet_tangential[i] += v,
            Kind::PlanetRunout => e.planet_runout[i] += v,
            Kind::PlanetThickness => e.planet_thickness[i] += v,
            Kind::SunPosition => e.sun_position_x += v,
            Kind::RingPosition => e.ring_position_x += v,
            Kind::SunRunout => e.sun_runout += v,
            Kind::RingRunout => e.ring_runout += v,
            Kind::SunThickness => e.sun_thickness = run(e.sun_thickness.thickness + v, sun_teeth),
            Kind::RingThickness => {
                e.ring_thickness = run(e.ring_thickness.thickness + v, ring_teeth)
            }
            // Not errors: the torque scale, the calibration unknowns.
            _ => {}
        }
    }
    e
}

/// The torque scale among `values` (1 + ε).
fn torque_factor(params: &[Param], values: &[f64]) -> f64 {
    1.0 + params
        .iter()
        .zip(values)
        .filter(|(p, _)| p.kind == Kind::TorqueScale)
        .map(|(_, v)| v)
        .sum::<f64>()
}

/// The twin's windows for the operating points `ops` (log time [ns], message) with the error
/// set `errors` and the input torque scaled by `torque_scale`: the same engine and model as
/// the node and `replay`, with the bag's time line as the clock.
pub fn predict(
    cfg: &GearboxConfig,
    tables: &Tables,
    ops: &[(u64, OperatingPoint)],
    errors: &ManufacturingErrors,
    torque_scale: f64,
) -> Result<Vec<BearingLoads>, IdentifyError> {
    let Some(first) = ops.first() else {
        return Ok(Vec::new());
    };
    let settings = TwinSettings {
        max_lag: f64::INFINITY,
        ..TwinSettings::default()
    };
    let mut engine = Engine::new(cfg, tables, settings, "gearbox", first.0 as i64)?;
    engine
        .set_errors(errors)
        .map_err(|e| IdentifyError::Input(format!("trial error set: {e}")))?;
    let mut out = Vec::new();
    let mut drain = |engine: &mut Engine, until: i64| {
        while let Progress::Window(w) = engine.advance(until) {
            out.push(w.messages.bearing_loads);
        }
    };
    for (t, op) in ops {
        let now = *t as i64;
        drain(&mut engine, now - 1);
        let mut op = op.clone();
        op.input_torque *= torque_scale;
        engine.push_operating_point(&op, now).map_err(|e| {
            IdentifyError::Input(format!("operating point at log time {t} ns: {e}"))
        })?;
    }
    if let Some(last) = ops.last() {
        drain(&mut engine, last.0 as i64);
    }
    Ok(out)
}

/// Options of an identification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentifyOptions {
    /// Measured windows that start within this time of the first operating point are left
    /// out (the start-up transient) [s], in [0, 60] (default 0.1).
    pub skip: f64,
    /// An error whose standard deviation (fitted alone, or beside the estimated errors) is
    /// larger than this is reported as not identifiable, and an error smaller than this is
    /// not claimed [m], in (0, 1e-3] (default 1 µm: a 3σ band of ±3 µm).
    pub resolution: f64,
    /// Forward selection: the χ² improvement, in units of the reduced χ², an error must bring
    /// to enter the fit [-] (default 25: 5σ for one parameter), in [1, 1e6].
    pub detection: f64,
    /// The model's own error as a fraction of each feature's nominal value [-], in [0, 0.5]
    /// (default 1e-3: 2.5× the 0.04% by which the real-time tier's planet forces differ from
    /// the reference tier's, docs/verify.md).
    pub model_error: f64,
    /// The model's error in its response to the errors, as a fraction of each feature's
    /// measured change from nominal [-], in [0, 0.5] (default 0.03: the sun and carrier forces
    /// where an error loads them are within 3%, docs/model.md). Both are added in quadrature
    /// to the measured noise floor.
    pub response_error: f64,
    /// Worker threads for the sensitivity runs, in [1, 256].
    pub threads: usize,
    /// Also estimate the calibration unknowns the configuration has ([`Kind::CALIBRATION`]:
    /// bearing stiffnesses, Rayleigh damping, a floating carrier's mass), one model run each
    /// (default true; the live estimator does not).
    pub calibrate: bool,
    /// The resolution of a calibration unknown, relative to its configured value [-], in
    /// (0, 1] (default 0.05: a 3σ band of ±15%, inside the 20%).
    pub relative_resolution: f64,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            skip: 0.1,
            resolution: 1e-6,
            detection: 25.0,
            model_error: 1e-3,
            response_error: 0.03,
            threads: 1,
            calibrate: true,
            relative_resolution: 0.05,
        }
    }
}

impl IdentifyOptions {
    /// Checks every option against its range; the message names it.
    pub fn validate(&self) -> Result<(), IdentifyError> {
        let check = |name: &str, v: f64, ok: bool, range: &str| {
            crate::record::check_option(name, v, ok, range).map_err(IdentifyError::Usage)
        };
        check(
            "skip",
            self.skip,
            (0.0..=60.0).contains(&self.skip),
            "0 <= value <= 60 s",
        )?;
        check(
            "resolution",
            self.resolution,
            self.resolution > 0.0 && self.resolution <= 1e-3,
            "0 < value <= 1e-3 m",
        )?;
        check(
            "detection",
            self.detection,
            (1.0..=1e6).contains(&self.detection),
            "1 <= value <= 1e6",
        )?;
        check(
            "model-error",
            self.model_error,
            (0.0..=0.5).contains(&self.model_error),
            "0 <= value <= 0.5",
        )?;
        check(
            "response-error",
            self.response_error,
            (0.0..=0.5).contains(&self.response_error),
            "0 <= value <= 0.5",
        )?;
        check(
            "relative-resolution",
            self.relative_resolution,
            self.relative_resolution > 0.0 && self.relative_resolution <= 1.0,
            "0 < value <= 1",
        )?;
        if !(1..=256).contains(&self.threads) {
            return Err(IdentifyError::Usage(format!(
                "--threads = {}: valid range is 1 <= value <= 256",
                self.threads
            )));
        }
        Ok(())
    }
}

/// The result of one identification.
#[derive(Debug, Clone)]
pub struct Identification {
    pub solution: solve::Solution,
    /// Each channel's noise floor: the window-mean scatter the basis leaves over [N].
    pub noise: Vec<(data::Channel, f64)>,
    pub regressors: Vec<features::Regressor>,
    /// Windows analysed, their span [s] and the model runs made.
    pub windows: usize,
    pub span: f64,
    pub runs: usize,
    pub planets: usize,
    /// Measured and model (before: nominal; after: estimated) features, unwhitened.
    pub measured_features: DVector<f64>,
    pub nominal_features: DVector<f64>,
    pub fitted_features: DVector<f64>,
    /// The window series behind them (offline; the live estimate keeps none).
    pub series: Option<Series>,
}

/// Measured and model window series of the analysed windows, per channel (the plots of
/// measured against predicted, before and after).
#[derive(Debug, Clone)]
pub struct Series {
    /// Window stamps [ns].
    pub stamps: Vec<i64>,
    pub channels: Vec<data::Channel>,
    /// Per channel, per window [N].
    pub measured: Vec<DVector<f64>>,
    /// The model without errors (before).
    pub nominal: Vec<DVector<f64>>,
    /// The model at the estimate (after).
    pub fitted: Vec<DVector<f64>>,
}

/// Identifies the errors of `measured` with the model of `cfg`; `reuse` is a sensitivity of
/// the same inputs (see [`Sensitivity::fits`]; or of more channels, see
/// [`Sensitivity::restricted`]), else one is computed (one model run per error). Returns the
/// identification and the sensitivity used.
pub fn identify(
    cfg: &GearboxConfig,
    tables: &Tables,
    measured: &data::Measured,
    options: &IdentifyOptions,
    reuse: Option<Sensitivity>,
) -> Result<(Identification, Sensitivity), IdentifyError> {
    options.validate()?;
    let sens = match reuse.and_then(|s| {
        if s.fits(measured, options) {
            Some(s)
        } else {
            s.restricted(measured, options)
        }
    }) {
        Some(s) => s,
        None => sensitivity(cfg, tables, measured, options)?,
    };
    let set = GearSet::new(cfg).map_err(|e| IdentifyError::Input(e.to_string()))?;
    let planets = set.planets.len();
    let (zs, zr) = (set.sun.teeth, set.ring.teeth);
    let m = sens.basis.len();
    let (z_meas, sigmas, measured_series) = sens.measured_features(measured)?;
    // Whitening: each feature over its standard deviation: the channel's noise floor and,
    // in quadrature, the model's own error: a fraction of the feature's nominal value and a
    // fraction of its measured change from nominal
    // (never zero: a noise-free series still has round-off and mesh leakage).
    let w = weights(&z_meas, &sens.nominal, &sigmas, m, options);
    let whiten =
        |v: &DVector<f64>| DVector::from_iterator(v.len(), (0..v.len()).map(|i| v[i] * w[i]));
    let whiten_matrix = |j: &DMatrix<f64>| {
        let mut jw = j.clone();
        for (i, &wi) in w.iter().enumerate() {
            jw.row_mut(i).scale_mut(wi);
        }
        jw
    };
    let measured_w = whiten(&z_meas);
    let residual = &measured_w - whiten(&sens.nominal);
    let params = &sens.params;
    let quadratures: Vec<usize> = (0..params.len())
        .filter(|&j| params[j].quadrature)
        .collect();
    let runs = std::sync::atomic::AtomicUsize::new(sens.runs);
    // The model at a full parameter vector: its window series per channel and its features
    // (the quadratures' linear terms added, from the Jacobian `jac`).
    // The last few runs, by the values the model saw (the in-phase ones): the estimate's own
    // run is the last accepted trial's, so the report's "after" costs no run of its own.
    let memo: std::sync::Mutex<Vec<(Vec<f64>, ChannelSeries)>> = Default::default();
    let model_at = |values: &[f64], jac: &DMatrix<f64>| -> Option<(DVector<f64>, ChannelSeries)> {
        let key: Vec<f64> = params
            .iter()
            .zip(values)
            .map(|(p, &v)| if p.quadrature { 0.0 } else { v })
            .collect();
        let known = memo
            .lock()
            .ok()
            .and_then(|m| m.iter().find(|(k, _)| *k == key).map(|(_, y)| y.clone()));
        let y = match known {
            Some(y) => y,
            None => {
                let e = error_set(params, values, planets, zs, zr);
                let c = calibrated(cfg, params, values);
                let windows =
                    predict(&c, tables, &sens.ops, &e, torque_factor(params, values)).ok()?;
                runs.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let y = channel_series(&windows, &sens.stamps, &sens.channels).ok()?;
                if let Ok(mut m) = memo.lock() {
                    if m.len() >= 8 {
                        m.remove(0);
                    }
                    m.push((key, y.clone()));
                }
                y
            }
        };
        let mut z = features_of(&y, m, &sens.basis);
        for &q in &quadratures {
            z += jac.column(q) * values[q];
        }
        Some((z, y))
    };
    let estimate = |jac: &DMatrix<f64>, start: Option<(&[usize], &[f64])>| {
        let jw = whiten_matrix(jac);
        let problem = solve::Problem {
            params,
            jacobian: &jw,
            residual: &residual,
            resolution: options.resolution,
            relative_resolution: options.relative_resolution,
            detection: options.detection,
            start,
        };
        let mut evaluate = |values: &[f64]| model_at(values, jac).map(|(z, _)| whiten(&z));
        solve::solve(&problem, Some(&mut evaluate), &measured_w)
    };
    let mut jac = sens.jacobian.clone();
    let mut solution = estimate(&jac, None);
    // The calibration unknowns at the estimate: a bearing's stiffness, the damping or a
    // carrier's mass barely move the loads of a balanced gear set (their columns at zero
    // errors are nearly zero), but they scale and shape the response to an error. With errors
    // estimated, their columns are taken again at the estimate (one model run each, and one
    // at the estimate), and the selection goes on from the estimate with them (a column taken
    // at the estimate holds about the estimate, not from zero errors).
    let calibration: Vec<usize> = (0..params.len())
        .filter(|&j| params[j].kind.is_calibration())
        .collect();
    let any_error = solution
        .results
        .iter()
        .any(|r| r.status == solve::Status::Estimated && !r.param.kind.is_relative());
    if !calibration.is_empty() && any_error {
        let at = solution.values.clone();
        let mut trials: Vec<Vec<f64>> = vec![at.clone()];
        for &j in &calibration {
            let mut v = at.clone();
            v[j] += params[j].step();
            trials.push(v);
        }
        let z = par_map(options.threads, &trials, &|v: &Vec<f64>| {
            model_at(v, &jac).map(|(z, _)| z)
        });
        if let Some(base) = z[0].clone() {
            for (k, &j) in calibration.iter().enumerate() {
                if let Some(zj) = &z[k + 1] {
                    jac.set_column(j, &((zj - &base) / params[j].step()));
                }
            }
            let (sel, at) = (solution.selection.clone(), solution.values.clone());
            solution = estimate(&jac, Some((&sel, &at)));
        }
    }
    // The model at the estimate (for the report's "after"); the linear model where the run
    // fails.
    let x = DVector::from_column_slice(&solution.values);
    let (fitted, fitted_series) = match model_at(&solution.values, &jac) {
        Some(f) => f,
        None => (&sens.nominal + &jac * &x, sens.nominal_series.clone()),
    };
    let duration = measured
        .windows
        .first()
        .map_or(0.01, |w| w.window.duration.to_nanos() as f64 * 1e-9);
    let ident = Identification {
        noise: sens.channels.iter().copied().zip(sigmas).collect(),
        regressors: sens.basis.regressors.clone(),
        windows: sens.stamps.len(),
        span: sens.stamps.len() as f64 * duration,
        runs: runs.load(std::sync::atomic::Ordering::Relaxed),
        planets,
        measured_features: z_meas,
        nominal_features: sens.nominal.clone(),
        fitted_features: fitted,
        series: Some(Series {
            stamps: sens.stamps.clone(),
            channels: sens.channels.clone(),
            measured: measured_series,
            nominal: sens.nominal_series.clone(),
            fitted: fitted_series,
        }),
        solution,
    };
    Ok((ident, sens))
}
