//! The real-time tier's accuracy budget (`gearbox-twin verify`, DESIGN.md §3 "two tiers").
//!
//! For the nominal case and the planet 1 tangential and runout cases (25 µm, the
//! configuration's planets), the baseline — real-time tier, the configured time step, the
//! configured FE mesh — is run against one change at a time:
//! - the reference tier (same time step and mesh): the contact model;
//! - smaller time steps (dt/2, dt/4 and dt/8; the smallest stands for the converged solution);
//! - a finer FE mesh (every element count × 1.5; new influence tables);
//!
//! each over the study's settling time and one carrier revolution (`study::run_case`). Every
//! bearing force is compared as the rms of the difference over the revolution, relative to the
//! variant's rms; the sun's maximum and minimum critical stress as the difference of their
//! extremes. The source whose change moves a quantity most dominates its error.

pub mod report;

use crate::config::{FeSettings, GearboxConfig, Tier};
use crate::drivers::study::{self, Case, CaseResult, ErrorKind, StudyOptions};
use crate::fe::{cache, tables::Tables};
use crate::geometry::GearSet;
use serde::Serialize;
use std::path::Path;

/// What a variant changes from the baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// The contact model: real-time against reference tier.
    Tier,
    /// The time step.
    TimeStep,
    /// The FE mesh of the influence tables.
    Mesh,
}

impl Source {
    pub fn label(self) -> &'static str {
        match self {
            Source::Tier => "contact model (tier)",
            Source::TimeStep => "time step",
            Source::Mesh => "FE mesh",
        }
    }
}

/// One model setting the cases run on.
#[derive(Debug, Clone, Serialize)]
pub struct Variant {
    /// E.g. `reference tier`, `dt = 2.5e-5 s`.
    pub label: String,
    /// None for the baseline.
    pub source: Option<Source>,
    pub tier: Tier,
    pub time_step: f64,
    /// Elements across the tooth and along the flank of the FE mesh.
    pub elements: (i64, i64),
    #[serde(skip)]
    pub cfg: GearboxConfig,
}

/// What to run.
#[derive(Debug, Clone)]
pub struct VerifyOptions {
    pub study: StudyOptions,
    /// The time steps compared: the baseline's divided by each (the last is the converged).
    pub time_step_divisors: Vec<u32>,
    /// Element-count factor of the finer FE mesh (None: no mesh comparison).
    pub mesh_refinement: Option<f64>,
    /// Error size of the planet cases [m].
    pub error_size: f64,
    pub threads: usize,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        VerifyOptions {
            study: StudyOptions::default(),
            time_step_divisors: vec![2, 4, 8],
            mesh_refinement: Some(1.5),
            error_size: 25e-6,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
}

/// How far a variant moves one quantity from the baseline.
#[derive(Debug, Clone, Serialize)]
pub struct Difference {
    /// E.g. `sun bearing`, `planet 2 bearing`, `sun max critical stress`.
    pub quantity: String,
    /// The baseline's and the variant's rms (forces) or extreme (stresses) [N or Pa].
    pub baseline: f64,
    pub variant: f64,
    /// Forces: rms of the difference over the revolution / the variant's rms; stresses:
    /// |baseline − variant| / |variant| of the extremes.
    pub relative: f64,
    /// The rms of the difference (forces) or the difference of the extremes [N or Pa].
    pub absolute: f64,
}

/// One case under one variant, against the baseline.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub case: String,
    pub variant: String,
    pub source: Source,
    pub differences: Vec<Difference>,
}

/// Everything `verify` ran and found.
#[derive(Debug, Clone)]
pub struct Verification {
    pub cases: Vec<Case>,
    /// The baseline first.
    pub variants: Vec<Variant>,
    /// results[case][variant].
    pub results: Vec<Vec<CaseResult>>,
    pub comparisons: Vec<Comparison>,
    /// Wall time [s] and worker threads.
    pub wall: f64,
    pub threads: usize,
}

impl Verification {
    /// The comparison of a case under a variant.
    pub fn comparison(&self, case: &Case, variant: &str) -> Option<&Comparison> {
        self.comparisons
            .iter()
            .find(|c| c.case == case.name() && c.variant == variant)
    }
}

