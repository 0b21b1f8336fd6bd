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

pub mod demo;
pub mod input;
pub mod measured;
pub mod params;
pub mod residuals;
pub mod window;

use gearbox_core::config::GearboxConfig;
use gearbox_core::contact::LcpStatus;
use gearbox_core::fe::tables::Tables;
use gearbox_core::manufacturing::ManufacturingErrors;
use gearbox_core::model::{Model, ModelError, StepInput};
use gearbox_msgs::{
    self as msgs, PublishWindow as W, TwinStatus as S, builtin_interfaces::Duration,
    diagnostic_msgs,
};
use input::{InputError, OperatingSample, OperatingTrack};
use measured::{Bearing, SampleAssembler};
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

/// Counters since start.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    pub steps: u64,
    pub skipped_steps: u64,
    pub skip_events: u64,
    pub quarantined_steps: u64,
    pub unsolved_steps: u64,
    /// Steps that left a contact candidate out (`StepOutput::contact_incomplete`).
    pub incomplete_contact_steps: u64,
    pub windows: u64,
    /// Every rejected input, of any topic (the sum of the three below and of rejections on
    /// other grounds, e.g. another message type on an input topic).
    pub rejected_inputs: u64,
    /// Rejected `operating_point` messages.
    pub rejected_operating_points: u64,
    /// Rejected `manufacturing_errors` messages.
    pub rejected_error_sets: u64,
    /// Rejected `measured/bearing_loads` messages.
    pub rejected_measured: u64,
    /// Rejected `joint_states` messages.
    pub rejected_joint_states: u64,
    /// Rejected load samples (`measured/wrench/*`, `measured/load_samples`).
    pub rejected_measured_samples: u64,
    /// Input samples lost below the twin (DDS), as the node counts them.
    pub lost: LostInputs,
}

/// Input samples their writers sent that never reached the twin, per topic: gaps in each
/// writer's sequence numbers (a best-effort writer's samples lost on the wire, a reader's
/// keep-last depth overflowing under a flood), counted by the node (src/node/input.rs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LostInputs {
    pub operating_points: u64,
    pub error_sets: u64,
    pub measured: u64,
    pub joint_states: u64,
    /// `measured/wrench/*` and `measured/load_samples`.
    pub measured_samples: u64,
}

impl LostInputs {
    pub fn total(&self) -> u64 {
        self.operating_points
            + self.error_sets
            + self.measured
            + self.joint_states
            + self.measured_samples
    }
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

    /// Records an input rejected before it reached the engine (e.g. undecodable).
    pub fn reject(&mut self, e: InputError) {
        self.counters.rejected_inputs += 1;
        match e.topic {
            "operating_point" => self.counters.rejected_operating_points += 1,
            "manufacturing_errors" => self.counters.rejected_error_sets += 1,
            "measured/bearing_loads" => self.counters.rejected_measured += 1,
            input::JOINT_STATES => self.counters.rejected_joint_states += 1,
            t if t == measured::LOAD_SAMPLES_TOPIC || t.starts_with("measured/wrench/") => {
                self.counters.rejected_measured_samples += 1
            }
            _ => {}
        }
        self.last_rejection = Some(e);
    }

    /// Error sets waiting for their stamps (at most [`MAX_PENDING_ERRORS`]).
    pub fn pending_error_sets(&self) -> usize {
        self.pending_errors.len()
    }

    /// Records a rejection; an accepted message clears the last rejection of its topic from
    /// the inputs diagnostic (the count stays).
    fn checked<T>(&mut self, topic: &str, r: Result<T, InputError>) -> Result<T, InputError> {
        match &r {
            Err(e) => self.reject(e.clone()),
            Ok(_) => {
                if self
                    .last_rejection
                    .as_ref()
                    .is_some_and(|e| e.topic == topic)
                {
                    self.last_rejection = None;
                }
            }
        }
        r
    }

    /// Takes an operating point received at clock time `now` [ns]. A rejected one leaves the
    /// last valid operating point in force.
    pub fn push_operating_point(
        &mut self,
        msg: &msgs::OperatingPoint,
        now: i64,
    ) -> Result<(), InputError> {
        self.clock_seen = now;
        let stamp = msg.header.stamp.to_nanos();
        let r = input::validate_operating_point(msg, &self.settings.limits)
            .and_then(|()| input::check_stamp("operating_point", stamp, now, MAX_STAMP_LEAD));
        self.checked("operating_point", r)?;
        self.accept_operating_point(msg, now);
        Ok(())
    }

