//! The twin's inputs: validation of every input message (naming the field and its valid range),
//! the conversion between the `ManufacturingErrors` message and the model's error set, and the
//! operating-point track that holds or interpolates the measured input between messages
//! (`track`).
//!
//! Length: under 400 lines of code; the unit tests of the validations, kept beside them,
//! take the file past 600.

pub use gearbox_core::config::MAX_INPUT_TORQUE;
use gearbox_core::manufacturing::{self, ManufacturingErrors, ToothRunError};
use gearbox_msgs as msgs;

mod track;

pub use track::{InputMode, MAX_TRACK_LEN, OperatingSample, OperatingTrack};

/// Why an input message was rejected: the topic's field, the value and its valid range. The
/// last valid input stays in force.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{topic}: field `{field}` = {value}: valid range is {range}; the last valid input stays in force"
)]
pub struct InputError {
    /// The input topic (relative name), e.g. `operating_point`.
    pub topic: &'static str,
    /// The field, as named in the `.msg` file (with an index for arrays).
    pub field: String,
    /// The rejected value, with its unit.
    pub value: String,
    /// The valid range, with its unit.
    pub range: String,
}

/// Limits of an acceptable operating point (parameters `limits.*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputLimits {
    /// Largest accepted input speed [rad/s] (default 1000 rad/s ≈ 9550 rpm, ~6× the OH-58's
    /// 1620 rpm): anything faster is a sensor fault, not a gearbox state.
    pub max_input_speed: f64,
    /// Largest accepted |input torque| [N·m], either sign (drive or coast): at most, and by
    /// default, [`MAX_INPUT_TORQUE`] (10 000 N·m, ~7× the OH-58's 1412 N·m); a node may
    /// tighten it.
    pub max_input_torque: f64,
}

impl Default for InputLimits {
    fn default() -> Self {
        InputLimits {
            max_input_speed: 1000.0,
            max_input_torque: MAX_INPUT_TORQUE,
        }
    }
}

/// Checks an operating point: both values finite, speed in [0, max], torque of either sign in
/// [−max, max] (a braking torque loads the coast flanks; max ≤ [`MAX_INPUT_TORQUE`]).
pub fn validate_operating_point(
    msg: &msgs::OperatingPoint,
    limits: &InputLimits,
) -> Result<(), InputError> {
    let check = |field: &str, v: f64, min: f64, max: f64, unit: &str| {
        if v.is_finite() && (min..=max).contains(&v) {
            Ok(())
        } else {
            Err(InputError {
                topic: "operating_point",
                field: field.into(),
                value: format!("{v} {unit}"),
                range: format!("a finite value in [{min}, {max}] {unit}"),
            })
        }
    };
    check(
        "input_speed",
        msg.input_speed,
        0.0,
        limits.max_input_speed,
        "rad/s",
    )?;
    let max_torque = limits.max_input_torque.min(MAX_INPUT_TORQUE);
    check(
        "input_torque",
        msg.input_torque,
        -max_torque,
        max_torque,
        "N*m",
    )?;
    Ok(())
}

/// The topic of the `sensor_msgs/JointState` input (relative, as joint_state_publisher and
/// ros2_control's joint_state_broadcaster publish it; remap it with `-r joint_states:=...`).
pub const JOINT_STATES: &str = "joint_states";

