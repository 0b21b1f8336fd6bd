//! The node's settings as ROS parameters: one registry ([`SPECS`]) from which everything about
//! a parameter comes (the node's declarations, the descriptors `describe_parameters` answers,
//! get, set and check, the params YAML file), each entry holding the parameter's name, what it
//! does and its unit, its range (the configuration's own constants where the configuration has
//! the quantity), the part of the engine a change affects (read-only: read at start), and typed
//! accessors of its field in [`ParamSet`]. Validation names the parameter and its range; an
//! unknown name is an error naming it. The params file is ROS 2's (`/**: ros__parameters:` or
//! `<node name>: ros__parameters:`).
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
    Bool,
}

/// A gear whose teeth bound a tooth-run parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gear {
    Sun,
    Ring,
}

/// The valid range of a parameter's value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// No numeric range (strings and booleans; a string's valid values are its `constraints`).
    None,
    /// `[from, to]`, both ends included (for a per-planet list: of each entry).
    Closed(f64, f64),
    /// A tooth of the gear: `0 <= value < teeth` (checked with the tooth run it starts).
    Tooth(Gear),
    /// A number of teeth of the gear: `0 <= value <= teeth` (checked with its tooth run).
    TeethCount(Gear),
}

/// Where a parameter's value lives in a [`ParamSet`]: typed accessors of its field, so that a
/// value of another type cannot reach it.
#[derive(Debug, Clone, Copy)]
pub enum Access {
    Double(fn(&ParamSet) -> &f64, fn(&mut ParamSet) -> &mut f64),
    /// An integer ≥ 0 (a tooth index or count).
    Count(fn(&ParamSet) -> &usize, fn(&mut ParamSet) -> &mut usize),
    /// One value per planet, planet 1 first, at most one per planet.
    PerPlanet(
        fn(&ParamSet) -> &Vec<f64>,
        fn(&mut ParamSet) -> &mut Vec<f64>,
    ),
    /// A string: its value, and the setter, which refuses (`false`, nothing set) a value
    /// outside the parameter's `constraints`.
    Text(fn(&ParamSet) -> &str, fn(&mut ParamSet, &str) -> bool),
    Bool(fn(&ParamSet) -> &bool, fn(&mut ParamSet) -> &mut bool),
}

/// What part of the engine a change affects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamChange {
    Settings,
    Model,
    Errors,
    /// Read at start only: the parameter is read-only (the parameter services refuse to change
    /// it; the params file and `-p` set it).
    Startup,
    /// What `/diagnostics` says (hardware_id), from the next publication on.
    Diagnostics,
}

/// One parameter: the one entry every use of it is made from.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    pub name: &'static str,
    /// What it does and its unit.
    pub description: &'static str,
    pub range: Range,
    /// The range in words (also for strings), as errors and descriptors state it.
    pub constraints: &'static str,
    /// What a change affects; [`ParamChange::Startup`]: read-only.
    pub change: ParamChange,
    pub access: Access,
}

impl ParamSpec {
    /// The parameter's type.
    pub const fn kind(&self) -> ParamKind {
        match self.access {
            Access::Double(..) => ParamKind::Double,
            Access::Count(..) => ParamKind::Integer,
            Access::PerPlanet(..) => ParamKind::DoubleArray,
            Access::Text(..) => ParamKind::String,
            Access::Bool(..) => ParamKind::Bool,
        }
    }

    /// Set only at start (params file, `-p`); the parameter services refuse to change it.
    pub const fn read_only(&self) -> bool {
        matches!(self.change, ParamChange::Startup)
    }

    /// Its value in `p`.
    pub fn get(&self, p: &ParamSet) -> ParamValue {
        match self.access {
            Access::Double(get, _) => ParamValue::Double(*get(p)),
            Access::Count(get, _) => {
                ParamValue::Integer(i64::try_from(*get(p)).unwrap_or(i64::MAX))
            }
            Access::PerPlanet(get, _) => ParamValue::DoubleArray(get(p).clone()),
            Access::Text(get, _) => ParamValue::String(get(p).to_string()),
            Access::Bool(get, _) => ParamValue::Bool(*get(p)),
        }
    }

