//! The real-time-decimated twin engine (DESIGN.md §2): drives the real [`Model`] in fixed
//! internal steps against a pacing clock, holds or interpolates the operating point between
//! messages, aggregates publish windows into the output messages, aligns measured loads for
//! residuals, and accounts for real-time factor, lag, input age and solver health.
//!
//! The engine never reads a clock and never touches DDS: its owner passes the pacing clock's
//! time (wall clock, or `/clock` under `use_sim_time`) to [`Engine::advance`], which steps the
//! model up to that time, at most one window per call. Model time `t` is mapped onto ROS time
//! as `epoch + t`, where the epoch is the first operating point's stamp, so stamps are in
//! model time and on the clock's time line. Input stamps must be on that time line: one more
//! than [`MAX_STAMP_LEAD`] ahead of the clock is rejected (naming `header.stamp`), since the
//! model would wait for it. That holds for every input (operating points, error sets, measured
//! loads), against the clock as the engine last saw it (`Engine::new`, `advance`,
//! `push_operating_point`).
//!
//! Bounded state (docs/reliability.md): the operating-point track keeps the samples model time
//! has not passed yet, at most [`input::MAX_TRACK_LEN`], error sets
//! waiting for their stamps at most [`MAX_PENDING_ERRORS`] (a further one is rejected, naming
//! the queue), measurements waiting for their window 200 (crates/engine/src/residuals.rs). With the
//! stamp lead bounded, nothing waits longer than [`MAX_STAMP_LEAD`] of clock time.
//!
//! Determinism: what the model computes depends only on the inputs' stamps, never on when
//! they arrived. Model time 0 is the first operating point's stamp (the step grid and the
//! windows start there), the operating point at a step is taken from the stamps of the
//! samples around the step's end, and an error set applies from the first step that ends
//! after its stamp. So an offline replay of a bag and a live node fed by `play` (which sends
//! inputs ahead of `/clock`) compute the same windows.
//!
//! Policy when the model falls behind: at each window boundary, if model time is behind the
//! clock by more than `max_lag`, the model skips ahead to the clock (model time jumps, the
//! skipped steps are counted, the next window is flagged FLAG_SKIPPED_AHEAD and the status
//! says SKIPPED_AHEAD); otherwise it computes windows back to back (CATCHING_UP) until it has
//! caught up. Tests drive it with a simulated clock, never with wall time.
//!
//! Here: the engine, its construction and its stepping through windows; the inputs are taken
//! in `intake`, the counters, status and diagnostics are in `status`.

pub mod demo;
pub mod input;
pub mod measured;
pub mod params;
pub mod residuals;
pub mod window;

mod intake;
mod status;

pub use status::{Counters, LostInputs};

use gearbox_core::config::GearboxConfig;
use gearbox_core::contact::LcpStatus;
use gearbox_core::fe::tables::Tables;
use gearbox_core::manufacturing::ManufacturingErrors;
use gearbox_core::model::{Model, ModelError, StepInput};
use gearbox_msgs::{self as msgs, PublishWindow as W};
use input::{InputError, OperatingSample, OperatingTrack};
use measured::SampleAssembler;
use params::{ModelSettings, TwinSettings};
use residuals::ResidualAligner;
use std::collections::VecDeque;
use std::time::Instant;
use window::{WindowAccumulator, WindowMessages, WindowMeta};

/// Nanoseconds per second.
const NS: f64 = 1e9;
/// How far ahead of the clock an input's stamp may be [ns]: `play` sends inputs up to 1 s
/// early; a larger lead means the publisher stamps on another time line (wall clock against
/// `use_sim_time`, or the reverse).
pub const MAX_STAMP_LEAD: i64 = 2_000_000_000;
/// How many accepted error sets may wait for their stamps at once: far more than a publisher
/// that changes errors at 1 kHz with stamps on the clock ever has waiting (it has none: each
/// applies at the next step), few enough that a flood of future-stamped sets holds tens of
/// kB at most (a set has at most one entry per planet in each list).
pub const MAX_PENDING_ERRORS: usize = 64;
/// Clock span over which the real-time factor is measured [ns].
const RTF_SPAN: i64 = 500_000_000;

