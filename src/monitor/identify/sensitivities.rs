//! The model's [`Sensitivity`]: nominal features and their derivatives by every parameter
//! (forward differences, one model run per parameter), the channel series behind them and
//! the fit's [`weights`].

use super::{
    IdentifyError, IdentifyOptions, Kind, Param, calibrated, data, error_set, features, par_map,
    parameters_of, predict, torque_factor,
};
use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::geometry::GearSet;
use crate::manufacturing::ManufacturingErrors;
use crate::msgs::{BearingLoads, OperatingPoint};
use nalgebra::{DMatrix, DVector};

/// One series per measured channel (window means at the record's stamps) [N].
pub type ChannelSeries = Vec<DVector<f64>>;

/// The measured features and the model's sensitivities of one analysis.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    pub params: Vec<Param>,
    pub basis: features::Basis,
    /// The measured channels the features are of, in order.
    pub channels: Vec<data::Channel>,
    /// Stamps of the analysed windows [ns].
    pub stamps: Vec<i64>,
    /// Operating points the model runs were made with (to check a reuse).
    pub(super) ops: Vec<(u64, OperatingPoint)>,
    /// Model features at zero errors (unwhitened, channel-major) [N].
    pub nominal: DVector<f64>,
    /// The model's window series at zero errors, per channel, at `stamps` [N].
    pub nominal_series: Vec<DVector<f64>>,
    /// Derivative of the features by each parameter [N/m, or N for the torque scale].
    pub jacobian: DMatrix<f64>,
    /// Model runs made.
    pub runs: usize,
}

/// The gear set's kinematic ratios: ω_c/ω_s and ω_pr/(ω_s − ω_c).
pub(crate) fn ratios(set: &GearSet) -> (f64, f64) {
    let k = &set.kinematics;
    (
        k.carrier_speed / k.sun_speed,
        k.planet_speed_relative / (k.sun_speed - k.carrier_speed),
    )
}