/// The operating point in a `sensor_msgs/JointState`: the velocity [rad/s] and effort [N·m] of
/// joint `joint` (the `joint_state.joint_name` parameter), stamped as the message. Rejected,
/// naming the JointState field and its valid range: a message without the joint, a `velocity`
/// or `effort` array without its entry, a value that is not finite or out of the operating
/// point's range ([`validate_operating_point`], with the same limits). The positive direction
/// of the joint must be the direction of input rotation (a negative velocity is refused).
pub fn operating_point_from_joint_state(
    msg: &msgs::sensor_msgs::JointState,
    joint: &str,
    limits: &InputLimits,
) -> Result<msgs::OperatingPoint, InputError> {
    let err = |field: String, value: String, range: String| InputError {
        topic: JOINT_STATES,
        field,
        value,
        range,
    };
    let Some(i) = msg.name.iter().position(|n| n == joint) else {
        let mut shown: Vec<String> = msg.name.iter().take(8).map(|n| format!("{n:?}")).collect();
        if msg.name.len() > 8 {
            shown.push(format!("… ({} names)", msg.name.len()));
        }
        return Err(err(
            "name".into(),
            format!("[{}]", shown.join(", ")),
            format!(
                "a list of joint names that contains {joint:?} (parameter joint_state.joint_name)"
            ),
        ));
    };
    let max_torque = limits.max_input_torque.min(MAX_INPUT_TORQUE);
    let entry = |field: &str, list: &[f64], min: f64, max: f64, unit: &str, what: &str| {
        let Some(&v) = list.get(i) else {
            return Err(err(
                field.into(),
                if list.is_empty() {
                    "empty".into()
                } else {
                    format!("{} entries", list.len())
                },
                format!(
                    "one entry per name ({}): entry {i} is the {what} of joint {joint:?} [{unit}]",
                    msg.name.len()
                ),
            ));
        };
        if v.is_finite() && (min..=max).contains(&v) {
            Ok(v)
        } else {
            Err(err(
                format!("{field}[{i}]"),
                format!("{v} {unit}"),
                format!("a finite value in [{min}, {max}] {unit} (the {what} of joint {joint:?})"),
            ))
        }
    };
    let speed = entry(
        "velocity",
        &msg.velocity,
        0.0,
        limits.max_input_speed,
        "rad/s",
        "input speed",
    )?;
    let torque = entry(
        "effort",
        &msg.effort,
        -max_torque,
        max_torque,
        "N*m",
        "input torque",
    )?;
    Ok(msgs::OperatingPoint {
        header: msgs::std_msgs::Header {
            stamp: msg.header.stamp.clone(),
            frame_id: String::new(),
        },
        input_speed: speed,
        input_torque: torque,
    })
}

/// Checks that a message stamped `stamp` [ns] (0: unstamped) received at clock time `now` is on
/// the clock's time line: at most `max_lead` ns ahead of it.
pub fn check_stamp(
    topic: &'static str,
    stamp: i64,
    now: i64,
    max_lead: i64,
) -> Result<(), InputError> {
    if stamp == 0 || stamp - now <= max_lead {
        return Ok(());
    }
    Err(InputError {
        topic,
        field: "header.stamp".into(),
        value: format!("{:.3} s", stamp as f64 * 1e-9),
        range: format!(
            "at most {} s ahead of the twin's clock, now {:.3} s (stamp on the clock's time line: check use_sim_time)",
            max_lead as f64 * 1e-9,
            now as f64 * 1e-9
        ),
    })
}

/// Converts an error-set message into the model's error set, checking every field: finite,
/// |value| ≤ [`manufacturing::MAX_ERROR`], per-planet arrays at most one entry per planet, tooth runs
/// within the gear. The message's field names are the model's, so the error names the field.
pub fn errors_from_msg(
    msg: &msgs::ManufacturingErrors,
    planets: usize,
    sun_teeth: usize,
    ring_teeth: usize,
) -> Result<ManufacturingErrors, InputError> {
    let run = |r: &msgs::ToothRunError| ToothRunError {
        thickness: r.thickness,
        first_tooth: r.first_tooth as usize,
        tooth_count: r.tooth_count as usize,
    };
    let set = ManufacturingErrors {
        sun_position_x: msg.sun_position_x,
        ring_position_x: msg.ring_position_x,
        planet_radial: msg.planet_radial.clone(),
        planet_tangential: msg.planet_tangential.clone(),
        sun_runout: msg.sun_runout,
        ring_runout: msg.ring_runout,
        planet_runout: msg.planet_runout.clone(),
        planet_thickness: msg.planet_thickness.clone(),
        sun_thickness: run(&msg.sun_thickness),
        ring_thickness: run(&msg.ring_thickness),
    };
    set.validate(planets, sun_teeth, ring_teeth)
        .map_err(|e| InputError {
            topic: "manufacturing_errors",
            field: e.field,
            value: e.value,
            range: e.range,
        })?;
    Ok(set)
}

