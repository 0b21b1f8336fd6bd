//! Predicted-vs-measured bearing loads (issue 8, DESIGN.md §5): align the twin's predicted
//! `BearingLoads` windows with measured `BearingLoads`, compute per bearing RMSE, normalised
//! RMSE, peak error, correlation and time lag, judge them against [`CompareThresholds`], and
//! write `report.md`, `report.json` and overlay plots.
//!
//! Layers (docs/compare.md):
//! - [`compare`] and [`judge`] are pure: series in, numbers and a verdict out, no I/O.
//! - [`run_compare`] is what `gearbox-twin compare` and `replay` call: it runs both and writes
//!   the outputs into a directory ([`report`]).
//! - [`cli`] reads the bags, finds the topics and maps the outcome to exit codes.
//!
//! Alignment: a measured message belongs to the predicted window whose span `[stamp, stamp +
//! duration)` contains its `header.stamp` — the rule of the live residuals
//! ([`crate::twin::residuals::window_contains`]), so an offline comparison and the node's
//! residuals pair the same samples. Several measurements may fall into one window (a faster
//! sensor); each is one aligned sample against that window's prediction.

pub mod report;

use crate::msgs::{BearingLoads, PublishWindow};
use crate::plot::PlotError;
use crate::signal::pearson;
use crate::twin::residuals::{window_contains, window_span};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;
use std::path::{Path, PathBuf};

/// Exit code of a comparison within every threshold.
pub const EXIT_PASS: u8 = 0;
/// Exit code when the comparison could not be made: unreadable bag, missing, ambiguous or
/// wrong-typed topic, different planet counts, no overlap in time, too few aligned samples,
/// outputs not writable.
pub const EXIT_INPUT: u8 = 1;
/// Exit code of a usage error: bad flags or flag values (clap's own code), an invalid
/// thresholds file.
pub const EXIT_USAGE: u8 = 2;
/// Exit code when at least one threshold is breached (the reports are written).
pub const EXIT_BREACH: u8 = 3;
/// Exit code when no threshold could be checked at all (every bearing not measured, too few
/// finite samples, e.g. all-NaN predictions): a gate that judged nothing must not pass
/// (issue 20, item 9). The reports are written; `--allow-nothing-judged` makes it exit 0.
pub const EXIT_NOTHING_JUDGED: u8 = 4;

/// Which of the two series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SeriesKind {
    Predicted,
    Measured,
}

impl fmt::Display for SeriesKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SeriesKind::Predicted => "predicted",
            SeriesKind::Measured => "measured",
        })
    }
}

/// A span of ROS time, ns since the epoch (both ends as given: windows end exclusive, measured
/// stamps are the first and last stamp).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct TimeRange {
    pub start_ns: i64,
    pub end_ns: i64,
}

/// `sec.nanosec` of a stamp in ns.
fn stamp_text(ns: i64) -> String {
    format!(
        "{}.{:09}",
        ns.div_euclid(1_000_000_000),
        ns.rem_euclid(1_000_000_000)
    )
}

impl fmt::Display for TimeRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{} s, {} s] ({:.3} s long)",
            stamp_text(self.start_ns),
            stamp_text(self.end_ns),
            (self.end_ns - self.start_ns) as f64 * 1e-9
        )
    }
}

/// Why two series could not be compared or the outputs not written. Every variant names the
/// series, message, field or file and the valid range.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("the {series} series has no message: nothing to compare")]
    Empty { series: SeriesKind },
    #[error(
        "measured message #{index} (stamp {stamp} s): field `{field}` has {found} entries, but the predicted windows have {expected} planets: the planet counts differ (a sensor that cannot give a planet publishes NaN for it; `load_sharing` may also be empty)",
        stamp = stamp_text(*.stamp_ns)
    )]
    PlanetCount {
        index: usize,
        stamp_ns: i64,
        field: &'static str,
        found: usize,
        expected: usize,
    },
    #[error(
        "predicted message #{index} (stamp {stamp} s): field `{field}` has {found} entries, but predicted message #0 has {expected} planets: a predicted series keeps one planet count",
        stamp = stamp_text(*.stamp_ns)
    )]
    PredictedPlanets {
        index: usize,
        stamp_ns: i64,
        field: &'static str,
        found: usize,
        expected: usize,
    },
    #[error(
        "predicted message #{index} (stamp {stamp} s): field `window.duration` = {duration_ns} ns: valid is > 0 (a window covers [stamp, stamp + duration))",
        stamp = stamp_text(*.stamp_ns)
    )]
    WindowDuration {
        index: usize,
        stamp_ns: i64,
        duration_ns: i64,
    },
    #[error(
        "the series do not overlap in time: the predicted windows cover {predicted}, the measured stamps {measured}"
    )]
    NoOverlap {
        predicted: TimeRange,
        measured: TimeRange,
    },
    #[error(
        "only {aligned} measured messages fall inside a kept predicted window; at least {required} are needed (min_samples): of {measured} measured, {unmatched} are outside every predicted window and {excluded} inside windows left out for their flags (exclude_flags = {exclude_flags:#x})"
    )]
    TooFewSamples {
        aligned: usize,
        required: usize,
        measured: usize,
        unmatched: usize,
        excluded: usize,
        exclude_flags: u32,
    },
    #[error("`{field}` = {value}: valid range is {valid}")]
    Setting {
        field: &'static str,
        value: String,
        valid: &'static str,
    },
    #[error("cannot write {path}: {source}", path = .path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot draw {figure}: {source}")]
    Plot {
        figure: &'static str,
        source: PlotError,
    },
}

