//! Measured loads as sensors give them: one bearing's force (vector or magnitude) at one
//! instant, from `geometry_msgs/WrenchStamped` (one topic per bearing) or the twin's own
//! `MeasuredBearingLoads` (msg/MeasuredBearingLoads.msg). The [`SampleAssembler`] averages the
//! samples of each bearing over each predicted publish window into a `BearingLoads` (NaN for
//! what no sample gave), which then takes the same path as a message on
//! `measured/bearing_loads`: the residual aligner (crates/engine/src/residuals.rs), the recording and the
//! live estimator. So measured loads no longer have to fill the model's window fields.
//!
//! When is a window's set of samples complete? Samples of different bearings come on different
//! topics, each late by its own latency. A predicted window closes once every bearing that has
//! sent a sample so far has sent one stamped at or after the window's end (each topic is in
//! stamp order), or, for a bearing that stopped, once the clock is [`GRACE`] past the window's
//! end. A sample of a window already closed is counted as unmatched (`residuals_unmatched`).
//!
//! Here: the bearings, the samples and their conversion from the messages; the assembler is in
//! `assembler`.

use super::input::InputError;
use gearbox_msgs::{self as msgs, MeasuredBearingLoad as M};

mod assembler;

pub use assembler::{GRACE, MAX_SAMPLES, SampleAssembler};

/// The topic of `MeasuredBearingLoads`.
pub const LOAD_SAMPLES_TOPIC: &str = "measured/load_samples";

/// Which bearing a sample is of: 0 sun, 1 carrier, 2 + i planet i (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Bearing {
    Sun,
    Carrier,
    Planet(usize),
}

impl Bearing {
    fn index(self) -> usize {
        match self {
            Bearing::Sun => 0,
            Bearing::Carrier => 1,
            Bearing::Planet(i) => 2 + i,
        }
    }

    /// The relative topic of this bearing's `WrenchStamped`: `measured/wrench/sun`,
    /// `measured/wrench/carrier`, `measured/wrench/planet_1` … (planets counted from 1, as
    /// "planet 1" everywhere in the docs).
    pub fn wrench_topic(self) -> String {
        match self {
            Bearing::Sun => "measured/wrench/sun".into(),
            Bearing::Carrier => "measured/wrench/carrier".into(),
            Bearing::Planet(i) => format!("measured/wrench/planet_{}", i + 1),
        }
    }

    /// The frame of this bearing's `WrenchStamped` (its `header.frame_id`) when the gearbox's
    /// fixed frame is `fixed`: `fixed` for the sun and the carrier; for planet i (1-based),
    /// its pin frame `<fixed>_planet_<i>_pin` (docs/ros.md "Frames"): x radially outward from
    /// the carrier axis through the pin, y in the direction of positive rotation, z the fixed
    /// frame's z; it turns with the carrier.
    pub fn wrench_frame(self, fixed: &str) -> String {
        match self {
            Bearing::Sun | Bearing::Carrier => fixed.to_string(),
            Bearing::Planet(i) => format!("{fixed}_planet_{}_pin", i + 1),
        }
    }

    /// Every bearing of a gear set of `planets` planets.
    pub fn all(planets: usize) -> impl Iterator<Item = Bearing> {
        [Bearing::Sun, Bearing::Carrier]
            .into_iter()
            .chain((0..planets).map(Bearing::Planet))
    }
}

/// One measured load of one bearing at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredSample {
    /// When it was measured [ns of ROS time] (the header stamp; the receipt time if zero).
    pub stamp: i64,
    pub bearing: Bearing,
    /// The force [N] when the sensor gives it: (x, y) in the fixed frame for the sun and the
    /// carrier, (radial, tangential) for a planet.
    pub force: Option<[f64; 2]>,
    /// Its magnitude [N], >= 0.
    pub magnitude: f64,
}

fn finite_force(topic: &'static str, field: &str, v: f64) -> Result<f64, InputError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(InputError {
            topic,
            field: field.into(),
            value: format!("{v} N"),
            range: "a finite force [N]".into(),
        })
    }
}

