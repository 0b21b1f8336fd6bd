//! The live estimator (issue 17 point 2; docs/identify.md, "Live estimation"): the offline
//! method's pieces, rearranged for real time.
//!
//! - **Sensitivities in the background.** The offline [`super::sensitivity`] (one model run
//!   per error) is run on a worker thread for a *steady* record at the current operating point
//!   (its speed and torque held for `skip` + `window` seconds), and again when the window's
//!   mean speed or torque has moved by more than `retune` (a fraction) from it. Its features are
//!   kept as regressor coefficients β = R⁻¹z per channel, which do not depend on where the
//!   record started: the response of a steady gear set is a function of the gears' angles, and
//!   the regressors are functions of the angles.
//! - **A fit per period.** Every `period` seconds of measured data (the stamps of
//!   `measured/bearing_loads`), the windows of the last `window` seconds are projected onto the
//!   same regressors at their own angles (integrated from the first operating point received,
//!   as offline), the sensitivity's β are mapped onto that basis (z = Rβ), and the offline
//!   estimator ([`super::solve::solve`], linear: no model runs) and verdicts
//!   ([`super::report::estimates`], [`super::tolerances::Tolerances::judge`]) run on them.
//! - **Never in the model's way.** [`LiveEstimator`] runs on its own thread, fed through a
//!   bounded queue with `try_send`: what does not fit is dropped and counted
//!   ([`LiveEstimator::dropped_windows`]); its reports come back through a bounded queue that
//!   the twin loop polls without waiting.

mod estimator_core;
mod fit;
mod steady;

use super::report::ErrorEstimate;
use super::solve::{self, Status};
use super::tolerances::{Tolerances, Verdict};
use super::{IdentifyError, IdentifyOptions};
use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::msgs::{self, BearingLoads, OperatingPoint};
pub use estimator_core::LiveCore;
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::time::Duration;
pub use steady::{LiveSensitivity, live_sensitivity};

/// Inputs in flight between the twin loop and the estimator: 10 s of 200 Hz operating points
/// and 100 Hz measured windows.
pub const QUEUE: usize = 3000;

/// Reports in flight back to the twin loop.
const REPORTS: usize = 16;

/// Settings of the live estimator (ROS parameters `identify.*`, crates/engine/src/params.rs).
#[derive(Debug, Clone, PartialEq)]
pub struct LiveSettings {
    /// Measured data per estimate [s], in [0.5, 30] (default 2: the offline acceptance's).
    pub window: f64,
    /// Measured time between estimates [s], in [0.1, 1] (default 1: 1 Hz).
    pub period: f64,
    /// The sensitivities are recomputed when the window's mean input speed or torque differs
    /// from theirs by more than this fraction, and a window whose operating points vary by more
    /// than it is not fitted [-], in [0.01, 0.5] (default 0.05).
    pub retune: f64,
    /// The offline options: resolution, detection, model and response error floors, and `skip`
    /// (the settling time of the sensitivity runs and after the first operating point).
    pub options: IdentifyOptions,
    /// Tolerance bands (`identify.tolerances`), if any.
    pub tolerances: Option<Tolerances>,
    /// Sensitivities computed at once at this (speed [rad/s], torque [N·m]), before any input:
    /// the node passes its configuration's operating point, so that an estimate can follow
    /// the first whole window when the gearbox runs there.
    pub initial: Option<(f64, f64)>,
    /// The share of a core a background sensitivity computation may use once measured loads
    /// arrive, in (0, 1] (default 0.25: it sleeps 3× as long as each model run took), so that
    /// the estimator stays within its budget beside the twin; such a recomputation takes about
    /// 4× its CPU time. Before the first measured window (the computation at start, when there
    /// is nothing to estimate yet) it runs at full speed. Either way at nice +10: the twin
    /// comes first.
    pub cpu_fraction: f64,
}