impl CompareError {
    /// The `gearbox-twin compare` exit code of this error: [`EXIT_USAGE`] for a setting out of
    /// range, else [`EXIT_INPUT`].
    pub fn exit_code(&self) -> u8 {
        match self {
            CompareError::Setting { .. } => EXIT_USAGE,
            _ => EXIT_INPUT,
        }
    }
}

/// How the metrics are computed (not the pass / fail limits, see [`CompareThresholds`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CompareOptions {
    /// Largest |lag| the cross-correlation searches [s], finite and > 0 (default 0.1 s: ten
    /// 10 ms windows each way). Also limited to half the compared span.
    pub max_lag: f64,
    /// Fewest aligned samples for a comparison at all, and per bearing for its metrics (also
    /// per shift of the lag search), ≥ 3 (default 10).
    pub min_samples: usize,
    /// Load that normalises the sun and carrier RMSE [N], finite and ≥ 0; 0 (default) uses
    /// the mean measured planet bearing load (the mean predicted one when no planet is
    /// measured). As in `twin::residuals`: the sun and carrier loads of a balanced set are
    /// near zero, so their own mean would turn noise into huge relative errors.
    pub reference_load: f64,
    /// Predicted windows with any of these `PublishWindow` flag bits are left out, with the
    /// measurements inside them (default `FLAG_SETTLING | FLAG_QUARANTINED`: the start-up
    /// transient and non-finite steps are not the model's prediction of the plant).
    pub exclude_flags: u32,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            max_lag: 0.1,
            min_samples: 10,
            reference_load: 0.0,
            exclude_flags: PublishWindow::FLAG_SETTLING | PublishWindow::FLAG_QUARANTINED,
        }
    }
}

/// Largest `--lag-range` [s] (see [`CompareOptions::validate`]).
pub const MAX_LAG_RANGE: f64 = 60.0;
/// Largest `--min-samples` [-].
pub const MAX_MIN_SAMPLES: usize = 10_000_000;

impl CompareOptions {
    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<(), CompareError> {
        // At most 60 s: the search is cut at half the compared span anyway, and a sensor
        // lagging a minute is a clock fault, not a lag to measure.
        if !(self.max_lag.is_finite() && self.max_lag > 0.0 && self.max_lag <= MAX_LAG_RANGE) {
            return Err(CompareError::Setting {
                field: "max_lag",
                value: format!("{} s", self.max_lag),
                valid: "finite and > 0 s, ≤ 60 s",
            });
        }
        // At most 1e7: ~3 hours of 1 kHz samples, more than any bag this reads in memory.
        if !(3..=MAX_MIN_SAMPLES).contains(&self.min_samples) {
            return Err(CompareError::Setting {
                field: "min_samples",
                value: self.min_samples.to_string(),
                valid: "≥ 3, ≤ 10000000",
            });
        }
        if !(self.reference_load.is_finite() && self.reference_load >= 0.0) {
            return Err(CompareError::Setting {
                field: "reference_load",
                value: format!("{} N", self.reference_load),
                valid: "finite and ≥ 0 N (0: the mean planet load)",
            });
        }
        Ok(())
    }
}

/// One compared quantity. Planets are numbered from 1, as in the messages' documentation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bearing {
    Sun,
    Carrier,
    /// The planet bearing of planet `n` (1-based).
    Planet(usize),
    /// Load sharing of planet `n` (1-based), dimensionless.
    LoadSharing(usize),
}