/// The frame a vector's `header.frame_id` must name, `expected`, or the error naming the field.
fn frame_is(
    topic: &'static str,
    field: &str,
    frame_id: &str,
    expected: &str,
    what: &str,
) -> Result<(), InputError> {
    if frame_id == expected {
        return Ok(());
    }
    Err(InputError {
        topic,
        field: field.into(),
        value: format!("{frame_id:?}"),
        range: format!(
            "{expected:?}, {what} (parameter frame_id; the twin applies no transform: rotate a \
             sensor's force into that frame before publishing it)"
        ),
    })
}

/// The sample of a `WrenchStamped` on `bearing`'s topic `topic`: force x and y, finite, in the
/// frame that `header.frame_id` must name, [`Bearing::wrench_frame`] of the fixed frame
/// `fixed_frame` (the fixed frame for the sun and the carrier, the pin frame for a planet, whose
/// x and y are its radial and tangential components); force z and the torque are ignored (the
/// model is plane: they are not compared, whatever they are). `stamp` is the header stamp, or
/// the receipt time when it is zero.
pub fn sample_from_wrench(
    msg: &msgs::geometry_msgs::WrenchStamped,
    bearing: Bearing,
    topic: &'static str,
    stamp: i64,
    fixed_frame: &str,
) -> Result<MeasuredSample, InputError> {
    let what = match bearing {
        Bearing::Planet(_) => "the planet's pin frame",
        _ => "the gearbox's fixed frame",
    };
    frame_is(
        topic,
        "header.frame_id",
        &msg.header.frame_id,
        &bearing.wrench_frame(fixed_frame),
        what,
    )?;
    let f = &msg.wrench.force;
    let x = finite_force(topic, "wrench.force.x", f.x)?;
    let y = finite_force(topic, "wrench.force.y", f.y)?;
    Ok(MeasuredSample {
        stamp,
        bearing,
        force: Some([x, y]),
        magnitude: x.hypot(y),
    })
}