/// Model steps per period of the third sun–planet mesh harmonic at sun speed `speed` [rad/s]
/// and time step `dt` [s]; `None` at standstill. That harmonic sits next to the sun's
/// translational modes; how well a step resolves it decides how close the peak loads come to
/// the converged ones: at 1620 rpm, against the 1e-6 s reference of the time-step sweep,
/// HHT-α keeps the planet peaks within 4.1% at 11.6 steps (dt = 5e-5 s) and 6.6% at 5.8
/// (1e-4 s), the presets' SDIRK3 within 3.7% at 5.8 (docs/model.md,
/// tests/model_converges_in_time_step.rs). Planet means converge at any step.
pub fn steps_per_third_mesh_harmonic(
    set: &gearbox_core::geometry::GearSet,
    speed: f64,
    dt: f64,
) -> Option<f64> {
    let f = set.kinematics_at(speed).mesh_frequency;
    (f > 0.0).then(|| 1.0 / (3.0 * f * dt))
}

/// Fewest steps per third-mesh-harmonic period at which a scheme's loads were measured within
/// the real-time floor of issue 16 (planet means 1%, peaks 5%; the sun's mean to 4 kHz and its
/// third harmonic 5%) on the OH-58 sweep (docs/model.md, "Time integration"), a little below
/// the measured point: SDIRK3 at 1e-4 s (5.8 steps at 1620 rpm); SDIRK2 from 2.5e-5 s (23);
/// HHT-α only from 1e-5 s (58: its planet peaks hold from 5e-5 s, 11.6 steps, but the sun's
/// third harmonic is 33% low there, which the warning must say).
pub fn steps_needed(scheme: gearbox_core::config::Scheme) -> f64 {
    use gearbox_core::config::Scheme;
    match scheme {
        Scheme::Sdirk3 => 5.5,
        Scheme::Sdirk2 => 23.0,
        Scheme::Hht => 55.0,
    }
}

/// Why the engine could not be built or reconfigured.
#[derive(Debug, thiserror::Error)]
pub enum TwinError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("time step {0} s is not a positive whole number of nanoseconds")]
    TimeStep(f64),
}

/// Everything one finished window produces.
#[derive(Debug, Clone)]
pub struct WindowOutputs {
    pub messages: WindowMessages,
    /// The engine's state after the window (also the content of /diagnostics).
    pub status: msgs::TwinStatus,
    /// Residuals of measurements that were waiting for this window.
    pub residuals: Vec<msgs::LoadResiduals>,
    /// Measured windows assembled from load samples (`measured/wrench/*`,
    /// `measured/load_samples`) that closed with this window; their residuals are in
    /// `residuals`.
    pub measured: Vec<msgs::BearingLoads>,
}

/// A measured window assembled from load samples ([`measured::SampleAssembler`]) and its
/// residual.
pub type Assembled = (msgs::BearingLoads, Option<msgs::LoadResiduals>);

/// What a call of [`Engine::advance`] did.
#[derive(Debug, Clone)]
pub enum Progress {
    /// No valid operating point yet: the model has not started.
    Idle,
    /// Caught up with the clock; the current window completes at this clock time [ns].
    Waiting { window_end: i64 },
    /// A window completed.
    Window(Box<WindowOutputs>),
}

/// The twin engine: the real model plus pacing, inputs, windows and residuals.
pub struct Engine {
    cfg: GearboxConfig,
    tables: Tables,
    model: Model,
    settings: TwinSettings,
    model_settings: ModelSettings,
    frame_id: String,
    planets: usize,
    sun_teeth: usize,
    ring_teeth: usize,
    dt_ns: i64,
    epoch: i64,
    /// Model time reached: the end of the last step [ns after the epoch].
    model_ns: i64,
    next_step: u64,
    started: bool,
    settle_until: i64,
    window: WindowAccumulator,
    window_start: i64,
    window_first_step: u64,
    window_steps: usize,
    window_flags: u32,
    window_step_time: (f64, f64),
    steps_per_window: usize,
    track: OperatingTrack,
    /// Accepted error sets waiting for their stamp [ns of ROS time], in stamp order (sets of
    /// equal stamps in arrival order); at most [`MAX_PENDING_ERRORS`].
    pending_errors: VecDeque<(i64, ManufacturingErrors)>,
    /// The pacing clock's time when the engine last saw it [ns]: the reference of the stamp
    /// checks of error sets and measured loads, which carry no receipt time.
    clock_seen: i64,
    pending_model: Option<ModelSettings>,
    errors_msg: msgs::ManufacturingErrors,
    aligner: ResidualAligner,
    /// Load samples waiting for their windows.
    assembler: SampleAssembler,
    counters: Counters,
    last_skip: Option<(f64, u64)>,
    last_window_clock: Option<(i64, u64)>,
    rtf: f64,
    last_rejection: Option<InputError>,
    last_model_error: Option<String>,
}

