//! The accuracy budget the findings are decided against: how far each kind of result of the
//! study may be from the converged model (time step, contact tier, FE mesh). A finding that
//! turns on a difference smaller than its results' own error is undecided, not held or failed
//! ([`super::findings::Verdict`]). The numbers live in `docs/study/accuracy_budget.json`
//! (embedded at build time, so the study needs no file at run time), with the measurements
//! they come from in its `provenance` field.

use super::{Case, ErrorKind};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The time-step sweeps the per-case errors are measured from (`scripts/dt-sweep`,
/// `scripts/dt-sweep study-cases`), embedded at build time.
pub const SWEEPS: [(&str, &str); 2] = [
    (
        "tests/data/dt_sweep.json",
        include_str!("../../../tests/data/dt_sweep.json"),
    ),
    (
        "tests/data/dt_sweep_study_cases.json",
        include_str!("../../../tests/data/dt_sweep_study_cases.json"),
    ),
];

/// The step below the reference both sweeps hold: how far it is from the reference is the
/// reference's own error, added to the study step's.
pub const NEXT_TO_REFERENCE: f64 = 2.5e-6;

/// The relative errors (fractions) of one case's bearing forces at the study's step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CaseErrors {
    /// Mean of a planet bearing force (and mean load sharing): worst planet.
    pub planet_mean: f64,
    /// Peak of a planet bearing force (and peak and overload sharing).
    pub planet_peak: f64,
    /// Peak-to-peak of a planet bearing force (and of its load sharing): the time-step sweeps
    /// record only peaks, so there it is the peak's error; the study-step sweep measures it.
    pub planet_peak_to_peak: f64,
    /// Mean (and rms) of the sun and carrier bearing forces: the worse of the two.
    pub sun_carrier_mean: f64,
    /// Peak and peak-to-peak of the sun and carrier bearing forces (the sweep records their
    /// peaks: the peak's error stands for the peak-to-peak's).
    pub sun_carrier_peak_to_peak: f64,
    /// Critical (fillet) stresses of every gear (relative).
    pub stress: f64,
    /// Correlations of two signals (absolute, on the −1…1 scale).
    pub correlation: f64,
}

impl CaseErrors {
    /// The larger of each.
    fn worst(self, o: CaseErrors) -> CaseErrors {
        CaseErrors {
            planet_mean: self.planet_mean.max(o.planet_mean),
            planet_peak: self.planet_peak.max(o.planet_peak),
            planet_peak_to_peak: self.planet_peak_to_peak.max(o.planet_peak_to_peak),
            sun_carrier_mean: self.sun_carrier_mean.max(o.sun_carrier_mean),
            sun_carrier_peak_to_peak: self
                .sun_carrier_peak_to_peak
                .max(o.sun_carrier_peak_to_peak),
            stress: self.stress.max(o.stress),
            correlation: self.correlation.max(o.correlation),
        }
    }
}

/// One case of a sweep and its measured errors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredCase {
    /// The sweep's name of the case, e.g. `4p_sun_position_50um`.
    pub name: String,
    pub planets: usize,
    /// The study's kind of the case's error set; `None` for a set no study case has (every
    /// error at once).
    pub kind: Option<ErrorKind>,
    /// Error size [m].
    pub size: f64,
    pub errors: CaseErrors,
    /// Sun and carrier forces zero by symmetry at the study's step (3 planets, no error):
    /// they have no relative error, and their 0 is left out of the worst case.
    pub zero_by_symmetry: bool,
}

/// The accuracy budget: per case, the time-step errors the sweeps measured for its planet
/// count and error kind, and the errors the study-step sweep (`scripts/study-sweep`,
/// `docs/study/study_sweep.json`) measured for the case itself (forces, stresses,
/// correlations); the worse of the two for each force.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AccuracyBudget {
    /// Where the numbers come from.
    pub provenance: String,
    /// The time step [s] the errors are of (the study's, [`super::STUDY_TIME_STEP`]).
    pub time_step: f64,
    /// Critical (fillet) stresses of a case the study-step sweep does not hold.
    pub stress: f64,
    /// The FE mesh's share of a stress's error, added to the time step's (relative).
    pub stress_mesh: f64,
    /// Correlation of two signals of a case the study-step sweep does not hold (absolute, on
    /// the −1…1 scale).
    pub correlation: f64,
    /// The measured cases.
    pub cases: Vec<MeasuredCase>,
    /// The study's own cases as the study-step sweep measured them: (case name, errors).
    pub study_cases: Vec<(String, CaseErrors)>,
    /// The worst over all measured cases: the errors of a kind no sweep holds.
    pub worst: CaseErrors,
}