impl Bearing {
    /// Stable identifier (report.json): `sun`, `carrier`, `planet_1`, `load_sharing_1`.
    pub fn id(self) -> String {
        match self {
            Bearing::Sun => "sun".into(),
            Bearing::Carrier => "carrier".into(),
            Bearing::Planet(n) => format!("planet_{n}"),
            Bearing::LoadSharing(n) => format!("load_sharing_{n}"),
        }
    }

    /// Human name: `sun bearing`, `planet 1 bearing`, `planet 1 load sharing`.
    pub fn name(self) -> String {
        match self {
            Bearing::Sun => "sun bearing".into(),
            Bearing::Carrier => "carrier bearing".into(),
            Bearing::Planet(n) => format!("planet {n} bearing"),
            Bearing::LoadSharing(n) => format!("planet {n} load sharing"),
        }
    }

    /// SI unit of its values: `N`, or `-` for load sharing.
    pub fn unit(self) -> &'static str {
        match self {
            Bearing::LoadSharing(_) => "-",
            _ => "N",
        }
    }

    /// Its value in one message: `mean_magnitude` of the bearing, or `load_sharing[n - 1]`.
    /// A message without that load sharing (an empty or NaN measured `load_sharing`, as from a
    /// sensor of bearing loads) gives the one its planet magnitudes imply,
    /// [`load_sharing_from_magnitudes`]; NaN when it has neither.
    pub fn value(self, m: &BearingLoads) -> f64 {
        match self {
            Bearing::Sun => m.sun.mean_magnitude,
            Bearing::Carrier => m.carrier.mean_magnitude,
            Bearing::Planet(n) => m
                .planets
                .get(n.wrapping_sub(1))
                .map_or(f64::NAN, |p| p.mean_magnitude),
            Bearing::LoadSharing(n) => match m.load_sharing.get(n.wrapping_sub(1)) {
                Some(&v) if !v.is_nan() => v,
                _ => load_sharing_from_magnitudes(m, n),
            },
        }
    }

    /// Sun, carrier, planets 1..=N, load sharing 1..=N: the report's order.
    pub fn all(planets: usize) -> Vec<Bearing> {
        let mut v = vec![Bearing::Sun, Bearing::Carrier];
        v.extend((1..=planets).map(Bearing::Planet));
        v.extend((1..=planets).map(Bearing::LoadSharing));
        v
    }
}

/// The load sharing of planet `n` (1-based) implied by the window's measured planet
/// magnitudes: paper eq. 5, LS_n = |F_n| / sum_j |F_j|, with the window means `mean_magnitude`
/// for |F|. NaN unless every planet's magnitude is finite and their sum positive (a sensor
/// that misses one planet cannot give any share). The prediction's `load_sharing` is the window
/// mean of the per-step ratio, so the two differ at second order in the window's load
/// fluctuation (the covariance of |F_n| and the total over their means), far below the
/// residuals a planet error causes (about 1% per 25 µm, DESIGN.md §3).
pub fn load_sharing_from_magnitudes(m: &BearingLoads, n: usize) -> f64 {
    let total: f64 = m.planets.iter().map(|p| p.mean_magnitude).sum();
    match m.planets.get(n.wrapping_sub(1)) {
        Some(p) if total.is_finite() && total > 0.0 && p.mean_magnitude >= 0.0 => {
            p.mean_magnitude / total
        }
        _ => f64::NAN,
    }
}

impl Serialize for Bearing {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.id())
    }
}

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
struct Raw {
    mean_predicted: f64,
    mean_measured: f64,
    mean_error: f64,
    rmse: f64,
    peak: (f64, i64),
    correlation: Option<f64>,
}

