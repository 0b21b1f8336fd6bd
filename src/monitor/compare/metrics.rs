//! What a comparison computes per bearing: the result types ([`Comparison`], [`Metrics`],
//! [`Lag`], ...), the raw statistics of the aligned samples and the lag by cross-correlation.

use super::{Bearing, CompareOptions, TimeRange};
use crate::signal::pearson;
use serde::Serialize;

/// Whether a bearing could be compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BearingStatus {
    /// Metrics computed.
    Measured,
    /// Every aligned measured value is NaN: the sensor does not give it. Not an error.
    NotMeasured,
    /// Some values, fewer than `min_samples`: no metrics, not judged.
    TooFewSamples,
}

/// What normalised an RMSE.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalizer {
    /// The bearing's own mean measured value (planet bearings, load sharing).
    OwnMeanMeasured,
    /// The mean of the measured planets' mean loads (sun and carrier).
    MeanMeasuredPlanetLoad,
    /// The mean predicted planet load of the aligned windows (sun and carrier when no planet
    /// is measured).
    MeanPredictedPlanetLoad,
    /// `CompareOptions::reference_load`.
    ReferenceLoad,
}

/// The largest absolute error of a bearing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeakError {
    /// measured − predicted at the peak, signed [N or -].
    pub value: f64,
    /// Its measured stamp, s after [`Comparison::start_ns`].
    pub time: f64,
    /// Its measured stamp, ns since the epoch.
    pub stamp_ns: i64,
}

/// The time lag of measured behind predicted, from the maximum of their cross-correlation.
///
/// Sign: **positive = measured lags predicted**, i.e. measured(t) ≈ predicted(t − lag).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Lag {
    /// [s].
    pub seconds: f64,
    /// The same in windows (the resolution of the series; sub-window by parabolic
    /// interpolation of the three correlations around the maximum).
    pub windows: f64,
    /// Pearson correlation at the best integer shift [-].
    pub correlation: f64,
    /// The maximum is at the end of the searched range (`max_lag`): the true lag may be
    /// larger, and it is not interpolated.
    pub at_search_limit: bool,
}

/// The metrics of one measured bearing over its aligned samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// Mean predicted value over the aligned samples [N or -].
    pub mean_predicted: f64,
    /// Mean measured value [N or -].
    pub mean_measured: f64,
    /// Mean of measured − predicted (bias) [N or -].
    pub mean_error: f64,
    /// Root mean square of measured − predicted [N or -].
    pub rmse: f64,
    /// What `normalized_rmse` divides by [N or -]; forces are floored at 1 N as in
    /// `twin::residuals`.
    pub normalizer: f64,
    pub normalized_by: Normalizer,
    /// `rmse / normalizer` [-].
    pub normalized_rmse: f64,
    pub peak_error: PeakError,
    /// Pearson correlation of measured with predicted [-]; `None` when either is constant
    /// (the correlation is undefined, e.g. a steady load).
    pub correlation: Option<f64>,
    /// `None` when the correlation is undefined at every shift or the span is too short.
    pub lag: Option<Lag>,
}

/// One bearing of a [`Comparison`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BearingComparison {
    /// Stable id (`sun`, `planet_1`, `load_sharing_1`, …).
    #[serde(rename = "id")]
    pub bearing: Bearing,
    pub name: String,
    pub unit: &'static str,
    pub status: BearingStatus,
    /// Aligned samples where both the measured and the predicted value are finite.
    pub samples: usize,
    /// `Some` exactly when `status` is `measured`.
    pub metrics: Option<Metrics>,
}

/// The series behind the plots, times in s after [`Comparison::start_ns`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Traces {
    /// Centres of the kept predicted windows from the first to the last aligned one.
    pub predicted_time: Vec<f64>,
    /// Stamps of the aligned measurements.
    pub measured_time: Vec<f64>,
    /// Per bearing, in [`Comparison::bearings`] order.
    pub bearings: Vec<Trace>,
}

/// One bearing's plotted values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// At [`Traces::predicted_time`].
    pub predicted: Vec<f64>,
    /// At [`Traces::measured_time`] (NaN where not measured).
    pub measured: Vec<f64>,
    /// measured − predicted of its window, at [`Traces::measured_time`].
    pub residual: Vec<f64>,
}

