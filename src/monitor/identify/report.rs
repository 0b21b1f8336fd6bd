//! `identify`'s report: one entry per error (a runout as amplitude and phase), report.md
//! and report.json.

use super::solve::{ParamResult, Status};
use super::{Identification, Kind};
use serde::Serialize;

/// One error as reported: a runout with amplitude and phase, the others with a value.
#[derive(Debug, Clone, Serialize)]
pub struct ErrorEstimate {
    /// The errors-file field, e.g. `planet_tangential[1]`.
    pub name: String,
    pub kind: Kind,
    pub planet: Option<usize>,
    pub description: String,
    pub status: Status,
    /// Value [m] (runout: amplitude); None when not identifiable.
    pub value: Option<f64>,
    /// Standard deviation [m] (runout: of the amplitude).
    pub sigma: Option<f64>,
    /// Runout phase from the gear's tooth-0 axis in the direction of rotation [rad], and its
    /// σ; None for other errors or when the amplitude is within 2σ of zero.
    pub phase: Option<f64>,
    pub phase_sigma: Option<f64>,
    /// Standard deviation were it the only unknown [m] and the sensitivity: how many noise σ
    /// (root sum of squares over the features) 1 µm of it moves the features.
    pub sigma_alone: f64,
    pub sensitivity_per_micron: f64,
    /// For a not identifiable error: the standard deviation that exceeds the resolution (alone,
    /// or beside the estimated errors) [m].
    pub evidence_sigma: Option<f64>,
    /// Other errors that explain the data as well (estimated errors only), with the χ²
    /// change of the swap in units of the reduced χ².
    pub alternatives: Vec<(String, f64, f64)>,
    /// Plain-words verdict.
    pub verdict: String,
}

fn um(v: f64) -> f64 {
    v * 1e6
}

