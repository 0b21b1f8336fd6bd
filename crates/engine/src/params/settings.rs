//! The typed settings the parameters hold: the engine's run-time settings, the settings that
//! rebuild the model, and the live estimator's and input topics' (read at start).

use crate::input::{InputLimits, InputMode};
use crate::residuals::ResidualSettings;
use gearbox_core::config::GearboxConfig;

/// Settings of the engine that can change while it runs (each takes effect at the next
/// window boundary).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinSettings {
    /// Publish windows per second [Hz], in [1, 1000] (default 100); a window is the nearest
    /// whole number (≥ 1) of internal steps.
    pub publish_rate: f64,
    /// An operating point older than this makes the twin STALE [s], in [0.01, 60] (default 0.5).
    pub input_timeout: f64,
    /// Catch-up bound [s], in [0, 10] (default 0.5): behind the clock by more than this at a
    /// window boundary, the model skips ahead to the clock instead of catching up. Half a
    /// second absorbs the stalls a shared VM gives a thread (the soaks: 0.10–0.14 s at once
    /// when the hypervisor steals the twin's CPU, 0.13 s of disk writeback), which a model at
    /// 3× real time makes up in half that time with nothing skipped; only an overload that
    /// lasts skips ahead. The price: in such a stall, windows arrive up to that much late,
    /// flagged CATCHING_UP.
    pub max_lag: f64,
    /// Hold or interpolate the operating point between messages (default hold).
    pub input_mode: InputMode,
    /// Windows within this time of the model's start or reset are flagged SETTLING [s], in
    /// [0, 10] (default 0.03: the start-up transient decays in ~5 ms with μ = 479 /s).
    pub settle_time: f64,
    /// Limits of an acceptable operating point.
    pub limits: InputLimits,
    /// Residual thresholds and normalisation.
    pub residuals: ResidualSettings,
}

impl Default for TwinSettings {
    fn default() -> Self {
        TwinSettings {
            publish_rate: 100.0,
            input_timeout: 0.5,
            max_lag: 0.5,
            input_mode: InputMode::Hold,
            settle_time: 0.03,
            limits: InputLimits::default(),
            residuals: ResidualSettings::default(),
        }
    }
}

/// Settings that rebuild the model (it restarts from rest, flagged SETTLING).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSettings {
    /// Rayleigh mass coefficient μ [1/s].
    pub mass_coefficient: f64,
    /// Rayleigh stiffness coefficient η [s].
    pub stiffness_coefficient: f64,
    /// Internal time step [s].
    pub time_step: f64,
    /// HHT-α parameter [-].
    pub hht_alpha: f64,
}

impl ModelSettings {
    /// The configuration's values.
    pub fn of(cfg: &GearboxConfig) -> Self {
        ModelSettings {
            mass_coefficient: cfg.damping.mass_coefficient.si(),
            stiffness_coefficient: cfg.damping.stiffness_coefficient.si(),
            time_step: cfg.solver.time_step.si(),
            hht_alpha: cfg.solver.hht_alpha,
        }
    }

    /// `cfg` with these values.
    pub fn applied_to(&self, cfg: &GearboxConfig) -> GearboxConfig {
        let mut c = cfg.clone();
        c.damping.mass_coefficient = gearbox_core::units::Rate(self.mass_coefficient);
        c.damping.stiffness_coefficient = gearbox_core::units::Time(self.stiffness_coefficient);
        c.solver.time_step = gearbox_core::units::Time(self.time_step);
        c.solver.hht_alpha = self.hht_alpha;
        c
    }
}

/// The live estimator's parameters (`identify.*`, read at start).
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyParams {
    pub enabled: bool,
    /// Measured data per estimate [s].
    pub window: f64,
    /// Measured time between estimates [s].
    pub period: f64,
    /// Relative move of speed or torque that recomputes the sensitivities [-].
    pub retune_fraction: f64,
    /// Tolerances file; empty: none.
    pub tolerances: String,
}

impl Default for IdentifyParams {
    fn default() -> Self {
        IdentifyParams {
            enabled: false,
            window: 2.0,
            period: 1.0,
            retune_fraction: 0.05,
            tolerances: String::new(),
        }
    }
}

/// Where the operating point comes from (parameter `input_source`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InputSource {
    /// `gearbox_twin_msgs/OperatingPoint` on `operating_point`.
    #[default]
    OperatingPoint,
    /// `sensor_msgs/JointState` on `joint_states`: the velocity and effort of one joint.
    JointStates,
}

/// Which input topics the node reads (`input_source`, `joint_state.*`, `measured.*`; read at
/// start).
#[derive(Debug, Clone, PartialEq)]
pub struct InputParams {
    pub source: InputSource,
    /// The joint of `joint_states` (`joint_state.joint_name`).
    pub joint_name: String,
    /// Subscribe `measured/wrench/<bearing>` (`measured.wrench_topics`).
    pub wrench_topics: bool,
}

impl Default for InputParams {
    fn default() -> Self {
        InputParams {
            source: InputSource::OperatingPoint,
            joint_name: "input_shaft".into(),
            wrench_topics: false,
        }
    }
}
