//! The table of every parameter ([`SPECS`]): name, accessors of its
//! [`ParamSet`](crate::params::ParamSet) field, range and the range in words, what a change
//! affects, and description, in declaration order; and the accessor helpers the entries are
//! written with.

use super::{Access, Gear, ParamSpec, Range};
use crate::input::InputMode;
use crate::params::{InputSource, ParamChange};
use gearbox_core::manufacturing::MAX_ERROR;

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
        Closed(1.0, gearbox_core::config::MAX_INPUT_SPEED),
        "1 <= value <= 10000 rad/s",
        "Largest accepted input_speed [rad/s]; faster is rejected as a sensor fault",
    ),
    param(
        Settings,
        "limits.max_input_torque",
        field!(Double, settings.limits.max_input_torque),
        Closed(1.0, gearbox_core::config::MAX_INPUT_TORQUE),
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
        closed(gearbox_core::config::MASS_COEFFICIENT_RANGE),
        "0 <= value <= 1e5 1/s",
        "Rayleigh damping mu of C = mu M + eta K [1/s] (rebuilds the model)",
    ),
    param(
        Model,
        "damping.stiffness_coefficient",
        field!(Double, model.stiffness_coefficient),
        closed(gearbox_core::config::STIFFNESS_COEFFICIENT_RANGE),
        "0 <= value <= 1e-3 s",
        "Rayleigh damping eta of C = mu M + eta K [s] (rebuilds the model)",
    ),
    param(
        Model,
        "solver.time_step",
        field!(Double, model.time_step),
        closed(gearbox_core::config::TIME_STEP_RANGE),
        "1e-6 <= value <= 1e-3 s",
        "Internal time step of the model [s] (rebuilds the model)",
    ),
    param(
        Model,
        "solver.hht_alpha",
        field!(Double, model.hht_alpha),
        closed(gearbox_core::config::HHT_ALPHA_RANGE),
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
