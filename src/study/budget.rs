//! The accuracy budget the findings are decided against: how far each kind of result of the
//! study may be from the converged model (time step, contact tier, FE mesh). A finding that
//! turns on a difference smaller than its results' own error is undecided, not held or failed
//! ([`super::findings::Verdict`]). The numbers live in `docs/study/accuracy_budget.json`
//! (embedded at build time, so the study needs no file at run time), with the measurements
//! they come from in its `provenance` field.

use serde::{Deserialize, Serialize};

/// Relative errors (fractions) of the study's results, and an absolute one for correlations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccuracyBudget {
    /// Where the numbers come from.
    pub provenance: String,
    /// The time step [s] the errors are of (the study's, [`super::STUDY_TIME_STEP`]).
    pub time_step: f64,
    /// Mean of a planet bearing force (and mean load sharing).
    pub planet_mean: f64,
    /// Peak and peak-to-peak of a planet bearing force.
    pub planet_peak: f64,
    /// Mean (and rms) of the sun and carrier bearing forces.
    pub sun_carrier_mean: f64,
    /// Peak and peak-to-peak of the sun and carrier bearing forces.
    pub sun_carrier_peak_to_peak: f64,
    /// Critical (fillet) stresses.
    pub stress: f64,
    /// Peak load sharing and overload sharing.
    pub load_sharing: f64,
    /// Correlation of two mesh-averaged signals (absolute, on the −1…1 scale).
    pub correlation: f64,
}

/// The committed budget file.
pub const BUDGET_JSON: &str = include_str!("../../docs/study/accuracy_budget.json");

impl AccuracyBudget {
    /// Parses a budget and checks every error is finite and in 0…1.
    pub fn from_json(text: &str) -> Result<AccuracyBudget, String> {
        let b: AccuracyBudget =
            serde_json::from_str(text).map_err(|e| format!("accuracy budget: {e}"))?;
        if !(b.time_step.is_finite() && b.time_step > 0.0) {
            return Err(format!(
                "accuracy budget: time_step = {}: valid range is > 0 s",
                b.time_step
            ));
        }
        for (name, v) in [
            ("planet_mean", b.planet_mean),
            ("planet_peak", b.planet_peak),
            ("sun_carrier_mean", b.sun_carrier_mean),
            ("sun_carrier_peak_to_peak", b.sun_carrier_peak_to_peak),
            ("stress", b.stress),
            ("load_sharing", b.load_sharing),
            ("correlation", b.correlation),
        ] {
            if !(v.is_finite() && (0.0..1.0).contains(&v)) {
                return Err(format!(
                    "accuracy budget: {name} = {v}: valid range is 0 ≤ error < 1"
                ));
            }
        }
        Ok(b)
    }

    /// The committed budget (`docs/study/accuracy_budget.json`).
    pub fn committed() -> AccuracyBudget {
        // The file is part of the source tree; a unit test parses it, so this cannot fail in
        // a build whose tests pass.
        Self::from_json(BUDGET_JSON).unwrap_or_else(|e| panic!("{e}"))
    }

    /// No error at all: every comparison is decided (for tests and to show what the margins
    /// change).
    pub fn exact() -> AccuracyBudget {
        AccuracyBudget {
            provenance: "exact (no margins)".into(),
            time_step: super::STUDY_TIME_STEP,
            planet_mean: 0.0,
            planet_peak: 0.0,
            sun_carrier_mean: 0.0,
            sun_carrier_peak_to_peak: 0.0,
            stress: 0.0,
            load_sharing: 0.0,
            correlation: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_budget_parses_and_says_where_it_comes_from() {
        let b = AccuracyBudget::from_json(BUDGET_JSON).unwrap();
        assert!(b.provenance.len() > 40, "{}", b.provenance);
        // The sun and carrier are the least converged results (the sweep: 11%).
        assert!(b.sun_carrier_mean >= b.planet_mean);
        assert_eq!(
            b.time_step,
            crate::study::STUDY_TIME_STEP,
            "the study's step"
        );
    }

    #[test]
    fn a_budget_out_of_range_is_rejected_naming_the_field() {
        let text = BUDGET_JSON.replace("\"stress\": 0.06", "\"stress\": 1.5");
        assert_ne!(
            text, BUDGET_JSON,
            "the file's stress entry is where the test expects it"
        );
        assert_eq!(
            AccuracyBudget::from_json(&text).unwrap_err(),
            "accuracy budget: stress = 1.5: valid range is 0 ≤ error < 1"
        );
    }
}
