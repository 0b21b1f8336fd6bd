//! `identify --tolerances F`: a band |error| ≤ tolerance per error kind, and the verdict:
//! outside with confidence (|estimate| − z σ > tolerance, z the one-sided normal quantile of
//! `confidence`), inside with confidence (|estimate| + z σ ≤ tolerance), or undecided.
//!
//! ```yaml
//! confidence: 0.95          # optional, in [0.5, 0.999999] (default 0.95)
//! default: 50 um            # optional: every error kind without its own
//! planet_tangential: 20 um
//! planet_runout: 30 um      # a runout's amplitude
//! ```

use super::report::ErrorEstimate;
use super::solve::Status;
use crate::units::Length;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file's form.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TolerancesFile {
    pub confidence: Option<f64>,
    pub default: Option<Length>,
    pub planet_radial: Option<Length>,
    pub planet_tangential: Option<Length>,
    pub planet_runout: Option<Length>,
    pub planet_thickness: Option<Length>,
    pub sun_position_x: Option<Length>,
    pub ring_position_x: Option<Length>,
    pub sun_runout: Option<Length>,
    pub ring_runout: Option<Length>,
    pub sun_thickness: Option<Length>,
    pub ring_thickness: Option<Length>,
}

/// Checked tolerances [m] by error-kind key.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tolerances {
    pub confidence: f64,
    pub bands: Vec<(String, f64)>,
}

/// Largest tolerance accepted [m]: five times the largest error the model takes.
const MAX_TOLERANCE: f64 = 5.0 * crate::manufacturing::MAX_ERROR;

impl Tolerances {
    /// Reads and checks `path`; the message names the file, the field and its valid range.
    pub fn from_file(path: &Path) -> Result<Tolerances, String> {
        let text = crate::files::read_text(path, crate::files::MAX_YAML_FILE_BYTES)
            .map_err(|e| format!("tolerances file {}: {e}", path.display()))?;
        crate::files::check_yaml_nesting(&text)
            .map_err(|e| format!("tolerances file {}: {e}", path.display()))?;
        let de = serde_yaml_ng::Deserializer::from_str(&text);
        let f: TolerancesFile = serde_path_to_error::deserialize(de).map_err(|e| {
            let (field, message) = crate::config::describe_path_error(&e);
            format!(
                "tolerances file {}: field `{field}`: {message}",
                path.display()
            )
        })?;
        Tolerances::from_parts(&f).map_err(|e| format!("tolerances file {}: {e}", path.display()))
    }

    /// Checks the file's values.
    pub fn from_parts(f: &TolerancesFile) -> Result<Tolerances, String> {
        let confidence = f.confidence.unwrap_or(0.95);
        if !(confidence.is_finite() && (0.5..=0.999999).contains(&confidence)) {
            return Err(format!(
                "field `confidence` = {confidence}: valid range is 0.5 <= value <= 0.999999"
            ));
        }
        let check = |name: &str, v: Option<Length>| -> Result<Option<f64>, String> {
            match v.map(|l| l.si()) {
                None => Ok(None),
                Some(x) if x.is_finite() && x > 0.0 && x <= MAX_TOLERANCE => Ok(Some(x)),
                Some(x) => Err(format!(
                    "field `{name}` = {x} m: valid range is 0 < value <= {} um",
                    MAX_TOLERANCE * 1e6
                )),
            }
        };
        let default = check("default", f.default)?;
        let mut bands = Vec::new();
        for (key, v) in [
            ("planet_radial", f.planet_radial),
            ("planet_tangential", f.planet_tangential),
            ("planet_runout", f.planet_runout),
            ("planet_thickness", f.planet_thickness),
            ("sun_position_x", f.sun_position_x),
            ("ring_position_x", f.ring_position_x),
            ("sun_runout", f.sun_runout),
            ("ring_runout", f.ring_runout),
            ("sun_thickness", f.sun_thickness),
            ("ring_thickness", f.ring_thickness),
        ] {
            if let Some(t) = check(key, v)?.or(default) {
                bands.push((key.to_string(), t));
            }
        }
        if bands.is_empty() {
            return Err(
                "no tolerance given: valid is at least one of `default` or an error kind (planet_tangential, ...) with a length, e.g. `planet_tangential: 20 um`".into(),
            );
        }
        Ok(Tolerances { confidence, bands })
    }

    fn band(&self, key: &str) -> Option<f64> {
        self.bands.iter().find(|(k, _)| k == key).map(|b| b.1)
    }

