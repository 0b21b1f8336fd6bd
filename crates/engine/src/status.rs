//! The Engine's health: its counters since start, the `TwinStatus` it reports (state, lag,
//! input age, step times) and the /diagnostics array built from them.

use crate::{Engine, NS, steps_per_third_mesh_harmonic};
use gearbox_msgs::{
    self as msgs, PublishWindow as W, TwinStatus as S, builtin_interfaces::Duration,
    diagnostic_msgs,
};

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

impl Engine {
    /// The engine's state at clock time `now` [ns], as after a window with `flags`.
    pub(crate) fn status_at(&self, now: i64, flags: u32) -> msgs::TwinStatus {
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