/// Steps per window at `rate` [Hz] with steps of `dt` [s]: the nearest whole number, ≥ 1.
pub fn steps_per_window(rate: f64, dt: f64) -> usize {
    ((1.0 / (rate * dt)).round() as usize).max(1)
}

fn dt_ns(dt: f64) -> Result<i64, TwinError> {
    let ns = (dt * NS).round() as i64;
    if ns > 0 {
        Ok(ns)
    } else {
        Err(TwinError::TimeStep(dt))
    }
}

impl Engine {
    /// Builds the engine on the real model of `cfg` (with its FE tables). `clock_now` is the
    /// pacing clock's time [ns]: model time 0 maps onto it.
    pub fn new(
        cfg: &GearboxConfig,
        tables: &Tables,
        settings: TwinSettings,
        frame_id: &str,
        clock_now: i64,
    ) -> Result<Engine, TwinError> {
        let model = Model::new(cfg, tables)?;
        let set = model.gear_set();
        let planet_angles: Vec<f64> = set.planets.iter().map(|p| p.angle).collect();
        let (planets, sun_teeth, ring_teeth) = (planet_angles.len(), set.sun.teeth, set.ring.teeth);
        let dt = model.time_step();
        let spw = steps_per_window(settings.publish_rate, dt);
        Ok(Engine {
            cfg: cfg.clone(),
            tables: tables.clone(),
            settings,
            model_settings: ModelSettings::of(cfg),
            frame_id: frame_id.to_string(),
            planets,
            sun_teeth,
            ring_teeth,
            dt_ns: dt_ns(dt)?,
            epoch: clock_now,
            model_ns: 0,
            next_step: 0,
            started: false,
            settle_until: 0,
            window: WindowAccumulator::new(planet_angles, spw),
            window_start: 0,
            window_first_step: 0,
            window_steps: 0,
            window_flags: 0,
            window_step_time: (0.0, 0.0),
            steps_per_window: spw,
            track: OperatingTrack::default(),
            pending_errors: VecDeque::with_capacity(MAX_PENDING_ERRORS),
            clock_seen: clock_now,
            pending_model: None,
            errors_msg: Default::default(),
            aligner: ResidualAligner::default(),
            assembler: SampleAssembler::new(planets, frame_id),
            counters: Counters::default(),
            last_skip: None,
            last_window_clock: None,
            rtf: 0.0,
            last_rejection: None,
            last_model_error: None,
            model,
        })
    }

    /// Number of planets of the gear set.
    pub fn planets(&self) -> usize {
        self.planets
    }

    /// Teeth of sun and ring.
    pub fn teeth(&self) -> (usize, usize) {
        (self.sun_teeth, self.ring_teeth)
    }

    /// The internal time step [s].
    pub fn time_step(&self) -> f64 {
        self.model.time_step()
    }

    /// Internal steps per publish window.
    pub fn steps_per_window(&self) -> usize {
        self.steps_per_window
    }

    /// The settings in force.
    pub fn settings(&self) -> &TwinSettings {
        &self.settings
    }

    /// Counters since start.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The ROS time of model time 0 [ns].
    pub fn epoch(&self) -> i64 {
        self.epoch
    }

    /// The most recent rejected input, if any.
    pub fn last_rejection(&self) -> Option<&InputError> {
        self.last_rejection.as_ref()
    }

    /// The newest accepted operating point.
    pub fn operating_point(&self) -> Option<&OperatingSample> {
        self.track.latest()
    }

    /// Replaces the run-time settings; they take effect at the next window boundary.
    pub fn set_settings(&mut self, settings: TwinSettings) {
        self.settings = settings;
    }

    /// Rebuilds the model with new damping or solver settings at the next window boundary
    /// (it restarts from rest, flagged SETTLING). An invalid combination is reported by the
    /// rebuild and the current model stays.
    pub fn set_model_settings(&mut self, m: ModelSettings) {
        if m != self.model_settings {
            self.pending_model = Some(m);
        }
    }

    /// The input samples lost below the twin since start (the node's count).
    pub fn set_lost_inputs(&mut self, lost: LostInputs) {
        self.counters.lost = lost;
    }

