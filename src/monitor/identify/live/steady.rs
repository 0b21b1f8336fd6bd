//! The live estimator's sensitivity: the offline sensitivity of a steady record at one
//! operating point, kept as regressor coefficients ([`LiveSensitivity`], [`live_sensitivity`]).

use super::super::data::Channel;
use super::super::features::Regressor;
use super::super::{IdentifyError, IdentifyOptions, Param, data};
use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::geometry::GearSet;
use crate::msgs::{self, OperatingPoint};
use nalgebra::{DMatrix, DVector};
use std::time::Instant;

/// The sensitivities at one steady operating point, as regressor coefficients.
#[derive(Debug, Clone)]
pub struct LiveSensitivity {
    pub speed: f64,
    pub torque: f64,
    pub params: Vec<Param>,
    pub regressors: Vec<Regressor>,
    /// Every channel of the gear set ([`Channel::all`]), in order.
    pub channels: Vec<Channel>,
    /// Features per channel.
    pub m: usize,
    /// Nominal model: regressor coefficients, channel-major [N].
    pub(super) beta_nominal: DVector<f64>,
    /// Derivatives of the coefficients by each parameter [N/m, N for the torque scale].
    pub(super) beta_jacobian: DMatrix<f64>,
    pub runs: usize,
    pub seconds: f64,
}

/// Operating points of a steady record: `speed` and `torque` every 5 ms from `t0` for
/// `duration` seconds.
fn steady_ops(speed: f64, torque: f64, t0: i64, duration: f64) -> Vec<(u64, OperatingPoint)> {
    let n = (duration / 0.005).ceil() as i64 + 1;
    (0..n)
        .map(|k| {
            let t = t0 + k * 5_000_000;
            (
                t as u64,
                OperatingPoint {
                    header: msgs::std_msgs::Header {
                        stamp: msgs::builtin_interfaces::Time::from_nanos(t),
                        frame_id: String::new(),
                    },
                    input_speed: speed,
                    input_torque: torque,
                },
            )
        })
        .collect()
}

/// The sensitivities of `cfg`'s model at a steady `speed` and `torque` over `span` seconds
/// after `options.skip`: the offline [`super::super::sensitivity`] of a steady record (one nominal run for
/// the window grid, then one run per in-phase error; the errors only, not the calibration
/// unknowns), kept as regressor coefficients; each model run using at most `duty` of a core
/// (see [`super::super::sensitivity_paced`]).
pub fn live_sensitivity(
    cfg: &GearboxConfig,
    tables: &Tables,
    speed: f64,
    torque: f64,
    span: f64,
    options: &IdentifyOptions,
    duty: f64,
) -> Result<LiveSensitivity, IdentifyError> {
    let started = Instant::now();
    let options = &IdentifyOptions {
        calibrate: false,
        ..*options
    };
    let set = GearSet::new(cfg).map_err(|e| IdentifyError::Input(e.to_string()))?;
    let planets = set.planets.len();
    let ops = steady_ops(speed, torque, 1_000_000_000, options.skip + span + 0.02);
    let run = Instant::now();
    let windows = super::super::predict(cfg, tables, &ops, &Default::default(), 1.0)?;
    if duty < 1.0 {
        std::thread::sleep(run.elapsed().mul_f64(1.0 / duty.max(0.01) - 1.0));
    }
    let measured = data::Measured {
        namespace: String::new(),
        operating_points: ops,
        windows,
        channels: Channel::all(planets),
        provenance: Vec::new(),
    };
    let s = super::super::sensitivity_paced(cfg, tables, &measured, options, duty)?;
    let m = s.basis.len();
    let nch = s.channels.len();
    let np = s.params.len();
    let to_beta = |z: DVector<f64>| -> DVector<f64> {
        s.basis
            .r
            .clone()
            .solve_upper_triangular(&z)
            .unwrap_or_else(|| DVector::zeros(m))
    };
    let mut beta_nominal = DVector::zeros(nch * m);
    let mut beta_jacobian = DMatrix::zeros(nch * m, np);
    for c in 0..nch {
        beta_nominal
            .rows_mut(c * m, m)
            .copy_from(&to_beta(s.nominal.rows(c * m, m).into_owned()));
        for j in 0..np {
            let b = to_beta(s.jacobian.view((c * m, j), (m, 1)).column(0).into_owned());
            beta_jacobian.view_mut((c * m, j), (m, 1)).copy_from(&b);
        }
    }
    Ok(LiveSensitivity {
        speed,
        torque,
        params: s.params,
        regressors: s.basis.regressors,
        channels: s.channels,
        m,
        beta_nominal,
        beta_jacobian,
        runs: s.runs + 1,
        seconds: started.elapsed().as_secs_f64(),
    })
}