fn raw_stats(samples: &[(i64, f64, f64)]) -> Raw {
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

/// Aligns `measured` with `predicted` (each message by its `header.stamp`; any order) and
/// computes the metrics of every bearing. Pure.
///
/// Errors: an empty series, a predicted window of length ≤ 0, planet counts that differ
/// (naming the field and the counts), no overlap in time (with both ranges), fewer than
/// `min_samples` aligned measurements.
pub fn compare(
    predicted: &[BearingLoads],
    measured: &[BearingLoads],
    options: &CompareOptions,
) -> Result<Comparison, CompareError> {
    options.validate()?;
    let first = predicted.first().ok_or(CompareError::Empty {
        series: SeriesKind::Predicted,
    })?;
    if measured.is_empty() {
        return Err(CompareError::Empty {
            series: SeriesKind::Measured,
        });
    }
    let planets = first.planets.len();
    for (index, p) in predicted.iter().enumerate() {
        let stamp_ns = p.header.stamp.to_nanos();
        let duration_ns = p.window.duration.to_nanos();
        if duration_ns <= 0 {
            return Err(CompareError::WindowDuration {
                index,
                stamp_ns,
                duration_ns,
            });
        }
        for (field, found) in [
            ("planets", p.planets.len()),
            ("load_sharing", p.load_sharing.len()),
        ] {
            if found != planets {
                return Err(CompareError::PredictedPlanets {
                    index,
                    stamp_ns,
                    field,
                    found,
                    expected: planets,
                });
            }
        }
    }
    for (index, m) in measured.iter().enumerate() {
        let stamp_ns = m.header.stamp.to_nanos();
        let planet_count_error = |field, found| CompareError::PlanetCount {
            index,
            stamp_ns,
            field,
            found,
            expected: planets,
        };
        if m.planets.len() != planets {
            return Err(planet_count_error("planets", m.planets.len()));
        }
        if !m.load_sharing.is_empty() && m.load_sharing.len() != planets {
            return Err(planet_count_error("load_sharing", m.load_sharing.len()));
        }
    }

    // Predicted windows in time order.
    let mut order: Vec<usize> = (0..predicted.len()).collect();
    order.sort_by_key(|&w| window_span(&predicted[w]).0);
    let starts: Vec<i64> = order
        .iter()
        .map(|&w| window_span(&predicted[w]).0)
        .collect();
    let start_ns = starts[0];
    let predicted_range = TimeRange {
        start_ns,
        end_ns: predicted
            .iter()
            .map(|p| window_span(p).1)
            .max()
            .unwrap_or(start_ns),
    };
    let stamps: Vec<i64> = measured.iter().map(|m| m.header.stamp.to_nanos()).collect();
    let measured_range = TimeRange {
        start_ns: stamps.iter().copied().min().unwrap_or(0),
        end_ns: stamps.iter().copied().max().unwrap_or(0),
    };
    if measured_range.end_ns < predicted_range.start_ns
        || measured_range.start_ns >= predicted_range.end_ns
    {
        return Err(CompareError::NoOverlap {
            predicted: predicted_range,
            measured: measured_range,
        });
    }
    let kept = |w: usize| predicted[w].window.flags & options.exclude_flags == 0;
    let excluded_windows = (0..predicted.len()).filter(|&w| !kept(w)).count();

    // Alignment: the latest window starting at or before the stamp, if it contains it.
    let mut by_stamp: Vec<usize> = (0..measured.len()).collect();
    by_stamp.sort_by_key(|&i| stamps[i]);
    // (measured index, rank of its window in `order`)
    let mut pairs: Vec<(usize, usize)> = Vec::with_capacity(measured.len());
    let (mut unmatched, mut excluded) = (0usize, 0usize);
    for &i in &by_stamp {
        let t = stamps[i];
        let rank = starts.partition_point(|&s| s <= t);
        match rank.checked_sub(1) {
            Some(r) if window_contains(&predicted[order[r]], t) => {
                if kept(order[r]) {
                    pairs.push((i, r));
                } else {
                    excluded += 1;
                }
            }
            _ => unmatched += 1,
        }
    }
    if pairs.len() < options.min_samples {
        return Err(CompareError::TooFewSamples {
            aligned: pairs.len(),
            required: options.min_samples,
            measured: measured.len(),
            unmatched,
            excluded,
            exclude_flags: options.exclude_flags,
        });
    }

    // The compared span: kept windows from the first to the last aligned one.
    let (lo, hi) = pairs
        .iter()
        .fold((usize::MAX, 0), |(a, b), &(_, r)| (a.min(r), b.max(r)));
    let span: Vec<usize> = (lo..=hi).filter(|&r| kept(order[r])).collect();
    let mut durations: Vec<i64> = span
        .iter()
        .map(|&r| predicted[order[r]].window.duration.to_nanos())
        .collect();
    durations.sort_unstable();
    let step_ns = durations[durations.len() / 2];
    let window = step_ns as f64 * 1e-9;
    let secs = |ns: i64| (ns - start_ns) as f64 * 1e-9;
    // Grid cell of a window on the uniform grid of step `step_ns` from the first aligned one.
    let cell = |r: usize| ((starts[r] - starts[lo]) as f64 / step_ns as f64).round() as usize;
    let cells = cell(hi) + 1;
    let max_shift = (options.max_lag / window + 1e-9).floor() as usize;

    let mut traces = Traces {
        predicted_time: span
            .iter()
            .map(|&r| secs(starts[r]) + 0.5 * predicted[order[r]].window.duration.as_secs_f64())
            .collect(),
        measured_time: pairs.iter().map(|&(i, _)| secs(stamps[i])).collect(),
        bearings: Vec::new(),
    };
    let bearings = Bearing::all(planets);
    let mut raws: Vec<(BearingStatus, usize, Option<Raw>, Option<Lag>)> = Vec::new();
    for &b in &bearings {
        let trace = Trace {
            predicted: span
                .iter()
                .map(|&r| b.value(&predicted[order[r]]))
                .collect(),
            measured: pairs.iter().map(|&(i, _)| b.value(&measured[i])).collect(),
            residual: pairs
                .iter()
                .map(|&(i, r)| b.value(&measured[i]) - b.value(&predicted[order[r]]))
                .collect(),
        };
        let samples: Vec<(i64, f64, f64)> = pairs
            .iter()
            .map(|&(i, r)| {
                (
                    stamps[i],
                    b.value(&predicted[order[r]]),
                    b.value(&measured[i]),
                )
            })
            .filter(|(_, p, m)| p.is_finite() && m.is_finite())
            .collect();
        let any_measured = trace.measured.iter().any(|m| m.is_finite());
        traces.bearings.push(trace);
        if !any_measured {
            raws.push((BearingStatus::NotMeasured, samples.len(), None, None));
            continue;
        }
        if samples.len() < options.min_samples {
            raws.push((BearingStatus::TooFewSamples, samples.len(), None, None));
            continue;
        }
        // The lag: both series on the window grid, a cell's measured value the mean of the
        // measurements in its window.
        let mut grid_p = vec![f64::NAN; cells];
        let mut grid_m = vec![(0.0, 0usize); cells];
        for &r in &span {
            grid_p[cell(r)] = b.value(&predicted[order[r]]);
        }
        for &(i, r) in &pairs {
            let (p, m) = (b.value(&predicted[order[r]]), b.value(&measured[i]));
            if p.is_finite() && m.is_finite() {
                let c = &mut grid_m[cell(r)];
                c.0 += m;
                c.1 += 1;
            }
        }
        let grid_m: Vec<f64> = grid_m
            .iter()
            .map(|&(s, n)| if n > 0 { s / n as f64 } else { f64::NAN })
            .collect();
        let lag = (max_shift > 0)
            .then(|| lag_by_cross_correlation(&grid_p, &grid_m, max_shift, options.min_samples))
            .flatten()
            .map(|(shift, correlation, at_search_limit)| Lag {
                seconds: shift * window,
                windows: shift,
                correlation,
                at_search_limit,
            });
        raws.push((
            BearingStatus::Measured,
            samples.len(),
            Some(raw_stats(&samples)),
            lag,
        ));
    }

    // Normalisers: planets and load sharing by their own mean measured value; sun and carrier
    // by a planet load (see `CompareOptions::reference_load`).
    let planet_means = |f: fn(&Raw) -> f64| {
        let v: Vec<f64> = bearings
            .iter()
            .zip(&raws)
            .filter(|(b, _)| matches!(b, Bearing::Planet(_)))
            .filter_map(|(_, (_, _, raw, _))| raw.as_ref().map(f))
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let mean_predicted_planet = || {
        let n = (pairs.len() * planets).max(1) as f64;
        pairs
            .iter()
            .flat_map(|&(_, r)| predicted[order[r]].planets.iter())
            .map(|p| p.mean_magnitude)
            .filter(|v| v.is_finite())
            .sum::<f64>()
            / n
    };
    let central = if options.reference_load > 0.0 {
        (options.reference_load, Normalizer::ReferenceLoad)
    } else if let Some(m) = planet_means(|r| r.mean_measured) {
        (m, Normalizer::MeanMeasuredPlanetLoad)
    } else {
        (mean_predicted_planet(), Normalizer::MeanPredictedPlanetLoad)
    };
    let entries = bearings
        .iter()
        .zip(raws)
        .map(|(&b, (status, samples, raw, lag))| {
            let metrics = raw.map(|raw| {
                let (value, normalized_by) = match b {
                    Bearing::Sun | Bearing::Carrier => central,
                    _ => (raw.mean_measured, Normalizer::OwnMeanMeasured),
                };
                // Forces floored at 1 N as in twin::residuals; load sharing at 1e-6.
                let floor = if b.unit() == "N" { 1.0 } else { 1e-6 };
                let normalizer = value.max(floor);
                Metrics {
                    mean_predicted: raw.mean_predicted,
                    mean_measured: raw.mean_measured,
                    mean_error: raw.mean_error,
                    rmse: raw.rmse,
                    normalizer,
                    normalized_by,
                    normalized_rmse: raw.rmse / normalizer,
                    peak_error: PeakError {
                        value: raw.peak.0,
                        time: secs(raw.peak.1),
                        stamp_ns: raw.peak.1,
                    },
                    correlation: raw.correlation,
                    lag,
                }
            });
            BearingComparison {
                bearing: b,
                name: b.name(),
                unit: b.unit(),
                status,
                samples,
                metrics,
            }
        })
        .collect();
    Ok(Comparison {
        start_ns,
        predicted_range,
        measured_range,
        window,
        planets,
        predicted_windows: predicted.len(),
        excluded_windows,
        measured_samples: measured.len(),
        aligned_samples: pairs.len(),
        excluded_samples: excluded,
        unmatched_samples: unmatched,
        options: *options,
        bearings: entries,
        traces,
    })
}

/// Pass / fail limits of a comparison. Dimensionless limits are bare numbers; in a
/// thresholds file `max_abs_lag` carries its unit (`"5 ms"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CompareThresholds {
    /// Largest RMSE of a planet bearing load over its mean measured load [-], finite and > 0
    /// (default 0.05).
    pub planet_nrmse: f64,
    /// Largest RMSE of the sun bearing load over the mean planet load [-], finite and > 0
    /// (default 0.05).
    pub sun_nrmse: f64,
    /// Largest RMSE of the carrier bearing load over the mean planet load [-], finite and > 0
    /// (default 0.05).
    pub carrier_nrmse: f64,
    /// Largest RMSE of a planet's load sharing [-] (absolute: an equal share is 1/N), finite
    /// and > 0 (default 0.02, the live residuals' alarm level).
    pub load_sharing_rmse: f64,
    /// Smallest Pearson correlation of the planet loads and load sharing [-], in [-1, 1]; not
    /// checked by default. Sun and carrier are exempt: their near-zero loads are noise.
    pub min_correlation: Option<f64>,
    /// Largest |lag| of the planet loads and load sharing [s], finite and > 0; not checked by
    /// default. Sun and carrier exempt as above.
    pub max_abs_lag: Option<f64>,
}

impl Default for CompareThresholds {
    fn default() -> Self {
        CompareThresholds {
            planet_nrmse: 0.05,
            sun_nrmse: 0.05,
            carrier_nrmse: 0.05,
            load_sharing_rmse: 0.02,
            min_correlation: None,
            max_abs_lag: None,
        }
    }
}

/// A thresholds YAML file: every field optional, the defaults (or flags) fill the rest.
///
/// ```yaml
/// planet_nrmse: 0.05
/// sun_nrmse: 0.05
/// carrier_nrmse: 0.05
/// load_sharing_rmse: 0.02
/// min_correlation: 0.9
/// max_abs_lag: 5 ms
/// ```
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdsFile {
    pub planet_nrmse: Option<f64>,
    pub sun_nrmse: Option<f64>,
    pub carrier_nrmse: Option<f64>,
    pub load_sharing_rmse: Option<f64>,
    pub min_correlation: Option<f64>,
    pub max_abs_lag: Option<crate::units::Time>,
}

impl ThresholdsFile {
    /// Parses YAML text; the error names the field.
    pub fn from_yaml_str(text: &str) -> Result<ThresholdsFile, String> {
        let de = serde_yaml_ng::Deserializer::from_str(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let (field, message) = crate::config::describe_path_error(&e);
            format!("field `{field}`: {message}")
        })
    }

    /// These values over `base`.
    pub fn apply(&self, base: CompareThresholds) -> CompareThresholds {
        CompareThresholds {
            planet_nrmse: self.planet_nrmse.unwrap_or(base.planet_nrmse),
            sun_nrmse: self.sun_nrmse.unwrap_or(base.sun_nrmse),
            carrier_nrmse: self.carrier_nrmse.unwrap_or(base.carrier_nrmse),
            load_sharing_rmse: self.load_sharing_rmse.unwrap_or(base.load_sharing_rmse),
            min_correlation: self.min_correlation.or(base.min_correlation),
            max_abs_lag: self.max_abs_lag.map(|t| t.si()).or(base.max_abs_lag),
        }
    }
}

