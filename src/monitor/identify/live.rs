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

use super::data::Channel;
use super::features::{Basis, Regressor};
use super::report::{self, ErrorEstimate};
use super::solve::{self, Status};
use super::tolerances::{Tolerances, Verdict};
use super::{Identification, IdentifyError, IdentifyOptions, Kind, Param, data};
use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::geometry::GearSet;
use crate::msgs::{self, BearingLoads, OperatingPoint};
use nalgebra::{DMatrix, DVector};
use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TryRecvError, TrySendError};
use std::time::{Duration, Instant};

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
    beta_nominal: DVector<f64>,
    /// Derivatives of the coefficients by each parameter [N/m, N for the torque scale].
    beta_jacobian: DMatrix<f64>,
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
/// after `options.skip`: the offline [`super::sensitivity`] of a steady record (one nominal run for
/// the window grid, then one run per in-phase error; the errors only, not the calibration
/// unknowns), kept as regressor coefficients; each model run using at most `duty` of a core
/// (see [`super::sensitivity_paced`]).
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
    let windows = super::predict(cfg, tables, &ops, &Default::default(), 1.0)?;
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
    let s = super::sensitivity_paced(cfg, tables, &measured, options, duty)?;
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

/// The operating points received: (stamp [ns], speed, torque, sun angle at the stamp [rad]),
/// the angle integrated from the first one with the speed held between stamps (as the twin
/// holds it and as `identify` integrates it).
#[derive(Debug, Default)]
struct Track {
    ops: VecDeque<(i64, f64, f64, f64)>,
    first: Option<i64>,
}

impl Track {
    /// Adds one; false when it goes back in time by more than a second (a restart).
    fn push(&mut self, stamp: i64, speed: f64, torque: f64) -> bool {
        match self.ops.back().copied() {
            None => {
                self.first = Some(stamp);
                self.ops.push_back((stamp, speed, torque, 0.0));
            }
            Some((s, w, _, th)) => {
                if stamp < s - 1_000_000_000 {
                    return false;
                }
                if stamp <= s {
                    return true;
                }
                self.ops
                    .push_back((stamp, speed, torque, th + w * (stamp - s) as f64 * 1e-9));
            }
        }
        true
    }

    fn held_at(&self, t: i64) -> Option<(i64, f64, f64, f64)> {
        let k = self.ops.partition_point(|o| o.0 <= t);
        (k > 0).then(|| self.ops[k - 1])
    }

    /// The sun's angle at `t` [rad] (None before the first operating point).
    fn sun_angle(&self, t: i64) -> Option<f64> {
        self.held_at(t)
            .map(|(s, w, _, th)| th + w * (t - s) as f64 * 1e-9)
    }

    /// Mean speed and torque over [a, b] (time-weighted, as held) and the largest relative
    /// deviation of either from its mean.
    fn stats(&self, a: i64, b: i64) -> Option<(f64, f64, f64)> {
        let (_, w0, t0, _) = self.held_at(a)?;
        let mut pts = vec![(a, w0, t0)];
        pts.extend(
            self.ops
                .iter()
                .filter(|o| o.0 > a && o.0 < b)
                .map(|o| (o.0, o.1, o.2)),
        );
        let (mut sw, mut st, mut dt) = (0.0, 0.0, 0.0);
        for (k, p) in pts.iter().enumerate() {
            let end = pts.get(k + 1).map_or(b, |n| n.0);
            let d = (end - p.0).max(0) as f64;
            sw += p.1 * d;
            st += p.2 * d;
            dt += d;
        }
        if dt <= 0.0 {
            return Some((w0, t0, 0.0));
        }
        let (mw, mt) = (sw / dt, st / dt);
        let dev = pts
            .iter()
            .map(|p| relative(p.1, mw).max(relative(p.2, mt)))
            .fold(0.0, f64::max);
        Some((mw, mt, dev))
    }

    /// Forgets operating points older than `t`, keeping the one held at `t`.
    fn prune(&mut self, t: i64) {
        while self.ops.len() > 1 && self.ops[1].0 <= t {
            self.ops.pop_front();
        }
    }
}

/// |a − b| relative to |b| (at least 1 in its unit, so a zero mean does not divide by zero).
fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

/// A sensitivity being computed: its speed, torque and where its result arrives.
type Job = (f64, f64, Receiver<Result<LiveSensitivity, IdentifyError>>);