impl Default for LiveSettings {
    fn default() -> Self {
        LiveSettings {
            window: 2.0,
            period: 1.0,
            retune: 0.05,
            options: IdentifyOptions::default(),
            tolerances: None,
            initial: None,
            cpu_fraction: 0.25,
        }
    }
}

/// What the twin loop hands the estimator.
#[derive(Debug, Clone)]
pub enum LiveInput {
    /// An accepted operating point: its stamp [ns], input speed [rad/s], torque [N·m].
    OperatingPoint { stamp: i64, speed: f64, torque: f64 },
    /// An accepted measured window.
    Measured(Box<BearingLoads>),
    /// The model settings changed: the sensitivities are recomputed with this configuration.
    Config(Box<GearboxConfig>),
}

impl LiveInput {
    /// The input of an operating point message (its header stamp, or `now` when it has none).
    pub fn operating_point(op: &OperatingPoint, now: i64) -> LiveInput {
        let s = op.header.stamp.to_nanos();
        LiveInput::OperatingPoint {
            stamp: if s == 0 { now } else { s },
            speed: op.input_speed,
            torque: op.input_torque,
        }
    }
}

/// One estimate.
#[derive(Debug, Clone)]
pub struct LiveEstimate {
    /// The `estimated_errors` message (its `dropped_windows` is the estimator's count; the
    /// node sets its own).
    pub message: msgs::EstimatedErrors,
    pub estimates: Vec<ErrorEstimate>,
    pub verdict: Option<Verdict>,
    pub solution: solve::Solution,
}

impl LiveEstimate {
    /// Whether an estimate is outside its tolerance with confidence.
    pub fn breached(&self) -> bool {
        self.verdict.as_ref().is_some_and(|v| v.breached())
    }

    /// The estimated errors in words, e.g. "planet_tangential[0] +25.31 ± 0.40 µm".
    pub fn summary(&self) -> String {
        let est: Vec<String> = self
            .estimates
            .iter()
            .filter(|e| e.status == Status::Estimated)
            .map(|e| format!("{} {}", e.description, e.verdict))
            .collect();
        if est.is_empty() {
            "no error estimated: every resolvable error consistent with zero".into()
        } else {
            est.join("; ")
        }
    }
}

/// What the estimator reports.
#[derive(Debug, Clone)]
pub enum LiveReport {
    Estimate(Box<LiveEstimate>),
    /// Why there is no estimate now (waiting for data or sensitivities, an unsteady window,
    /// a measured gap); `error` for a failure (a sensitivity run that failed).
    State {
        message: String,
        error: bool,
    },
    /// A sensitivity became ready: its operating point, model runs and wall time [s].
    Sensitivity {
        speed: f64,
        torque: f64,
        runs: usize,
        seconds: f64,
    },
}