/// The committed file's part: what the sweeps do not measure.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BudgetFile {
    provenance: String,
    time_step: f64,
    stress: f64,
    stress_mesh: f64,
    correlation: f64,
}

/// The committed budget file.
pub const BUDGET_JSON: &str = include_str!("../../../docs/study/accuracy_budget.json");

/// The study-step sweep (`scripts/study-sweep`): the study itself at its step and at the
/// reference steps, each case's errors measured from its own `results.csv` rows.
pub const STUDY_SWEEP_JSON: &str = include_str!("../../../docs/study/study_sweep.json");

/// The errors of every case of a study-step sweep (its JSON text), checking it is of `dt`.
pub fn parse_study_sweep(text: &str, dt: f64) -> Result<Vec<(String, CaseErrors)>, String> {
    let sweep: Value = serde_json::from_str(text).map_err(|e| format!("study sweep: {e}"))?;
    let step = sweep["time_step"]
        .as_f64()
        .ok_or("study sweep: no time_step")?;
    if (step / dt - 1.0).abs() > 1e-9 {
        return Err(format!(
            "study sweep: time_step = {step} s, not the budget's {dt} s: rerun scripts/study-sweep"
        ));
    }
    let cases = sweep["cases"].as_object().ok_or("study sweep: no cases")?;
    let mut out = Vec::new();
    for (name, c) in cases {
        let get = |key: &str| -> Result<f64, String> {
            let v = c["errors"][key]
                .as_f64()
                .ok_or_else(|| format!("study sweep: {name}: no {key}"))?;
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(format!(
                    "study sweep: {name}: {key} = {v}: valid range is ≥ 0"
                ))
            }
        };
        out.push((
            name.clone(),
            CaseErrors {
                planet_mean: get("planet_mean")?,
                planet_peak: get("planet_peak")?,
                planet_peak_to_peak: get("planet_peak_to_peak")?,
                sun_carrier_mean: get("sun_carrier_mean")?,
                sun_carrier_peak_to_peak: get("sun_carrier_peak_to_peak")?,
                stress: get("stress")?,
                correlation: get("correlation")?,
            },
        ));
    }
    Ok(out)
}

/// The study's kind and size of a sweep case's name (`4p_planet1_tangential_25um`).
fn parse_case_name(name: &str) -> Option<(usize, Option<ErrorKind>, f64)> {
    let (planets, rest) = name.split_once("p_")?;
    let planets: usize = planets.parse().ok()?;
    if rest == "nominal" {
        return Some((planets, Some(ErrorKind::Normal), 0.0));
    }
    let (what, size) = rest.rsplit_once('_')?;
    let size = size.strip_suffix("um")?.parse::<f64>().ok()? / 1e6;
    use ErrorKind::*;
    let kind = match what {
        "sun_position" => Some(SunPosition),
        "ring_position" => Some(RingPosition),
        "planet1_radial" => Some(PlanetRadial),
        "planet1_tangential" => Some(PlanetTangential),
        "sun_runout" => Some(SunRunout),
        "ring_runout" => Some(RingRunout),
        "planet1_runout" => Some(PlanetRunout),
        "sun_thickness" => Some(SunThickness),
        "ring_thickness" => Some(RingThickness),
        "planet1_thickness" => Some(PlanetThickness),
        "every_error" => None,
        _ => return None,
    };
    Some((planets, kind, size))
}