    /// The clock time at which the current window completes [ns] (once started).
    pub fn window_end(&self) -> Option<i64> {
        self.started.then(|| {
            self.epoch
                + self.window_start
                + self.dt_ns * self.steps_per_window.max(self.window_steps) as i64
        })
    }

    /// Steps the model up to clock time `now` [ns], at most one window per call.
    pub fn advance(&mut self, now: i64) -> Progress {
        self.clock_seen = now;
        if !self.started {
            if self.track.latest().is_none() {
                return Progress::Idle;
            }
            self.started = true;
            // Model time 0 is the first operating point's stamp: the step grid and the
            // windows depend on the inputs only, not on when the first one arrived. One
            // that is older than `max_lag` makes the first window skip ahead to the clock.
            if let Some(first) = self.track.first() {
                self.epoch = first.stamp;
            }
            self.model_ns = 0;
            self.settle_until = self.model_ns + (self.settings.settle_time * NS) as i64;
            self.begin_window(now);
        }
        let clock = now - self.epoch;
        if self.window_steps == 0 {
            self.window_boundary(clock);
        }
        loop {
            if self.window_steps >= self.steps_per_window {
                return Progress::Window(Box::new(self.finish_window(now)));
            }
            if self.model_ns + self.dt_ns > clock {
                return Progress::Waiting {
                    window_end: self.window_end().unwrap_or(now),
                };
            }
            self.step();
        }
    }

    /// At a window boundary: rebuild the model, re-size the window, skip ahead if too far
    /// behind.
    fn window_boundary(&mut self, clock: i64) {
        if let Some(m) = self.pending_model.take() {
            match self.rebuild(m) {
                Ok(()) => self.last_model_error = None,
                Err(e) => self.last_model_error = Some(e.to_string()),
            }
        }
        let spw = steps_per_window(self.settings.publish_rate, self.model.time_step());
        self.steps_per_window = spw;
        let lag = clock - self.model_ns;
        if lag as f64 > self.settings.max_lag * NS {
            let steps = (lag / self.dt_ns) as u64;
            self.model_ns += steps as i64 * self.dt_ns;
            self.next_step += steps;
            self.counters.skipped_steps += steps;
            self.counters.skip_events += 1;
            self.last_skip = Some((lag as f64 / NS, steps));
            self.window_start = self.model_ns;
            self.window_first_step = self.next_step;
            self.window_flags |= W::FLAG_SKIPPED_AHEAD;
        }
    }

    fn rebuild(&mut self, m: ModelSettings) -> Result<(), TwinError> {
        let cfg = m.applied_to(&self.cfg);
        let mut model = Model::new(&cfg, &self.tables)?;
        model.set_errors(self.model.errors())?;
        let dt = dt_ns(model.time_step())?;
        // Keep model time on the new step grid.
        self.model_ns = self.model_ns / dt * dt;
        self.window_start = self.model_ns;
        self.dt_ns = dt;
        self.model = model;
        self.model_settings = m;
        self.settle_until = self.model_ns + (self.settings.settle_time * NS) as i64;
        Ok(())
    }

    fn begin_window(&mut self, now: i64) {
        self.window.clear();
        self.window_start = self.model_ns;
        self.window_first_step = self.next_step;
        self.window_steps = 0;
        self.window_flags = 0;
        self.window_step_time = (0.0, 0.0);
        if self.last_window_clock.is_none() {
            self.last_window_clock = Some((now, self.counters.steps));
        }
    }