/// The live estimator on its own thread: fed with [`LiveEstimator::feed`] (never waits: a
/// full queue drops the input and counts it), polled with [`LiveEstimator::try_report`].
pub struct LiveEstimator {
    tx: Option<SyncSender<LiveInput>>,
    rx: Receiver<LiveReport>,
    dropped_windows: u64,
    dropped_inputs: u64,
    dropped_reports: Arc<std::sync::atomic::AtomicU64>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl LiveEstimator {
    /// Starts the estimator thread.
    pub fn spawn(
        cfg: GearboxConfig,
        tables: Arc<Tables>,
        settings: LiveSettings,
        frame_id: &str,
    ) -> Result<LiveEstimator, IdentifyError> {
        let mut core = LiveCore::new(cfg, tables, settings, frame_id)?;
        let (tx, rx_in) = mpsc::sync_channel::<LiveInput>(QUEUE);
        let (tx_out, rx) = mpsc::sync_channel::<LiveReport>(REPORTS);
        let dropped_reports = Arc::new(std::sync::atomic::AtomicU64::new(0));
        let dropped = Arc::clone(&dropped_reports);
        let thread = std::thread::Builder::new()
            .name("identify".into())
            .spawn(move || {
                loop {
                    match rx_in.recv_timeout(Duration::from_millis(50)) {
                        Ok(i) => {
                            core.push(i);
                            // Everything queued first, then one fit at most.
                            for _ in 0..QUEUE {
                                match rx_in.try_recv() {
                                    Ok(i) => core.push(i),
                                    Err(_) => break,
                                }
                            }
                        }
                        Err(RecvTimeoutError::Timeout) => {}
                        Err(RecvTimeoutError::Disconnected) => break,
                    }
                    core.poll();
                    for r in core.take_reports() {
                        if let Err(TrySendError::Full(_)) = tx_out.try_send(r) {
                            dropped.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        }
                    }
                }
            })
            .map_err(|e| IdentifyError::Input(format!("cannot start the estimator thread: {e}")))?;
        Ok(LiveEstimator {
            tx: Some(tx),
            rx,
            dropped_windows: 0,
            dropped_inputs: 0,
            dropped_reports,
            thread: Some(thread),
        })
    }

    /// Hands over one input without waiting; false when the queue was full (it is dropped and
    /// counted).
    pub fn feed(&mut self, input: LiveInput) -> bool {
        let Some(tx) = &self.tx else { return false };
        let window = matches!(input, LiveInput::Measured(_));
        match tx.try_send(input) {
            Ok(()) => true,
            Err(_) => {
                if window {
                    self.dropped_windows += 1;
                } else {
                    self.dropped_inputs += 1;
                }
                false
            }
        }
    }

    /// Hands over one input, waiting for room (offline use and tests; never the node).
    pub fn feed_waiting(&self, input: LiveInput) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(input);
        }
    }

    /// The next report, if one is ready (never waits).
    pub fn try_report(&self) -> Option<LiveReport> {
        self.rx.try_recv().ok()
    }

    /// The next report within `timeout`.
    pub fn report_within(&self, timeout: Duration) -> Option<LiveReport> {
        self.rx.recv_timeout(timeout).ok()
    }

    /// Measured windows dropped because the queue was full.
    pub fn dropped_windows(&self) -> u64 {
        self.dropped_windows
    }

    /// Operating points (and configurations) dropped because the queue was full.
    pub fn dropped_inputs(&self) -> u64 {
        self.dropped_inputs
    }

    /// Reports dropped because the twin loop had not taken the earlier ones.
    pub fn dropped_reports(&self) -> u64 {
        self.dropped_reports
            .load(std::sync::atomic::Ordering::Relaxed)
    }
}