impl CompareThresholds {
    /// Checks every limit against its valid range.
    pub fn validate(&self) -> Result<(), CompareError> {
        let positive = |field, v: f64, unit: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(CompareError::Setting {
                    field,
                    value: format!("{v}{unit}"),
                    valid: "finite and > 0",
                })
            }
        };
        positive("planet_nrmse", self.planet_nrmse, "")?;
        positive("sun_nrmse", self.sun_nrmse, "")?;
        positive("carrier_nrmse", self.carrier_nrmse, "")?;
        positive("load_sharing_rmse", self.load_sharing_rmse, "")?;
        if let Some(c) = self.min_correlation
            && !(-1.0..=1.0).contains(&c)
        {
            return Err(CompareError::Setting {
                field: "min_correlation",
                value: c.to_string(),
                valid: "-1 ≤ value ≤ 1",
            });
        }
        if let Some(l) = self.max_abs_lag {
            positive("max_abs_lag", l, " s")?;
        }
        Ok(())
    }
}

/// Which side of a limit is allowed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// The value must not exceed the limit.
    Max,
    /// The value must not fall below the limit.
    Min,
}

/// A breached threshold: which bearing and metric, its value and the limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Breach {
    /// Bearing id (`planet_1`, …).
    pub bearing: String,
    pub name: String,
    /// `normalized_rmse`, `rmse`, `correlation` or `abs_lag`.
    pub metric: &'static str,
    pub value: f64,
    pub limit: f64,
    pub kind: LimitKind,
    /// The threshold's field in [`CompareThresholds`].
    pub threshold: &'static str,
}