    /// Sets its field of `p` to `value` after checking the type and this parameter's own range
    /// (what depends on other parameters, the error set as a whole, is [`ParamSet::apply`]'s);
    /// on error `p` is unchanged.
    fn set(&self, p: &mut ParamSet, value: &ParamValue) -> Result<(), ParamError> {
        let refused = |name: String, v: String, range: &str| ParamError::OutOfRange {
            name,
            value: v,
            range: range.into(),
        };
        let out_of_range = |v: String| refused(self.name.into(), v, self.constraints);
        let in_range = |v: f64| match self.range {
            Range::None => true,
            Range::Closed(lo, hi) => v.is_finite() && v >= lo && v <= hi,
            Range::Tooth(_) | Range::TeethCount(_) => v >= 0.0,
        };
        match (self.access, value) {
            (Access::Double(_, field), ParamValue::Double(v)) => {
                if !in_range(*v) {
                    return Err(out_of_range(format!("{v}")));
                }
                *field(p) = *v;
            }
            // A params file may write a whole number for a double.
            (Access::Double(..), ParamValue::Integer(v)) => {
                return self.set(p, &ParamValue::Double(*v as f64));
            }
            (Access::Count(_, field), ParamValue::Integer(v)) => {
                match usize::try_from(*v).ok().filter(|_| in_range(*v as f64)) {
                    Some(n) => *field(p) = n,
                    None => return Err(out_of_range(format!("{v}"))),
                }
            }
            (Access::PerPlanet(_, field), ParamValue::DoubleArray(v)) => {
                if v.len() > p.planets {
                    return Err(refused(
                        self.name.into(),
                        format!("{} entries", v.len()),
                        &format!("at most one entry per planet ({})", p.planets),
                    ));
                }
                if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !in_range(**x)) {
                    let name = format!("{}[{i}]", self.name);
                    return Err(refused(name, format!("{x}"), self.constraints));
                }
                *field(p) = v.clone();
            }
            (Access::Text(_, set), ParamValue::String(v)) => {
                if !set(p, v) {
                    return Err(out_of_range(format!("\"{v}\"")));
                }
            }
            (Access::Bool(_, field), ParamValue::Bool(b)) => *field(p) = *b,
            _ => {
                return Err(ParamError::Type {
                    name: self.name.into(),
                    expected: self.kind(),
                    got: format!("{value:?}"),
                });
            }
        }
        Ok(())
    }
}

/// ros2-client's built-in `use_sim_time`, described like ours. Its value lives in ros2-client's
/// parameter store, not in a [`ParamSet`]: the node and the params file reader hand it on.
pub mod use_sim_time {
    pub const NAME: &str = "use_sim_time";
    pub const DESCRIPTION: &str = "Pace the model against /clock (rosgraph_msgs/Clock) instead of the wall clock; the model stops when /clock stops";
    pub const CONSTRAINTS: &str = "true or false";
}

/// A string parameter that takes one of a fixed set of names.
trait Choice: Copy + 'static {
    const ALL: &'static [Self];
    fn name(self) -> &'static str;
    fn parse(v: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.name() == v)
    }
}

impl Choice for InputMode {
    const ALL: &'static [Self] = &[InputMode::Hold, InputMode::Interpolate];
    fn name(self) -> &'static str {
        match self {
            InputMode::Hold => "hold",
            InputMode::Interpolate => "interpolate",
        }
    }
}

impl Choice for InputSource {
    const ALL: &'static [Self] = &[InputSource::OperatingPoint, InputSource::JointStates];
    fn name(self) -> &'static str {
        match self {
            InputSource::OperatingPoint => "operating_point",
            InputSource::JointStates => "joint_states",
        }
    }
}

/// Sets `field` to the choice named `v`; `false` (nothing set) if `v` names none.
fn choose<T: Choice>(field: &mut T, v: &str) -> bool {
    T::parse(v).map(|c| *field = c).is_some()
}

/// Sets `field` to `v` if `valid`.
fn put(valid: bool, field: &mut String, v: &str) -> bool {
    if valid {
        *field = v.to_string();
    }
    valid
}

/// A name such as a ROS frame or joint name: non-empty, no whitespace.
fn is_name(v: &str) -> bool {
    !v.is_empty() && !v.contains(char::is_whitespace)
}

