//! The Engine's inputs: checking and taking operating points, joint states, error sets,
//! measured loads and load samples, and counting the rejected ones.

use crate::input::{self, InputError, OperatingSample};
use crate::measured::{self, Bearing};
use crate::{Assembled, Engine, MAX_PENDING_ERRORS, MAX_STAMP_LEAD, NS};
use gearbox_core::manufacturing::ManufacturingErrors;
use gearbox_msgs as msgs;

impl Engine {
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
    pub(crate) fn close_measured(&mut self) -> Vec<Assembled> {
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
}