/// The samples of a `MeasuredBearingLoads` of a gear set of `planets` planets, stamped `stamp`
/// (header stamp, or receipt time when zero): at least one entry, each bearing at most once,
/// each entry's bearing, planet and quantity one of the defined values and its measured value
/// finite (a magnitude >= 0); a vector entry's fields of the other kind of bearing 0 (a
/// planet's load in `force` is refused, not misread), and the header's frame_id `fixed_frame`
/// when a sun or carrier entry gives a vector.
pub fn samples_from_loads(
    msg: &msgs::MeasuredBearingLoads,
    planets: usize,
    stamp: i64,
    fixed_frame: &str,
) -> Result<Vec<MeasuredSample>, InputError> {
    const TOPIC: &str = LOAD_SAMPLES_TOPIC;
    let err = |field: String, value: String, range: String| InputError {
        topic: TOPIC,
        field,
        value,
        range,
    };
    if msg.loads.is_empty() {
        return Err(err(
            "loads".into(),
            "0 entries".into(),
            format!(
                "1 to {} entries (sun, carrier, {planets} planets)",
                planets + 2
            ),
        ));
    }
    let mut out: Vec<MeasuredSample> = Vec::with_capacity(msg.loads.len());
    for (k, l) in msg.loads.iter().enumerate() {
        let bearing = match l.bearing {
            M::BEARING_SUN => Bearing::Sun,
            M::BEARING_CARRIER => Bearing::Carrier,
            M::BEARING_PLANET if (l.planet as usize) < planets => {
                Bearing::Planet(l.planet as usize)
            }
            M::BEARING_PLANET => {
                return Err(err(
                    format!("loads[{k}].planet"),
                    l.planet.to_string(),
                    format!("0 <= planet < {planets} (0-based: planet 1 is 0)"),
                ));
            }
            b => {
                return Err(err(
                    format!("loads[{k}].bearing"),
                    b.to_string(),
                    "BEARING_SUN (0), BEARING_CARRIER (1) or BEARING_PLANET (2)".into(),
                ));
            }
        };
        if out.iter().any(|s| s.bearing == bearing) {
            return Err(err(
                format!("loads[{k}]"),
                format!("a second entry of {bearing:?}"),
                "each bearing at most once per message".into(),
            ));
        }
        let sample = match l.quantity {
            M::QUANTITY_VECTOR => {
                let f = |name: &str, v: f64| finite_force(TOPIC, &format!("loads[{k}].{name}"), v);
                let zero = |name: &str, v: f64, range: &str| {
                    if v == 0.0 {
                        Ok(())
                    } else {
                        Err(err(
                            format!("loads[{k}].{name}"),
                            format!("{v} N"),
                            range.into(),
                        ))
                    }
                };
                let (x, y) = if let Bearing::Planet(_) = bearing {
                    let range = "0: a planet's load is radial_force and tangential_force, \
                                 components along its pin (force is the sun's or the carrier's, \
                                 in the header's frame)";
                    zero("force.x", l.force.x, range)?;
                    zero("force.y", l.force.y, range)?;
                    (
                        f("radial_force", l.radial_force)?,
                        f("tangential_force", l.tangential_force)?,
                    )
                } else {
                    let range = "0: radial_force and tangential_force are a planet's; the sun's \
                                 and the carrier's load is force, in the header's frame";
                    zero("radial_force", l.radial_force, range)?;
                    zero("tangential_force", l.tangential_force, range)?;
                    frame_is(
                        TOPIC,
                        "header.frame_id",
                        &msg.header.frame_id,
                        fixed_frame,
                        "the gearbox's fixed frame, the frame of `force`",
                    )?;
                    (f("force.x", l.force.x)?, f("force.y", l.force.y)?)
                };
                MeasuredSample {
                    stamp,
                    bearing,
                    force: Some([x, y]),
                    magnitude: x.hypot(y),
                }
            }
            M::QUANTITY_MAGNITUDE => {
                if !(l.magnitude.is_finite() && l.magnitude >= 0.0) {
                    return Err(err(
                        format!("loads[{k}].magnitude"),
                        format!("{} N", l.magnitude),
                        "a finite magnitude >= 0 N".into(),
                    ));
                }
                MeasuredSample {
                    stamp,
                    bearing,
                    force: None,
                    magnitude: l.magnitude,
                }
            }
            q => {
                return Err(err(
                    format!("loads[{k}].quantity"),
                    q.to_string(),
                    "QUANTITY_VECTOR (0) or QUANTITY_MAGNITUDE (1)".into(),
                ));
            }
        };
        out.push(sample);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_samples_are_rejected_naming_the_field_and_range() {
        let w = msgs::geometry_msgs::WrenchStamped {
            header: msgs::std_msgs::Header {
                frame_id: "gearbox".into(),
                ..Default::default()
            },
            wrench: msgs::geometry_msgs::Wrench {
                force: msgs::geometry_msgs::Vector3 {
                    x: 3.0,
                    y: f64::NAN,
                    // z and torque are ignored, whatever they are.
                    z: f64::INFINITY,
                },
                ..Default::default()
            },
        };
        let e =
            sample_from_wrench(&w, Bearing::Sun, "measured/wrench/sun", 0, "gearbox").unwrap_err();
        assert_eq!(
            e.to_string(),
            "measured/wrench/sun: field `wrench.force.y` = NaN N: valid range is a finite force \
             [N]; the last valid input stays in force"
        );
        let mut ok = w.clone();
        ok.wrench.force.y = 4.0;
        ok.wrench.torque.z = f64::NAN;
        // A planet's wrench is in its pin frame, which its frame_id must name.
        let planet3 = |w: &msgs::geometry_msgs::WrenchStamped| {
            sample_from_wrench(
                w,
                Bearing::Planet(2),
                "measured/wrench/planet_3",
                5,
                "gearbox",
            )
        };
        let e = planet3(&ok).unwrap_err();
        assert_eq!(
            e.to_string(),
            "measured/wrench/planet_3: field `header.frame_id` = \"gearbox\": valid range is \
             \"gearbox_planet_3_pin\", the planet's pin frame (parameter frame_id; the twin \
             applies no transform: rotate a sensor's force into that frame before publishing \
             it); the last valid input stays in force"
        );
        ok.header.frame_id = "gearbox_planet_3_pin".into();
        assert_eq!(
            planet3(&ok).map(|s| (s.force, s.magnitude)),
            Ok((Some([3.0, 4.0]), 5.0))
        );
        let entry = |bearing, planet, quantity, magnitude| M {
            bearing,
            planet,
            quantity,
            magnitude,
            ..Default::default()
        };
        let loads = |l: Vec<M>| msgs::MeasuredBearingLoads {
            loads: l,
            ..Default::default()
        };
        let samples =
            |m: &msgs::MeasuredBearingLoads, stamp| samples_from_loads(m, 4, stamp, "gearbox");
        let e = samples(&loads(vec![]), 0).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.range.as_str()),
            ("loads", "1 to 6 entries (sun, carrier, 4 planets)")
        );
        let e = samples(&loads(vec![entry(2, 4, 1, 1.0)]), 0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "measured/load_samples: field `loads[0].planet` = 4: valid range is 0 <= planet < 4 \
             (0-based: planet 1 is 0); the last valid input stays in force"
        );
        let e = samples(&loads(vec![entry(7, 0, 1, 1.0)]), 0).unwrap_err();
        assert_eq!(e.field, "loads[0].bearing");
        let e = samples(&loads(vec![entry(0, 0, 1, -1.0)]), 0).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.range.as_str()),
            ("loads[0].magnitude", "a finite magnitude >= 0 N")
        );
        let e = samples(&loads(vec![entry(0, 0, 9, 1.0)]), 0).unwrap_err();
        assert_eq!(e.field, "loads[0].quantity");
        let e = samples(&loads(vec![entry(1, 0, 1, 1.0), entry(1, 3, 1, 2.0)]), 0).unwrap_err();
        assert_eq!(e.field, "loads[1]");
        let got = samples(&loads(vec![entry(2, 3, 1, 7.0), entry(0, 9, 1, 1.0)]), 9).unwrap();
        assert_eq!(got[0].bearing, Bearing::Planet(3));
        assert_eq!(
            (got[0].stamp, got[0].magnitude, got[0].force),
            (9, 7.0, None)
        );
        assert_eq!(
            got[1].bearing,
            Bearing::Sun,
            "planet is ignored for the sun"
        );
        // Vectors: a planet's as its components along the pin, the sun's in the header's
        // frame, which must be the fixed frame; a planet's load in `force` is refused.
        let planet = M {
            bearing: M::BEARING_PLANET,
            planet: 1,
            quantity: M::QUANTITY_VECTOR,
            radial_force: 6.0,
            tangential_force: -8.0,
            ..Default::default()
        };
        let mut sun = M {
            bearing: M::BEARING_SUN,
            quantity: M::QUANTITY_VECTOR,
            ..Default::default()
        };
        sun.force.x = 1.0;
        let mut m = loads(vec![planet.clone()]);
        let got = samples(&m, 1).unwrap();
        assert_eq!((got[0].force, got[0].magnitude), (Some([6.0, -8.0]), 10.0));
        m.loads.push(sun.clone());
        let e = samples(&m, 1).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.value.as_str()),
            ("header.frame_id", "\"\"")
        );
        m.header.frame_id = "gearbox".into();
        assert_eq!(samples(&m, 1).unwrap()[1].force, Some([1.0, 0.0]));
        m.loads[0].force.y = 8.0;
        let e = samples(&m, 1).unwrap_err();
        assert_eq!(e.field, "loads[0].force.y");
        assert!(
            e.range.contains("radial_force and tangential_force"),
            "{}",
            e.range
        );
        m.loads[0].force.y = 0.0;
        m.loads[1].tangential_force = 2.0;
        assert_eq!(
            samples(&m, 1).unwrap_err().field,
            "loads[1].tangential_force"
        );
    }
}