/// The accessors of the field at `path` of a [`ParamSet`], as `variant` (a scalar, list or
/// boolean field); `choice` a [`Choice`] field, `text` a `String` field valid where
/// `valid(&str)` holds.
macro_rules! field {
    ($variant:ident, $($path:ident).+) => {
        Access::$variant(|p| &p.$($path).+, |p| &mut p.$($path).+)
    };
}
macro_rules! choice {
    ($($path:ident).+) => {
        Access::Text(|p| p.$($path).+.name(), |p, v| choose(&mut p.$($path).+, v))
    };
}
macro_rules! text {
    ($($path:ident).+, $valid:expr) => {
        Access::Text(|p| p.$($path).+.as_str(), |p, v| put($valid(v), &mut p.$($path).+, v))
    };
}

const fn param(
    change: ParamChange,
    name: &'static str,
    access: Access,
    range: Range,
    constraints: &'static str,
    description: &'static str,
) -> ParamSpec {
    ParamSpec {
        name,
        description,
        range,
        constraints,
        change,
        access,
    }
}

use ParamChange::{Diagnostics, Errors, Model, Settings, Startup};
use Range::{Closed, TeethCount, Tooth};

/// ±[`MAX_ERROR`]: the range of every manufacturing error.
const ERROR_RANGE: Range = Closed(-MAX_ERROR, MAX_ERROR);
const ERROR_TEXT: &str = "|value| <= 0.2 mm";
const PER_PLANET_ERROR_TEXT: &str = "at most one entry per planet, each |value| <= 0.2 mm";

