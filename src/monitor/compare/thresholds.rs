//! The pass / fail side of a comparison: [`CompareThresholds`], the thresholds YAML file
//! ([`ThresholdsFile`]) and [`judge`], which turns a [`Comparison`] into a [`Verdict`].

use super::metrics::{BearingStatus, Comparison};
use super::{Bearing, CompareError};
use serde::{Deserialize, Serialize};
use std::fmt;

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
