//! The estimator: whitened features, forward selection of the errors the data demand,
//! Gauss–Newton refinement on the model, scaled covariance, and the identifiability verdict
//! of every other error (docs/identify.md).

use super::{Kind, Param};
use nalgebra::{DMatrix, DVector};

/// What became of one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Selected: the data demand it (a χ² improvement above the detection threshold) and its
    /// size exceeds the resolution.
    Estimated,
    /// Resolvable, but not demanded: its value if added, with its σ, is within 3σ of zero or
    /// smaller than the resolution.
    ConsistentWithZero,
    /// Its σ, alone (every other error zero) or beside the estimated errors, exceeds the
    /// resolution: not a number.
    NotIdentifiable,
}

/// The verdict on one parameter.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ParamResult {
    pub param: Param,
    pub name: String,
    pub status: Status,
    /// Estimate [m] (torque scale: relative); for NotIdentifiable the value a fit with it
    /// would give, not to be used (kept for the evidence).
    pub value: f64,
    /// Standard deviation [m], scaled by the fit's √(reduced χ²) where that exceeds 1.
    pub sigma: f64,
    /// Its standard deviation were it the only unknown [m] (the noise floor over the
    /// sensitivity, scaled as `sigma`).
    pub sigma_alone: f64,
    /// How far 1 µm (torque: 1%) of it moves the features, in noise standard deviations
    /// (root sum of squares over every whitened feature).
    pub sensitivity_per_micron: f64,
    /// For an estimated parameter: the other parameters that explain the data as well
    /// (swapping them in changes χ² by less than the detection threshold), with that change
    /// (in units of the reduced χ²) and the value they would have [m] (a runout: amplitude).
    pub alternatives: Vec<(String, f64, f64)>,
    /// For one not identifiable beside the estimated errors: the estimated parameter it is
    /// most correlated with and the correlation coefficient.
    pub confounded_with: Option<(String, f64)>,
}

/// The estimator's result.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Solution {
    pub results: Vec<ParamResult>,
    /// Every parameter's value (zero outside the selection).
    pub values: Vec<f64>,
    /// Covariance of the selected parameters (rows/columns of every parameter; zero outside).
    #[serde(skip)]
    pub covariance: DMatrix<f64>,
    /// χ² of the whitened features before (no errors) and after.
    pub chi2_nominal: f64,
    pub chi2: f64,
    /// Degrees of freedom after the fit, and the scale √max(1, χ²/dof) applied to the σs.
    pub dof: f64,
    pub scale: f64,
    /// Features fitted.
    pub features: usize,
    /// Gauss–Newton iterations on the model that were accepted.
    pub iterations: usize,
    /// The selection, in the order the errors entered.
    pub selected: Vec<String>,
    /// The selected parameters' indices (with the torque scale), in order.
    #[serde(skip)]
    pub selection: Vec<usize>,
}

/// The detection threshold on Δχ² for a block of `dof` parameters with the same tail
/// probability as `detection` for one (Gaussian tail: χ²₂ threshold ≈ d + ln(π d / 2)).
fn threshold(detection: f64, dof: usize) -> f64 {
    if dof <= 1 {
        detection
    } else {
        detection + (std::f64::consts::PI * detection / 2.0).ln().max(0.0)
    }
}

/// Regularised least squares of `r` on the columns `cols` of `j`: the values, the inverse
/// of the normal matrix, and χ² (with the prior's term).
fn lsq(
    j: &DMatrix<f64>,
    r: &DVector<f64>,
    cols: &[usize],
    prior: &[f64],
) -> Option<(DVector<f64>, DMatrix<f64>, f64)> {
    if cols.is_empty() {
        return Some((DVector::zeros(0), DMatrix::zeros(0, 0), r.norm_squared()));
    }
    let a = j.select_columns(cols);
    let mut h = a.transpose() * &a;
    for (k, &c) in cols.iter().enumerate() {
        h[(k, k)] += 1.0 / (prior[c] * prior[c]);
    }
    let chol = h.cholesky()?;
    let x = chol.solve(&(a.transpose() * r));
    let res = r - &a * &x;
    let reg: f64 = cols
        .iter()
        .enumerate()
        .map(|(k, &c)| (x[k] / prior[c]).powi(2))
        .sum();
    Some((x, chol.inverse(), res.norm_squared() + reg))
}

