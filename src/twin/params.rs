//! The node's settings as ROS parameters: one table of names, descriptions, units, ranges and
//! defaults ([`SPECS`]), validation that names the parameter and its range, and the ROS-2-style
//! params YAML file (`/**: ros__parameters:` or `<node name>: ros__parameters:`).
//!
//! Nothing here touches DDS: `node` declares the table with ros2-client, runs [`ParamSet::check`]
//! as the parameter validator and [`ParamSet::apply`] when a value is set.

use super::input::{InputLimits, InputMode};
use super::residuals::ResidualSettings;
use crate::config::GearboxConfig;
use crate::errors::{MAX_ERROR, ManufacturingErrors};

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
        c.damping.mass_coefficient = crate::units::Rate(self.mass_coefficient);
        c.damping.stiffness_coefficient = crate::units::Time(self.stiffness_coefficient);
        c.solver.time_step = crate::units::Time(self.time_step);
        c.solver.hht_alpha = self.hht_alpha;
        c
    }
}

/// A parameter value (the subset of ROS parameter types the node uses).
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Integer(i64),
    Double(f64),
    String(String),
    DoubleArray(Vec<f64>),
    Bool(bool),
}

/// The type of a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    Integer,
    Double,
    String,
    DoubleArray,
    /// Only `use_sim_time` (ros2-client's own parameter).
    Bool,
}

/// One declared parameter.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    pub name: &'static str,
    pub kind: ParamKind,
    /// What it does and its unit.
    pub description: &'static str,
    /// Numeric range [from, to] (for arrays: of each element), if any.
    pub range: Option<(f64, f64)>,
    /// The range in words (also for strings).
    pub constraints: &'static str,
    /// Set only at start (params file); the parameter services refuse to change it.
    pub read_only: bool,
}

const fn spec(
    name: &'static str,
    kind: ParamKind,
    description: &'static str,
    range: Option<(f64, f64)>,
    constraints: &'static str,
) -> ParamSpec {
    ParamSpec {
        name,
        kind,
        description,
        range,
        constraints,
        read_only: false,
    }
}

/// `s`, read only.
const fn read_only(s: ParamSpec) -> ParamSpec {
    ParamSpec {
        read_only: true,
        ..s
    }
}

/// ros2-client's built-in `use_sim_time`, described like ours.
pub const USE_SIM_TIME: ParamSpec = spec(
    "use_sim_time",
    ParamKind::Bool,
    "Pace the model against /clock (rosgraph_msgs/Clock) instead of the wall clock; the model stops when /clock stops",
    None,
    "true or false",
);

use ParamKind::{Bool, Double, DoubleArray, Integer, String as Str};

/// Every parameter of the node (besides ros2-client's `use_sim_time`).
pub const SPECS: &[ParamSpec] = &[
    spec(
        "publish_rate",
        Double,
        "Publish windows per second [Hz]; a window is the nearest whole number of internal steps",
        Some((1.0, 1000.0)),
        "1 <= value <= 1000 Hz",
    ),
    spec(
        "input_timeout",
        Double,
        "No valid operating_point for longer than this [s] makes the twin STALE",
        Some((0.01, 60.0)),
        "0.01 <= value <= 60 s",
    ),
    spec(
        "max_lag",
        Double,
        "Catch-up bound [s]: behind the clock by more than this, the model skips ahead",
        Some((0.0, 10.0)),
        "0 <= value <= 10 s",
    ),
    spec(
        "input_mode",
        Str,
        "How the operating point is applied between messages: hold or interpolate (linear in the stamps)",
        None,
        "hold or interpolate",
    ),
    spec(
        "settle_time",
        Double,
        "Windows within this time of the model's start or reset are flagged SETTLING [s]",
        Some((0.0, 10.0)),
        "0 <= value <= 10 s",
    ),
    read_only(spec(
        "frame_id",
        Str,
        "frame_id of the output headers: the gearbox's global frame (read at start)",
        None,
        "a non-empty ROS frame name",
    )),
    spec(
        "hardware_id",
        Str,
        "hardware_id of every /diagnostics status: which gearbox this twin watches (default: the configuration's name)",
        None,
        "a non-empty string",
    ),
    spec(
        "limits.max_input_speed",
        Double,
        "Largest accepted input_speed [rad/s]; faster is rejected as a sensor fault",
        Some((1.0, crate::config::MAX_INPUT_SPEED)),
        "1 <= value <= 10000 rad/s",
    ),
    spec(
        "limits.max_input_torque",
        Double,
        "Largest accepted |input_torque| [N*m], of either sign (negative: braking, on the coast flanks); at most the model's bound, 10000 N*m",
        Some((1.0, crate::config::MAX_INPUT_TORQUE)),
        "1 <= value <= 10000 N*m",
    ),
    spec(
        "residuals.threshold",
        Double,
        "Alarm threshold on |normalised mean-load residual| [-]",
        Some((1e-6, 100.0)),
        "1e-6 <= value <= 100",
    ),
    spec(
        "residuals.load_sharing_threshold",
        Double,
        "Alarm threshold on |load sharing residual| [-]",
        Some((1e-6, 1.0)),
        "1e-6 <= value <= 1",
    ),
    spec(
        "residuals.reference_load",
        Double,
        "Load that normalises residuals [N]; 0 uses the predicted mean planet bearing load",
        Some((0.0, 1.0e7)),
        "0 <= value <= 1e7 N",
    ),
    spec(
        "damping.mass_coefficient",
        Double,
        "Rayleigh damping mu of C = mu M + eta K [1/s] (rebuilds the model)",
        Some(crate::config::MASS_COEFFICIENT_RANGE),
        "0 <= value <= 1e5 1/s",
    ),
    spec(
        "damping.stiffness_coefficient",
        Double,
        "Rayleigh damping eta of C = mu M + eta K [s] (rebuilds the model)",
        Some(crate::config::STIFFNESS_COEFFICIENT_RANGE),
        "0 <= value <= 1e-3 s",
    ),
    spec(
        "solver.time_step",
        Double,
        "Internal time step of the model [s] (rebuilds the model)",
        Some(crate::config::TIME_STEP_RANGE),
        "1e-6 <= value <= 1e-3 s",
    ),
    spec(
        "solver.hht_alpha",
        Double,
        "HHT-alpha of the time integration [-]; 0 is Newmark average acceleration (rebuilds the model)",
        Some(crate::config::HHT_ALPHA_RANGE),
        "-1/3 <= value <= 0",
    ),
    read_only(spec(
        "input_source",
        Str,
        "Where the operating point comes from (read at start): operating_point (gearbox_twin_msgs/OperatingPoint on operating_point) or joint_states (sensor_msgs/JointState on joint_states: the velocity [rad/s] and effort [N*m] of joint joint_state.joint_name)",
        None,
        "operating_point or joint_states",
    )),
    read_only(spec(
        "joint_state.joint_name",
        Str,
        "The joint of joint_states whose velocity [rad/s] is the input speed and whose effort [N*m] is the input torque, positive in the direction of input rotation (read at start; with input_source joint_states)",
        None,
        "a joint name: non-empty, no whitespace",
    )),
    read_only(spec(
        "measured.wrench_topics",
        Bool,
        "Also take measured loads from geometry_msgs/WrenchStamped on measured/wrench/sun, measured/wrench/carrier and measured/wrench/planet_1 ... planet_N: force x and y [N] in the bearing's frame, z and torque ignored (read at start)",
        None,
        "true or false",
    )),
    read_only(spec(
        "identify.enabled",
        Bool,
        "Estimate the manufacturing errors while running, from measured/bearing_loads, and publish estimated_errors (read at start)",
        None,
        "true or false",
    )),
    read_only(spec(
        "identify.window",
        Double,
        "Measured data per live estimate [s] (read at start)",
        Some((0.5, 30.0)),
        "0.5 <= value <= 30 s",
    )),
    read_only(spec(
        "identify.period",
        Double,
        "Measured time between live estimates [s] (read at start)",
        Some((0.1, 1.0)),
        "0.1 <= value <= 1 s",
    )),
    read_only(spec(
        "identify.retune_fraction",
        Double,
        "The live sensitivities are recomputed when the window's mean input speed or torque moves by more than this fraction from theirs; a window varying by more is not fitted [-] (read at start)",
        Some((0.01, 0.5)),
        "0.01 <= value <= 0.5",
    )),
    read_only(spec(
        "identify.tolerances",
        Str,
        "Tolerance file of the live estimate (the YAML of `identify --tolerances`); empty: none (read at start)",
        None,
        "a path to a tolerances YAML file, or empty",
    )),
    spec(
        "errors.sun_position_x",
        Double,
        "Sun axis displacement along global x [m]",
        Some((-MAX_ERROR, MAX_ERROR)),
        "|value| <= 0.2 mm",
    ),
    spec(
        "errors.ring_position_x",
        Double,
        "Ring axis displacement along global x [m]",
        Some((-MAX_ERROR, MAX_ERROR)),
        "|value| <= 0.2 mm",
    ),
    spec(
        "errors.planet_radial",
        DoubleArray,
        "Radial pin position error of each planet [m], planet 1 first",
        Some((-MAX_ERROR, MAX_ERROR)),
        "at most one entry per planet, each |value| <= 0.2 mm",
    ),
    spec(
        "errors.planet_tangential",
        DoubleArray,
        "Tangential pin position error of each planet [m], positive against carrier rotation",
        Some((-MAX_ERROR, MAX_ERROR)),
        "at most one entry per planet, each |value| <= 0.2 mm",
    ),
    spec(
        "errors.sun_runout",
        Double,
        "Sun runout along its own x axis [m]",
        Some((-MAX_ERROR, MAX_ERROR)),
        "|value| <= 0.2 mm",
    ),
    spec(
        "errors.ring_runout",
        Double,
        "Ring runout along its own x axis [m]",
        Some((-MAX_ERROR, MAX_ERROR)),
        "|value| <= 0.2 mm",
    ),
    spec(
        "errors.planet_runout",
        DoubleArray,
        "Runout of each planet [m]",
        Some((-MAX_ERROR, MAX_ERROR)),
        "at most one entry per planet, each |value| <= 0.2 mm",
    ),
    spec(
        "errors.planet_thickness",
        DoubleArray,
        "Tooth thickness error of all teeth of each planet [m]",
        Some((-MAX_ERROR, MAX_ERROR)),
        "at most one entry per planet, each |value| <= 0.2 mm",
    ),
    spec(
        "errors.sun_thickness.thickness",
        Double,
        "Tooth thickness error on a run of sun teeth [m]",
        Some((-MAX_ERROR, MAX_ERROR)),
        "|value| <= 0.2 mm",
    ),
    spec(
        "errors.sun_thickness.first_tooth",
        Integer,
        "First sun tooth of the thickness error run",
        Some((0.0, 1000.0)),
        "0 <= value < sun teeth",
    ),
    spec(
        "errors.sun_thickness.tooth_count",
        Integer,
        "Number of sun teeth in the run",
        Some((0.0, 1000.0)),
        "0 <= value <= sun teeth",
    ),
    spec(
        "errors.ring_thickness.thickness",
        Double,
        "Tooth thickness error on a run of ring teeth [m]",
        Some((-MAX_ERROR, MAX_ERROR)),
        "|value| <= 0.2 mm",
    ),
    spec(
        "errors.ring_thickness.first_tooth",
        Integer,
        "First ring tooth of the thickness error run",
        Some((0.0, 1000.0)),
        "0 <= value < ring teeth",
    ),
    spec(
        "errors.ring_thickness.tooth_count",
        Integer,
        "Number of ring teeth in the run",
        Some((0.0, 1000.0)),
        "0 <= value <= ring teeth",
    ),
];