/// The measured errors of every case of a sweep (its JSON text) at `dt` against its finest
/// step: |x(dt) − x(ref)| / |x(ref)| + |x(2.5e-6 s) − x(ref)| / |x(ref)| (the study step's
/// error and the reference's own).
pub fn measure_sweep(text: &str, dt: f64) -> Result<Vec<MeasuredCase>, String> {
    let sweep: Value = serde_json::from_str(text).map_err(|e| format!("sweep: {e}"))?;
    let cases = sweep["cases"].as_object().ok_or("sweep: no cases")?;
    let num = |v: &Value| {
        v.as_f64()
            .ok_or_else(|| format!("sweep: {v} is not a number"))
    };
    let mut out = Vec::new();
    for (name, case) in cases {
        let (planets, kind, size) =
            parse_case_name(name).ok_or_else(|| format!("sweep: case name {name}"))?;
        let runs = case["runs"].as_array().ok_or("sweep: no runs")?;
        let at = |t: f64| {
            runs.iter()
                .find(|r| {
                    r["time_step"]
                        .as_f64()
                        .is_some_and(|s| (s / t - 1.0).abs() < 1e-9)
                })
                .ok_or_else(|| format!("sweep: {name} has no run at {t} s"))
        };
        let (r, near) = (at(dt)?, at(NEXT_TO_REFERENCE)?);
        let x = runs.last().ok_or("sweep: no runs")?;
        let e = |get: &dyn Fn(&Value) -> Result<f64, String>| -> Result<f64, String> {
            let x0 = get(x)?;
            Ok(((get(r)? - x0) / x0).abs() + ((get(near)? - x0) / x0).abs())
        };
        let planet_count = x["planets"].as_array().map_or(0, |p| p.len());
        let mut errors = CaseErrors::default();
        for i in 0..planet_count {
            errors.planet_mean = errors
                .planet_mean
                .max(e(&|v| num(&v["planets"][i]["mean"]))?);
            errors.planet_peak = errors
                .planet_peak
                .max(e(&|v| num(&v["planets"][i]["max"]))?);
        }
        let planet_load = num(&r["planets"][0]["mean"])?;
        let zero_by_symmetry = num(&r["sun"]["max"])? <= 1e-9 * planet_load
            && num(&r["carrier"]["max"])? <= 1e-9 * planet_load;
        if !zero_by_symmetry {
            for body in ["sun", "carrier"] {
                errors.sun_carrier_mean =
                    errors.sun_carrier_mean.max(e(&|v| num(&v[body]["mean"]))?);
                errors.sun_carrier_peak_to_peak = errors
                    .sun_carrier_peak_to_peak
                    .max(e(&|v| num(&v[body]["max"]))?);
            }
        }
        errors.planet_peak_to_peak = errors.planet_peak;
        for v in [
            errors.planet_mean,
            errors.planet_peak,
            errors.sun_carrier_mean,
            errors.sun_carrier_peak_to_peak,
        ] {
            if !v.is_finite() {
                return Err(format!("sweep: {name}: an error is {v}"));
            }
        }
        out.push(MeasuredCase {
            name: name.clone(),
            planets,
            kind,
            size,
            errors,
            zero_by_symmetry,
        });
    }
    Ok(out)
}

impl AccuracyBudget {
    /// Parses a budget file, checks every error is finite and in 0…1, and measures the
    /// per-case errors from the committed sweeps at its time step.
    pub fn from_json(text: &str) -> Result<AccuracyBudget, String> {
        let b: BudgetFile =
            serde_json::from_str(text).map_err(|e| format!("accuracy budget: {e}"))?;
        if !(b.time_step.is_finite() && b.time_step > 0.0) {
            return Err(format!(
                "accuracy budget: time_step = {}: valid range is > 0 s",
                b.time_step
            ));
        }
        for (name, v) in [
            ("stress", b.stress),
            ("stress_mesh", b.stress_mesh),
            ("correlation", b.correlation),
        ] {
            if !(v.is_finite() && (0.0..1.0).contains(&v)) {
                return Err(format!(
                    "accuracy budget: {name} = {v}: valid range is 0 ≤ error < 1"
                ));
            }
        }
        let mut cases = Vec::new();
        for (path, sweep) in SWEEPS {
            cases.extend(
                measure_sweep(sweep, b.time_step)
                    .map_err(|e| format!("accuracy budget: {path}: {e}"))?,
            );
        }
        let worst = cases.iter().fold(
            CaseErrors {
                stress: b.stress,
                correlation: b.correlation,
                ..CaseErrors::default()
            },
            |w, c| w.worst(c.errors),
        );
        let study_cases = parse_study_sweep(STUDY_SWEEP_JSON, b.time_step)
            .map_err(|e| format!("accuracy budget: docs/study/study_sweep.json: {e}"))?;
        Ok(AccuracyBudget {
            provenance: b.provenance,
            time_step: b.time_step,
            stress: b.stress,
            stress_mesh: b.stress_mesh,
            correlation: b.correlation,
            cases,
            study_cases,
            worst,
        })
    }