    /// The verdict on `estimates`.
    pub fn judge(&self, estimates: &[ErrorEstimate]) -> Verdict {
        let z = normal_quantile(self.confidence);
        let mut items = Vec::new();
        for e in estimates {
            let Some(tol) = self.band(e.kind.key()) else {
                continue;
            };
            let outcome = match (e.status, e.value, e.sigma) {
                (Status::NotIdentifiable, _, _) | (_, None, _) | (_, _, None) => {
                    Outcome::CannotCheck
                }
                (_, Some(v), Some(s)) => {
                    if v.abs() - z * s > tol {
                        Outcome::Outside
                    } else if v.abs() + z * s <= tol {
                        Outcome::Inside
                    } else {
                        Outcome::Undecided
                    }
                }
            };
            items.push(VerdictItem {
                name: e.name.clone(),
                description: e.description.clone(),
                tolerance: tol,
                value: e.value,
                sigma: e.sigma,
                outcome,
            });
        }
        Verdict {
            confidence: self.confidence,
            z,
            items,
        }
    }
}

/// One error against its band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Inside,
    Outside,
    Undecided,
    CannotCheck,
}

#[derive(Debug, Clone, Serialize)]
pub struct VerdictItem {
    pub name: String,
    pub description: String,
    pub tolerance: f64,
    pub value: Option<f64>,
    pub sigma: Option<f64>,
    pub outcome: Outcome,
}

/// Every error with a band, judged.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    pub confidence: f64,
    pub z: f64,
    pub items: Vec<VerdictItem>,
}

impl Verdict {
    /// Whether an error is outside its band with confidence.
    pub fn breached(&self) -> bool {
        self.items.iter().any(|i| i.outcome == Outcome::Outside)
    }

    /// One line per error with a band; those outside first.
    pub fn text(&self) -> String {
        let mut s = format!(
            "confidence {} (z = {:.3}); {}\n",
            self.confidence,
            self.z,
            if self.breached() {
                "OUTSIDE TOLERANCE"
            } else {
                "no error outside its tolerance with confidence"
            }
        );
        let mut items: Vec<&VerdictItem> = self.items.iter().collect();
        items.sort_by_key(|i| i.outcome != Outcome::Outside);
        for i in items {
            s.push_str(&format!("- {}\n", i.line()));
        }
        s
    }
}

impl VerdictItem {
    /// One line, e.g. "planet 2 tangential position error 31.0 ± 4.0 µm exceeds 20.0 µm".
    pub fn line(&self) -> String {
        let what = match (self.value, self.sigma) {
            (Some(v), Some(sd)) => format!("{:.1} ± {:.1} µm", v.abs() * 1e6, sd * 1e6),
            _ => "not identifiable".into(),
        };
        let word = match self.outcome {
            Outcome::Outside => "exceeds",
            Outcome::Inside => "within",
            Outcome::Undecided => "undecided against",
            Outcome::CannotCheck => "cannot be checked against",
        };
        format!(
            "{} {what} {word} {:.1} µm",
            self.description,
            self.tolerance * 1e6
        )
    }
}

/// Complementary error function (Numerical Recipes' erfcc, |error| < 1.2e-7).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398
                                    + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// The standard normal quantile of p in (0, 1), by bisection on Φ.
pub fn normal_quantile(p: f64) -> f64 {
    let cdf = |x: f64| 1.0 - 0.5 * erfc(x / std::f64::consts::SQRT_2);
    let (mut lo, mut hi) = (-10.0, 10.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_of_the_normal() {
        // Tables: Φ⁻¹(0.95) = 1.644854, Φ⁻¹(0.975) = 1.959964.
        assert!((normal_quantile(0.95) - 1.644854).abs() < 1e-5);
        assert!((normal_quantile(0.975) - 1.959964).abs() < 1e-5);
    }

    #[test]
    fn bad_values_name_the_field() {
        let f: TolerancesFile = serde_yaml_ng::from_str("planet_tangential: -2 um\n").unwrap();
        let e = Tolerances::from_parts(&f).unwrap_err();
        assert!(
            e.contains("`planet_tangential`") && e.contains("valid range"),
            "{e}"
        );
        let f: TolerancesFile =
            serde_yaml_ng::from_str("confidence: 1.5\ndefault: 1 um\n").unwrap();
        assert!(
            Tolerances::from_parts(&f)
                .unwrap_err()
                .contains("`confidence`")
        );
    }
}
