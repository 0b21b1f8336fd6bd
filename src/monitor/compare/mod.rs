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

mod alignment;
mod metrics;
pub mod report;
mod thresholds;

pub use alignment::compare;
pub use metrics::{
    BearingComparison, BearingStatus, Comparison, Lag, Metrics, Normalizer, PeakError, Trace,
    Traces, lag_by_cross_correlation,
};
pub use thresholds::{Breach, CompareThresholds, LimitKind, ThresholdsFile, Verdict, judge};

use crate::msgs::{BearingLoads, PublishWindow};
use crate::plot::PlotError;
use serde::{Serialize, Serializer};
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