/// The estimator's state, without threads: what [`LiveEstimator`]'s thread runs. Public so
/// that it can be driven synchronously (tests, benchmarks).
pub struct LiveCore {
    cfg: GearboxConfig,
    tables: Arc<Tables>,
    settings: LiveSettings,
    frame_id: String,
    carrier_per_sun: f64,
    planet_per_relative_sun: f64,
    track: Track,
    windows: VecDeque<BearingLoads>,
    /// The end [ns, measured time] of the next cut on the grid: the first a whole window after
    /// the settling, then one every period.
    next_cut: Option<i64>,
    /// Cuts due (the measured data reached them), oldest first, not yet fitted: several when
    /// the windows arrive in a burst, one while the sensitivities are computed.
    cuts: VecDeque<i64>,
    /// Whether a measured window has arrived (from then on a sensitivity computation is paced
    /// to `cpu_fraction`).
    measuring: bool,
    sensitivity: Option<Arc<LiveSensitivity>>,
    job: Option<Job>,
    failed_at: Option<(f64, f64)>,
    reports: Vec<LiveReport>,
}

impl LiveCore {
    pub fn new(
        cfg: GearboxConfig,
        tables: Arc<Tables>,
        settings: LiveSettings,
        frame_id: &str,
    ) -> Result<LiveCore, IdentifyError> {
        settings.options.validate()?;
        let set = GearSet::new(&cfg).map_err(|e| IdentifyError::Input(e.to_string()))?;
        let (cps, ppr) = super::ratios(&set);
        let initial = settings.initial;
        let mut core = LiveCore {
            cfg,
            tables,
            settings,
            frame_id: frame_id.into(),
            carrier_per_sun: cps,
            planet_per_relative_sun: ppr,
            track: Track::default(),
            windows: VecDeque::new(),
            next_cut: None,
            cuts: VecDeque::new(),
            measuring: false,
            sensitivity: None,
            job: None,
            failed_at: None,
            reports: Vec::new(),
        };
        if let Some((w, m)) = initial {
            core.start_job(w, m);
        }
        Ok(core)
    }

    /// The sensitivity in use, if any.
    pub fn sensitivity(&self) -> Option<&LiveSensitivity> {
        self.sensitivity.as_deref()
    }

    /// Whether a sensitivity is being computed.
    pub fn computing(&self) -> bool {
        self.job.is_some()
    }

    fn state(&mut self, message: String, error: bool) {
        self.reports.push(LiveReport::State { message, error });
    }

    fn window_ns(&self) -> i64 {
        (self.settings.window * 1e9) as i64
    }

    /// Takes one input.
    pub fn push(&mut self, input: LiveInput) {
        match input {
            LiveInput::OperatingPoint {
                stamp,
                speed,
                torque,
            } => {
                if !self.track.push(stamp, speed, torque) {
                    // The time line went back (a bag restarted, the clock was reset): start
                    // again; the sensitivity is kept (it is of an operating point, not a time).
                    self.track = Track::default();
                    self.windows.clear();
                    self.next_cut = None;
                    self.cuts.clear();
                    self.track.push(stamp, speed, torque);
                }
                self.maybe_start_job();
            }
            LiveInput::Measured(w) => {
                self.measuring = true;
                let s = w.header.stamp.to_nanos();
                let pos = self
                    .windows
                    .partition_point(|x| x.header.stamp.to_nanos() < s);
                if self
                    .windows
                    .get(pos)
                    .is_some_and(|x| x.header.stamp.to_nanos() == s)
                {
                    return;
                }
                self.windows.insert(pos, *w);
                let end = self.latest_end();
                let Some(first) = self.track.first else {
                    self.prune(end);
                    return;
                };
                let settled = first + (self.settings.options.skip * 1e9) as i64;
                // Cuts on a grid of measured time: the first a whole window after the settling,
                // then one every period, each due once the measured windows reach its end, so
                // that neither a late delivery nor a burst moves them (or skips one).
                let period = (self.settings.period * 1e9).round() as i64;
                let mut cut = *self.next_cut.get_or_insert(settled + self.window_ns());
                while end >= cut {
                    self.cuts.push_back(cut);
                    cut += period;
                }
                self.next_cut = Some(cut);
                self.prune(end);
            }
            LiveInput::Config(cfg) => {
                // The node's parameter store reports every parameter once at start: only model
                // settings that differ (the parameters that rebuild the model) recompute.
                use crate::twin::params::ModelSettings;
                if ModelSettings::of(&cfg) == ModelSettings::of(&self.cfg) {
                    return;
                }
                let at = self
                    .sensitivity
                    .as_ref()
                    .map(|s| (s.speed, s.torque))
                    .or(self.job.as_ref().map(|j| (j.0, j.1)))
                    .or(self.settings.initial);
                self.cfg = *cfg;
                self.sensitivity = None;
                self.failed_at = None;
                self.job = None;
                match at {
                    Some((w, m)) => self.start_job(w, m),
                    None => self.maybe_start_job(),
                }
            }
        }
    }