/// Gauss–Newton (chord: the nominal Jacobian `j`) on the columns `selected` from `values`,
/// whose residual is `r`; at most 3 steps, each kept only when it lowers χ². Returns the
/// steps kept.
fn refine(
    j: &DMatrix<f64>,
    prior: &[f64],
    residual_at: &mut dyn FnMut(&[f64]) -> Option<DVector<f64>>,
    values: &mut Vec<f64>,
    r: &mut DVector<f64>,
    selected: &[usize],
) -> usize {
    let mut kept = 0;
    for _ in 0..3 {
        let Some((dx, _, _)) = lsq(j, r, selected, prior) else {
            break;
        };
        let mut trial = values.clone();
        for (k, &c) in selected.iter().enumerate() {
            trial[c] += dx[k];
        }
        let Some(r_new) = residual_at(&trial) else {
            break;
        };
        if r_new.norm_squared() >= r.norm_squared() {
            break;
        }
        *values = trial;
        *r = r_new;
        kept += 1;
        let size = DVector::from_column_slice(values).norm().max(1e-12);
        if dx.norm() < 1e-3 * size {
            break;
        }
    }
    kept
}

/// Inputs of the estimator.
pub struct Problem<'a> {
    pub params: &'a [Param],
    /// Whitened Jacobian (features × parameters), per unit of each parameter.
    pub jacobian: &'a DMatrix<f64>,
    /// Whitened measured − nominal features.
    pub residual: &'a DVector<f64>,
    /// The resolution of an error [m] and of a calibration unknown (relative).
    pub resolution: f64,
    pub relative_resolution: f64,
    pub detection: f64,
    /// Where the selection starts: an earlier solution's selection (parameter indices, with
    /// the torque scale) and values, e.g. to go on with columns taken again at its estimate;
    /// None: from no errors.
    pub start: Option<(&'a [usize], &'a [f64])>,
}

impl Problem<'_> {
    /// The resolution of parameter `k`.
    fn resolution_of(&self, k: usize) -> f64 {
        if self.params[k].kind.is_calibration() {
            self.relative_resolution
        } else {
            self.resolution
        }
    }
}

/// Blocks of parameters estimated together: a runout's two components, else one each.
fn blocks(params: &[Param]) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    for (j, p) in params.iter().enumerate() {
        if p.quadrature
            && let Some(b) = out.iter_mut().find(|b| {
                let q = params[b[0]];
                q.kind == p.kind && q.planet == p.planet
            })
        {
            b.push(j);
            continue;
        }
        out.push(vec![j]);
    }
    out
}

/// The model's whitened features at a full parameter vector (None: the run failed).
pub type Evaluate<'a> = dyn FnMut(&[f64]) -> Option<DVector<f64>> + 'a;

/// The best candidate of a selection stage: its block, the fitted increments of the columns,
/// the columns, the new χ².
type Candidate<'a> = (&'a Vec<usize>, DVector<f64>, Vec<usize>, f64);