    fn step(&mut self) {
        let end = self.model_ns + self.dt_ns;
        let stamp_end = self.epoch + end;
        while self
            .pending_errors
            .front()
            .is_some_and(|(stamp, _)| *stamp < stamp_end)
        {
            let Some((_, e)) = self.pending_errors.pop_front() else {
                break;
            };
            // The same set again (e.g. the parameters declared at start) changes nothing.
            let changed = !self.model.errors().equivalent(&e);
            match self.model.set_errors(&e) {
                Ok(()) => {
                    self.errors_msg = input::errors_to_msg(&e);
                    if changed {
                        self.window_flags |= W::FLAG_ERRORS_CHANGED;
                    }
                }
                Err(err) => self.last_model_error = Some(err.to_string()),
            }
        }
        // Samples older than this step are needed by no later one (bounded by model time, so
        // a model behind its clock takes the same samples as a replay).
        self.track.prune_before(stamp_end);
        let (speed, torque) = self
            .track
            .at(stamp_end, self.settings.input_mode)
            .unwrap_or((0.0, 0.0));
        if let Some(s) = self.track.latest()
            && (stamp_end - s.received) as f64 > self.settings.input_timeout * NS
        {
            self.window_flags |= W::FLAG_STALE_INPUT;
        }
        if end <= self.settle_until {
            self.window_flags |= W::FLAG_SETTLING;
        }
        let offset = (self.model_ns - self.window_start) as f64 / NS;
        let t0 = Instant::now();
        match self.model.step(&StepInput {
            sun_speed: speed,
            sun_torque: torque,
        }) {
            Ok(out) => {
                if out.lcp.status != LcpStatus::Solved {
                    self.counters.unsolved_steps += 1;
                }
                if out.contact_incomplete {
                    self.counters.incomplete_contact_steps += 1;
                }
                self.window.add(out, offset);
            }
            Err(e) => {
                self.counters.quarantined_steps += 1;
                self.window_flags |= W::FLAG_QUARANTINED;
                self.last_model_error = Some(e.to_string());
            }
        }
        let took = t0.elapsed().as_secs_f64();
        self.window_step_time.0 += took;
        self.window_step_time.1 = self.window_step_time.1.max(took);
        self.model_ns = end;
        self.next_step += 1;
        self.window_steps += 1;
        self.counters.steps += 1;
    }

    fn finish_window(&mut self, now: i64) -> WindowOutputs {
        let dt = self.model.time_step();
        let meta = WindowMeta {
            stamp: self.epoch + self.window_start,
            first_step: self.window_first_step,
            step_size: dt,
            duration: (self.model_ns - self.window_start) as f64 / NS,
            flags: self.window_flags,
            frame_id: self.frame_id.clone(),
        };
        let messages = self.window.messages(&meta);
        let mut residuals = self
            .aligner
            .add_predicted(&messages.bearing_loads, &self.settings.residuals);
        self.assembler.add_window(&messages.bearing_loads);
        self.clock_seen = now;
        let mut measured = Vec::new();
        for (m, r) in self.close_measured() {
            residuals.extend(r);
            measured.push(m);
        }
        self.counters.windows += 1;
        // Real-time factor: model time computed per second of clock, over at least 0.5 s of
        // clock (a single window's span is too short to measure on a jittery clock).
        if let Some((t, steps)) = self.last_window_clock
            && now - t >= RTF_SPAN
        {
            self.rtf = (self.counters.steps - steps) as f64 * dt / ((now - t) as f64 / NS);
            self.last_window_clock = Some((now, self.counters.steps));
        }
        let status = self.status_at(now, self.window_flags);
        self.begin_window(now);
        WindowOutputs {
            messages,
            status,
            residuals,
            measured,
        }
    }
}

#[cfg(test)]
mod tests {
    //! The start-up warning's thresholds against the measured sweep (docs/model.md, "Time
    //! integration"): the closed form 1 / (3 f_mesh dt) at the OH-58's 1620 rpm (f_mesh =
    //! 572.8 Hz) puts the presets' SDIRK3 at 1e-4 s (5.8 steps, within the floor) above its
    //! threshold, and HHT-α at 5e-5 s (11.6 steps: planet peaks right, the sun's third
    //! harmonic 33% low) and 2.5e-5 s below its own, 1e-5 s (58 steps, within 5%) above.
    use super::*;
    use gearbox_core::config::{GearboxConfig, OH58_4PLANET_YAML, Scheme};

    #[test]
    fn the_warning_thresholds_follow_the_sweep() {
        let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).unwrap();
        let set = gearbox_core::geometry::GearSet::new(&cfg).unwrap();
        let speed = 1620.0 * std::f64::consts::PI / 30.0;
        let steps = |dt| steps_per_third_mesh_harmonic(&set, speed, dt).unwrap();
        assert!((steps(1e-4) - 5.82).abs() < 0.01, "{}", steps(1e-4));
        assert!(steps(1e-4) >= steps_needed(Scheme::Sdirk3));
        assert!(steps(2e-4) < steps_needed(Scheme::Sdirk3));
        assert!(steps(5e-5) < steps_needed(Scheme::Hht));
        assert!(steps(2.5e-5) < steps_needed(Scheme::Hht));
        assert!(steps(1e-5) >= steps_needed(Scheme::Hht));
        assert!(steps(2.5e-5) >= steps_needed(Scheme::Sdirk2));
        assert!(steps_per_third_mesh_harmonic(&set, 0.0, 1e-4).is_none());
    }
}