/// The message form of a model error set (what the node reports back on its status).
pub fn errors_to_msg(set: &ManufacturingErrors) -> msgs::ManufacturingErrors {
    let run = |r: &ToothRunError| msgs::ToothRunError {
        thickness: r.thickness,
        first_tooth: u32::try_from(r.first_tooth).unwrap_or(u32::MAX),
        tooth_count: u32::try_from(r.tooth_count).unwrap_or(u32::MAX),
    };
    msgs::ManufacturingErrors {
        header: Default::default(),
        sun_position_x: set.sun_position_x,
        ring_position_x: set.ring_position_x,
        planet_radial: set.planet_radial.clone(),
        planet_tangential: set.planet_tangential.clone(),
        sun_runout: set.sun_runout,
        ring_runout: set.ring_runout,
        planet_runout: set.planet_runout.clone(),
        planet_thickness: set.planet_thickness.clone(),
        sun_thickness: run(&set.sun_thickness),
        ring_thickness: run(&set.ring_thickness),
    }
}

/// Checks a measured `BearingLoads` message: `planets` holds one entry per planet, the
/// `load_sharing` arrays one per planet or none; a value a sensor cannot give is NaN, but an
/// infinite value, or a negative magnitude, rejects the message; and when the sun's or the
/// carrier's `mean_force` is measured (not NaN), `header.frame_id` must be the gearbox's fixed
/// frame `fixed_frame`, the frame of those vectors (no transform is applied).
pub fn validate_measured(
    msg: &msgs::BearingLoads,
    planets: usize,
    fixed_frame: &str,
) -> Result<(), InputError> {
    const TOPIC: &str = "measured/bearing_loads";
    let err = |field: String, value: String, range: String| InputError {
        topic: TOPIC,
        field,
        value,
        range,
    };
    if msg.planets.len() != planets {
        return Err(err(
            "planets".into(),
            format!("{} entries", msg.planets.len()),
            format!("exactly one entry per planet ({planets})"),
        ));
    }
    for (name, list) in [
        ("load_sharing", &msg.load_sharing),
        ("load_sharing_peak", &msg.load_sharing_peak),
    ] {
        if !list.is_empty() && list.len() != planets {
            return Err(err(
                name.into(),
                format!("{} entries", list.len()),
                format!("one entry per planet ({planets}) or none"),
            ));
        }
        for (i, &v) in list.iter().enumerate() {
            if !v.is_nan() && !(0.0..=1.0).contains(&v) {
                return Err(err(
                    format!("{name}[{i}]"),
                    format!("{v}"),
                    "[0, 1], or NaN when not measured".into(),
                ));
            }
        }
    }
    let vector = |name: &str, b: &msgs::BearingLoad| {
        let f = b.mean_force.clone();
        let m = [
            b.mean_magnitude,
            b.min_magnitude,
            b.peak_magnitude,
            b.rms_magnitude,
        ];
        (
            name.to_string(),
            ["mean_force.x", "mean_force.y"],
            [f.x, f.y],
            m,
        )
    };
    let bearings = [vector("sun", &msg.sun), vector("carrier", &msg.carrier)]
        .into_iter()
        .chain(msg.planets.iter().enumerate().map(|(i, p)| {
            let m = [
                p.mean_magnitude,
                p.min_magnitude,
                p.peak_magnitude,
                p.rms_magnitude,
            ];
            (
                format!("planets[{i}]"),
                ["mean_radial_force", "mean_tangential_force"],
                [p.mean_radial_force, p.mean_tangential_force],
                m,
            )
        }));
    let vectors = [&msg.sun, &msg.carrier]
        .iter()
        .any(|b| !(b.mean_force.x.is_nan() && b.mean_force.y.is_nan()));
    if vectors && msg.header.frame_id != fixed_frame {
        return Err(err(
            "header.frame_id".into(),
            format!("{:?}", msg.header.frame_id),
            format!(
                "{fixed_frame:?}, the gearbox's fixed frame (parameter frame_id), the frame of \
                 sun.mean_force and carrier.mean_force (the twin applies no transform; a \
                 message whose vectors are NaN may have any frame_id)"
            ),
        ));
    }
    for (name, names, forces, mags) in bearings {
        for (field, v) in names.into_iter().zip(forces) {
            if v.is_infinite() {
                return Err(err(
                    format!("{name}.{field}"),
                    format!("{v} N"),
                    "a finite force [N], or NaN when not measured".into(),
                ));
            }
        }
        let fields = [
            "mean_magnitude",
            "min_magnitude",
            "peak_magnitude",
            "rms_magnitude",
        ];
        for (field, v) in fields.into_iter().zip(mags) {
            if v.is_infinite() || v < 0.0 {
                return Err(err(
                    format!("{name}.{field}"),
                    format!("{v} N"),
                    "a finite magnitude >= 0 N, or NaN when not measured".into(),
                ));
            }
        }
    }
    if msg.overload_sharing.is_infinite() || msg.overload_sharing < 0.0 {
        return Err(err(
            "overload_sharing".into(),
            format!("{}", msg.overload_sharing),
            "a finite value >= 0, or NaN when not measured".into(),
        ));
    }
    Ok(())
}