/// The result of [`compare`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Start of the earliest predicted window, ns since the epoch: times are after it.
    pub start_ns: i64,
    /// From the earliest window start to the latest window end.
    pub predicted_range: TimeRange,
    /// First and last measured stamp.
    pub measured_range: TimeRange,
    /// Median length of the compared predicted windows [s]: the lag's resolution before
    /// interpolation.
    pub window: f64,
    pub planets: usize,
    pub predicted_windows: usize,
    /// Predicted windows left out for their flags.
    pub excluded_windows: usize,
    pub measured_samples: usize,
    /// Measured messages inside a kept predicted window.
    pub aligned_samples: usize,
    /// Measured messages inside a window left out for its flags.
    pub excluded_samples: usize,
    /// Measured messages outside every predicted window (before, after, or in a gap).
    pub unmatched_samples: usize,
    pub options: CompareOptions,
    pub bearings: Vec<BearingComparison>,
    #[serde(skip)]
    pub traces: Traces,
}

impl Comparison {
    /// The entry of `bearing`, if the set has it.
    pub fn bearing(&self, bearing: Bearing) -> Option<&BearingComparison> {
        self.bearings.iter().find(|b| b.bearing == bearing)
    }
}

/// Mean, RMSE, peak and correlation of (stamp, predicted, measured) samples, all finite.
pub(super) struct Raw {
    pub(super) mean_predicted: f64,
    pub(super) mean_measured: f64,
    pub(super) mean_error: f64,
    pub(super) rmse: f64,
    pub(super) peak: (f64, i64),
    pub(super) correlation: Option<f64>,
}

pub(super) fn raw_stats(samples: &[(i64, f64, f64)]) -> Raw {
    let n = samples.len() as f64;
    let (mut sp, mut sm, mut se, mut se2) = (0.0, 0.0, 0.0, 0.0);
    let mut peak = (0.0f64, samples.first().map_or(0, |s| s.0));
    for &(t, p, m) in samples {
        let e = m - p;
        sp += p;
        sm += m;
        se += e;
        se2 += e * e;
        if e.abs() > peak.0.abs() {
            peak = (e, t);
        }
    }
    Raw {
        mean_predicted: sp / n,
        mean_measured: sm / n,
        mean_error: se / n,
        rmse: (se2 / n).sqrt(),
        peak,
        correlation: pearson(samples.iter().map(|s| (s.1, s.2))),
    }
}

/// The lag of `measured` behind `predicted`, both sampled on one uniform grid (NaN where
/// missing), in grid steps: the shift s in `-max_shift..=max_shift` maximising the Pearson
/// correlation of `predicted[k]` with `measured[k + s]` over the pairs both have (at least
/// `min_pairs`; `max_shift` is cut to half the grid), refined by the vertex of the parabola
/// through the correlations at s − 1, s and s + 1. Positive: measured lags predicted. Returns (shift, correlation at the best
/// integer shift, at the limit of the range), or `None` if no shift has a defined correlation.
pub fn lag_by_cross_correlation(
    predicted: &[f64],
    measured: &[f64],
    max_shift: usize,
    min_pairs: usize,
) -> Option<(f64, f64, bool)> {
    let len = predicted.len().min(measured.len()) as isize;
    // At most half the span each way, so that every shift compares at least half the series.
    let max_shift = max_shift.min((len.max(1) as usize - 1) / 2) as isize;
    let corr = |s: isize| {
        let lo = 0.max(-s);
        let hi = len.min(len - s);
        let pairs = (lo..hi)
            .map(move |k| (predicted[k as usize], measured[(k + s) as usize]))
            .filter(|(p, m)| p.is_finite() && m.is_finite());
        if pairs.clone().count() < min_pairs {
            return None;
        }
        pearson(pairs)
    };
    let r: Vec<Option<f64>> = (-max_shift..=max_shift).map(corr).collect();
    let centre = max_shift as usize;
    let (best, r0) = r
        .iter()
        .enumerate()
        .filter_map(|(i, v)| v.map(|v| (i, v)))
        // Of equal maxima, the smallest |shift|.
        .fold(None, |acc: Option<(usize, f64)>, (i, v)| match acc {
            Some((j, a)) if a > v || (a == v && j.abs_diff(centre) <= i.abs_diff(centre)) => acc,
            _ => Some((i, v)),
        })?;
    let shift = best as isize - max_shift;
    let at_limit = shift.unsigned_abs() == max_shift as usize;
    let neighbours = (best > 0 && best + 1 < r.len())
        .then(|| r[best - 1].zip(r[best + 1]))
        .flatten();
    let delta = match neighbours {
        Some((rm, rp)) if !at_limit => {
            let curvature = rm - 2.0 * r0 + rp;
            if curvature < 0.0 {
                (0.5 * (rm - rp) / curvature).clamp(-0.5, 0.5)
            } else {
                0.0
            }
        }
        _ => 0.0,
    };
    Some((shift as f64 + delta, r0, at_limit))
}
