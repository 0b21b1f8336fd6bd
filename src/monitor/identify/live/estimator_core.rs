//! [`LiveCore`], the live estimator's state machine: the operating points received, the
//! measured windows kept, when to (re)compute the sensitivity in the background and when to fit.

use super::super::IdentifyError;
use super::fit::fit;
use super::steady::{LiveSensitivity, live_sensitivity};
use super::{LiveInput, LiveReport, LiveSettings};
use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::geometry::GearSet;
use crate::msgs::BearingLoads;
use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::Duration;

/// The operating points received: (stamp [ns], speed, torque, sun angle at the stamp [rad]),
/// the angle integrated from the first one with the speed held between stamps (as the twin
/// holds it and as `identify` integrates it).
#[derive(Debug, Default)]
pub(super) struct Track {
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
    pub(super) fn sun_angle(&self, t: i64) -> Option<f64> {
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
pub(super) fn relative(a: f64, b: f64) -> f64 {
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
    pub(super) sensitivity: Option<Arc<LiveSensitivity>>,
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
        let (cps, ppr) = super::super::ratios(&set);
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