/// Every parameter of the node (besides ros2-client's [`use_sim_time`]), in declaration order.
pub const SPECS: &[ParamSpec] = &[
    param(
        Settings,
        "publish_rate",
        field!(Double, settings.publish_rate),
        Closed(1.0, 1000.0),
        "1 <= value <= 1000 Hz",
        "Publish windows per second [Hz]; a window is the nearest whole number of internal steps",
    ),
    param(
        Settings,
        "input_timeout",
        field!(Double, settings.input_timeout),
        Closed(0.01, 60.0),
        "0.01 <= value <= 60 s",
        "No valid operating_point for longer than this [s] makes the twin STALE",
    ),
    param(
        Settings,
        "max_lag",
        field!(Double, settings.max_lag),
        Closed(0.0, 10.0),
        "0 <= value <= 10 s",
        "Catch-up bound [s]: behind the clock by more than this, the model skips ahead",
    ),
    param(
        Settings,
        "input_mode",
        choice!(settings.input_mode),
        Range::None,
        "hold or interpolate",
        "How the operating point is applied between messages: hold or interpolate (linear in the stamps)",
    ),
    param(
        Settings,
        "settle_time",
        field!(Double, settings.settle_time),
        Closed(0.0, 10.0),
        "0 <= value <= 10 s",
        "Windows within this time of the model's start or reset are flagged SETTLING [s]",
    ),
    param(
        Startup,
        "frame_id",
        text!(frame_id, is_name),
        Range::None,
        "a non-empty ROS frame name",
        "frame_id of the output headers: the gearbox's global frame (read at start)",
    ),
    param(
        Diagnostics,
        "hardware_id",
        text!(hardware_id, |v: &str| !v.trim().is_empty()),
        Range::None,
        "a non-empty string",
        "hardware_id of every /diagnostics status: which gearbox this twin watches (default: the configuration's name)",
    ),
    param(
        Settings,
        "limits.max_input_speed",
        field!(Double, settings.limits.max_input_speed),
        Closed(1.0, crate::config::MAX_INPUT_SPEED),
        "1 <= value <= 10000 rad/s",
        "Largest accepted input_speed [rad/s]; faster is rejected as a sensor fault",
    ),
    param(
        Settings,
        "limits.max_input_torque",
        field!(Double, settings.limits.max_input_torque),
        Closed(1.0, crate::config::MAX_INPUT_TORQUE),
        "1 <= value <= 10000 N*m",
        "Largest accepted |input_torque| [N*m], of either sign (negative: braking, on the coast flanks); at most the model's bound, 10000 N*m",
    ),
    param(
        Settings,
        "residuals.threshold",
        field!(Double, settings.residuals.threshold),
        Closed(1e-6, 100.0),
        "1e-6 <= value <= 100",
        "Alarm threshold on |normalised mean-load residual| [-]",
    ),
    param(
        Settings,
        "residuals.load_sharing_threshold",
        field!(Double, settings.residuals.load_sharing_threshold),
        Closed(1e-6, 1.0),
        "1e-6 <= value <= 1",
        "Alarm threshold on |load sharing residual| [-]",
    ),
    param(
        Settings,
        "residuals.reference_load",
        field!(Double, settings.residuals.reference_load),
        Closed(0.0, 1.0e7),
        "0 <= value <= 1e7 N",
        "Load that normalises residuals [N]; 0 uses the predicted mean planet bearing load",
    ),
    param(
        Model,
        "damping.mass_coefficient",
        field!(Double, model.mass_coefficient),
        closed(crate::config::MASS_COEFFICIENT_RANGE),
        "0 <= value <= 1e5 1/s",
        "Rayleigh damping mu of C = mu M + eta K [1/s] (rebuilds the model)",
    ),
    param(
        Model,
        "damping.stiffness_coefficient",
        field!(Double, model.stiffness_coefficient),
        closed(crate::config::STIFFNESS_COEFFICIENT_RANGE),
        "0 <= value <= 1e-3 s",
        "Rayleigh damping eta of C = mu M + eta K [s] (rebuilds the model)",
    ),
    param(
        Model,
        "solver.time_step",
        field!(Double, model.time_step),
        closed(crate::config::TIME_STEP_RANGE),
        "1e-6 <= value <= 1e-3 s",
        "Internal time step of the model [s] (rebuilds the model)",
    ),
    param(
        Model,
        "solver.hht_alpha",
        field!(Double, model.hht_alpha),
        closed(crate::config::HHT_ALPHA_RANGE),
        "-1/3 <= value <= 0",
        "HHT-alpha of the time integration [-]; 0 is Newmark average acceleration (rebuilds the model)",
    ),
    param(
        Startup,
        "input_source",
        choice!(inputs.source),
        Range::None,
        "operating_point or joint_states",
        "Where the operating point comes from (read at start): operating_point (gearbox_twin_msgs/OperatingPoint on operating_point) or joint_states (sensor_msgs/JointState on joint_states: the velocity [rad/s] and effort [N*m] of joint joint_state.joint_name)",
    ),
    param(
        Startup,
        "joint_state.joint_name",
        text!(inputs.joint_name, is_name),
        Range::None,
        "a joint name: non-empty, no whitespace",
        "The joint of joint_states whose velocity [rad/s] is the input speed and whose effort [N*m] is the input torque, positive in the direction of input rotation (read at start; with input_source joint_states)",
    ),
    param(
        Startup,
        "measured.wrench_topics",
        field!(Bool, inputs.wrench_topics),
        Range::None,
        "true or false",
        "Also take measured loads from geometry_msgs/WrenchStamped on measured/wrench/sun, measured/wrench/carrier and measured/wrench/planet_1 ... planet_N: force x and y [N] in the bearing's frame, z and torque ignored (read at start)",
    ),
    param(
        Startup,
        "identify.enabled",
        field!(Bool, identify.enabled),
        Range::None,
        "true or false",
        "Estimate the manufacturing errors while running, from measured/bearing_loads, and publish estimated_errors (read at start)",
    ),
    param(
        Startup,
        "identify.window",
        field!(Double, identify.window),
        Closed(0.5, 30.0),
        "0.5 <= value <= 30 s",
        "Measured data per live estimate [s] (read at start)",
    ),
    param(
        Startup,
        "identify.period",
        field!(Double, identify.period),
        Closed(0.1, 1.0),
        "0.1 <= value <= 1 s",
        "Measured time between live estimates [s] (read at start)",
    ),
    param(
        Startup,
        "identify.retune_fraction",
        field!(Double, identify.retune_fraction),
        Closed(0.01, 0.5),
        "0.01 <= value <= 0.5",
        "The live sensitivities are recomputed when the window's mean input speed or torque moves by more than this fraction from theirs; a window varying by more is not fitted [-] (read at start)",
    ),
    param(
        Startup,
        "identify.tolerances",
        text!(identify.tolerances, |v: &str| v.trim() == v),
        Range::None,
        "a path to a tolerances YAML file, or empty",
        "Tolerance file of the live estimate (the YAML of `identify --tolerances`); empty: none (read at start)",
    ),
    param(
        Errors,
        "errors.sun_position_x",
        field!(Double, errors.sun_position_x),
        ERROR_RANGE,
        ERROR_TEXT,
        "Sun axis displacement along global x [m]",
    ),
    param(
        Errors,
        "errors.ring_position_x",
        field!(Double, errors.ring_position_x),
        ERROR_RANGE,
        ERROR_TEXT,
        "Ring axis displacement along global x [m]",
    ),
    param(
        Errors,
        "errors.planet_radial",
        field!(PerPlanet, errors.planet_radial),
        ERROR_RANGE,
        PER_PLANET_ERROR_TEXT,
        "Radial pin position error of each planet [m], planet 1 first",
    ),
    param(
        Errors,
        "errors.planet_tangential",
        field!(PerPlanet, errors.planet_tangential),
        ERROR_RANGE,
        PER_PLANET_ERROR_TEXT,
        "Tangential pin position error of each planet [m], positive against carrier rotation",
    ),
    param(
        Errors,
        "errors.sun_runout",
        field!(Double, errors.sun_runout),
        ERROR_RANGE,
        ERROR_TEXT,
        "Sun runout along its own x axis [m]",
    ),
    param(
        Errors,
        "errors.ring_runout",
        field!(Double, errors.ring_runout),
        ERROR_RANGE,
        ERROR_TEXT,
        "Ring runout along its own x axis [m]",
    ),
    param(
        Errors,
        "errors.planet_runout",
        field!(PerPlanet, errors.planet_runout),
        ERROR_RANGE,
        PER_PLANET_ERROR_TEXT,
        "Runout of each planet [m]",
    ),
    param(
        Errors,
        "errors.planet_thickness",
        field!(PerPlanet, errors.planet_thickness),
        ERROR_RANGE,
        PER_PLANET_ERROR_TEXT,
        "Tooth thickness error of all teeth of each planet [m]",
    ),
    param(
        Errors,
        "errors.sun_thickness.thickness",
        field!(Double, errors.sun_thickness.thickness),
        ERROR_RANGE,
        ERROR_TEXT,
        "Tooth thickness error on a run of sun teeth [m]",
    ),
    param(
        Errors,
        "errors.sun_thickness.first_tooth",
        field!(Count, errors.sun_thickness.first_tooth),
        Tooth(Gear::Sun),
        "0 <= value < sun teeth",
        "First sun tooth of the thickness error run",
    ),
    param(
        Errors,
        "errors.sun_thickness.tooth_count",
        field!(Count, errors.sun_thickness.tooth_count),
        TeethCount(Gear::Sun),
        "0 <= value <= sun teeth",
        "Number of sun teeth in the run",
    ),
    param(
        Errors,
        "errors.ring_thickness.thickness",
        field!(Double, errors.ring_thickness.thickness),
        ERROR_RANGE,
        ERROR_TEXT,
        "Tooth thickness error on a run of ring teeth [m]",
    ),
    param(
        Errors,
        "errors.ring_thickness.first_tooth",
        field!(Count, errors.ring_thickness.first_tooth),
        Tooth(Gear::Ring),
        "0 <= value < ring teeth",
        "First ring tooth of the thickness error run",
    ),
    param(
        Errors,
        "errors.ring_thickness.tooth_count",
        field!(Count, errors.ring_thickness.tooth_count),
        TeethCount(Gear::Ring),
        "0 <= value <= ring teeth",
        "Number of ring teeth in the run",
    ),
];