impl fmt::Display for Breach {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (op, word) = match self.kind {
            LimitKind::Max => (">", "max"),
            LimitKind::Min => ("<", "min"),
        };
        write!(
            f,
            "{}: {} = {:.6} {op} {word} {:.6} ({})",
            self.name, self.metric, self.value, self.limit, self.threshold
        )
    }
}

/// The outcome of [`judge`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// No threshold breached and at least one checked (`judged > 0`).
    pub passed: bool,
    /// How many threshold checks were made (metric against limit, over all bearings). Zero
    /// means the comparison judged nothing: not a pass ([`EXIT_NOTHING_JUDGED`]).
    pub judged: u64,
    pub breaches: Vec<Breach>,
    /// Checks that could not be made (a bearing with too few samples, an undefined
    /// correlation or lag under a limit); they do not fail the verdict.
    pub not_judged: Vec<String>,
}

/// Checks a comparison against the thresholds. Bearings that are not measured are skipped.
pub fn judge(c: &Comparison, t: &CompareThresholds) -> Verdict {
    let mut breaches = Vec::new();
    let mut not_judged = Vec::new();
    let mut judged = 0u64;
    for b in &c.bearings {
        let Some(m) = &b.metrics else {
            if b.status == BearingStatus::TooFewSamples {
                not_judged.push(format!(
                    "{}: {} aligned samples, fewer than min_samples = {}",
                    b.name, b.samples, c.options.min_samples
                ));
            }
            continue;
        };
        let mut check = |metric, value: f64, limit: f64, kind, threshold| {
            judged += 1;
            let bad = match kind {
                LimitKind::Max => value > limit,
                LimitKind::Min => value < limit,
            };
            if bad {
                breaches.push(Breach {
                    bearing: b.bearing.id(),
                    name: b.name.clone(),
                    metric,
                    value,
                    limit,
                    kind,
                    threshold,
                });
            }
        };
        let planet_like = match b.bearing {
            Bearing::Sun => {
                check(
                    "normalized_rmse",
                    m.normalized_rmse,
                    t.sun_nrmse,
                    LimitKind::Max,
                    "sun_nrmse",
                );
                false
            }
            Bearing::Carrier => {
                check(
                    "normalized_rmse",
                    m.normalized_rmse,
                    t.carrier_nrmse,
                    LimitKind::Max,
                    "carrier_nrmse",
                );
                false
            }
            Bearing::Planet(_) => {
                check(
                    "normalized_rmse",
                    m.normalized_rmse,
                    t.planet_nrmse,
                    LimitKind::Max,
                    "planet_nrmse",
                );
                true
            }
            Bearing::LoadSharing(_) => {
                check(
                    "rmse",
                    m.rmse,
                    t.load_sharing_rmse,
                    LimitKind::Max,
                    "load_sharing_rmse",
                );
                true
            }
        };
        if !planet_like {
            continue;
        }
        if let Some(limit) = t.min_correlation {
            match m.correlation {
                Some(r) => check("correlation", r, limit, LimitKind::Min, "min_correlation"),
                None => not_judged.push(format!(
                    "{}: correlation undefined (a constant series), min_correlation not checked",
                    b.name
                )),
            }
        }
        if let Some(limit) = t.max_abs_lag {
            match m.lag {
                Some(l) => check(
                    "abs_lag",
                    l.seconds.abs(),
                    limit,
                    LimitKind::Max,
                    "max_abs_lag",
                ),
                None => not_judged.push(format!(
                    "{}: lag undefined (a constant series or a span too short), max_abs_lag not checked",
                    b.name
                )),
            }
        }
    }
    Verdict {
        passed: breaches.is_empty() && judged > 0,
        judged,
        breaches,
        not_judged,
    }
}

