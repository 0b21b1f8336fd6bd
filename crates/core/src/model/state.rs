//! The model's state between steps (the degrees of freedom, their rates, the nominal motion
//! reached and the last input) and the nominal motion over a step that it and the next input
//! make.

use super::StepInput;
use crate::geometry::GearSet;

/// What a step starts from and leaves for the next: the only data besides the contact
/// solver's warm start ([`super::lcp::ContactLcp`]) that carries from step to step.
pub(super) struct State {
    /// Model time [s].
    pub(super) time: f64,
    /// Displacements, velocities and accelerations of the degrees of freedom (global frame, SI).
    pub(super) q: Vec<f64>,
    pub(super) v: Vec<f64>,
    pub(super) a: Vec<f64>,
    /// HHT-α: the external and inertial loads of the last step's end.
    pub(super) force_prev: Vec<f64>,
    /// Nominal sun and carrier angles and planet spin reached [rad].
    pub(super) sun_angle: f64,
    pub(super) carrier_angle: f64,
    pub(super) planet_spin: f64,
    /// The last step's input (none before the first step).
    pub(super) speed_prev: Option<f64>,
    pub(super) torque_prev: Option<f64>,
}

impl State {
    /// At rest at time 0, `n` degrees of freedom.
    pub(super) fn new(n: usize) -> State {
        State {
            time: 0.0,
            q: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            force_prev: vec![0.0; n],
            sun_angle: 0.0,
            carrier_angle: 0.0,
            planet_spin: 0.0,
            speed_prev: None,
            torque_prev: None,
        }
    }

    /// The nominal motion over a step of `dt` from this state to `input` at its end.
    pub(super) fn motion(&self, input: &StepInput, set: &GearSet, dt: f64) -> Motion {
        let (zs, zp, zr) = (
            set.sun.teeth as f64,
            set.planet.teeth as f64,
            set.ring.teeth as f64,
        );
        let carrier_ratio = zs / (zs + zr);
        Motion {
            dt,
            w0: self.speed_prev.unwrap_or(input.sun_speed),
            w1: input.sun_speed,
            torque0: self.torque_prev.unwrap_or(input.sun_torque),
            torque1: input.sun_torque,
            carrier_ratio,
            spin_ratio: -(1.0 - carrier_ratio) * zs / zp,
            start: (self.sun_angle, self.carrier_angle, self.planet_spin),
        }
    }

    /// Takes the step: the time, the nominal motion at its end `end`, and its input.
    pub(super) fn advance(&mut self, end: &NominalPose, input: &StepInput, dt: f64) {
        self.time += dt;
        self.sun_angle = end.sun_angle;
        self.carrier_angle = end.carrier_angle;
        self.planet_spin = end.planet_spin;
        self.speed_prev = Some(input.sun_speed);
        self.torque_prev = Some(input.sun_torque);
    }
}

/// The nominal motion over one step: the measured speed varies linearly over the step
/// (trapezoidal angles), and so does the torque.
#[derive(Debug, Clone, Copy)]
pub(super) struct Motion {
    dt: f64,
    /// Sun speed [rad/s] and torque [N·m] at the start and the end of the step.
    w0: f64,
    w1: f64,
    torque0: f64,
    torque1: f64,
    carrier_ratio: f64,
    spin_ratio: f64,
    /// Sun angle, carrier angle and planet spin at the start [rad].
    start: (f64, f64, f64),
}

impl Motion {
    /// The pose at instant c ∈ (0, 1] of the step; at c = 1 every figure is the one the
    /// HHT step has always used, to the bit.
    pub(super) fn at(&self, c: f64) -> NominalPose {
        let (w0, w1, dt, start) = (self.w0, self.w1, self.dt, self.start);
        let accel = (w1 - w0) / dt;
        let speed = (1.0 - c) * w0 + c * w1;
        let sun_turn = 0.5 * (c * dt) * (w0 + speed);
        NominalPose {
            sun_angle: start.0 + sun_turn,
            carrier_angle: start.1 + sun_turn * self.carrier_ratio,
            planet_spin: start.2 + sun_turn * self.spin_ratio,
            carrier_speed: speed * self.carrier_ratio,
            sun_accel: accel,
            carrier_accel: accel * self.carrier_ratio,
            spin_ratio: self.spin_ratio,
            carrier_ratio: self.carrier_ratio,
            sun_torque: (1.0 - c) * self.torque0 + c * self.torque1,
        }
    }
}

/// The nominal (rigid, error-free) motion at one instant of a step, and the loads it makes.
#[derive(Debug, Clone, Copy)]
pub(super) struct NominalPose {
    pub(super) sun_angle: f64,
    pub(super) carrier_angle: f64,
    pub(super) planet_spin: f64,
    pub(super) carrier_speed: f64,
    pub(super) sun_accel: f64,
    pub(super) carrier_accel: f64,
    /// Planet spin and carrier speed per unit sun speed.
    pub(super) spin_ratio: f64,
    pub(super) carrier_ratio: f64,
    pub(super) sun_torque: f64,
}