/// Estimates. `evaluate(values)` returns the whitened model features at a full parameter
/// vector (the model run for the in-phase errors, the linear term for the rest), for the
/// Gauss–Newton refinement; `None` skips it (a purely linear estimate).
pub fn solve(
    problem: &Problem,
    mut evaluate: Option<&mut Evaluate>,
    measured: &DVector<f64>,
) -> Solution {
    let (params, j, r0) = (problem.params, problem.jacobian, problem.residual);
    let n = r0.len();
    let np = params.len();
    let prior: Vec<f64> = params.iter().map(|p| p.prior_sigma()).collect();
    let sens: Vec<f64> = (0..np).map(|k| j.column(k).norm()).collect();
    let all = blocks(params);
    let base: Vec<usize> = (0..np)
        .filter(|&k| params[k].kind == Kind::TorqueScale)
        .collect();
    let resolvable = |b: &[usize]| {
        b.iter().all(|&k| {
            params[k].kind != Kind::TorqueScale && 1.0 / sens[k] <= problem.resolution_of(k)
        })
    };
    let candidates: Vec<&Vec<usize>> = all.iter().filter(|b| resolvable(b)).collect();
    let chi2_nominal = r0.norm_squared();
    // The residual at `values`: the model's (Gauss–Newton on the model) or the linear one.
    let mut residual_at = |values: &[f64]| -> Option<DVector<f64>> {
        match evaluate.as_mut() {
            Some(eval) => eval(values).map(|z| measured - z),
            None => Some(r0 - j * DVector::from_column_slice(values)),
        }
    };
    let mut runs_accepted = 0;
    // Forward selection: each stage tests every candidate block on the residual of the
    // model refined at the current selection (so the nonlinearity of an error already
    // selected is not taken for another error).
    let mut selected: Vec<usize> = base.clone();
    let mut order: Vec<String> = Vec::new();
    let mut values = vec![0.0; np];
    let mut residual = r0.clone();
    if let Some((sel, v)) = problem.start {
        for &k in sel {
            if !selected.contains(&k) {
                selected.push(k);
            }
        }
        let mut seen: Vec<String> = Vec::new();
        for &k in sel {
            let name = params[k].name().replace(".quadrature", "");
            if params[k].kind != Kind::TorqueScale && !seen.contains(&name) {
                seen.push(name);
            }
        }
        order = seen;
        if let Some(r) = residual_at(v) {
            values = v.to_vec();
            residual = r;
        }
        runs_accepted += refine(
            j,
            &prior,
            &mut residual_at,
            &mut values,
            &mut residual,
            &selected,
        );
    } else if let Some((x, _, _)) = lsq(j, r0, &selected, &prior) {
        // The torque scale alone: linear (the loads scale with the torque), no model run; the
        // first error that enters is refined with it on the model.
        for (k, &c) in selected.iter().enumerate() {
            values[c] = x[k];
        }
        residual = r0 - j * DVector::from_column_slice(&values);
    }
    for _ in 0..8 {
        let chi2 = residual.norm_squared();
        let mut best: Option<Candidate> = None;
        for b in &candidates {
            if b.iter().any(|k| selected.contains(k)) {
                continue;
            }
            let cols: Vec<usize> = selected.iter().chain(b.iter()).copied().collect();
            let Some((dx, hinv, c2)) = lsq(j, &residual, &cols, &prior) else {
                continue;
            };
            let dof = (n as f64 - cols.len() as f64).max(1.0);
            let s2 = (c2 / dof).max(1.0);
            // Resolvable beside the errors already selected, too: by its σ from the noise and
            // model floors, not scaled by this stage's reduced χ² (errors not yet selected
            // inflate it: two strong errors would each hide the other). The final fit's scale
            // is applied to the σs of the selection once it is complete.
            let resolved = (selected.len()..cols.len())
                .all(|i| hinv[(i, i)].sqrt() <= problem.resolution_of(cols[i]));
            let stat = (chi2 - c2) / s2;
            // Its size: an error smaller than the resolution is not claimed however
            // significant (that is the model's own accuracy, e.g. tier mismatch).
            let at = selected.len();
            let size = (0..b.len())
                .map(|i| (values[cols[at + i]] + dx[at + i]).powi(2))
                .sum::<f64>()
                .sqrt();
            if stat > threshold(problem.detection, b.len())
                && size > problem.resolution_of(b[0])
                && resolved
                && best.as_ref().is_none_or(|x| c2 < x.3)
            {
                best = Some((b, dx, cols, c2));
            }
        }
        let Some((b, dx, cols, _)) = best else { break };
        let mut trial = values.clone();
        for (k, &c) in cols.iter().enumerate() {
            trial[c] += dx[k];
        }
        selected.extend(b.iter().copied());
        order.push(params[b[0]].name().replace(".quadrature", ""));
        match residual_at(&trial) {
            Some(r) => {
                values = trial;
                residual = r;
            }
            None => break,
        }
        runs_accepted += refine(
            j,
            &prior,
            &mut residual_at,
            &mut values,
            &mut residual,
            &selected,
        );
    }
    let iterations = runs_accepted;
    let chi2 = residual.norm_squared();
    let dof = (n as f64 - selected.len() as f64).max(1.0);
    let scale = (chi2 / dof).max(1.0).sqrt();
    let mut covariance = DMatrix::zeros(np, np);
    if let Some((_, hinv, _)) = lsq(j, &residual, &selected, &prior) {
        for (a, &ca) in selected.iter().enumerate() {
            for (b, &cb) in selected.iter().enumerate() {
                covariance[(ca, cb)] = scale * scale * hinv[(a, b)];
            }
        }
    }
    // Verdicts.
    let mut results = Vec::with_capacity(np);
    for (k, p) in params.iter().enumerate() {
        let block = all
            .iter()
            .find(|b| b.contains(&k))
            .cloned()
            .unwrap_or_default();
        let sigma_alone = scale / sens[k].max(1e-300);
        let mut alternatives = Vec::new();
        let mut confounded = None;
        let (status, value, sigma) = if selected.contains(&k) {
            if p.kind != Kind::TorqueScale && !block.is_empty() && block[0] == k {
                // Which other error explains the data as well as this one?
                let rest: Vec<usize> = selected
                    .iter()
                    .copied()
                    .filter(|c| !block.contains(c))
                    .collect();
                // The residual without this error (linearised), refitted with another.
                let mut without = residual.clone();
                for &c in &block {
                    without += j.column(c) * values[c];
                }
                // Every other error, resolvable or not: an error the signals cannot resolve
                // whose effect this estimate takes up (a planet's radial error seen as a small
                // tangential one) is named beside it, with the value it would have.
                for c in &all {
                    // Errors are the alternatives of errors, calibration unknowns of
                    // calibration unknowns (their units differ).
                    if c.iter().any(|x| selected.contains(x))
                        || params[c[0]].kind == Kind::TorqueScale
                        || params[c[0]].kind.is_calibration() != p.kind.is_calibration()
                    {
                        continue;
                    }
                    let cols: Vec<usize> = rest.iter().chain(c.iter()).copied().collect();
                    if let Some((x, _, c2)) = lsq(j, &without, &cols, &prior) {
                        let d = (c2 - chi2) / (scale * scale);
                        if d < threshold(problem.detection, c.len()) {
                            let at = rest.len();
                            let v = if c.len() == 2 {
                                x[at].hypot(x[at + 1])
                            } else {
                                x[at]
                            };
                            alternatives.push((params[c[0]].name(), d, v));
                        }
                    }
                }
            }
            (Status::Estimated, values[k], covariance[(k, k)].sqrt())
        } else if sigma_alone > problem.resolution_of(k) || p.kind == Kind::TorqueScale {
            let cols: Vec<usize> = selected.iter().copied().chain([k]).collect();
            let v = lsq(j, &residual, &cols, &prior)
                .map(|(x, _, _)| x[cols.len() - 1])
                .unwrap_or(0.0);
            (Status::NotIdentifiable, v, sigma_alone)
        } else {
            // Its value were it added (with its block) to the selection.
            let cols: Vec<usize> = selected
                .iter()
                .copied()
                .chain(block.iter().copied())
                .collect();
            match lsq(j, &residual, &cols, &prior) {
                Some((x, hinv, _)) => {
                    let at = cols.iter().rposition(|&c| c == k).unwrap_or(0);
                    let sigma = scale * hinv[(at, at)].sqrt();
                    if sigma > problem.resolution_of(k) {
                        // Resolvable alone, but not beside the errors estimated: name the
                        // one it is most correlated with.
                        if let Some((b, rho)) = (0..cols.len())
                            .filter(|&b| b != at && !block.contains(&cols[b]))
                            .map(|b| {
                                let rho = hinv[(at, b)] / (hinv[(at, at)] * hinv[(b, b)]).sqrt();
                                (b, rho)
                            })
                            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                        {
                            confounded = Some((params[cols[b]].name(), rho));
                        }
                        (Status::NotIdentifiable, values[k] + x[at], sigma)
                    } else {
                        (Status::ConsistentWithZero, values[k] + x[at], sigma)
                    }
                }
                None => (Status::NotIdentifiable, 0.0, sigma_alone),
            }
        };
        results.push(ParamResult {
            param: *p,
            name: p.name(),
            status,
            value,
            sigma,
            sigma_alone,
            sensitivity_per_micron: sens[k] * p.unit(),
            alternatives,
            confounded_with: confounded,
        });
    }
    Solution {
        results,
        values,
        covariance,
        chi2_nominal,
        chi2,
        dof,
        scale,
        features: n,
        iterations,
        selected: order,
        selection: selected,
    }
}