/// Each channel's series at `stamps` from windows (model or measured); an error names the
/// missing window.
pub(super) fn channel_series(
    windows: &[BearingLoads],
    stamps: &[i64],
    channels: &[data::Channel],
) -> Result<Vec<DVector<f64>>, IdentifyError> {
    let by_stamp: std::collections::HashMap<i64, &BearingLoads> = windows
        .iter()
        .map(|w| (w.header.stamp.to_nanos(), w))
        .collect();
    let ws: Vec<&BearingLoads> = stamps
        .iter()
        .map(|s| {
            by_stamp.get(s).copied().ok_or_else(|| {
                IdentifyError::Input(format!(
                    "the model computed no window at stamp {s} ns, which the measured loads have; the measured windows must lie on the twin's window grid (publish_rate, time step) from the first operating point"
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(channels
        .iter()
        .map(|ch| DVector::from_iterator(ws.len(), ws.iter().map(|w| ch.of(w))))
        .collect())
}

/// The features (channel-major, `m` per channel) of per-channel series.
pub(super) fn features_of(
    series: &[DVector<f64>],
    m: usize,
    basis: &features::Basis,
) -> DVector<f64> {
    let mut z = DVector::zeros(series.len() * m);
    for (c, y) in series.iter().enumerate() {
        z.rows_mut(c * m, m).copy_from(&basis.project(y));
    }
    z
}

/// Features of `channels` at `stamps` from model windows; an error names the missing window.
fn series(
    windows: &[BearingLoads],
    stamps: &[i64],
    channels: &[data::Channel],
    m: usize,
    basis: &features::Basis,
) -> Result<DVector<f64>, IdentifyError> {
    Ok(features_of(
        &channel_series(windows, stamps, channels)?,
        m,
        basis,
    ))
}

/// The stamps (after `skip`) of the measured windows, the basis over them, and the nominal
/// model's features; then one model run per in-phase parameter.
pub fn sensitivity(
    cfg: &GearboxConfig,
    tables: &Tables,
    measured: &data::Measured,
    options: &IdentifyOptions,
) -> Result<Sensitivity, IdentifyError> {
    sensitivity_paced(cfg, tables, measured, options, 1.0)
}

/// [`sensitivity`], each worker using at most `duty` of a core (in (0, 1]: after each model
/// run it sleeps for the run's time × (1/duty − 1)), so that a background computation beside
/// the twin (the live estimator's) stays within a CPU budget.
pub fn sensitivity_paced(
    cfg: &GearboxConfig,
    tables: &Tables,
    measured: &data::Measured,
    options: &IdentifyOptions,
    duty: f64,
) -> Result<Sensitivity, IdentifyError> {
    options.validate()?;
    let duty = duty.clamp(0.01, 1.0);
    let paced = |started: std::time::Instant| {
        if duty < 1.0 {
            std::thread::sleep(started.elapsed().mul_f64(1.0 / duty - 1.0));
        }
    };
    let set = GearSet::new(cfg).map_err(|e| IdentifyError::Input(e.to_string()))?;
    let planets = set.planets.len();
    let params = parameters_of(cfg, planets, options.calibrate);
    let ops = measured.operating_points.clone();
    let started = std::time::Instant::now();
    let nominal_windows = predict(cfg, tables, &ops, &ManufacturingErrors::default(), 1.0)?;
    paced(started);
    let model_stamps: std::collections::HashSet<i64> = nominal_windows
        .iter()
        .map(|w| w.header.stamp.to_nanos())
        .collect();
    let t0 = ops.first().map_or(0, |o| o.1.header.stamp.to_nanos());
    let t0 = if t0 == 0 {
        ops.first().map_or(0, |o| o.0 as i64)
    } else {
        t0
    };
    let skip_until = t0 + (options.skip * 1e9) as i64;
    let used: Vec<&BearingLoads> = measured
        .windows
        .iter()
        .filter(|w| w.header.stamp.to_nanos() >= skip_until)
        .filter(|w| model_stamps.contains(&w.header.stamp.to_nanos()))
        .collect();
    let stamps: Vec<i64> = used.iter().map(|w| w.header.stamp.to_nanos()).collect();
    let duration = used
        .first()
        .map_or(0.01, |w| w.window.duration.to_nanos() as f64 * 1e-9);
    let (cps, ppr) = ratios(&set);
    let speeds: Vec<(i64, f64)> = ops
        .iter()
        .map(|(t, o)| {
            let s = o.header.stamp.to_nanos();
            (if s == 0 { *t as i64 } else { s }, o.input_speed)
        })
        .collect();
    let centres: Vec<i64> = stamps
        .iter()
        .map(|s| s + (duration * 0.5e9) as i64)
        .collect();
    let angles = features::angles(&speeds, &centres, cps, ppr);
    let span = stamps.len() as f64 * duration;
    let mean_speed = speeds.iter().map(|s| s.1).sum::<f64>() / speeds.len().max(1) as f64;
    let rates = [
        mean_speed * cps,
        mean_speed * (1.0 - cps),
        mean_speed * (1.0 - cps) * ppr,
    ];
    let basis = features::Basis::new(&angles, rates, span, 1.0 / duration);
    let m = basis.len();
    if stamps.len() < 2 * m + 10 {
        return Err(IdentifyError::Input(format!(
            "{} measured windows after the first {} s (and on the twin's window grid): identify needs at least {} ({:.2} s of steady measured loads at this window rate) to fit {} features per channel",
            stamps.len(),
            options.skip,
            2 * m + 10,
            (2 * m + 10) as f64 * duration,
            m
        )));
    }
    let channels = measured.channels.clone();
    let nominal_series = channel_series(&nominal_windows, &stamps, &channels)?;
    let nominal = features_of(&nominal_series, m, &basis);
    // One run per in-phase parameter, spread over the threads.
    let runs: Vec<usize> = (0..params.len())
        .filter(|&j| !params[j].quadrature)
        .collect();
    let (zs, zr) = (set.sun.teeth, set.ring.teeth);
    let column = |&j: &usize| -> Result<DVector<f64>, IdentifyError> {
        let started = std::time::Instant::now();
        let p = params[j];
        let mut values = vec![0.0; params.len()];
        values[j] = p.step();
        let e = error_set(&params, &values, planets, zs, zr);
        let c = calibrated(cfg, &params, &values);
        let w = predict(&c, tables, &ops, &e, torque_factor(&params, &values))?;
        let z = series(&w, &stamps, &channels, m, &basis)?;
        paced(started);
        Ok((z - &nominal) / p.step())
    };
    let mut columns: Vec<Option<DVector<f64>>> = vec![None; params.len()];
    for (&j, c) in runs.iter().zip(par_map(options.threads, &runs, &column)) {
        columns[j] = Some(c?);
    }
    // Quadratures: the in-phase column with its gear's harmonics advanced by 90°, channel by
    // channel (sun: the sun's angle relative to the carrier; planets: their own angle).
    for j in 0..params.len() {
        let p = params[j];
        if !p.quadrature {
            continue;
        }
        let base = params
            .iter()
            .position(|q| q.kind == p.kind && q.planet == p.planet && !q.quadrature)
            .expect("every quadrature has its in-phase parameter");
        let which = if p.kind == Kind::SunRunout { 1 } else { 2 };
        let src = columns[base].clone().unwrap_or_else(|| DVector::zeros(0));
        let mut col = DVector::zeros(src.len());
        for c in 0..channels.len() {
            let z = src.rows(c * m, m).into_owned();
            col.rows_mut(c * m, m).copy_from(&basis.shifted(
                &z,
                which,
                std::f64::consts::FRAC_PI_2,
            ));
        }
        columns[j] = Some(col);
    }
    let n = channels.len() * m;
    let mut jacobian = DMatrix::zeros(n, params.len());
    for (j, c) in columns.into_iter().enumerate() {
        if let Some(c) = c {
            jacobian.set_column(j, &c);
        }
    }
    Ok(Sensitivity {
        params,
        basis,
        channels,
        stamps,
        ops,
        nominal,
        nominal_series,
        jacobian,
        runs: runs.len() + 1,
    })
}

impl Sensitivity {
    /// Whether this sensitivity was made from the same inputs, windows and channels as
    /// `measured` needs (so it can be reused for another bag of the same run).
    pub fn fits(&self, measured: &data::Measured, options: &IdentifyOptions) -> bool {
        let t0 = self.ops.first().map_or(0, |o| o.1.header.stamp.to_nanos());
        let skip_until = t0 + (options.skip * 1e9) as i64;
        let stamps: Vec<i64> = measured
            .windows
            .iter()
            .map(|w| w.header.stamp.to_nanos())
            .filter(|&s| s >= skip_until)
            .filter(|s| self.stamps.binary_search(s).is_ok())
            .collect();
        self.ops == measured.operating_points
            && stamps == self.stamps
            && self.channels == measured.channels
    }

    /// This sensitivity for a measurement of the same inputs and windows that has some of its
    /// channels (e.g. the planets' of a bag that measured every bearing): its rows of those
    /// channels, without a model run. None when the inputs, the windows or a channel differ.
    pub fn restricted(&self, measured: &data::Measured, options: &IdentifyOptions) -> Option<Self> {
        let all = data::Measured {
            channels: self.channels.clone(),
            ..measured.clone()
        };
        if !self.fits(&all, options) {
            return None;
        }
        let m = self.basis.len();
        let kept: Vec<usize> = measured
            .channels
            .iter()
            .map(|ch| self.channels.iter().position(|c| c == ch))
            .collect::<Option<Vec<usize>>>()?;
        let rows: Vec<usize> = kept.iter().flat_map(|&c| c * m..(c + 1) * m).collect();
        Some(Sensitivity {
            channels: measured.channels.clone(),
            nominal_series: kept
                .iter()
                .map(|&c| self.nominal_series[c].clone())
                .collect(),
            nominal: self.nominal.select_rows(&rows),
            jacobian: self.jacobian.select_rows(&rows),
            ..self.clone()
        })
    }

    /// The measured features of `measured`, each channel's noise floor σ [N] and its series.
    pub fn measured_features(
        &self,
        measured: &data::Measured,
    ) -> Result<(DVector<f64>, Vec<f64>, ChannelSeries), IdentifyError> {
        let y = channel_series(&measured.windows, &self.stamps, &self.channels)?;
        let z = features_of(&y, self.basis.len(), &self.basis);
        let sigmas = y.iter().map(|y| self.basis.residual_sigma(y)).collect();
        Ok((z, sigmas, y))
    }
}

/// The whitening weights of the features `z_meas` (channel-major, `m` per channel): each
/// feature over its standard deviation: the channel's noise floor `sigmas[c]` and, in
/// quadrature, the model's own error: a fraction of the feature's nominal value and a fraction
/// of its measured change from nominal (never zero: a noise-free series still has round-off
/// and mesh leakage). Shared by `identify` and the live estimator.
pub fn weights(
    z_meas: &DVector<f64>,
    nominal: &DVector<f64>,
    sigmas: &[f64],
    m: usize,
    options: &IdentifyOptions,
) -> Vec<f64> {
    (0..z_meas.len())
        .map(|i| {
            let c = i / m;
            let floor = 1e-9 * z_meas.rows(c * m, m).amax().max(1.0);
            let model = options.model_error * nominal[i].abs()
                + options.response_error * (z_meas[i] - nominal[i]).abs();
            1.0 / sigmas[c].hypot(model).max(floor)
        })
        .collect()
}