    /// Takes a `sensor_msgs/JointState` received at clock time `now` [ns]: the velocity and
    /// effort of joint `joint` become the operating point, exactly as an `OperatingPoint`
    /// message of that stamp, speed and torque would ([`input::operating_point_from_joint_state`]);
    /// returns that operating point. A rejected one names the JointState's field and leaves the
    /// last valid operating point in force.
    pub fn push_joint_state(
        &mut self,
        msg: &msgs::sensor_msgs::JointState,
        joint: &str,
        now: i64,
    ) -> Result<msgs::OperatingPoint, InputError> {
        self.clock_seen = now;
        let stamp = msg.header.stamp.to_nanos();
        let r = input::operating_point_from_joint_state(msg, joint, &self.settings.limits)
            .and_then(|op| {
                input::check_stamp(input::JOINT_STATES, stamp, now, MAX_STAMP_LEAD)?;
                Ok(op)
            });
        let op = self.checked(input::JOINT_STATES, r)?;
        self.accept_operating_point(&op, now);
        Ok(op)
    }

    /// Takes a `geometry_msgs/WrenchStamped` of `bearing` from its topic `topic`
    /// ([`measured::sample_from_wrench`]): the measured windows it completes, each with its
    /// residual.
    pub fn push_wrench(
        &mut self,
        msg: &msgs::geometry_msgs::WrenchStamped,
        bearing: Bearing,
        topic: &'static str,
    ) -> Result<Vec<Assembled>, InputError> {
        let stamp = self.sample_stamp(msg.header.stamp.to_nanos());
        let r = measured::sample_from_wrench(msg, bearing, topic, stamp, &self.frame_id).and_then(
            |s| {
                if matches!(bearing, Bearing::Planet(i) if i >= self.planets) {
                    return Err(InputError {
                        topic,
                        field: "(topic)".into(),
                        value: format!("{bearing:?}"),
                        range: format!("a planet of the gear set ({})", self.planets),
                    });
                }
                input::check_stamp(
                    topic,
                    msg.header.stamp.to_nanos(),
                    self.clock_seen,
                    MAX_STAMP_LEAD,
                )?;
                Ok(s)
            },
        );
        let sample = self.checked(topic, r)?;
        self.assembler.push(sample);
        Ok(self.close_measured())
    }

    /// Takes a `MeasuredBearingLoads` ([`measured::samples_from_loads`]): the measured windows
    /// it completes, each with its residual.
    pub fn push_load_samples(
        &mut self,
        msg: &msgs::MeasuredBearingLoads,
    ) -> Result<Vec<Assembled>, InputError> {
        const TOPIC: &str = measured::LOAD_SAMPLES_TOPIC;
        let stamp = self.sample_stamp(msg.header.stamp.to_nanos());
        let r =
            measured::samples_from_loads(msg, self.planets, stamp, &self.frame_id).and_then(|s| {
                input::check_stamp(
                    TOPIC,
                    msg.header.stamp.to_nanos(),
                    self.clock_seen,
                    MAX_STAMP_LEAD,
                )?;
                Ok(s)
            });
        for s in self.checked(TOPIC, r)? {
            self.assembler.push(s);
        }
        Ok(self.close_measured())
    }

    /// A sample's stamp: its header's, or the clock's as last seen when that is zero.
    fn sample_stamp(&self, stamp: i64) -> i64 {
        if stamp == 0 { self.clock_seen } else { stamp }
    }

    /// The measured windows the assembler can close now, each with its residual.
    fn close_measured(&mut self) -> Vec<Assembled> {
        self.assembler
            .close_ready(self.clock_seen)
            .into_iter()
            .map(|m| {
                let r = self
                    .aligner
                    .add_measured(m.clone(), &self.settings.residuals);
                (m, r)
            })
            .collect()
    }

    /// Load samples waiting for their windows, and those that found none since start.
    pub fn measured_samples(&self) -> (usize, u64) {
        (self.assembler.waiting(), self.assembler.unmatched)
    }

    fn accept_operating_point(&mut self, msg: &msgs::OperatingPoint, now: i64) {
        let stamp = msg.header.stamp.to_nanos();
        self.track.push(OperatingSample {
            stamp: if stamp == 0 { now } else { stamp },
            received: now,
            speed: msg.input_speed,
            torque: msg.input_torque,
        });
    }