/// The spec of `name`.
pub fn spec_of(name: &str) -> Option<&'static ParamSpec> {
    SPECS.iter().find(|s| s.name == name)
}

/// A numeric range as rcl_interfaces/ParameterDescriptor carries it (step 0: continuous).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NumericRange {
    None,
    /// rcl_interfaces/IntegerRange, both ends included.
    Integer {
        from: i64,
        to: i64,
    },
    /// rcl_interfaces/FloatingPointRange, both ends included (for arrays: of each element).
    FloatingPoint {
        from: f64,
        to: f64,
    },
}

/// What `describe_parameters` answers for one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Descriptor {
    pub name: &'static str,
    pub kind: ParamKind,
    pub description: &'static str,
    /// The range in words (rcl_interfaces' `additional_constraints`).
    pub constraints: String,
    pub read_only: bool,
    pub range: NumericRange,
}

/// Why a parameter value was rejected: names the parameter and its valid range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("parameter `{name}` = {value}: valid range is {range}")]
    OutOfRange {
        name: String,
        value: String,
        range: String,
    },
    #[error("parameter `{name}` has type {expected:?}; got {got}")]
    Type {
        name: String,
        expected: ParamKind,
        got: String,
    },
    #[error("unknown parameter `{name}`")]
    Unknown { name: String },
    #[error("params file {path}: {message}")]
    File { path: String, message: String },
}

/// What part of the engine a change affects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamChange {
    Settings,
    Model,
    Errors,
    /// Read at start only (frame_id).
    Startup,
    /// What `/diagnostics` says (hardware_id), from the next publication on.
    Diagnostics,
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

/// Every parameter's current value, typed.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSet {
    pub settings: TwinSettings,
    pub model: ModelSettings,
    pub errors: ManufacturingErrors,
    pub frame_id: String,
    /// `hardware_id` of the `/diagnostics` statuses.
    pub hardware_id: String,
    /// The live estimator (`identify.*`).
    pub identify: IdentifyParams,
    /// The input topics (`input_source`, `joint_state.*`, `measured.*`).
    pub inputs: InputParams,
    planets: usize,
    sun_teeth: usize,
    ring_teeth: usize,
}

impl ParamSet {
    /// Defaults for a gear set of `cfg` (model settings from the configuration).
    pub fn new(cfg: &GearboxConfig, planets: usize, sun_teeth: usize, ring_teeth: usize) -> Self {
        ParamSet {
            settings: TwinSettings::default(),
            model: ModelSettings::of(cfg),
            errors: ManufacturingErrors::default(),
            frame_id: "gearbox".into(),
            hardware_id: cfg.name.clone(),
            identify: IdentifyParams::default(),
            inputs: InputParams::default(),
            planets,
            sun_teeth,
            ring_teeth,
        }
    }

    /// The current value of every parameter, in [`SPECS`] order.
    pub fn values(&self) -> Vec<(&'static str, ParamValue)> {
        SPECS
            .iter()
            .filter_map(|s| self.get(s.name).map(|v| (s.name, v)))
            .collect()
    }