/// The cases of the accuracy report: nominal, planet 1 tangential and planet 1 runout.
pub fn cases(planets: usize, size: f64) -> Vec<Case> {
    [
        (ErrorKind::Normal, 0.0),
        (ErrorKind::PlanetTangential, size),
        (ErrorKind::PlanetRunout, size),
    ]
    .into_iter()
    .map(|(kind, size)| Case {
        planets,
        kind,
        size,
    })
    .collect()
}

/// The baseline and its variants.
pub fn variants(base: &GearboxConfig, options: &VerifyOptions) -> Vec<Variant> {
    let of = |label: String, source: Option<Source>, cfg: GearboxConfig| Variant {
        label,
        source,
        tier: cfg.solver.tier,
        time_step: cfg.solver.time_step.si(),
        elements: (cfg.fe.elements_across_tooth, cfg.fe.elements_along_flank),
        cfg,
    };
    let mut baseline = base.clone();
    baseline.solver.tier = Tier::Realtime;
    let mut out = vec![of("baseline".into(), None, baseline.clone())];
    let mut reference = baseline.clone();
    reference.solver.tier = Tier::Reference;
    out.push(of("reference tier".into(), Some(Source::Tier), reference));
    for &k in &options.time_step_divisors {
        let mut c = baseline.clone();
        c.solver.time_step = crate::units::Time(baseline.solver.time_step.si() / k as f64);
        out.push(of(
            format!("dt = {:.3e} s", c.solver.time_step.si()),
            Some(Source::TimeStep),
            c,
        ));
    }
    if let Some(f) = options.mesh_refinement {
        let mut c = baseline.clone();
        c.fe = refined(&baseline.fe, f);
        out.push(of(format!("FE mesh × {f}"), Some(Source::Mesh), c));
    }
    out
}

/// Every element count × `factor` (rounded, at least the original + 1).
pub fn refined(fe: &FeSettings, factor: f64) -> FeSettings {
    let sc = |n: i64| ((n as f64 * factor).round() as i64).max(n + 1);
    FeSettings {
        elements_across_tooth: sc(fe.elements_across_tooth),
        elements_along_flank: sc(fe.elements_along_flank),
        elements_along_fillet: sc(fe.elements_along_fillet),
        elements_on_root_land: sc(fe.elements_on_root_land),
        elements_in_rim: sc(fe.elements_in_rim),
        ..fe.clone()
    }
}