    /// Forgets the windows and operating points that no cut due or to come needs: those
    /// older than a window (and a second) before the oldest cut not yet fitted, or before `end`.
    fn prune(&mut self, end: i64) {
        let oldest = self.cuts.front().copied().unwrap_or(end).min(end);
        let keep_from = oldest - self.window_ns() - 1_000_000_000;
        while self
            .windows
            .front()
            .is_some_and(|x| x.header.stamp.to_nanos() < keep_from)
        {
            self.windows.pop_front();
        }
        self.track.prune(keep_from);
    }

    fn latest_end(&self) -> i64 {
        self.windows.back().map_or(0, |w| {
            w.header.stamp.to_nanos() + w.window.duration.to_nanos()
        })
    }

    /// Starts a sensitivity at the latest operating point once it has settled, when there is
    /// none (or none close to it) and none is being computed.
    fn maybe_start_job(&mut self) {
        if self.job.is_some() {
            return;
        }
        let (Some(first), Some(&(t, w, m, _))) = (self.track.first, self.track.ops.back()) else {
            return;
        };
        if t < first + (self.settings.options.skip * 1e9) as i64 {
            return;
        }
        let near = |s: (f64, f64)| {
            relative(w, s.0) <= self.settings.retune && relative(m, s.1) <= self.settings.retune
        };
        if self
            .sensitivity
            .as_ref()
            .is_some_and(|s| near((s.speed, s.torque)))
            || self.failed_at.is_some_and(near)
        {
            return;
        }
        self.start_job(w, m);
    }