    /// Takes an error set; it applies from the first internal step that ends after its
    /// stamp (at the next step when the stamp is zero or already past). Sets apply in stamp
    /// order, so one stamped ahead never holds back a later one stamped before it. Rejected:
    /// a stamp more than [`MAX_STAMP_LEAD`] ahead of the clock (as for an operating point;
    /// stamp 0, e.g. a set given as parameters, applies at once), and a set that finds
    /// [`MAX_PENDING_ERRORS`] sets already waiting.
    pub fn push_errors(&mut self, msg: &msgs::ManufacturingErrors) -> Result<(), InputError> {
        const TOPIC: &str = "manufacturing_errors";
        let stamp = msg.header.stamp.to_nanos();
        let r = input::errors_from_msg(msg, self.planets, self.sun_teeth, self.ring_teeth)
            .and_then(|set| {
                input::check_stamp(TOPIC, stamp, self.clock_seen, MAX_STAMP_LEAD)?;
                if self.pending_errors.len() >= MAX_PENDING_ERRORS {
                    return Err(InputError {
                        topic: TOPIC,
                        field: "header.stamp".into(),
                        value: format!(
                            "{:.3} s, with {} sets already waiting for their stamps",
                            stamp as f64 / NS,
                            self.pending_errors.len()
                        ),
                        range: format!(
                            "at most {MAX_PENDING_ERRORS} error sets waiting for their stamps \
                             (stamp 0 or on the clock's time line applies at the next step)"
                        ),
                    });
                }
                Ok(set)
            });
        let set = self.checked(TOPIC, r)?;
        let at = self.pending_errors.partition_point(|(s, _)| *s <= stamp);
        self.pending_errors.insert(at, (stamp, set));
        Ok(())
    }

    /// Applies an error set given as parameters (already validated by the parameter layer,
    /// checked again here) at the next internal step.
    pub fn set_errors(&mut self, set: &ManufacturingErrors) -> Result<(), InputError> {
        self.push_errors(&input::errors_to_msg(set))
    }