    /// The value of `name`.
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        use ParamValue as V;
        let s = &self.settings;
        let e = &self.errors;
        Some(match name {
            "publish_rate" => V::Double(s.publish_rate),
            "input_timeout" => V::Double(s.input_timeout),
            "max_lag" => V::Double(s.max_lag),
            "input_mode" => V::String(
                match s.input_mode {
                    InputMode::Hold => "hold",
                    InputMode::Interpolate => "interpolate",
                }
                .into(),
            ),
            "settle_time" => V::Double(s.settle_time),
            "frame_id" => V::String(self.frame_id.clone()),
            "hardware_id" => V::String(self.hardware_id.clone()),
            "limits.max_input_speed" => V::Double(s.limits.max_input_speed),
            "limits.max_input_torque" => V::Double(s.limits.max_input_torque),
            "residuals.threshold" => V::Double(s.residuals.threshold),
            "residuals.load_sharing_threshold" => V::Double(s.residuals.load_sharing_threshold),
            "residuals.reference_load" => V::Double(s.residuals.reference_load),
            "damping.mass_coefficient" => V::Double(self.model.mass_coefficient),
            "damping.stiffness_coefficient" => V::Double(self.model.stiffness_coefficient),
            "solver.time_step" => V::Double(self.model.time_step),
            "solver.hht_alpha" => V::Double(self.model.hht_alpha),
            "input_source" => V::String(
                match self.inputs.source {
                    InputSource::OperatingPoint => "operating_point",
                    InputSource::JointStates => "joint_states",
                }
                .into(),
            ),
            "joint_state.joint_name" => V::String(self.inputs.joint_name.clone()),
            "measured.wrench_topics" => V::Bool(self.inputs.wrench_topics),
            "identify.enabled" => V::Bool(self.identify.enabled),
            "identify.window" => V::Double(self.identify.window),
            "identify.period" => V::Double(self.identify.period),
            "identify.retune_fraction" => V::Double(self.identify.retune_fraction),
            "identify.tolerances" => V::String(self.identify.tolerances.clone()),
            "errors.sun_position_x" => V::Double(e.sun_position_x),
            "errors.ring_position_x" => V::Double(e.ring_position_x),
            "errors.planet_radial" => V::DoubleArray(e.planet_radial.clone()),
            "errors.planet_tangential" => V::DoubleArray(e.planet_tangential.clone()),
            "errors.sun_runout" => V::Double(e.sun_runout),
            "errors.ring_runout" => V::Double(e.ring_runout),
            "errors.planet_runout" => V::DoubleArray(e.planet_runout.clone()),
            "errors.planet_thickness" => V::DoubleArray(e.planet_thickness.clone()),
            "errors.sun_thickness.thickness" => V::Double(e.sun_thickness.thickness),
            "errors.sun_thickness.first_tooth" => V::Integer(e.sun_thickness.first_tooth as i64),
            "errors.sun_thickness.tooth_count" => V::Integer(e.sun_thickness.tooth_count as i64),
            "errors.ring_thickness.thickness" => V::Double(e.ring_thickness.thickness),
            "errors.ring_thickness.first_tooth" => V::Integer(e.ring_thickness.first_tooth as i64),
            "errors.ring_thickness.tooth_count" => V::Integer(e.ring_thickness.tooth_count as i64),
            _ => return None,
        })
    }

    /// The descriptor of `name` (also `use_sim_time`): description, constraints, read-only flag
    /// and numeric range, with the tooth ranges of this gear set (first_tooth < teeth,
    /// tooth_count <= teeth).
    pub fn descriptor(&self, name: &str) -> Option<Descriptor> {
        let s = if name == USE_SIM_TIME.name {
            &USE_SIM_TIME
        } else {
            spec_of(name)?
        };
        let teeth = if name.starts_with("errors.sun_thickness.") {
            self.sun_teeth as i64
        } else {
            self.ring_teeth as i64
        };
        let (range, constraints) = match (s.kind, s.range) {
            (ParamKind::Integer, Some(_)) if name.ends_with(".first_tooth") => (
                NumericRange::Integer {
                    from: 0,
                    to: teeth - 1,
                },
                format!("0 <= value <= {} (a tooth of the gear)", teeth - 1),
            ),
            (ParamKind::Integer, Some(_)) if name.ends_with(".tooth_count") => (
                NumericRange::Integer { from: 0, to: teeth },
                format!("0 <= value <= {teeth} teeth"),
            ),
            (ParamKind::Integer, Some((lo, hi))) => (
                NumericRange::Integer {
                    from: lo as i64,
                    to: hi as i64,
                },
                s.constraints.to_string(),
            ),
            (ParamKind::Double | ParamKind::DoubleArray, Some((lo, hi))) => (
                NumericRange::FloatingPoint { from: lo, to: hi },
                match s.kind {
                    ParamKind::DoubleArray => {
                        format!("{} ({} planets)", s.constraints, self.planets)
                    }
                    _ => s.constraints.to_string(),
                },
            ),
            _ => (NumericRange::None, s.constraints.to_string()),
        };
        Some(Descriptor {
            name: s.name,
            kind: s.kind,
            description: s.description,
            constraints,
            read_only: s.read_only,
            range,
        })
    }

    /// Whether `value` would be accepted for `name` (nothing changes).
    pub fn check(&self, name: &str, value: &ParamValue) -> Result<ParamChange, ParamError> {
        self.clone().apply(name, value)
    }

    /// Sets `name` to `value` after checking its type and range; on error nothing changes.
    pub fn apply(&mut self, name: &str, value: &ParamValue) -> Result<ParamChange, ParamError> {
        let spec = spec_of(name).ok_or_else(|| ParamError::Unknown { name: name.into() })?;
        let out_of_range = |v: String| ParamError::OutOfRange {
            name: name.into(),
            value: v,
            range: spec.constraints.into(),
        };
        let type_error = || ParamError::Type {
            name: name.into(),
            expected: spec.kind,
            got: format!("{value:?}"),
        };
        let in_range = |v: f64| {
            spec.range
                .is_none_or(|(lo, hi)| v.is_finite() && v >= lo && v <= hi)
        };
        let mut next = self.clone();
        let change = match (spec.kind, value) {
            (ParamKind::Double, ParamValue::Double(v)) => {
                if !in_range(*v) {
                    return Err(out_of_range(format!("{v}")));
                }
                next.set_double(name, *v)
            }
            (ParamKind::Integer, ParamValue::Integer(v)) => {
                if !in_range(*v as f64) {
                    return Err(out_of_range(format!("{v}")));
                }
                next.set_integer(name, *v as usize)
            }
            (ParamKind::DoubleArray, ParamValue::DoubleArray(v)) => {
                if v.len() > self.planets {
                    return Err(ParamError::OutOfRange {
                        name: name.into(),
                        value: format!("{} entries", v.len()),
                        range: format!("at most one entry per planet ({})", self.planets),
                    });
                }
                if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !in_range(**x)) {
                    return Err(ParamError::OutOfRange {
                        name: format!("{name}[{i}]"),
                        value: format!("{x}"),
                        range: spec.constraints.into(),
                    });
                }
                next.set_array(name, v.clone())
            }
            (ParamKind::String, ParamValue::String(v)) => match name {
                "input_mode" => {
                    next.settings.input_mode = match v.as_str() {
                        "hold" => InputMode::Hold,
                        "interpolate" => InputMode::Interpolate,
                        _ => return Err(out_of_range(format!("\"{v}\""))),
                    };
                    ParamChange::Settings
                }
                "hardware_id" => {
                    if v.trim().is_empty() {
                        return Err(out_of_range(format!("\"{v}\"")));
                    }
                    next.hardware_id = v.clone();
                    ParamChange::Diagnostics
                }
                "input_source" => {
                    next.inputs.source = match v.as_str() {
                        "operating_point" => InputSource::OperatingPoint,
                        "joint_states" => InputSource::JointStates,
                        _ => return Err(out_of_range(format!("\"{v}\""))),
                    };
                    ParamChange::Startup
                }
                "joint_state.joint_name" => {
                    if v.is_empty() || v.contains(char::is_whitespace) {
                        return Err(out_of_range(format!("\"{v}\"")));
                    }
                    next.inputs.joint_name = v.clone();
                    ParamChange::Startup
                }
                "identify.tolerances" => {
                    if v.trim() != v.as_str() {
                        return Err(out_of_range(format!("\"{v}\"")));
                    }
                    next.identify.tolerances = v.clone();
                    ParamChange::Startup
                }
                _ => {
                    if v.is_empty() || v.contains(char::is_whitespace) {
                        return Err(out_of_range(format!("\"{v}\"")));
                    }
                    next.frame_id = v.clone();
                    ParamChange::Startup
                }
            },
            (ParamKind::Bool, ParamValue::Bool(b)) => {
                match name {
                    "measured.wrench_topics" => next.inputs.wrench_topics = *b,
                    _ => next.identify.enabled = *b,
                }
                ParamChange::Startup
            }
            // A params file may write a whole number for a double.
            (ParamKind::Double, ParamValue::Integer(v)) => {
                return self.apply(name, &ParamValue::Double(*v as f64));
            }
            _ => return Err(type_error()),
        };
        if change == ParamChange::Errors {
            next.errors
                .validate(self.planets, self.sun_teeth, self.ring_teeth)
                .map_err(|e| ParamError::OutOfRange {
                    name: format!("errors.{}", e.field),
                    value: e.value,
                    range: e
                        .reason
                        .strip_prefix("valid range is ")
                        .unwrap_or(&e.reason)
                        .into(),
                })?;
        }
        *self = next;
        Ok(change)
    }

    fn set_double(&mut self, name: &str, v: f64) -> ParamChange {
        let s = &mut self.settings;
        let e = &mut self.errors;
        match name {
            "publish_rate" => s.publish_rate = v,
            "input_timeout" => s.input_timeout = v,
            "max_lag" => s.max_lag = v,
            "settle_time" => s.settle_time = v,
            "limits.max_input_speed" => s.limits.max_input_speed = v,
            "limits.max_input_torque" => s.limits.max_input_torque = v,
            "residuals.threshold" => s.residuals.threshold = v,
            "residuals.load_sharing_threshold" => s.residuals.load_sharing_threshold = v,
            "residuals.reference_load" => s.residuals.reference_load = v,
            "damping.mass_coefficient" => {
                self.model.mass_coefficient = v;
                return ParamChange::Model;
            }
            "damping.stiffness_coefficient" => {
                self.model.stiffness_coefficient = v;
                return ParamChange::Model;
            }
            "solver.time_step" => {
                self.model.time_step = v;
                return ParamChange::Model;
            }
            "solver.hht_alpha" => {
                self.model.hht_alpha = v;
                return ParamChange::Model;
            }
            "identify.window" => {
                self.identify.window = v;
                return ParamChange::Startup;
            }
            "identify.period" => {
                self.identify.period = v;
                return ParamChange::Startup;
            }
            "identify.retune_fraction" => {
                self.identify.retune_fraction = v;
                return ParamChange::Startup;
            }
            "errors.sun_position_x" => e.sun_position_x = v,
            "errors.ring_position_x" => e.ring_position_x = v,
            "errors.sun_runout" => e.sun_runout = v,
            "errors.ring_runout" => e.ring_runout = v,
            "errors.sun_thickness.thickness" => e.sun_thickness.thickness = v,
            "errors.ring_thickness.thickness" => e.ring_thickness.thickness = v,
            _ => {}
        }
        if name.starts_with("errors.") {
            ParamChange::Errors
        } else {
            ParamChange::Settings
        }
    }

    fn set_integer(&mut self, name: &str, v: usize) -> ParamChange {
        let e = &mut self.errors;
        match name {
            "errors.sun_thickness.first_tooth" => e.sun_thickness.first_tooth = v,
            "errors.sun_thickness.tooth_count" => e.sun_thickness.tooth_count = v,
            "errors.ring_thickness.first_tooth" => e.ring_thickness.first_tooth = v,
            "errors.ring_thickness.tooth_count" => e.ring_thickness.tooth_count = v,
            _ => {}
        }
        ParamChange::Errors
    }

    fn set_array(&mut self, name: &str, v: Vec<f64>) -> ParamChange {
        let e = &mut self.errors;
        match name {
            "errors.planet_radial" => e.planet_radial = v,
            "errors.planet_tangential" => e.planet_tangential = v,
            "errors.planet_runout" => e.planet_runout = v,
            "errors.planet_thickness" => e.planet_thickness = v,
            _ => {}
        }
        ParamChange::Errors
    }

    /// Reads and applies the params YAML file at `path` ([`Self::apply_yaml`]); returns its
    /// `use_sim_time`, if given.
    pub fn apply_file(
        &mut self,
        path: &std::path::Path,
        node_name: &str,
        namespace: &str,
    ) -> Result<Option<bool>, ParamError> {
        let shown = path.display().to_string();
        let text = crate::files::read_text(path, crate::files::MAX_YAML_FILE_BYTES).map_err(
            |message| ParamError::File {
                path: shown.clone(),
                message,
            },
        )?;
        let (_, use_sim_time) = self.apply_sections(&text, &shown, node_name, namespace)?;
        Ok(use_sim_time)
    }

    /// Applies a params YAML file: the `ros__parameters` of every section whose node-name key
    /// matches the node as rcl matches it ([`node_key_matches`]: `/**`, `/**/<name>`,
    /// `/<ns>/*`, `/<ns>/<name>`, a bare `<name>` only in the root namespace; nested namespace
    /// keys joined with `/`), in file order, nested parameter mappings joined with `.`.
    /// Unknown parameters and bad values are errors naming the parameter.
    pub fn apply_yaml(
        &mut self,
        text: &str,
        path: &str,
        node_name: &str,
        namespace: &str,
    ) -> Result<Vec<&'static str>, ParamError> {
        Ok(self.apply_sections(text, path, node_name, namespace)?.0)
    }

    /// [`Self::apply_yaml`], also returning the `use_sim_time` of this node's sections: a
    /// boolean, or refused like every other wrongly typed parameter (`1` and `"yes please"`
    /// were taken as false, issue 20 item 5).
    fn apply_sections(
        &mut self,
        text: &str,
        path: &str,
        node_name: &str,
        namespace: &str,
    ) -> Result<(Vec<&'static str>, Option<bool>), ParamError> {
        let file_err = |message: String| ParamError::File {
            path: path.into(),
            message,
        };
        crate::files::check_yaml_nesting(text).map_err(file_err)?;
        let doc: serde_yaml_ng::Value =
            serde_yaml_ng::from_str(text).map_err(|e| file_err(e.to_string()))?;
        let fqn = fully_qualified(namespace, node_name);
        let mut sections = Vec::new();
        node_sections("", &doc, &mut sections).map_err(file_err)?;
        let mut set = Vec::new();
        let mut use_sim_time = None;
        let mut matched = false;
        for (key, params) in sections {
            if !node_key_matches(&key, &fqn).map_err(file_err)? {
                continue;
            }
            matched = true;
            let (names, sim) = self.apply_values(params, &[])?;
            set.extend(names);
            use_sim_time = sim.or(use_sim_time);
        }
        if !matched {
            return Err(file_err(no_section(node_name, namespace)));
        }
        Ok((set, use_sim_time))
    }

    /// Applies the parameter mapping `params` (a section's `ros__parameters`, or the YAML value
    /// of a `-p` override, whose name is `prefix`); returns the names set and `use_sim_time`.
    pub fn apply_values(
        &mut self,
        params: &serde_yaml_ng::Value,
        prefix: &[&str],
    ) -> Result<(Vec<&'static str>, Option<bool>), ParamError> {
        let mut flat = Vec::new();
        flatten(&prefix.join("."), params, &mut flat);
        let mut set = Vec::new();
        let mut use_sim_time = None;
        for (name, value) in flat {
            if name == "use_sim_time" {
                // ros2-client's own parameter: the node applies it; its type is ours to
                // check (a YAML boolean: true / false).
                use_sim_time = Some(value.as_bool().ok_or_else(|| ParamError::Type {
                    name: name.clone(),
                    expected: ParamKind::Bool,
                    got: format!("{value:?} (valid: true or false)"),
                })?);
                continue;
            }
            let value = yaml_value(&value).ok_or_else(|| ParamError::Type {
                name: name.clone(),
                expected: spec_of(&name).map(|s| s.kind).unwrap_or(ParamKind::String),
                got: format!("{value:?}"),
            })?;
            self.apply(&name, &value)?;
            if let Some(s) = spec_of(&name) {
                set.push(s.name);
            }
        }
        Ok((set, use_sim_time))
    }
}