/// Everything a comparison needs besides the two series.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CompareSetup {
    pub options: CompareOptions,
    pub thresholds: CompareThresholds,
    /// What the predicted series is, for the report (e.g. `run1 topic /gearbox/bearing_loads`).
    pub predicted_source: String,
    /// What the measured series is.
    pub measured_source: String,
}

/// Version of the report.json layout; bumped when a field changes meaning or name.
pub const REPORT_FORMAT: u32 = 1;

/// report.json: sources, thresholds, verdict, per-bearing metrics and the files written.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareReport {
    pub format: u32,
    pub predicted_source: String,
    pub measured_source: String,
    pub thresholds: CompareThresholds,
    pub verdict: Verdict,
    pub comparison: Comparison,
    /// Files written into the output directory (names relative to it).
    pub files: Vec<String>,
    /// E.g. PNGs drawn without text for want of a font.
    pub warnings: Vec<String>,
}

impl CompareReport {
    /// [`EXIT_PASS`], [`EXIT_BREACH`], or [`EXIT_NOTHING_JUDGED`] when no threshold was
    /// checked (a breach outranks it; there is none then).
    pub fn exit_code(&self) -> u8 {
        if self.verdict.passed {
            EXIT_PASS
        } else if self.verdict.judged == 0 {
            EXIT_NOTHING_JUDGED
        } else {
            EXIT_BREACH
        }
    }