/// Runs every case under every variant (tables from `cache_dir`, computed where missing) and
/// compares each variant with the baseline. `progress(done, total)` after each run.
pub fn run(
    base: &GearboxConfig,
    cache_dir: &Path,
    options: &VerifyOptions,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Verification, String> {
    let started = std::time::Instant::now();
    let variants = variants(base, options);
    let set = GearSet::new(base).map_err(|e| e.to_string())?;
    let cases = cases(set.planets.len(), options.error_size);
    // Tables per distinct FE mesh (the tier and the time step do not change them).
    let mut tables: Vec<(FeSettings, Tables)> = Vec::new();
    for v in &variants {
        if !tables.iter().any(|(fe, _)| *fe == v.cfg.fe) {
            let set = GearSet::new(&v.cfg).map_err(|e| e.to_string())?;
            let (t, _) = cache::load_or_compute(&v.cfg, &set, cache_dir)
                .map_err(|e| format!("{}: {e}", v.label))?;
            tables.push((v.cfg.fe.clone(), t));
        }
    }
    let table_of = |v: &Variant| &tables.iter().find(|(fe, _)| *fe == v.cfg.fe).unwrap().1;
    // The slowest runs first, so that the workers finish together.
    let mut jobs: Vec<(usize, usize)> = (0..cases.len())
        .flat_map(|c| (0..variants.len()).map(move |v| (c, v)))
        .collect();
    let cost = |v: &Variant| {
        let strips = match v.tier {
            Tier::Realtime => 1.0,
            Tier::Reference => 100.0,
        };
        strips / v.time_step
    };
    jobs.sort_by(|a, b| cost(&variants[b.1]).total_cmp(&cost(&variants[a.1])));
    let runs = study::parallel_map(
        &jobs,
        options.threads,
        |&(c, v)| {
            study::run_case(
                &variants[v].cfg,
                table_of(&variants[v]),
                cases[c],
                options.study,
            )
            .map_err(|e| format!("{}, {}: {e}", cases[c].name(), variants[v].label))
        },
        progress,
    )?;
    let mut results: Vec<Vec<Option<CaseResult>>> = vec![vec![None; variants.len()]; cases.len()];
    for ((c, v), r) in jobs.into_iter().zip(runs) {
        results[c][v] = Some(r?);
    }
    let results: Vec<Vec<CaseResult>> = results
        .into_iter()
        .map(|row| row.into_iter().map(|r| r.expect("every job ran")).collect())
        .collect();
    let mut comparisons = Vec::new();
    for (c, row) in results.iter().enumerate() {
        for (v, variant) in variants.iter().enumerate() {
            // The baseline (no source) is what the others are compared with.
            let Some(source) = variant.source else {
                continue;
            };
            comparisons.push(Comparison {
                case: cases[c].name(),
                variant: variant.label.clone(),
                source,
                differences: differences(&row[0], &row[v]),
            });
        }
    }
    Ok(Verification {
        cases,
        variants,
        results,
        comparisons,
        wall: started.elapsed().as_secs_f64(),
        threads: options.threads,
    })
}

/// The differences of a run from the baseline's run of the same case.
pub fn differences(baseline: &CaseResult, variant: &CaseResult) -> Vec<Difference> {
    let (b, v) = (&baseline.series, &variant.series);
    let mut out = Vec::new();
    let mut force = |quantity: String, xb: &[f64], xv: &[f64]| {
        let on_b = resample(&v.time, xv, &b.time);
        let rms = |x: &[f64]| (x.iter().map(|a| a * a).sum::<f64>() / x.len().max(1) as f64).sqrt();
        let diff: Vec<f64> = xb.iter().zip(&on_b).map(|(a, b)| a - b).collect();
        let (rb, rv, rd) = (rms(xb), rms(xv), rms(&diff));
        out.push(Difference {
            quantity,
            baseline: rb,
            variant: rv,
            relative: rd / rv.max(f64::MIN_POSITIVE),
            absolute: rd,
        });
    };
    force("sun bearing".into(), &b.sun, &v.sun);
    force("carrier bearing".into(), &b.carrier, &v.carrier);
    for (i, (xb, xv)) in b.planets.iter().zip(&v.planets).enumerate() {
        force(format!("planet {} bearing", i + 1), xb, xv);
    }
    let (mb, mv) = (&baseline.metrics, &variant.metrics);
    for (quantity, xb, xv) in [
        (
            "sun max critical stress",
            mb.max_critical_stress,
            mv.max_critical_stress,
        ),
        (
            "sun min critical stress",
            mb.min_critical_stress,
            mv.min_critical_stress,
        ),
    ] {
        out.push(Difference {
            quantity: quantity.into(),
            baseline: xb,
            variant: xv,
            relative: (xb - xv).abs() / xv.abs().max(f64::MIN_POSITIVE),
            absolute: xb - xv,
        });
    }
    out
}

/// `y(x)` (x ascending) linearly interpolated at `at`, held beyond its ends.
fn resample(x: &[f64], y: &[f64], at: &[f64]) -> Vec<f64> {
    let mut k = 0;
    at.iter()
        .map(|&t| {
            while k + 2 < x.len() && x[k + 1] < t {
                k += 1;
            }
            if x.len() < 2 || t <= x[0] {
                return y.first().copied().unwrap_or(0.0);
            }
            if t >= x[x.len() - 1] {
                return y[y.len() - 1];
            }
            let w = (t - x[k]) / (x[k + 1] - x[k]);
            y[k] + w * (y[k + 1] - y[k])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_is_exact_on_a_line_and_holds_the_ends() {
        let x: Vec<f64> = (0..11).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = x.iter().map(|t| 3.0 * t - 1.0).collect();
        let at = [-0.5, 0.0, 0.05, 0.33, 0.999, 1.0, 2.0];
        let got = resample(&x, &y, &at);
        let want = [-1.0, -1.0, -0.85, -0.01, 1.997, 2.0, 2.0];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
    }
}