    fn start_job(&mut self, speed: f64, torque: f64) {
        let (tx, rx) = mpsc::sync_channel(1);
        let cfg = self.cfg.clone();
        let tables = Arc::clone(&self.tables);
        let (span, options) = (self.settings.window, self.settings.options);
        let duty = if self.measuring {
            self.settings.cpu_fraction
        } else {
            1.0
        };
        let spawned = std::thread::Builder::new()
            .name("identify-sensitivity".into())
            .spawn(move || {
                // Below the twin in the scheduler (nice +10 for this thread and the one it
                // starts; Linux sets the nice value per thread), and paced to `duty`.
                // SAFETY: setpriority(2) on this thread's own id.
                unsafe {
                    libc::setpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t, 10);
                }
                let _ = tx.send(live_sensitivity(
                    &cfg, &tables, speed, torque, span, &options, duty,
                ));
            });
        match spawned {
            Ok(_) => {
                self.job = Some((speed, torque, rx));
                self.state(
                    format!(
                        "computing the sensitivities at {:.1} rpm, {:.1} N·m (one model run per error, in the background)",
                        speed * 30.0 / std::f64::consts::PI,
                        torque
                    ),
                    false,
                );
            }
            Err(e) => self.state(format!("cannot start the sensitivity thread: {e}"), true),
        }
    }

    /// Collects a finished sensitivity (without waiting) and fits when a fit is due.
    pub fn poll(&mut self) {
        if let Some((w, m, rx)) = &self.job {
            let (w, m) = (*w, *m);
            match rx.try_recv() {
                Ok(Ok(s)) => {
                    self.reports.push(LiveReport::Sensitivity {
                        speed: s.speed,
                        torque: s.torque,
                        runs: s.runs,
                        seconds: s.seconds,
                    });
                    self.sensitivity = Some(Arc::new(s));
                    self.job = None;
                }
                Ok(Err(e)) => {
                    self.state(
                        format!(
                            "the sensitivities at {:.1} rpm, {:.1} N·m failed: {e}",
                            w * 30.0 / std::f64::consts::PI,
                            m
                        ),
                        true,
                    );
                    self.failed_at = Some((w, m));
                    self.job = None;
                }
                Err(TryRecvError::Empty) => {}
                Err(TryRecvError::Disconnected) => {
                    self.state("the sensitivity thread stopped".into(), true);
                    self.failed_at = Some((w, m));
                    self.job = None;
                }
            }
        }
        while let Some(&cut) = self.cuts.front() {
            if !self.fit_due(cut) {
                // Waiting for the sensitivities: only the latest cut is kept (it is fitted when
                // they are ready; the older ones would be stale).
                while self.cuts.len() > 1 {
                    self.cuts.pop_front();
                }
                break;
            }
            self.cuts.pop_front();
        }
    }

    /// Blocks until the sensitivity being computed is ready (tests and benchmarks only: the
    /// node never calls it).
    pub fn wait_for_sensitivity(&mut self) {
        while self.job.is_some() {
            std::thread::sleep(Duration::from_millis(20));
            let cuts = std::mem::take(&mut self.cuts);
            self.poll();
            self.cuts = cuts;
        }
    }

    /// The reports since the last call.
    pub fn take_reports(&mut self) -> Vec<LiveReport> {
        std::mem::take(&mut self.reports)
    }

    /// Fits the cut that ends at `cut` [ns]: the measured windows that lie in the `window`
    /// before it (after the settling). False when it must wait for sensitivities at its
    /// operating point (it stays due); true when it is done (an estimate, or why there is none).
    fn fit_due(&mut self, cut: i64) -> bool {
        let Some(first) = self.track.first else {
            return true;
        };
        let settled = first + (self.settings.options.skip * 1e9) as i64;
        let start = (cut - self.window_ns()).max(settled);
        let Some((speed, torque, dev)) = self.track.stats(start, cut) else {
            self.state(
                "no operating point before the measured window".into(),
                false,
            );
            return true;
        };
        if dev > self.settings.retune {
            self.state(
                format!(
                    "no estimate: the operating point varies by {:.1}% in the window, more than identify.retune_fraction ({:.1}%)",
                    dev * 100.0,
                    self.settings.retune * 100.0
                ),
                false,
            );
            return true;
        }
        let near = |s: &LiveSensitivity| {
            relative(speed, s.speed) <= self.settings.retune
                && relative(torque, s.torque) <= self.settings.retune
        };
        let sens = match &self.sensitivity {
            Some(s) if near(s) => Arc::clone(s),
            _ => {
                // Wait (the cut stays due) for sensitivities at this operating point.
                let job_near = self.job.as_ref().is_some_and(|(w, m, _)| {
                    relative(speed, *w) <= self.settings.retune
                        && relative(torque, *m) <= self.settings.retune
                });
                if job_near {
                    return false;
                }
                if self.failed_at.is_none_or(|f| {
                    relative(speed, f.0) > self.settings.retune
                        || relative(torque, f.1) > self.settings.retune
                }) {
                    self.job = None;
                    self.start_job(speed, torque);
                    return false;
                }
                return true;
            }
        };
        // The windows inside the cut (half a window of slack for a grid that does not divide
        // the period).
        let slack = self
            .windows
            .back()
            .map_or(0, |w| w.window.duration.to_nanos() / 2);
        let used: Vec<&BearingLoads> = self
            .windows
            .iter()
            .filter(|w| {
                let s = w.header.stamp.to_nanos();
                s >= start && s + w.window.duration.to_nanos() <= cut + slack
            })
            .collect();
        match fit(
            &sens,
            &used,
            &self.track,
            (self.carrier_per_sun, self.planet_per_relative_sun),
            (speed, torque),
            &self.settings,
            &self.frame_id,
        ) {
            Ok(e) => self.reports.push(LiveReport::Estimate(Box::new(e))),
            Err(message) => self.state(format!("no estimate: {message}"), false),
        }
        true
    }
}

/// One fit of the windows `used` with the sensitivity `sens`.
fn fit(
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
    let w = super::weights(&z_meas, &nominal, &sigmas, m, &settings.options);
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
                    .is_some_and(|i| i.outcome == super::tolerances::Outcome::Outside),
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