/// The largest error magnitude accepted [m] (re-exported for diagnostics and docs).
pub const MAX_ERROR: f64 = manufacturing::MAX_ERROR;

#[cfg(test)]
mod tests {
    use super::*;

    fn op(speed: f64, torque: f64) -> msgs::OperatingPoint {
        msgs::OperatingPoint {
            input_speed: speed,
            input_torque: torque,
            ..Default::default()
        }
    }

    #[test]
    fn operating_point_rejections_name_field_and_range() {
        let limits = InputLimits::default();
        assert!(validate_operating_point(&op(169.65, 1412.0), &limits).is_ok());
        assert!(validate_operating_point(&op(0.0, 0.0), &limits).is_ok());
        let e = validate_operating_point(&op(f64::NAN, 1412.0), &limits).unwrap_err();
        assert_eq!(
            e.to_string(),
            "operating_point: field `input_speed` = NaN rad/s: valid range is a finite value in \
             [0, 1000] rad/s; the last valid input stays in force"
        );
        let e = validate_operating_point(&op(100.0, f64::INFINITY), &limits).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.value.as_str()),
            ("input_torque", "inf N*m")
        );
        let e = validate_operating_point(&op(-1.0, 10.0), &limits).unwrap_err();
        assert_eq!(e.field, "input_speed");
        // A braking torque (coast flanks) is as valid as a driving one, up to the same bound.
        assert!(validate_operating_point(&op(169.65, -1412.0), &limits).is_ok());
        assert!(validate_operating_point(&op(0.0, -MAX_INPUT_TORQUE), &limits).is_ok());
        let e = validate_operating_point(&op(1.0, -1.0e7), &limits).unwrap_err();
        assert_eq!(
            e.to_string(),
            "operating_point: field `input_torque` = -10000000 N*m: valid range is a finite \
             value in [-10000, 10000] N*m; the last valid input stays in force"
        );
        // The same range as the configuration's operating_point.input_torque.
        assert_eq!(e.range, gearbox_core::config::input_torque_range());
        // A tightened limit applies to both signs.
        let tight = InputLimits {
            max_input_torque: 2000.0,
            ..limits
        };
        assert!(validate_operating_point(&op(1.0, -2000.0), &tight).is_ok());
        let e = validate_operating_point(&op(1.0, -2000.5), &tight).unwrap_err();
        assert_eq!(e.range, "a finite value in [-2000, 2000] N*m");
        let e = validate_operating_point(&op(1e6, 10.0), &limits).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.range.as_str()),
            ("input_speed", "a finite value in [0, 1000] rad/s")
        );
        let e = validate_operating_point(&op(1.0, 1e7), &limits).unwrap_err();
        assert_eq!(e.range, "a finite value in [-10000, 10000] N*m");
    }

    fn joints(velocity: Vec<f64>, effort: Vec<f64>) -> msgs::sensor_msgs::JointState {
        msgs::sensor_msgs::JointState {
            name: vec!["wheel".into(), "input_shaft".into(), "output_shaft".into()],
            position: vec![],
            velocity,
            effort,
            ..Default::default()
        }
    }

    #[test]
    fn joint_state_gives_the_named_joints_velocity_and_effort_or_names_the_bad_field() {
        let limits = InputLimits::default();
        let mut js = joints(vec![1.0, 169.65, 36.4], vec![0.0, 1412.0, -6590.0]);
        js.header.stamp = msgs::builtin_interfaces::Time::from_nanos(1_500_000_000);
        let op = operating_point_from_joint_state(&js, "input_shaft", &limits).unwrap();
        assert_eq!((op.input_speed, op.input_torque), (169.65, 1412.0));
        assert_eq!(op.header.stamp, js.header.stamp);
        // The same operating point passes the operating point's own check.
        assert!(validate_operating_point(&op, &limits).is_ok());
        let e = operating_point_from_joint_state(&js, "sun", &limits).unwrap_err();
        assert_eq!(
            e.to_string(),
            "joint_states: field `name` = [\"wheel\", \"input_shaft\", \"output_shaft\"]: valid \
             range is a list of joint names that contains \"sun\" (parameter \
             joint_state.joint_name); the last valid input stays in force"
        );
        let e =
            operating_point_from_joint_state(&joints(vec![], vec![0.0; 3]), "input_shaft", &limits)
                .unwrap_err();
        assert_eq!(
            e.to_string(),
            "joint_states: field `velocity` = empty: valid range is one entry per name (3): \
             entry 1 is the input speed of joint \"input_shaft\" [rad/s]; the last valid input \
             stays in force"
        );
        let e = operating_point_from_joint_state(
            &joints(vec![0.0; 3], vec![1.0]),
            "input_shaft",
            &limits,
        )
        .unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.value.as_str()),
            ("effort", "1 entries")
        );
        let e = operating_point_from_joint_state(
            &joints(vec![0.0, f64::NAN, 0.0], vec![0.0; 3]),
            "input_shaft",
            &limits,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "joint_states: field `velocity[1]` = NaN rad/s: valid range is a finite value in \
             [0, 1000] rad/s (the input speed of joint \"input_shaft\"); the last valid input \
             stays in force"
        );
        let e = operating_point_from_joint_state(
            &joints(vec![0.0; 3], vec![0.0, f64::INFINITY, 0.0]),
            "input_shaft",
            &limits,
        )
        .unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.range.as_str()),
            (
                "effort[1]",
                "a finite value in [-10000, 10000] N*m (the input torque of joint \"input_shaft\")"
            )
        );
        // Another joint's bad value does not matter.
        let ok = joints(vec![f64::NAN, 100.0, 0.0], vec![f64::NAN, -5.0, 0.0]);
        assert!(operating_point_from_joint_state(&ok, "input_shaft", &limits).is_ok());
    }

    #[test]
    fn a_stamp_far_ahead_of_the_clock_is_rejected_naming_the_field() {
        assert!(check_stamp("operating_point", 0, 5_000_000_000, 2_000_000_000).is_ok());
        assert!(
            check_stamp(
                "operating_point",
                7_000_000_000,
                5_000_000_000,
                2_000_000_000
            )
            .is_ok()
        );
        assert!(
            check_stamp(
                "operating_point",
                1_000_000_000,
                5_000_000_000,
                2_000_000_000
            )
            .is_ok()
        );
        let e = check_stamp(
            "operating_point",
            7_000_000_001,
            5_000_000_000,
            2_000_000_000,
        )
        .unwrap_err();
        assert_eq!(e.field, "header.stamp");
        assert!(e.to_string().contains("at most 2 s ahead"), "{e}");
    }

    #[test]
    fn error_message_converts_both_ways_and_rejects_wrong_lengths() {
        let msg = msgs::ManufacturingErrors {
            planet_tangential: vec![25e-6],
            sun_thickness: msgs::ToothRunError {
                thickness: 10e-6,
                first_tooth: 3,
                tooth_count: 7,
            },
            ..Default::default()
        };
        let set = errors_from_msg(&msg, 4, 27, 99).unwrap();
        assert_eq!(set.planet_tangential, vec![25e-6]);
        assert_eq!(set.sun_thickness.first_tooth, 3);
        assert_eq!(errors_to_msg(&set), msg);
        let five = msgs::ManufacturingErrors {
            planet_radial: vec![0.0; 5],
            ..Default::default()
        };
        let e = errors_from_msg(&five, 4, 27, 99).unwrap_err();
        assert_eq!(
            e.to_string(),
            "manufacturing_errors: field `planet_radial` = 5 entries: valid range is at most one \
             entry per planet (4); the last valid input stays in force"
        );
        let big = msgs::ManufacturingErrors {
            planet_tangential: vec![0.0, 1.5e-3],
            ..Default::default()
        };
        let e = errors_from_msg(&big, 4, 27, 99).unwrap_err();
        assert_eq!(e.field, "planet_tangential[1]");
        assert_eq!(e.range, "a finite value with |value| ≤ 200 µm");
        let run = msgs::ManufacturingErrors {
            ring_thickness: msgs::ToothRunError {
                thickness: 1e-6,
                first_tooth: 120,
                tooth_count: 1,
            },
            ..Default::default()
        };
        assert_eq!(
            errors_from_msg(&run, 4, 27, 99).unwrap_err().field,
            "ring_thickness"
        );
    }

    #[test]
    fn measured_loads_need_one_entry_per_planet() {
        let mut m = msgs::BearingLoads {
            planets: vec![Default::default(); 4],
            ..Default::default()
        };
        m.header.frame_id = "gearbox".into();
        assert!(validate_measured(&m, 4, "gearbox").is_ok());
        // The sun's and the carrier's vectors are in the header's frame: it must be the fixed
        // frame, unless both are NaN (not measured).
        let e = validate_measured(&m, 4, "base").unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.value.as_str()),
            ("header.frame_id", "\"gearbox\"")
        );
        let mut nan = m.clone();
        for b in [&mut nan.sun, &mut nan.carrier] {
            b.mean_force.x = f64::NAN;
            b.mean_force.y = f64::NAN;
        }
        assert!(validate_measured(&nan, 4, "base").is_ok());
        m.planets[1].mean_tangential_force = f64::INFINITY;
        assert_eq!(
            validate_measured(&m, 4, "gearbox").unwrap_err().field,
            "planets[1].mean_tangential_force"
        );
        m.planets[1].mean_tangential_force = 0.0;
        m.planets[2].mean_magnitude = f64::NAN; // not measured: fine
        assert!(validate_measured(&m, 4, "gearbox").is_ok());
        m.planets[2].mean_magnitude = -3.0;
        assert_eq!(
            validate_measured(&m, 4, "gearbox").unwrap_err().field,
            "planets[2].mean_magnitude"
        );
        m.planets.push(Default::default());
        let e = validate_measured(&m, 4, "gearbox").unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.value.as_str()),
            ("planets", "5 entries")
        );
    }
}