/// The per-error view of a solution.
pub fn estimates(id: &Identification, resolution: f64) -> Vec<ErrorEstimate> {
    let res = &id.solution.results;
    let cov = &id.solution.covariance;
    let mut out = Vec::new();
    for (k, r) in res.iter().enumerate() {
        let p = r.param;
        if p.quadrature || p.kind.is_relative() {
            continue;
        }
        let q = res.iter().position(|x| {
            x.param.quadrature && x.param.kind == p.kind && x.param.planet == p.planet
        });
        let name = r.name.clone();
        let evidence = |r: &ParamResult| match &r.confounded_with {
            Some((other, rho)) => format!(
                "1 µm moves the features by {:.3} noise σ (alone its σ would be {:.2} µm), but beside the estimated {other} (correlation {rho:+.3}) its σ is {:.2} µm, above the resolution {:.2} µm",
                r.sensitivity_per_micron,
                um(r.sigma_alone),
                um(r.sigma),
                um(resolution)
            ),
            None => format!(
                "1 µm moves the features by {:.3} noise σ; alone its σ would be {:.2} µm, above the resolution {:.2} µm",
                r.sensitivity_per_micron,
                um(r.sigma_alone),
                um(resolution)
            ),
        };
        let (status, value, sigma, phase, phase_sigma, sigma_alone, sens) = match q {
            None => (
                r.status,
                (r.status != Status::NotIdentifiable).then_some(r.value),
                (r.status != Status::NotIdentifiable).then_some(r.sigma),
                None,
                None,
                r.sigma_alone,
                r.sensitivity_per_micron,
            ),
            Some(qi) => {
                let rq = &res[qi];
                let status = if r.status == Status::NotIdentifiable
                    || rq.status == Status::NotIdentifiable
                {
                    Status::NotIdentifiable
                } else {
                    r.status
                };
                let (c, s) = (r.value, rq.value);
                let a = c.hypot(s);
                let (vc, vs, vcs) = if r.status == Status::Estimated {
                    (cov[(k, k)], cov[(qi, qi)], cov[(k, qi)])
                } else {
                    (r.sigma.powi(2), rq.sigma.powi(2), 0.0)
                };
                let (sa, sp) = if a > 0.0 {
                    let sa = ((c * c * vc + 2.0 * c * s * vcs + s * s * vs) / (a * a)).sqrt();
                    let sp = ((s * s * vc - 2.0 * c * s * vcs + c * c * vs) / a.powi(4)).sqrt();
                    (sa, sp)
                } else {
                    (vc.max(vs).sqrt(), f64::INFINITY)
                };
                let ok = status != Status::NotIdentifiable;
                let phased = ok && a > 2.0 * sa;
                (
                    status,
                    ok.then_some(a),
                    ok.then_some(sa),
                    phased.then_some(s.atan2(c).rem_euclid(std::f64::consts::TAU)),
                    phased.then_some(sp),
                    r.sigma_alone.max(rq.sigma_alone),
                    r.sensitivity_per_micron.min(rq.sensitivity_per_micron),
                )
            }
        };
        let alternatives = r.alternatives.clone();
        let evidence_sigma = (status == Status::NotIdentifiable).then(|| match q {
            Some(qi) => r.sigma.max(res[qi].sigma),
            None => r.sigma,
        });
        let verdict = match status {
            Status::Estimated => {
                let mut v = format!(
                    "{:+.2} ± {:.2} µm",
                    um(value.unwrap_or(0.0)),
                    um(sigma.unwrap_or(0.0))
                );
                if let (Some(ph), Some(sp)) = (phase, phase_sigma) {
                    v.push_str(&format!(
                        " at {:.1}° ± {:.1}°",
                        ph.to_degrees(),
                        sp.to_degrees()
                    ));
                }
                if !alternatives.is_empty() {
                    v.push_str(&format!(
                        "; the signals cannot tell it from {}",
                        alternatives
                            .iter()
                            .map(|(n, _, v)| format!("{n} = {:+.2} µm", um(*v)))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
                v
            }
            Status::ConsistentWithZero => {
                let (v, sd) = (value.unwrap_or(0.0), sigma.unwrap_or(0.0));
                if v.abs() <= 3.0 * sd {
                    format!("consistent with zero: {:+.2} ± {:.2} µm", um(v), um(sd))
                } else {
                    format!(
                        "consistent with zero within the resolution: {:+.2} ± {:.2} µm (beyond 3σ but under the {:.2} µm resolution: the model's own accuracy)",
                        um(v),
                        um(sd),
                        um(resolution)
                    )
                }
            }
            Status::NotIdentifiable => format!(
                "not identifiable: {}",
                if q.is_some() {
                    let worst = [k, q.unwrap_or(k)]
                        .into_iter()
                        .max_by(|&a, &b| res[a].sigma.total_cmp(&res[b].sigma))
                        .unwrap_or(k);
                    evidence(&res[worst])
                } else {
                    evidence(r)
                }
            ),
        };
        out.push(ErrorEstimate {
            name,
            kind: p.kind,
            planet: p.planet,
            description: p.describe(),
            status,
            value,
            sigma,
            phase,
            phase_sigma,
            sigma_alone,
            sensitivity_per_micron: sens,
            evidence_sigma,
            alternatives,
            verdict,
        });
    }
    out
}

/// One calibration unknown as reported (relative to its configured value, and absolute).
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationEstimate {
    /// e.g. `carrier_mass`.
    pub name: String,
    pub description: String,
    pub status: Status,
    /// The configured value and its unit; None when the model has no such parameter.
    pub configured: Option<f64>,
    pub unit: &'static str,
    /// The estimate relative to the configured value (0: as configured) and its σ; None when
    /// not identifiable.
    pub relative: Option<f64>,
    pub relative_sigma: Option<f64>,
    /// The same in the unit.
    pub value: Option<f64>,
    pub sigma: Option<f64>,
    /// Its relative σ were it the only unknown, and how many noise σ (root sum of squares
    /// over the features) 1% of it moves the features; None when not in the model.
    pub sigma_alone: Option<f64>,
    pub sensitivity_per_percent: Option<f64>,
    /// For one not identifiable beside the estimated errors: the estimated parameter it is
    /// most correlated with, and the correlation.
    pub confounded_with: Option<(String, f64)>,
    pub verdict: String,
}

/// The calibration unknowns of `cfg` (every one of [`Kind::CALIBRATION`], those the model has
/// not with why), when the identification estimated them (`IdentifyOptions::calibrate`).
pub fn calibration(
    id: &Identification,
    cfg: &crate::config::GearboxConfig,
    relative_resolution: f64,
) -> Vec<CalibrationEstimate> {
    let res = &id.solution.results;
    if !res.iter().any(|r| r.param.kind.is_calibration()) {
        return Vec::new();
    }
    let pct = |v: f64| v * 100.0;
    Kind::CALIBRATION
        .into_iter()
        .map(|kind| {
            let description = super::Param {
                kind,
                planet: None,
                quadrature: false,
            }
            .describe();
            let name = kind.key().to_string();
            let (Some((configured, unit)), Some(r)) = (
                kind.configured(cfg),
                res.iter().find(|r| r.param.kind == kind),
            ) else {
                let why = match kind {
                    Kind::CarrierMass | Kind::CarrierBearingStiffness
                        if cfg.bearings.carrier.bearing().is_none() =>
                    {
                        "the carrier is held in translation (bearings.carrier: fixed): it has no bearing, and its mass does not enter the model"
                    }
                    Kind::CarrierMass => "the configuration gives the carrier no mass",
                    Kind::DampingMass | Kind::DampingStiffness => {
                        "the configuration has no such damping term (zero): there is nothing to scale"
                    }
                    _ => "not in the model",
                };
                return CalibrationEstimate {
                    name,
                    description,
                    status: Status::NotIdentifiable,
                    configured: None,
                    unit: "",
                    relative: None,
                    relative_sigma: None,
                    value: None,
                    sigma: None,
                    sigma_alone: None,
                    sensitivity_per_percent: None,
                    confounded_with: None,
                    verdict: format!("not identifiable: {why}"),
                };
            };
            let ok = r.status != Status::NotIdentifiable;
            let verdict = match r.status {
                Status::Estimated => format!(
                    "{:+.1}% ± {:.1}% of the configured {configured:.4e} {unit}: {:.4e} ± {:.2e} {unit}",
                    pct(r.value),
                    pct(r.sigma),
                    configured * (1.0 + r.value),
                    configured * r.sigma
                ),
                Status::ConsistentWithZero => format!(
                    "consistent with the configured {configured:.4e} {unit}: {:+.1}% ± {:.1}%",
                    pct(r.value),
                    pct(r.sigma)
                ),
                Status::NotIdentifiable => match &r.confounded_with {
                    Some((other, rho)) => format!(
                        "not identifiable: 1% moves the features by {:.3} noise σ (alone its σ would be {:.1}%), but beside the estimated {other} (correlation {rho:+.3}) its σ is {:.1}%, above the resolution {:.1}%",
                        r.sensitivity_per_micron,
                        pct(r.sigma_alone),
                        pct(r.sigma),
                        pct(relative_resolution)
                    ),
                    None => format!(
                        "not identifiable: 1% moves the features by {:.4} noise σ; alone its σ would be {:.1}%, above the resolution {:.1}%",
                        r.sensitivity_per_micron,
                        pct(r.sigma_alone),
                        pct(relative_resolution)
                    ),
                },
            };
            CalibrationEstimate {
                name,
                description,
                status: r.status,
                configured: Some(configured),
                unit,
                relative: ok.then_some(r.value),
                relative_sigma: ok.then_some(r.sigma),
                value: ok.then_some(configured * (1.0 + r.value)),
                sigma: ok.then_some(configured * r.sigma),
                sigma_alone: Some(r.sigma_alone),
                sensitivity_per_percent: Some(r.sensitivity_per_micron),
                confounded_with: r.confounded_with.clone(),
                verdict,
            }
        })
        .collect()
}

/// report.json's document.
#[derive(Debug, Serialize)]
pub struct Document<'a> {
    pub bag: String,
    pub namespace: &'a str,
    pub provenance: &'a [(String, String)],
    pub method: &'static str,
    pub windows: usize,
    pub span_s: f64,
    pub model_runs: usize,
    pub features: usize,
    pub harmonics: &'a [super::features::Regressor],
    pub noise_floor_n: Vec<(String, f64)>,
    pub chi2_nominal: f64,
    pub chi2: f64,
    pub dof: f64,
    pub sigma_scale: f64,
    pub gauss_newton_iterations: usize,
    pub selected: &'a [String],
    pub torque_scale: Option<(f64, f64)>,
    pub estimates: &'a [ErrorEstimate],
    /// The calibration unknowns (empty when not estimated).
    pub calibration: &'a [CalibrationEstimate],
    pub tolerances: Option<&'a super::tolerances::Verdict>,
    /// The plots written beside the report (file names).
    pub plots: Vec<String>,
}

pub const METHOD: &str = "features: per channel (each measured bearing force component, planets in the pin frame) the window-mean series projected on an orthonormal basis of a constant and carrier / sun / planet rotation harmonics; sensitivities: forward differences (10 um) of the real-time-tier model replaying the bag's inputs, runout quadratures by a 90-degree shift of the gear's harmonics; estimator: forward selection (chi2 improvement above the detection threshold in units of the reduced chi2), Gauss-Newton on the model, covariance scaled by sqrt(max(1, chi2/dof))";

/// report.md.
pub fn markdown(doc: &Document) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "# identify: {}\n\nNamespace `{}`; {} windows ({:.2} s) analysed, {} features, {} model runs.\n\n",
        doc.bag, doc.namespace, doc.windows, doc.span_s, doc.features, doc.model_runs
    ));
    if !doc.provenance.is_empty() {
        s.push_str("What made the bag (its metadata):\n\n");
        for (k, v) in doc.provenance {
            s.push_str(&format!("- `{k}`: {v}\n"));
        }
        s.push('\n');
    }
    s.push_str(&format!(
        "Fit: χ² {:.1} with no errors, {:.1} after ({:.0} degrees of freedom; σs scaled by {:.2}); selected, in order: {}; {} Gauss–Newton iterations on the model.\n\n",
        doc.chi2_nominal,
        doc.chi2,
        doc.dof,
        doc.sigma_scale,
        if doc.selected.is_empty() {
            "none".to_string()
        } else {
            doc.selected.join(", ")
        },
        doc.gauss_newton_iterations
    ));
    if let Some((v, sd)) = doc.torque_scale {
        s.push_str(&format!(
            "Nuisance: input torque scale {:+.3}% ± {:.3}%.\n\n",
            v * 100.0,
            sd * 100.0
        ));
    }
    s.push_str(
        "| error | verdict | σ alone [µm] | sensitivity [noise σ / µm] |\n|---|---|---|---|\n",
    );
    for e in doc.estimates {
        s.push_str(&format!(
            "| {} (`{}`) | {} | {:.3} | {:.3} |\n",
            e.description,
            e.name,
            e.verdict,
            e.sigma_alone * 1e6,
            e.sensitivity_per_micron
        ));
    }
    if !doc.calibration.is_empty() {
        s.push_str("\n## Calibration unknowns\n\nParameters the paper does not give, relative to their configured values.\n\n| parameter | verdict | σ alone [%] | sensitivity [noise σ / %] |\n|---|---|---|---|\n");
        for c in doc.calibration {
            let opt =
                |v: Option<f64>, f: f64| v.map_or("—".to_string(), |v| format!("{:.3}", v * f));
            s.push_str(&format!(
                "| {} (`{}`) | {} | {} | {} |\n",
                c.description,
                c.name,
                c.verdict,
                opt(c.sigma_alone, 100.0),
                opt(c.sensitivity_per_percent, 1.0)
            ));
        }
    }
    if let Some(t) = doc.tolerances {
        s.push_str(&format!("\n## Tolerances\n\n{}\n", t.text()));
    }
    if !doc.plots.is_empty() {
        s.push_str("\n## Measured against predicted\n\nBefore (the model without errors) and after (the model at the estimate):\n\n");
        for p in &doc.plots {
            s.push_str(&format!("- [{p}]({p})\n"));
        }
    }
    s.push_str("\n## Noise floor per channel [N]\n\n");
    for (ch, sd) in &doc.noise_floor_n {
        s.push_str(&format!("- `{ch}`: {sd:.2}\n"));
    }
    s.push_str("\n## Harmonics\n\n");
    for r in doc.harmonics {
        s.push_str(&format!("- {} ({:.2} Hz)\n", r.label, r.frequency));
    }
    s.push_str(&format!("\nMethod: {}.\n", doc.method));
    s
}