impl Drop for LiveEstimator {
    fn drop(&mut self) {
        self.tx = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    //! The cuts of the live estimate lie on a grid of measured time however the windows
    //! arrive (one by one, or in bursts that pass several cuts before the estimator runs).
    //! Reference: the grid itself (the first cut a whole window after the settling, then one
    //! every period); the sensitivity is a stand-in (zero response: only the cut is tested).
    use super::*;
    use crate::config::{GearboxConfig, OH58_4PLANET_YAML};
    use crate::geometry::GearSet;
    use crate::monitor::identify::data::Channel;
    use crate::monitor::identify::features::Basis;
    use nalgebra::{DMatrix, DVector};

    fn window(stamp: i64, planets: usize, k: i64) -> BearingLoads {
        // Some loads (a slow wave and a deterministic scatter), so that the fit has a noise floor.
        let v = |c: i64| 1000.0 + 10.0 * ((k * 7919 + c * 104_729) % 997) as f64 / 997.0;
        let load = |c: i64| msgs::BearingLoad {
            mean_force: msgs::geometry_msgs::Vector3 {
                x: v(c),
                y: v(c + 1),
                z: 0.0,
            },
            ..Default::default()
        };
        BearingLoads {
            header: msgs::std_msgs::Header {
                stamp: msgs::builtin_interfaces::Time::from_nanos(stamp),
                frame_id: "gearbox".into(),
            },
            window: msgs::PublishWindow {
                duration: msgs::builtin_interfaces::Duration::from_nanos(10_000_000),
                ..Default::default()
            },
            sun: load(100),
            carrier: load(200),
            planets: (0..planets as i64)
                .map(|i| msgs::PlanetBearingLoad {
                    mean_radial_force: v(2 * i),
                    mean_tangential_force: v(2 * i + 1),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        }
    }

    #[test]
    fn cuts_lie_on_a_grid_of_measured_time_through_bursts() {
        let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).unwrap();
        let set = GearSet::new(&cfg).unwrap();
        let tables = Arc::new(
            crate::fe::cache::load_or_compute(&cfg, &set, &crate::fe::cache::default_dir())
                .unwrap()
                .0,
        );
        let planets = set.planets.len();
        let (speed, torque) = (169.6, 1412.0);
        let settings = LiveSettings::default();
        let mut core = LiveCore::new(cfg, tables, settings.clone(), "gearbox").unwrap();
        // A stand-in sensitivity at the data's operating point (no model runs).
        let params = super::super::parameters(planets);
        let (cps, ppr) = super::super::ratios(&set);
        let rates = [speed * cps, speed * (1.0 - cps), speed * (1.0 - cps) * ppr];
        let regressors = Basis::new(&[[0.0; 3]; 4], rates, settings.window, 100.0).regressors;
        let m = 1 + 2 * regressors.len();
        let channels = Channel::all(planets);
        let n = channels.len() * m;
        core.sensitivity = Some(Arc::new(LiveSensitivity {
            speed,
            torque,
            params: params.clone(),
            regressors,
            channels,
            m,
            beta_nominal: DVector::zeros(n),
            beta_jacobian: DMatrix::zeros(n, params.len()),
            runs: 0,
            seconds: 0.0,
        }));
        let t0: i64 = 5_000_000_000;
        let mut ends = Vec::new();
        let mut k = 0i64;
        // 9.5 s of data: operating points every 5 ms, windows every 10 ms; the estimator runs
        // after each window for the first 4 s, then only every 1.3 s (a burst of 130 windows
        // passes a cut, sometimes two).
        let mut last_poll = t0;
        while k * 10_000_000 < 9_500_000_000 {
            let s = t0 + k * 10_000_000;
            for d in [0, 5_000_000] {
                core.push(LiveInput::OperatingPoint {
                    stamp: s + d,
                    speed,
                    torque,
                });
            }
            core.push(LiveInput::Measured(Box::new(window(s, planets, k))));
            k += 1;
            let end = s + 10_000_000;
            if end - t0 <= 4_000_000_000 || end - last_poll >= 1_300_000_000 {
                core.poll();
                last_poll = end;
            }
            for r in core.take_reports() {
                match r {
                    LiveReport::Estimate(e) => ends.push((
                        e.message.window_start.to_nanos(),
                        e.message.window_end.to_nanos(),
                        e.message.windows,
                    )),
                    LiveReport::State { message, error } => {
                        assert!(!error, "{message}")
                    }
                    LiveReport::Sensitivity { .. } => panic!("no sensitivity is computed"),
                }
            }
        }
        core.poll();
        for r in core.take_reports() {
            if let LiveReport::Estimate(e) = r {
                ends.push((
                    e.message.window_start.to_nanos(),
                    e.message.window_end.to_nanos(),
                    e.message.windows,
                ));
            }
        }
        // The grid: the first cut 0.1 s (skip) + 2 s (window) after the first operating
        // point, then every 1 s, to the last whole one: 2.1, 3.1, ..., 9.1 s.
        let want: Vec<(i64, i64, u32)> = (0..8)
            .map(|j| {
                let end = t0 + 2_100_000_000 + j * 1_000_000_000;
                (end - 2_000_000_000, end, 200)
            })
            .collect();
        assert_eq!(ends, want);
    }
}
