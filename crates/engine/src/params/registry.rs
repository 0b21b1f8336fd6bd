//! The parameter registry: one entry per parameter ([`SPECS`]), from which the node's
//! declarations, the descriptors, get, set and check and the params file reading all come.
//! Each entry holds the name, what it does and its unit, its range (the configuration's own
//! constants where the configuration has the quantity: one range per quantity) and the range in
//! words, the part of the engine a change affects (read-only: read at start), and typed
//! accessors of its field in [`ParamSet`].

use super::InputSource;
use super::{ParamChange, ParamError, ParamKind, ParamSet, ParamValue};
use crate::input::InputMode;
use gearbox_core::manufacturing::MAX_ERROR;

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
    pub(super) fn set(&self, p: &mut ParamSet, value: &ParamValue) -> Result<(), ParamError> {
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

/// The spec of `name`.
pub fn spec_of(name: &str) -> Option<&'static ParamSpec> {
    SPECS.iter().find(|s| s.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use gearbox_core::config::GearboxConfig;

    fn set() -> ParamSet {
        ParamSet::new(&GearboxConfig::default_preset(), 4, 27, 99)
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
}
