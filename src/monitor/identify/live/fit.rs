//! One live fit: the last windows projected onto the sensitivity's regressors at their own
//! angles, then the offline linear estimator and verdicts on them.

use super::super::data::Channel;
use super::super::features::Basis;
use super::super::report;
use super::super::solve::{self, Status};
use super::super::{Identification, Kind};
use super::estimator_core::Track;
use super::steady::LiveSensitivity;
use super::{LiveEstimate, LiveSettings};
use crate::msgs::{self, BearingLoads};
use nalgebra::{DMatrix, DVector};

/// One fit of the windows `used` with the sensitivity `sens`.
pub(super) fn fit(
    sens: &LiveSensitivity,
    used: &[&BearingLoads],
    track: &Track,
    (cps, ppr): (f64, f64),
    (speed, torque): (f64, f64),
    settings: &LiveSettings,
    frame_id: &str,
) -> Result<LiveEstimate, String> {
    let m = sens.m;
    if used.len() < 2 * m + 10 {
        return Err(format!(
            "{} measured windows in the last {} s: the fit needs at least {} for {m} features per channel",
            used.len(),
            settings.window,
            2 * m + 10
        ));
    }
    let duration = used[0].window.duration.to_nanos();
    let expected = (settings.window * 1e9 / duration.max(1) as f64).floor() as usize;
    if used.len() * 2 < expected {
        return Err(format!(
            "{} measured windows in the last {} s, fewer than half of the {expected} expected (gaps in measured/bearing_loads)",
            used.len(),
            settings.window
        ));
    }
    // Channels: measured in every window of this one (NaN in all: no sensor).
    let mut channels = Vec::new();
    for (ci, ch) in sens.channels.iter().enumerate() {
        let finite = used.iter().filter(|w| ch.of(w).is_finite()).count();
        if finite == used.len() {
            channels.push((ci, *ch));
        } else if finite > 0 {
            let w = used
                .iter()
                .find(|w| !ch.of(w).is_finite())
                .expect("a non-finite window exists");
            return Err(format!(
                "measured window at stamp {} ns: `{}` = {}: valid range is a finite force [N] in every window of the estimate (or NaN in all of them for a bearing without a sensor)",
                w.header.stamp.to_nanos(),
                ch.field(),
                ch.of(w)
            ));
        }
    }
    if channels.is_empty() {
        return Err("no bearing has a finite mean_force in the window".into());
    }
    let angles: Vec<[f64; 3]> = used
        .iter()
        .map(|w| {
            let t = w.header.stamp.to_nanos() + w.window.duration.to_nanos() / 2;
            let ts = track.sun_angle(t).unwrap_or(0.0);
            let tc = ts * cps;
            let tsr = ts - tc;
            [tc, tsr, tsr * ppr]
        })
        .collect();
    let basis = Basis::with_regressors(&angles, sens.regressors.clone());
    if basis.len() != m {
        return Err("the basis lost a regressor".into());
    }
    let np = sens.params.len();
    let n = channels.len() * m;
    let ratio = torque
        / if sens.torque.abs() > 0.0 {
            sens.torque
        } else {
            1.0
        };
    let torque_col = sens.params.iter().position(|p| p.kind == Kind::TorqueScale);
    let mut z_meas = DVector::zeros(n);
    let mut nominal = DVector::zeros(n);
    let mut jacobian = DMatrix::zeros(n, np);
    let mut sigmas = Vec::with_capacity(channels.len());
    for (k, (ci, ch)) in channels.iter().enumerate() {
        let y = DVector::from_iterator(used.len(), used.iter().map(|w| ch.of(w)));
        z_meas.rows_mut(k * m, m).copy_from(&basis.project(&y));
        sigmas.push(basis.residual_sigma(&y));
        // The nominal loads and the torque-scale column scale with the torque (the window's
        // mean against the sensitivity's); the errors' columns are kept as computed.
        let bn = sens.beta_nominal.rows(ci * m, m) * ratio;
        nominal.rows_mut(k * m, m).copy_from(&(&basis.r * bn));
        let bj = sens.beta_jacobian.rows(ci * m, m);
        let mut block = &basis.r * bj;
        if let Some(c) = torque_col {
            block.column_mut(c).scale_mut(ratio);
        }
        jacobian.rows_mut(k * m, m).copy_from(&block);
    }
    let w = super::super::weights(&z_meas, &nominal, &sigmas, m, &settings.options);
    let whiten =
        |v: &DVector<f64>| DVector::from_iterator(v.len(), (0..v.len()).map(|i| v[i] * w[i]));
    let mut jw = jacobian.clone();
    for (i, &wi) in w.iter().enumerate() {
        jw.row_mut(i).scale_mut(wi);
    }
    let measured_w = whiten(&z_meas);
    let residual = &measured_w - whiten(&nominal);
    let problem = solve::Problem {
        params: &sens.params,
        jacobian: &jw,
        residual: &residual,
        resolution: settings.options.resolution,
        relative_resolution: settings.options.relative_resolution,
        detection: settings.options.detection,
        start: None,
    };
    let solution = solve::solve(&problem, None, &measured_w);
    let x = DVector::from_column_slice(&solution.values);
    let fitted = &nominal + &jacobian * x;
    let first = used[0].header.stamp.to_nanos();
    let last = used[used.len() - 1];
    let end = last.header.stamp.to_nanos() + last.window.duration.to_nanos();
    let planets = sens
        .channels
        .iter()
        .filter(|c| matches!(c, Channel::Planet(_, 0)))
        .count();
    let id = Identification {
        noise: channels.iter().map(|c| c.1).zip(sigmas).collect(),
        regressors: basis.regressors.clone(),
        windows: used.len(),
        span: used.len() as f64 * duration as f64 * 1e-9,
        runs: 0,
        planets,
        measured_features: z_meas,
        nominal_features: nominal,
        fitted_features: fitted,
        series: None,
        solution,
    };
    let estimates = report::estimates(&id, settings.options.resolution);
    let verdict = settings.tolerances.as_ref().map(|t| t.judge(&estimates));
    let torque_result = id
        .solution
        .results
        .iter()
        .find(|r| r.param.kind == Kind::TorqueScale);
    let nan = f64::NAN;
    let errors = estimates
        .iter()
        .map(|e| {
            let item = verdict
                .as_ref()
                .and_then(|v| v.items.iter().find(|i| i.name == e.name));
            msgs::ErrorEstimate {
                kind: e.kind.key().into(),
                planet: e.planet.map_or(-1, |p| p as i32),
                name: e.name.clone(),
                description: e.description.clone(),
                verdict: match e.status {
                    Status::Estimated => msgs::ErrorEstimate::VERDICT_ESTIMATED,
                    Status::ConsistentWithZero => msgs::ErrorEstimate::VERDICT_CONSISTENT_WITH_ZERO,
                    Status::NotIdentifiable => msgs::ErrorEstimate::VERDICT_NOT_IDENTIFIABLE,
                },
                value: e.value.unwrap_or(nan),
                sigma: e.sigma.unwrap_or(nan),
                phase: e.phase.unwrap_or(nan),
                phase_sigma: e.phase_sigma.unwrap_or(nan),
                sigma_alone: e.sigma_alone,
                sensitivity_per_micron: e.sensitivity_per_micron,
                alternatives: e.alternatives.iter().map(|a| a.0.clone()).collect(),
                alternative_values: e.alternatives.iter().map(|a| a.2).collect(),
                tolerance: item.map_or(nan, |i| i.tolerance),
                outside_tolerance: item
                    .is_some_and(|i| i.outcome == super::super::tolerances::Outcome::Outside),
            }
        })
        .collect();
    let message = msgs::EstimatedErrors {
        header: msgs::std_msgs::Header {
            stamp: msgs::builtin_interfaces::Time::from_nanos(end),
            frame_id: frame_id.into(),
        },
        window_start: msgs::builtin_interfaces::Time::from_nanos(first),
        window_end: msgs::builtin_interfaces::Time::from_nanos(end),
        windows: used.len() as u32,
        features: n as u32,
        sensitivity_speed: sens.speed,
        sensitivity_torque: sens.torque,
        window_speed: speed,
        window_torque: torque,
        chi2_nominal: id.solution.chi2_nominal,
        chi2: id.solution.chi2,
        torque_scale: torque_result.map_or(nan, |r| r.value),
        torque_scale_sigma: torque_result.map_or(nan, |r| r.sigma),
        dropped_windows: 0,
        errors,
    };
    Ok(LiveEstimate {
        message,
        estimates,
        verdict,
        solution: id.solution,
    })
}