    /// The table `gearbox-twin compare` prints.
    pub fn table(&self) -> String {
        report::text_table(self)
    }
}

/// Compares, judges and, with `out`, writes `report.md`, `report.json` and the plots
/// (`bearing_loads`, `residuals`, `load_sharing`, each `.svg` and `.png`) into `out` (created
/// if missing). The entry point of `gearbox-twin compare` and of `replay` after it has
/// computed its predictions.
pub fn run_compare(
    predicted: &[BearingLoads],
    measured: &[BearingLoads],
    setup: &CompareSetup,
    out: Option<&Path>,
) -> Result<CompareReport, CompareError> {
    setup.thresholds.validate()?;
    let comparison = compare(predicted, measured, &setup.options)?;
    let verdict = judge(&comparison, &setup.thresholds);
    let mut report = CompareReport {
        format: REPORT_FORMAT,
        predicted_source: setup.predicted_source.clone(),
        measured_source: setup.measured_source.clone(),
        thresholds: setup.thresholds,
        verdict,
        comparison,
        files: Vec::new(),
        warnings: Vec::new(),
    };
    if let Some(out) = out {
        report::write_all(&mut report, out)?;
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bearings_are_listed_sun_carrier_planets_then_load_sharing() {
        let ids: Vec<String> = Bearing::all(2).into_iter().map(Bearing::id).collect();
        assert_eq!(
            ids,
            [
                "sun",
                "carrier",
                "planet_1",
                "planet_2",
                "load_sharing_1",
                "load_sharing_2"
            ]
        );
        assert_eq!(Bearing::LoadSharing(2).name(), "planet 2 load sharing");
        assert_eq!(Bearing::LoadSharing(2).unit(), "-");
        let m = BearingLoads {
            load_sharing: vec![0.4],
            ..Default::default()
        };
        assert_eq!(Bearing::LoadSharing(1).value(&m), 0.4);
        assert!(Bearing::LoadSharing(2).value(&m).is_nan(), "missing → NaN");
        assert!(Bearing::Planet(1).value(&m).is_nan());
    }

    #[test]
    fn exit_codes_separate_usage_from_input_errors() {
        let setting = CompareError::Setting {
            field: "max_lag",
            value: "0 s".into(),
            valid: "> 0",
        };
        assert_eq!(setting.exit_code(), EXIT_USAGE);
        let empty = CompareError::Empty {
            series: SeriesKind::Measured,
        };
        assert_eq!(empty.exit_code(), EXIT_INPUT);
    }
}