    /// The committed budget (`docs/study/accuracy_budget.json` and the sweeps).
    pub fn committed() -> AccuracyBudget {
        // The files are part of the source tree; a unit test parses them, so this cannot fail
        // in a build whose tests pass.
        Self::from_json(BUDGET_JSON).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The errors of `case`'s numbers, and whether they were measured for it: those the
    /// study-step sweep measured for the case itself (exactly the study's numbers, at its step
    /// and band), its stresses plus the FE mesh's share; for a case that sweep does not hold,
    /// the time-step sweeps' for its planet count and kind (the worst over the sizes measured;
    /// full band) with the file's stress and correlation errors; else the worst over all
    /// sweep cases.
    pub fn of(&self, case: &Case) -> (CaseErrors, bool) {
        if let Some((_, o)) = self.study_cases.iter().find(|(n, _)| *n == case.name()) {
            return (
                CaseErrors {
                    stress: o.stress + self.stress_mesh,
                    ..*o
                },
                true,
            );
        }
        let mut measured = self
            .cases
            .iter()
            .filter(|c| c.planets == case.planets && c.kind == Some(case.kind))
            .peekable();
        if measured.peek().is_none() {
            return (self.worst, false);
        }
        let start = CaseErrors {
            stress: self.stress,
            correlation: self.correlation,
            ..CaseErrors::default()
        };
        (measured.fold(start, |w, c| w.worst(c.errors)), true)
    }

    /// No error at all: every comparison is decided (for tests and to show what the margins
    /// change).
    pub fn exact() -> AccuracyBudget {
        AccuracyBudget {
            provenance: "exact (no margins)".into(),
            time_step: super::STUDY_TIME_STEP,
            stress: 0.0,
            stress_mesh: 0.0,
            correlation: 0.0,
            cases: Vec::new(),
            study_cases: Vec::new(),
            worst: CaseErrors::default(),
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
        assert_eq!(
            b.time_step,
            crate::drivers::study::STUDY_TIME_STEP,
            "the study's step"
        );
        // The sun and carrier are the least converged results.
        assert!(b.worst.sun_carrier_mean >= b.worst.planet_mean);
    }

    #[test]
    fn every_study_case_has_the_errors_measured_for_its_own_kind() {
        let b = AccuracyBudget::committed();
        for case in crate::drivers::study::paper_cases(&[4, 3]) {
            let (e, measured) = b.of(&case);
            assert!(measured, "{}: no sweep case of its kind", case.name());
            for v in [
                e.planet_mean,
                e.planet_peak,
                e.sun_carrier_mean,
                e.sun_carrier_peak_to_peak,
            ] {
                assert!(v.is_finite() && v >= 0.0, "{}: {e:?}", case.name());
            }
        }
        let of = |planets, kind, size| {
            b.of(&Case {
                planets,
                kind,
                size,
            })
            .0
        };
        // A case the study-step sweep holds takes its own errors (stresses plus the FE mesh's
        // share); one it does not, the time-step sweeps' for its kind.
        let nominal = of(4, ErrorKind::Normal, 0.0);
        let (_, own) = b
            .study_cases
            .iter()
            .find(|(n, _)| n == "4p normal")
            .unwrap();
        assert_eq!(nominal.planet_mean, own.planet_mean);
        assert_eq!(nominal.stress, own.stress + b.stress_mesh);
        let mut kind_only = b.clone();
        kind_only.study_cases.clear();
        let loaded = kind_only
            .of(&Case {
                planets: 4,
                kind: ErrorKind::SunPosition,
                size: 50e-6,
            })
            .0;
        // Where the sun position error loads them, the sun and carrier means converge to a
        // few percent.
        assert!(loaded.sun_carrier_mean < 0.1, "{loaded:?}");
        assert_eq!(loaded.stress, b.stress);
        // 3 planets, normal: the sun and carrier are zero by symmetry.
        let c = b.cases.iter().find(|c| c.name == "3p_nominal").unwrap();
        assert!(c.zero_by_symmetry);
    }

    #[test]
    fn a_kind_no_sweep_holds_takes_the_worst_of_every_case() {
        let mut b = AccuracyBudget::committed();
        b.cases.retain(|c| c.kind != Some(ErrorKind::RingRunout));
        b.study_cases.clear();
        let case = Case {
            planets: 4,
            kind: ErrorKind::RingRunout,
            size: 25e-6,
        };
        assert_eq!(b.of(&case), (b.worst, false));
    }

    #[test]
    fn sweep_case_names_parse_to_the_studys_kinds() {
        assert_eq!(
            parse_case_name("4p_planet1_tangential_25um"),
            Some((4, Some(ErrorKind::PlanetTangential), 25e-6))
        );
        assert_eq!(
            parse_case_name("3p_nominal"),
            Some((3, Some(ErrorKind::Normal), 0.0))
        );
        assert_eq!(
            parse_case_name("4p_every_error_25um"),
            Some((4, None, 25e-6))
        );
        assert_eq!(parse_case_name("4p_odd_25um"), None);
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