/// A params file's sections, in file order: each node-name key with its parameters (nested
/// names joined with `.`), as rcl_yaml_param_parser files them.
pub type Sections = Vec<(String, Vec<(String, serde_yaml_ng::Value)>)>;

/// Reads the params file at `path` into [`Sections`]; an error when no section selects the node
/// `node_name` in `namespace` ([`node_key_matches`]) or the file is not a params file.
pub fn read_params_file(
    path: &std::path::Path,
    node_name: &str,
    namespace: &str,
) -> Result<Sections, ParamError> {
    let shown = path.display().to_string();
    let file_err = |message: String| ParamError::File {
        path: shown.clone(),
        message,
    };
    let text =
        crate::files::read_text(path, crate::files::MAX_YAML_FILE_BYTES).map_err(file_err)?;
    crate::files::check_yaml_nesting(&text).map_err(file_err)?;
    let doc: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&text).map_err(|e| file_err(e.to_string()))?;
    let mut sections = Vec::new();
    node_sections("", &doc, &mut sections).map_err(file_err)?;
    let fqn = fully_qualified(namespace, node_name);
    let mut matched = false;
    let mut out = Vec::new();
    for (key, params) in sections {
        matched |= node_key_matches(&key, &fqn).map_err(file_err)?;
        let mut flat = Vec::new();
        flatten("", params, &mut flat);
        out.push((key, flat));
    }
    if !matched {
        return Err(file_err(no_section(node_name, namespace)));
    }
    Ok(out)
}