    /// Takes measured bearing loads: their residual if the window containing their stamp has
    /// been computed (else they wait for it).
    pub fn push_measured(
        &mut self,
        msg: msgs::BearingLoads,
    ) -> Result<Option<msgs::LoadResiduals>, InputError> {
        const TOPIC: &str = "measured/bearing_loads";
        let stamp = msg.header.stamp.to_nanos();
        let r = input::validate_measured(&msg, self.planets, &self.frame_id)
            .and_then(|()| input::check_stamp(TOPIC, stamp, self.clock_seen, MAX_STAMP_LEAD));
        self.checked(TOPIC, r)?;
        Ok(self.aligner.add_measured(msg, &self.settings.residuals))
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

    /// The engine's state at clock time `now` [ns], as after a window with `flags`.
    fn status_at(&self, now: i64, flags: u32) -> msgs::TwinStatus {
        let lag = ((now - self.epoch - self.model_ns) as f64 / NS).max(0.0);
        let input_age = self
            .track
            .latest()
            .map(|s| ((now - s.received) as f64 / NS).max(0.0))
            .unwrap_or(f64::INFINITY);
        let window_len = self.steps_per_window as f64 * self.model.time_step();
        let mut notes = Vec::new();
        let state = if !self.started {
            notes.push("waiting for a valid operating_point".to_string());
            S::STATE_STARTING
        } else if flags & W::FLAG_STALE_INPUT != 0 {
            notes.push(format!(
                "no valid operating_point for {input_age:.3} s (input_timeout {} s): the model runs on the last one",
                self.settings.input_timeout
            ));
            // A skip in the same window is said too (the state can name only one).
            if flags & W::FLAG_SKIPPED_AHEAD != 0 {
                let (behind, steps) = self.last_skip.unwrap_or((0.0, 0));
                notes.push(format!(
                    "and fell {behind:.3} s behind the clock (max_lag {} s): skipped {steps} steps ahead",
                    self.settings.max_lag
                ));
            }
            S::STATE_STALE
        } else if flags & W::FLAG_SKIPPED_AHEAD != 0 {
            let (behind, steps) = self.last_skip.unwrap_or((0.0, 0));
            notes.push(format!(
                "fell {behind:.3} s behind the clock (max_lag {} s): skipped {steps} steps ahead",
                self.settings.max_lag
            ));
            S::STATE_SKIPPED_AHEAD
        } else if lag > window_len {
            notes.push(format!(
                "{lag:.3} s behind the clock, catching up (max_lag {} s)",
                self.settings.max_lag
            ));
            S::STATE_CATCHING_UP
        } else {
            S::STATE_RUNNING
        };
        if flags & W::FLAG_QUARANTINED != 0
            && let Some(e) = &self.last_model_error
        {
            notes.push(format!("quarantined step: {e}"));
        }
        let n = self.window_steps.max(1) as f64;
        msgs::TwinStatus {
            header: msgs::std_msgs::Header {
                stamp: msgs::builtin_interfaces::Time::from_nanos(now),
                frame_id: self.frame_id.clone(),
            },
            state,
            message: notes.join("; "),
            model_time: msgs::builtin_interfaces::Time::from_nanos(self.epoch + self.model_ns),
            real_time_factor: self.rtf,
            lag: Duration::from_secs_f64(lag),
            // Infinite before any operating point: the largest Duration.
            input_age: Duration::from_secs_f64(input_age),
            step_count: self.counters.steps,
            skipped_steps: self.counters.skipped_steps,
            quarantined_steps: self.counters.quarantined_steps,
            step_time_mean: Duration::from_secs_f64(self.window_step_time.0 / n),
            step_time_max: Duration::from_secs_f64(self.window_step_time.1),
            errors: self.errors_msg.clone(),
        }
    }

    /// The current state at `now` [ns] between windows (e.g. while idle).
    pub fn status(&self, now: i64) -> msgs::TwinStatus {
        let input_stale = self
            .track
            .latest()
            .is_some_and(|s| (now - s.received) as f64 > self.settings.input_timeout * NS);
        self.status_at(now, if input_stale { W::FLAG_STALE_INPUT } else { 0 })
    }

    /// /diagnostics content: the engine's state and the inputs' health.
    /// The DiagnosticArray of `status`, its statuses named `<name>: engine` and
    /// `<name>: inputs` (`name`: the node's fully qualified name, e.g. `/plant1/twin_a`).
    pub fn diagnostics(
        &self,
        status: &msgs::TwinStatus,
        name: &str,
        hardware_id: &str,
    ) -> msgs::diagnostic_msgs::DiagnosticArray {
        diagnostics(status, self, name, hardware_id)
    }
}

fn kv(key: &str, value: impl std::fmt::Display) -> diagnostic_msgs::KeyValue {
    diagnostic_msgs::KeyValue {
        key: key.into(),
        value: value.to_string(),
    }
}

/// The DiagnosticArray of a status: `<name>: engine` (level by state) and `<name>: inputs`
/// (WARN with the last rejection, naming the field and range), `name` the node's fully
/// qualified name, so that the twins of many gearboxes are told apart.
fn diagnostics(
    status: &msgs::TwinStatus,
    engine: &Engine,
    name: &str,
    hardware_id: &str,
) -> diagnostic_msgs::DiagnosticArray {
    use diagnostic_msgs::DiagnosticStatus as D;
    let level = match status.state {
        S::STATE_RUNNING => D::OK,
        S::STATE_STALE => D::STALE,
        S::STATE_FAULT => D::ERROR,
        _ => D::WARN,
    };
    let state = match status.state {
        S::STATE_STARTING => "STARTING",
        S::STATE_RUNNING => "RUNNING",
        S::STATE_STALE => "STALE",
        S::STATE_CATCHING_UP => "CATCHING_UP",
        S::STATE_SKIPPED_AHEAD => "SKIPPED_AHEAD",
        _ => "FAULT",
    };
    let c = engine.counters;
    let step_time_mean = status.step_time_mean.as_secs_f64();
    let compute_rtf = if step_time_mean > 0.0 {
        engine.time_step() / step_time_mean
    } else {
        0.0
    };
    // Loads of a step that left a contact candidate out may be wrong: never report OK then.
    let incomplete = (c.incomplete_contact_steps > 0).then(|| {
        format!(
            "{} steps left a contact candidate out (at most {} contact unknowns)",
            c.incomplete_contact_steps,
            engine.model.max_contact_unknowns()
        )
    });
    let level = if level == D::OK && incomplete.is_some() {
        D::WARN
    } else {
        level
    };
    let engine_status = D {
        level,
        name: format!("{name}: engine"),
        message: [
            (!status.message.is_empty()).then(|| status.message.clone()),
            incomplete,
        ]
        .into_iter()
        .flatten()
        .fold(state.to_string(), |m, part| format!("{m}: {part}")),
        hardware_id: hardware_id.into(),
        values: vec![
            kv("state", state),
            kv(
                "model_time [s]",
                format!("{:.6}", status.model_time.as_secs_f64()),
            ),
            kv(
                "real_time_factor",
                format!("{:.3}", status.real_time_factor),
            ),
            kv("compute_real_time_factor", format!("{compute_rtf:.3}")),
            kv("lag [s]", format!("{:.6}", status.lag.as_secs_f64())),
            kv(
                "input_age [s]",
                if status.input_age == Duration::MAX {
                    "inf".to_string()
                } else {
                    format!("{:.6}", status.input_age.as_secs_f64())
                },
            ),
            kv("step_time_mean [s]", format!("{step_time_mean:.3e}")),
            kv(
                "step_time_max [s]",
                format!("{:.3e}", status.step_time_max.as_secs_f64()),
            ),
            kv("time_step [s]", engine.time_step()),
            // How well the step resolves the sun's response ([`steps_per_third_mesh_harmonic`]).
            kv(
                "steps_per_third_mesh_harmonic",
                engine
                    .track
                    .latest()
                    .and_then(|s| {
                        steps_per_third_mesh_harmonic(
                            engine.model.gear_set(),
                            s.speed,
                            engine.time_step(),
                        )
                    })
                    .map_or("n/a (no speed)".to_string(), |n| format!("{n:.2}")),
            ),
            kv("steps_per_window", engine.steps_per_window),
            kv("steps", c.steps),
            kv("skipped_steps", c.skipped_steps),
            kv("skip_events", c.skip_events),
            kv("quarantined_steps", c.quarantined_steps),
            kv("lcp_unsolved_steps", c.unsolved_steps),
            kv("contact_incomplete_steps", c.incomplete_contact_steps),
            kv("max_contact_unknowns", engine.model.max_contact_unknowns()),
            kv("windows", c.windows),
            kv("residuals_unmatched", engine.aligner.unmatched),
            kv("measured_samples_waiting", engine.assembler.waiting()),
            kv("measured_samples_unmatched", engine.assembler.unmatched),
            kv(
                "model_error",
                engine.last_model_error.as_deref().unwrap_or("none"),
            ),
        ],
    };
    let counts = [
        kv("rejected_inputs", c.rejected_inputs),
        kv(
            "rejected_inputs.operating_point",
            c.rejected_operating_points,
        ),
        kv(
            "rejected_inputs.manufacturing_errors",
            c.rejected_error_sets,
        ),
        kv(
            "rejected_inputs.measured/bearing_loads",
            c.rejected_measured,
        ),
        kv("rejected_inputs.joint_states", c.rejected_joint_states),
        kv(
            "rejected_inputs.measured_samples",
            c.rejected_measured_samples,
        ),
        kv("pending_error_sets", engine.pending_errors.len()),
        kv("lost_inputs", c.lost.total()),
        kv("lost_inputs.operating_point", c.lost.operating_points),
        kv("lost_inputs.manufacturing_errors", c.lost.error_sets),
        kv("lost_inputs.measured/bearing_loads", c.lost.measured),
        kv("lost_inputs.joint_states", c.lost.joint_states),
        kv("lost_inputs.measured_samples", c.lost.measured_samples),
    ];
    let inputs = match &engine.last_rejection {
        Some(e) => D {
            level: D::WARN,
            name: format!("{name}: inputs"),
            message: e.to_string(),
            hardware_id: hardware_id.into(),
            values: [
                kv("topic", e.topic),
                kv("field", &e.field),
                kv("value", &e.value),
                kv("valid_range", &e.range),
            ]
            .into_iter()
            .chain(counts)
            .collect(),
        },
        // The counts are since start: an input accepted after a rejection clears the
        // rejection's WARN, never the count.
        None => D {
            level: D::OK,
            name: format!("{name}: inputs"),
            message: {
                let mut m = if c.rejected_inputs == 0 {
                    "all inputs valid".to_string()
                } else {
                    format!(
                        "the latest inputs are valid ({} rejected since start)",
                        c.rejected_inputs
                    )
                };
                if c.lost.total() > 0 {
                    m.push_str(&format!(
                        "; {} input samples lost before reaching the twin",
                        c.lost.total()
                    ));
                }
                m
            },
            hardware_id: hardware_id.into(),
            values: counts.to_vec(),
        },
    };
    diagnostic_msgs::DiagnosticArray {
        header: status.header.clone(),
        status: vec![engine_status, inputs],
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