/// A configuration range constant as a [`Range`].
const fn closed((from, to): (f64, f64)) -> Range {
    Closed(from, to)
}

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
        SPECS.iter().map(|s| (s.name, s.get(self))).collect()
    }

    /// The value of `name`.
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        spec_of(name).map(|s| s.get(self))
    }

    /// The number of teeth of `gear`.
    fn teeth(&self, gear: Gear) -> usize {
        match gear {
            Gear::Sun => self.sun_teeth,
            Gear::Ring => self.ring_teeth,
        }
    }

    /// The descriptor of `name` (also `use_sim_time`): description, constraints, read-only flag
    /// and numeric range, with the tooth ranges of this gear set (first_tooth < teeth,
    /// tooth_count <= teeth) and its planet count.
    pub fn descriptor(&self, name: &str) -> Option<Descriptor> {
        if name == use_sim_time::NAME {
            return Some(Descriptor {
                name: use_sim_time::NAME,
                kind: ParamKind::Bool,
                description: use_sim_time::DESCRIPTION,
                constraints: use_sim_time::CONSTRAINTS.into(),
                read_only: false,
                range: NumericRange::None,
            });
        }
        let s = spec_of(name)?;
        let (range, constraints) = match (s.range, s.kind()) {
            (Range::Tooth(gear), _) => {
                let last = self.teeth(gear) as i64 - 1;
                (
                    NumericRange::Integer { from: 0, to: last },
                    format!("0 <= value <= {last} (a tooth of the gear)"),
                )
            }
            (Range::TeethCount(gear), _) => {
                let teeth = self.teeth(gear) as i64;
                (
                    NumericRange::Integer { from: 0, to: teeth },
                    format!("0 <= value <= {teeth} teeth"),
                )
            }
            (Range::Closed(from, to), ParamKind::Integer) => (
                NumericRange::Integer {
                    from: from as i64,
                    to: to as i64,
                },
                s.constraints.to_string(),
            ),
            (Range::Closed(from, to), ParamKind::DoubleArray) => (
                NumericRange::FloatingPoint { from, to },
                format!("{} ({} planets)", s.constraints, self.planets),
            ),
            (Range::Closed(from, to), ParamKind::Double) => (
                NumericRange::FloatingPoint { from, to },
                s.constraints.to_string(),
            ),
            (Range::Closed(..), ParamKind::String | ParamKind::Bool) | (Range::None, _) => {
                (NumericRange::None, s.constraints.to_string())
            }
        };
        Some(Descriptor {
            name: s.name,
            kind: s.kind(),
            description: s.description,
            constraints,
            read_only: s.read_only(),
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
        self.apply_spec(spec, value)
    }

    /// [`Self::apply`] of the parameter of `spec`: its own range, then (for a manufacturing
    /// error) the error set as a whole against this gear set.
    fn apply_spec(
        &mut self,
        spec: &ParamSpec,
        value: &ParamValue,
    ) -> Result<ParamChange, ParamError> {
        let mut next = self.clone();
        spec.set(&mut next, value)?;
        if spec.change == ParamChange::Errors {
            next.errors
                .validate(self.planets, self.sun_teeth, self.ring_teeth)
                .map_err(|e| ParamError::OutOfRange {
                    name: format!("errors.{}", e.field),
                    value: e.value,
                    range: e.range,
                })?;
        }
        *self = next;
        Ok(spec.change)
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
        let text = read_file_text(path, &shown)?;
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
        let mut set = Vec::new();
        let mut use_sim_time = None;
        for section in parse_sections(text, path, node_name, namespace)? {
            if section.ours {
                let (names, sim) = self.apply_values(&section.params, &[])?;
                set.extend(names);
                use_sim_time = sim.or(use_sim_time);
            }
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
        let mut sim_time = None;
        for (name, value) in flat {
            if name == use_sim_time::NAME {
                // ros2-client's own parameter: the node applies it; its type is ours to
                // check (a YAML boolean: true / false).
                sim_time = Some(value.as_bool().ok_or_else(|| ParamError::Type {
                    name: name.clone(),
                    expected: ParamKind::Bool,
                    got: format!("{value:?} (valid: {})", use_sim_time::CONSTRAINTS),
                })?);
                continue;
            }
            let spec = spec_of(&name).ok_or_else(|| ParamError::Unknown { name: name.clone() })?;
            let value = yaml_value(&value).ok_or_else(|| ParamError::Type {
                name: name.clone(),
                expected: spec.kind(),
                got: format!("{value:?}"),
            })?;
            self.apply_spec(spec, &value)?;
            set.push(spec.name);
        }
        Ok((set, sim_time))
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
    let text = read_file_text(path, &shown)?;
    Ok(parse_sections(&text, &shown, node_name, namespace)?
        .into_iter()
        .map(|section| {
            let mut flat = Vec::new();
            flatten("", &section.params, &mut flat);
            (section.key, flat)
        })
        .collect())
}

/// The text of the params file at `path` (shown as `shown`), within the size cap.
fn read_file_text(path: &std::path::Path, shown: &str) -> Result<String, ParamError> {
    crate::files::read_text(path, crate::files::MAX_YAML_FILE_BYTES).map_err(|message| {
        ParamError::File {
            path: shown.into(),
            message,
        }
    })
}

/// One node section of a params file.
struct Section {
    /// The node-name key (nested keys joined with `/`).
    key: String,
    /// Its `ros__parameters`.
    params: serde_yaml_ng::Value,
    /// Whether the key selects this node ([`node_key_matches`]).
    ours: bool,
}

/// The node sections of the params file text `text` (shown as `path`), in file order; an
/// error when the text is not a params file, a key is not a valid node-name key, or no
/// section selects the node `node_name` in `namespace`.
fn parse_sections(
    text: &str,
    path: &str,
    node_name: &str,
    namespace: &str,
) -> Result<Vec<Section>, ParamError> {
    let file_err = |message: String| ParamError::File {
        path: path.into(),
        message,
    };
    crate::files::check_yaml_nesting(text).map_err(file_err)?;
    let doc: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(text).map_err(|e| file_err(e.to_string()))?;
    let mut found = Vec::new();
    node_sections("", &doc, &mut found).map_err(file_err)?;
    let fqn = fully_qualified(namespace, node_name);
    let mut sections = Vec::new();
    for (key, params) in found {
        let ours = node_key_matches(&key, &fqn).map_err(file_err)?;
        sections.push(Section {
            key,
            params: params.clone(),
            ours,
        });
    }
    if !sections.iter().any(|s| s.ours) {
        return Err(file_err(no_section(node_name, namespace)));
    }
    Ok(sections)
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

    /// A valid value of `s` other than `now` (the registry's own ranges and choices; for a
    /// string, the first of a few candidates the setter accepts).
    fn another_value(p: &ParamSet, s: &ParamSpec, now: &ParamValue) -> ParamValue {
        let inside = |lo: f64, hi: f64| {
            let x = lo + 0.37 * (hi - lo);
            if ParamValue::Double(x) == *now {
                lo + 0.61 * (hi - lo)
            } else {
                x
            }
        };
        match (s.access, s.range) {
            (Access::Double(..), Range::Closed(lo, hi)) => ParamValue::Double(inside(lo, hi)),
            (Access::PerPlanet(..), Range::Closed(lo, hi)) => ParamValue::DoubleArray(
                (0..p.planets)
                    .map(|i| inside(lo, hi) / (i + 1) as f64)
                    .collect(),
            ),
            (Access::Count(get, _), _) => ParamValue::Integer(*get(p) as i64 + 1),
            (Access::Bool(get, _), _) => ParamValue::Bool(!*get(p)),
            (Access::Text(..), _) => {
                let candidates = [
                    "interpolate",
                    "joint_states",
                    "hold",
                    "operating_point",
                    "gearbox_b",
                    "/tmp/t.yaml",
                ];
                candidates
                    .iter()
                    .map(|c| ParamValue::String(c.to_string()))
                    .find(|v| v != now && p.check(s.name, v).is_ok())
                    .unwrap_or_else(|| panic!("{}: no candidate value is accepted", s.name))
            }
            _ => panic!(
                "{}: no test value for {:?} in {:?}",
                s.name,
                s.kind(),
                s.range
            ),
        }
    }

    /// The registry is one table: no name in two entries, each entry's get gives a value of
    /// its type, and for every entry get → set → get round-trips a new value (and then the old
    /// one) through its own field and no other parameter's.
    #[test]
    fn every_spec_round_trips_through_its_own_field() {
        for (i, s) in SPECS.iter().enumerate() {
            assert!(
                SPECS[i + 1..].iter().all(|t| t.name != s.name),
                "`{}` is in two entries",
                s.name
            );
            assert_ne!(s.name, use_sim_time::NAME);
        }
        for s in SPECS {
            let mut p = set();
            let before = p.values();
            let old = p.get(s.name).unwrap();
            let kind = match old {
                ParamValue::Integer(_) => ParamKind::Integer,
                ParamValue::Double(_) => ParamKind::Double,
                ParamValue::String(_) => ParamKind::String,
                ParamValue::DoubleArray(_) => ParamKind::DoubleArray,
                ParamValue::Bool(_) => ParamKind::Bool,
            };
            assert_eq!(kind, s.kind(), "{}", s.name);
            let new = another_value(&p, s, &old);
            assert_ne!(new, old, "{}", s.name);
            assert_eq!(p.apply(s.name, &new), Ok(s.change), "{} = {new:?}", s.name);
            assert_eq!(p.get(s.name), Some(new.clone()), "{}", s.name);
            for ((name, was), (_, is)) in before.iter().zip(p.values()) {
                if *name != s.name {
                    assert_eq!(*was, is, "setting {} changed {name}", s.name);
                }
            }
            assert_eq!(p.apply(s.name, &old), Ok(s.change), "{} back", s.name);
            assert_eq!(p.values(), before, "{} back", s.name);
        }
    }

    /// Each range fits its type (a closed range on a number, a tooth range on an integer), and
    /// the words a ROS user reads state the same bounds as the number the value is checked
    /// against ("lo <= value <= hi unit" or "|value| <= hi unit", in SI or mm).
    #[test]
    fn the_constraints_state_the_checked_range() {
        let number = |t: &str| -> f64 {
            match t.split_once('/') {
                Some((a, b)) => a.parse::<f64>().unwrap() / b.parse::<f64>().unwrap(),
                None => t.parse().unwrap_or_else(|e| panic!("`{t}`: {e}")),
            }
        };
        let scale = |unit: Option<&str>| if unit == Some("mm") { 1e-3 } else { 1.0 };
        let mut closed = 0;
        for s in SPECS {
            match (s.range, s.kind()) {
                (Range::None, ParamKind::String | ParamKind::Bool) => continue,
                (Range::Tooth(_) | Range::TeethCount(_), ParamKind::Integer) => continue,
                (Range::Closed(..), ParamKind::Double | ParamKind::DoubleArray) => {}
                (r, k) => panic!("{}: range {r:?} on a {k:?}", s.name),
            }
            let Range::Closed(lo, hi) = s.range else {
                unreachable!()
            };
            let text = s.constraints.rsplit(", each ").next().unwrap();
            let (left, right) = text
                .split_once(" <= value <= ")
                .map(|(l, r)| (Some(l), r))
                .or_else(|| text.strip_prefix("|value| <= ").map(|r| (None, r)))
                .unwrap_or_else(|| panic!("{}: `{}` states no range", s.name, s.constraints));
            let mut words = right.split(' ');
            let top = number(words.next().unwrap());
            let unit = words.next();
            let k = scale(unit);
            let bottom = left.map_or(-top, number);
            for (stated, checked) in [(bottom * k, lo), (top * k, hi)] {
                assert!(
                    (stated - checked).abs() <= 1e-12 * checked.abs(),
                    "{}: `{}` states {stated}, the check uses {checked}",
                    s.name,
                    s.constraints
                );
            }
            closed += 1;
        }
        assert!(closed >= 20, "only {closed} closed ranges compared");
    }

    /// An unknown name is an error naming it, whatever its value (a params file's `null` too).
    #[test]
    fn an_unknown_name_is_an_error_naming_it() {
        let mut p = set();
        for v in [ParamValue::Double(1.0), ParamValue::Bool(true)] {
            assert_eq!(
                p.apply("publish_rat", &v).unwrap_err().to_string(),
                "unknown parameter `publish_rat`"
            );
        }
        for value in ["1.0", "~", "{a: 1}", "[x, 2]"] {
            let text =
                format!("/**:\n  ros__parameters:\n    residuals:\n      treshold: {value}\n");
            let e = p
                .apply_yaml(&text, "p.yaml", "gearbox_twin", "/")
                .unwrap_err()
                .to_string();
            let name = if value.starts_with('{') {
                "residuals.treshold.a"
            } else {
                "residuals.treshold"
            };
            assert_eq!(e, format!("unknown parameter `{name}`"), "{value}");
        }
        assert_eq!(p, set(), "nothing changed");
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
            assert_eq!(s.range, Range::Closed(range.0, range.1), "{name}");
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
        assert_eq!(s.range, Range::Closed(1.0, max));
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
                s.range == Range::None,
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