fn no_section(node_name: &str, namespace: &str) -> String {
    let fqn = fully_qualified(namespace, node_name);
    format!(
        "no section for node `{fqn}`: expected a key that matches it as rcl matches node names \
         (`/**`, `/**/{node_name}`, `{ns}/*` or `{fqn}`; a bare `{node_name}` matches only in \
         the root namespace) with `ros__parameters`",
        ns = namespace.trim_end_matches('/'),
    )
}

/// The fully qualified name of node `name` in `namespace` (`/` or `/a/b`).
pub fn fully_qualified(namespace: &str, name: &str) -> String {
    format!("{}/{name}", namespace.trim_end_matches('/'))
}

/// The node sections of a params file: every `ros__parameters` mapping with the node-name
/// key above it, nested keys joined with `/` as rcl_yaml_param_parser joins a namespace and a
/// node name (`/plant7: {gearbox_twin: {ros__parameters: ...}}` is `/plant7/gearbox_twin`).
fn node_sections<'a>(
    prefix: &str,
    v: &'a serde_yaml_ng::Value,
    out: &mut Vec<(String, &'a serde_yaml_ng::Value)>,
) -> Result<(), String> {
    let map = v.as_mapping().ok_or_else(|| {
        if prefix.is_empty() {
            "expected a mapping of node names".to_string()
        } else {
            format!("section `{prefix}` has no `ros__parameters`")
        }
    })?;
    for (key, child) in map {
        let key = key
            .as_str()
            .ok_or_else(|| format!("a node-name key under `{prefix}` is not a string: {key:?}"))?;
        if key == "ros__parameters" {
            if prefix.is_empty() {
                return Err(
                    "`ros__parameters` at the top level: put it under a node name \
                            (e.g. `/**:`)"
                        .into(),
                );
            }
            out.push((prefix.to_string(), child));
            continue;
        }
        let name = if prefix.is_empty() {
            key.to_string()
        } else {
            format!(
                "{}/{}",
                prefix.trim_end_matches('/'),
                key.trim_start_matches('/')
            )
        };
        node_sections(&name, child, out)?;
    }
    Ok(())
}

/// Whether the node-name key `key` of a params file (or of a `-p node:name:=value` override)
/// selects the node `fqn` (fully qualified, e.g. `/plant7/gearbox_twin`), as rclcpp and rclpy
/// select it (rclcpp `parameter_map_from`, rclpy `_rclpy.cpp`, both on rcl's parsed file):
///
/// > Make sure there is a leading slash on the fully qualified node name
/// > Update the regular expression ["/*" -> "(/\\w+)" and "/**" -> "(/\\w+)*"]
///
/// and the key's expression must match the whole name (`std::regex_match`). So `/**` matches
/// every node, `/**/gearbox_twin` a `gearbox_twin` in any namespace (the root one too),
/// `/plant7/*` any node directly in `/plant7`, and a bare `gearbox_twin` becomes
/// `/gearbox_twin`: only the node in the root namespace. ROS 2's documentation ("Passing ROS
/// arguments to nodes via the command-line", parameters from YAML files): "`*` matches a
/// single token delimited by slashes (`/`)", "`**` matches zero or more tokens delimited by
/// slashes", "Partial matches are not allowed (e.g. `foo*`)": such a key is an error here.
pub fn node_key_matches(key: &str, fqn: &str) -> Result<bool, String> {
    #[derive(Clone, Copy)]
    enum Tok<'a> {
        One,
        Any,
        Name(&'a str),
    }
    let body = key.strip_prefix('/').unwrap_or(key);
    let mut pattern = Vec::new();
    for token in body.split('/') {
        pattern.push(match token {
            "*" => Tok::One,
            "**" => Tok::Any,
            "" => {
                return Err(format!(
                    "node-name key `{key}`: empty token (`//` or a trailing `/`); valid are \
                     `/`-separated tokens, each a name, `*` (one token) or `**` (any number)"
                ));
            }
            t if t.contains('*') => {
                return Err(format!(
                    "node-name key `{key}`: token `{t}` is a partial wildcard; valid are \
                     whole-token wildcards, `*` (one token) or `**` (any number), as in \
                     `/**/gearbox_twin` or `/plant7/*`"
                ));
            }
            t => Tok::Name(t),
        });
    }
    let name: Vec<&str> = fqn.trim_start_matches('/').split('/').collect();
    fn matches(p: &[Tok<'_>], n: &[&str]) -> bool {
        match p.split_first() {
            None => n.is_empty(),
            Some((Tok::Any, rest)) => (0..=n.len()).any(|k| matches(rest, &n[k..])),
            Some((Tok::One, rest)) => !n.is_empty() && matches(rest, &n[1..]),
            Some((Tok::Name(t), rest)) => n.first() == Some(t) && matches(rest, &n[1..]),
        }
    }
    Ok(matches(&pattern, &name))
}

/// `use_sim_time` from a params file, if given (ros2-client owns that parameter).
pub fn yaml_use_sim_time(text: &str) -> Option<bool> {
    let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(text).ok()?;
    doc.as_mapping()?.iter().find_map(|(_, section)| {
        section
            .get("ros__parameters")?
            .get("use_sim_time")?
            .as_bool()
    })
}

fn flatten(prefix: &str, v: &serde_yaml_ng::Value, out: &mut Vec<(String, serde_yaml_ng::Value)>) {
    match v.as_mapping() {
        Some(m) => {
            for (k, child) in m {
                let k = k.as_str().unwrap_or_default();
                let name = if prefix.is_empty() {
                    k.to_string()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, child, out);
            }
        }
        None => out.push((prefix.to_string(), v.clone())),
    }
}

fn yaml_value(v: &serde_yaml_ng::Value) -> Option<ParamValue> {
    use serde_yaml_ng::Value as Y;
    Some(match v {
        Y::Number(n) if n.is_i64() => ParamValue::Integer(n.as_i64()?),
        Y::Number(n) => ParamValue::Double(n.as_f64()?),
        Y::String(s) => ParamValue::String(s.clone()),
        Y::Bool(b) => ParamValue::Bool(*b),
        Y::Sequence(items) => ParamValue::DoubleArray(
            items
                .iter()
                .map(|x| x.as_f64())
                .collect::<Option<Vec<f64>>>()?,
        ),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set() -> ParamSet {
        ParamSet::new(&GearboxConfig::default_preset(), 4, 27, 99)
    }

    #[test]
    fn every_spec_has_a_value_and_a_description() {
        let p = set();
        for s in SPECS {
            assert!(p.get(s.name).is_some(), "{}", s.name);
            assert!(!s.description.is_empty() && !s.constraints.is_empty());
        }
        assert_eq!(p.values().len(), SPECS.len());
        assert_eq!(p.get("solver.time_step"), Some(ParamValue::Double(1e-4)));
    }

    #[test]
    fn identify_parameters_are_read_only_checked_and_read_from_a_params_file() {
        let mut p = set();
        assert_eq!(p.identify, IdentifyParams::default());
        assert!(!p.identify.enabled);
        for name in [
            "identify.enabled",
            "identify.window",
            "identify.period",
            "identify.retune_fraction",
            "identify.tolerances",
        ] {
            assert!(p.descriptor(name).unwrap().read_only, "{name}");
        }
        assert_eq!(
            p.descriptor("identify.enabled").unwrap().kind,
            ParamKind::Bool
        );
        let text = "/**:\n  ros__parameters:\n    identify:\n      enabled: true\n      window: 3.0\n      tolerances: /tmp/t.yaml\n";
        p.apply_yaml(text, "p.yaml", "gearbox_twin", "/").unwrap();
        assert!(p.identify.enabled);
        assert_eq!(p.identify.window, 3.0);
        assert_eq!(p.identify.tolerances, "/tmp/t.yaml");
        let e = p
            .apply("identify.window", &ParamValue::Double(0.1))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("identify.window") && e.contains("0.5 <= value <= 30 s"),
            "{e}"
        );
        let e = p
            .apply("identify.period", &ParamValue::Double(2.0))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("identify.period") && e.contains("0.1 <= value <= 1 s"),
            "{e}"
        );
        let e = p
            .apply("identify.enabled", &ParamValue::Double(1.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("identify.enabled"), "{e}");
        assert_eq!(p.identify.window, 3.0, "a refused value changes nothing");
    }

    #[test]
    fn input_parameters_are_read_only_checked_and_read_from_a_params_file() {
        let mut p = set();
        assert_eq!(p.inputs, InputParams::default());
        assert_eq!(p.inputs.source, InputSource::OperatingPoint);
        for name in [
            "input_source",
            "joint_state.joint_name",
            "measured.wrench_topics",
        ] {
            assert!(p.descriptor(name).unwrap().read_only, "{name}");
        }
        assert_eq!(
            p.get("joint_state.joint_name"),
            Some(ParamValue::String("input_shaft".into()))
        );
        let text = "/**:\n  ros__parameters:\n    input_source: joint_states\n    joint_state:\n      joint_name: sun_shaft\n    measured:\n      wrench_topics: true\n";
        p.apply_yaml(text, "p.yaml", "gearbox_twin", "/").unwrap();
        assert_eq!(
            p.inputs,
            InputParams {
                source: InputSource::JointStates,
                joint_name: "sun_shaft".into(),
                wrench_topics: true,
            }
        );
        assert!(!p.identify.enabled, "another boolean is untouched");
        assert_eq!(
            p.apply("input_source", &ParamValue::String("joint_state".into()))
                .unwrap_err()
                .to_string(),
            "parameter `input_source` = \"joint_state\": valid range is operating_point or joint_states"
        );
        assert_eq!(
            p.apply(
                "joint_state.joint_name",
                &ParamValue::String("sun shaft".into())
            )
            .unwrap_err()
            .to_string(),
            "parameter `joint_state.joint_name` = \"sun shaft\": valid range is a joint name: non-empty, no whitespace"
        );
        assert!(
            p.apply("measured.wrench_topics", &ParamValue::Double(1.0))
                .is_err()
        );
        assert_eq!(
            p.inputs.joint_name, "sun_shaft",
            "a refused value changes nothing"
        );
    }

    /// The parameters that set a configuration quantity take the config's one range (issue 20,
    /// item 6): a value `config check` refuses is refused here, and the reverse; the text a ROS
    /// user reads states the same bounds. Each range's ends are accepted, a step past them not.
    #[test]
    fn model_parameters_use_the_configs_ranges() {
        use crate::config as c;
        for (name, range, text) in [
            (
                "solver.time_step",
                c::TIME_STEP_RANGE,
                "1e-6 <= value <= 1e-3 s",
            ),
            ("solver.hht_alpha", c::HHT_ALPHA_RANGE, "-1/3 <= value <= 0"),
            (
                "damping.mass_coefficient",
                c::MASS_COEFFICIENT_RANGE,
                "0 <= value <= 1e5 1/s",
            ),
            (
                "damping.stiffness_coefficient",
                c::STIFFNESS_COEFFICIENT_RANGE,
                "0 <= value <= 1e-3 s",
            ),
            (
                "limits.max_input_speed",
                (1.0, c::MAX_INPUT_SPEED),
                "1 <= value <= 10000 rad/s",
            ),
        ] {
            let s = spec_of(name).unwrap();
            assert_eq!(s.range, Some(range), "{name}");
            assert_eq!(s.constraints, text, "{name}");
            let mut p = set();
            for ok in [range.0, range.1] {
                p.apply(name, &ParamValue::Double(ok))
                    .unwrap_or_else(|e| panic!("{name} = {ok}: {e}"));
            }
            for bad in [
                range.0 - range.0.abs().max(1e-9) * 1e-3,
                range.1 + range.1.abs().max(1e-9) * 1e-3,
                f64::NAN,
                f64::INFINITY,
            ] {
                let e = p.apply(name, &ParamValue::Double(bad)).unwrap_err();
                assert!(e.to_string().contains(text), "{name} = {bad}: {e}");
            }
        }
        // The config refuses what the parameter refuses: 1.5e-10 s (issue 20's example).
        let mut cfg = GearboxConfig::default_preset();
        cfg.solver.time_step = crate::units::Time(1.5e-10);
        let e = crate::config::format_errors(&cfg.validate().unwrap_err());
        assert!(
            e.contains("solver.time_step") && e.contains("[1e-6, 0.001] s"),
            "{e}"
        );
        let mut p = set();
        assert!(
            p.apply("solver.time_step", &ParamValue::Double(1.5e-10))
                .is_err()
        );
    }

    /// The torque limit's range is the one bound on |torque| (config::MAX_INPUT_TORQUE), and
    /// the text a ROS user reads states it.
    #[test]
    fn the_torque_limit_is_bounded_by_the_one_torque_bound() {
        let max = crate::config::MAX_INPUT_TORQUE;
        let s = spec_of("limits.max_input_torque").unwrap();
        assert_eq!(s.range, Some((1.0, max)));
        assert_eq!(s.constraints, format!("1 <= value <= {max} N*m"));
        assert!(s.description.contains(&format!("{max} N*m")));
        let mut p = set();
        assert_eq!(
            p.get("limits.max_input_torque"),
            Some(ParamValue::Double(max))
        );
        assert!(
            p.apply("limits.max_input_torque", &ParamValue::Double(2000.0))
                .is_ok()
        );
        assert!(
            p.apply("limits.max_input_torque", &ParamValue::Double(max + 1.0))
                .is_err()
        );
    }

    #[test]
    fn descriptors_carry_description_range_and_read_only() {
        let p = set();
        let d = p.descriptor("publish_rate").unwrap();
        assert_eq!(d.kind, ParamKind::Double);
        assert!(d.description.starts_with("Publish windows per second [Hz]"));
        assert_eq!(
            d.range,
            NumericRange::FloatingPoint {
                from: 1.0,
                to: 1000.0
            }
        );
        assert_eq!(d.constraints, "1 <= value <= 1000 Hz");
        assert!(!d.read_only);
        assert!(p.descriptor("frame_id").unwrap().read_only);
        assert_eq!(p.descriptor("frame_id").unwrap().range, NumericRange::None);
        // Tooth ranges follow this gear set (27 sun teeth, 99 ring teeth).
        assert_eq!(
            p.descriptor("errors.sun_thickness.first_tooth")
                .unwrap()
                .range,
            NumericRange::Integer { from: 0, to: 26 }
        );
        assert_eq!(
            p.descriptor("errors.ring_thickness.tooth_count")
                .unwrap()
                .range,
            NumericRange::Integer { from: 0, to: 99 }
        );
        let u = p.descriptor("use_sim_time").unwrap();
        assert_eq!(u.kind, ParamKind::Bool);
        assert!(u.description.contains("/clock"));
        assert!(p.descriptor("nope").is_none());
        for s in SPECS {
            let d = p.descriptor(s.name).unwrap();
            assert_eq!(
                matches!(d.range, NumericRange::None),
                s.range.is_none(),
                "{}",
                s.name
            );
        }
    }

    #[test]
    fn values_are_checked_against_their_ranges() {
        let mut p = set();
        assert_eq!(
            p.apply("publish_rate", &ParamValue::Double(50.0)),
            Ok(ParamChange::Settings)
        );
        assert_eq!(p.settings.publish_rate, 50.0);
        let e = p
            .apply("publish_rate", &ParamValue::Double(0.0))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter `publish_rate` = 0: valid range is 1 <= value <= 1000 Hz"
        );
        assert_eq!(p.settings.publish_rate, 50.0);
        assert!(
            p.apply("publish_rate", &ParamValue::Double(f64::NAN))
                .is_err()
        );
        assert!(matches!(
            p.apply("publish_rate", &ParamValue::String("x".into())),
            Err(ParamError::Type { .. })
        ));
        assert_eq!(
            p.apply("solver.time_step", &ParamValue::Double(2.5e-5)),
            Ok(ParamChange::Model)
        );
        let e = p
            .apply(
                "errors.planet_tangential",
                &ParamValue::DoubleArray(vec![0.0; 5]),
            )
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter `errors.planet_tangential` = 5 entries: valid range is at most one entry per planet (4)"
        );
        let e = p
            .apply(
                "errors.planet_tangential",
                &ParamValue::DoubleArray(vec![0.0, 2e-3]),
            )
            .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("parameter `errors.planet_tangential[1]` = 0.002")
        );
        assert_eq!(
            p.apply(
                "errors.planet_tangential",
                &ParamValue::DoubleArray(vec![25e-6])
            ),
            Ok(ParamChange::Errors)
        );
        assert_eq!(p.errors.planet_tangential, vec![25e-6]);
        let e = p
            .apply("errors.sun_thickness.first_tooth", &ParamValue::Integer(27))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter `errors.sun_thickness` = first_tooth 27 tooth_count 0: valid range is first_tooth < 27 and tooth_count ≤ 27"
        );
        assert!(
            p.apply("input_mode", &ParamValue::String("spline".into()))
                .is_err()
        );
        assert!(p.apply("nope", &ParamValue::Double(1.0)).is_err());
    }

    /// Issue 20, item 5: `use_sim_time` of a wrong type (`1`, `"yes please"`, `"true"` as a
    /// string) in a params file is refused naming it and what is valid, as every other wrongly
    /// typed parameter is, instead of being taken as false; a boolean is returned, and another
    /// node's section is not ours to read. Also: a params file over the size cap is refused.
    #[test]
    fn params_file_use_sim_time_must_be_a_boolean() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("p.yaml");
        let run = |body: &str| {
            std::fs::write(&file, body).unwrap();
            set().apply_file(&file, "gearbox_twin", "/")
        };
        for bad in ["1", "\"yes please\"", "\"true\"", "[true]"] {
            let e = run(&format!(
                "/**:\n  ros__parameters:\n    use_sim_time: {bad}\n"
            ))
            .unwrap_err()
            .to_string();
            assert!(
                e.starts_with("parameter `use_sim_time` has type Bool; got")
                    && e.contains("valid: true or false"),
                "{bad}: {e}"
            );
        }
        for (text, want) in [("true", Some(true)), ("false", Some(false))] {
            let got = run(&format!(
                "/**:\n  ros__parameters:\n    use_sim_time: {text}\n"
            ));
            assert_eq!(got.unwrap(), want, "{text}");
        }
        let other = "/**:\n  ros__parameters:\n    publish_rate: 50\nother:\n  ros__parameters:\n    use_sim_time: true\n";
        assert_eq!(run(other).unwrap(), None);
        let huge = format!(
            "/**:\n  ros__parameters:\n    x: \"{}\"\n",
            "a".repeat(2 << 20)
        );
        let e = run(&huge).unwrap_err().to_string();
        assert!(
            e.contains("larger than the maximum of 1048576 bytes"),
            "{e}"
        );
        let deep = format!("/**:\n  ros__parameters:\n    x: {}\n", "[".repeat(100_000));
        let e = run(&deep).unwrap_err().to_string();
        assert!(e.contains("nested deeper than 64"), "{e}");
    }

    /// rclcpp's `parameter_map_from` (and rclpy's `_rclpy.cpp`): "Make sure there is a leading
    /// slash on the fully qualified node name", then `"/*" -> "(/\\w+)"` and `"/**" ->
    /// "(/\\w+)*"`, matched against the whole name. ROS 2's documentation: "`*` matches a
    /// single token delimited by slashes (`/`)", "`**` matches zero or more tokens delimited by
    /// slashes", "Partial matches are not allowed (e.g. `foo*`)".
    #[test]
    fn node_keys_match_as_rcl_matches_them() {
        let m = |key: &str, fqn: &str| node_key_matches(key, fqn).unwrap();
        // `/**`: zero or more tokens, then nothing: every node.
        for fqn in ["/gearbox_twin", "/plant7/gearbox_twin", "/a/b/c/other"] {
            assert!(m("/**", fqn), "{fqn}");
        }
        // `/**/gearbox_twin`: the node of that name in any namespace, the root one too.
        assert!(m("/**/gearbox_twin", "/gearbox_twin"));
        assert!(m("/**/gearbox_twin", "/plant7/gearbox_twin"));
        assert!(m("/**/gearbox_twin", "/site/plant7/gearbox_twin"));
        assert!(!m("/**/gearbox_twin", "/plant7/twin_b"));
        assert!(!m("/**/gearbox_twin", "/gearbox_twin_2"));
        // `/plant7/*`: one token under /plant7, not deeper, not elsewhere.
        assert!(m("/plant7/*", "/plant7/gearbox_twin"));
        assert!(m("/plant7/*", "/plant7/twin_b"));
        assert!(!m("/plant7/*", "/plant7/sub/gearbox_twin"));
        assert!(!m("/plant7/*", "/plant8/gearbox_twin"));
        assert!(!m("/plant7/*", "/gearbox_twin"));
        // `/plant7/**`: any depth under /plant7 ("(/\w+)*" after /plant7 may be empty, so
        // regex_match also takes a node named plant7 in the root namespace).
        assert!(m("/plant7/**", "/plant7/sub/gearbox_twin"));
        assert!(m("/plant7/**", "/plant7"));
        // `/*/gearbox_twin`: exactly one namespace token.
        assert!(m("/*/gearbox_twin", "/plant7/gearbox_twin"));
        assert!(!m("/*/gearbox_twin", "/gearbox_twin"));
        // Exact names.
        assert!(m("/plant7/gearbox_twin", "/plant7/gearbox_twin"));
        assert!(!m("/plant7/gearbox_twin", "/plant8/gearbox_twin"));
        // A bare name gets the leading slash: only the node in the root namespace.
        assert!(m("gearbox_twin", "/gearbox_twin"));
        assert!(!m("gearbox_twin", "/plant7/gearbox_twin"));
        // A key without the leading slash is the same key.
        assert!(m("plant7/gearbox_twin", "/plant7/gearbox_twin"));
        // Partial wildcards and empty tokens are refused, naming the key and the valid forms.
        let e = node_key_matches("/plant*/gearbox_twin", "/plant7/gearbox_twin").unwrap_err();
        assert!(
            e.contains("`/plant*/gearbox_twin`") && e.contains("`*` (one token)"),
            "{e}"
        );
        let e = node_key_matches("/plant7//gearbox_twin", "/plant7/gearbox_twin").unwrap_err();
        assert!(e.contains("empty token"), "{e}");
    }

    #[test]
    fn params_file_sections_select_nodes_as_rcl_does() {
        let text = "\
/**:
  ros__parameters:
    publish_rate: 20
/**/gearbox_twin:
  ros__parameters:
    input_timeout: 2.0
/plant7/*:
  ros__parameters:
    max_lag: 0.5
/plant7:
  gearbox_twin:
    ros__parameters:
      settle_time: 0.25
gearbox_twin:
  ros__parameters:
    publish_rate: 40
/plant8/gearbox_twin:
  ros__parameters:
    publish_rate: 80
";
        let names = |ns: &str, name: &str| set().apply_yaml(text, "p.yaml", name, ns).unwrap();
        // In /plant7: `/**`, `/**/gearbox_twin`, `/plant7/*` and the nested
        // `/plant7: gearbox_twin:`; not the bare `gearbox_twin:` (root only), not /plant8's.
        let mut p = set();
        let got = p
            .apply_yaml(text, "p.yaml", "gearbox_twin", "/plant7")
            .unwrap();
        assert_eq!(
            got,
            vec!["publish_rate", "input_timeout", "max_lag", "settle_time"]
        );
        assert_eq!(p.settings.publish_rate, 20.0);
        assert_eq!(p.settings.input_timeout, 2.0);
        assert_eq!(p.settings.max_lag, 0.5);
        assert_eq!(p.settings.settle_time, 0.25);
        // In the root namespace: the bare key matches and, later in the file, wins.
        let mut p = set();
        p.apply_yaml(text, "p.yaml", "gearbox_twin", "/").unwrap();
        assert_eq!(p.settings.publish_rate, 40.0);
        assert_eq!(p.settings.input_timeout, 2.0);
        assert_eq!(p.settings.max_lag, set().settings.max_lag);
        // Another node in /plant7: `/**` and `/plant7/*` only.
        assert_eq!(names("/plant7", "twin_b"), vec!["publish_rate", "max_lag"]);
        // /plant8/gearbox_twin: `/**`, `/**/gearbox_twin`, its own.
        let mut p = set();
        p.apply_yaml(text, "p.yaml", "gearbox_twin", "/plant8")
            .unwrap();
        assert_eq!(p.settings.publish_rate, 80.0);
        // No section for a node: the error names the node and the forms that would match.
        let e = set()
            .apply_yaml(
                "gearbox_twin:\n  ros__parameters: {}\n",
                "p.yaml",
                "gearbox_twin",
                "/plant7",
            )
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/plant7/gearbox_twin") && e.contains("only in the root namespace"),
            "{e}"
        );
    }

    #[test]
    fn params_file_in_ros2_format() {
        let text = "\
/**:
  ros__parameters:
    publish_rate: 50
    use_sim_time: true
    residuals:
      threshold: 0.2
gearbox_twin:
  ros__parameters:
    errors:
      planet_tangential: [25.0e-6, 0.0]
other_node:
  ros__parameters:
    publish_rate: 7.0
";
        let mut p = set();
        let names = p.apply_yaml(text, "p.yaml", "gearbox_twin", "/").unwrap();
        assert_eq!(
            names,
            vec![
                "publish_rate",
                "residuals.threshold",
                "errors.planet_tangential"
            ]
        );
        assert_eq!(p.settings.publish_rate, 50.0);
        assert_eq!(p.settings.residuals.threshold, 0.2);
        assert_eq!(p.errors.planet_tangential, vec![25e-6, 0.0]);
        assert_eq!(yaml_use_sim_time(text), Some(true));
        let bad = "/**:\n  ros__parameters:\n    max_lag: -1.0\n";
        assert_eq!(
            p.apply_yaml(bad, "p.yaml", "gearbox_twin", "/")
                .unwrap_err()
                .to_string(),
            "parameter `max_lag` = -1: valid range is 0 <= value <= 10 s"
        );
        assert!(
            p.apply_yaml("x:\n  ros__parameters: {}\n", "p.yaml", "gearbox_twin", "/")
                .is_err()
        );
    }
}
