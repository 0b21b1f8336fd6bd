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

use super::input::InputError;
use super::window::{bearing_load, planet_load};
use gearbox_msgs::{self as msgs, MeasuredBearingLoad as M, PlanetBearingLoad};
use std::collections::VecDeque;

/// Clock time after a window's end [ns] at which it closes even when a bearing seen before has
/// sent nothing newer (a sensor that stopped or lost samples): 0.25 s.
pub const GRACE: i64 = 250_000_000;

/// Samples kept waiting for their window at most: 2 s of six bearings at 1 kHz, beyond the
/// stamp lead (2 s) of every input; the oldest beyond it is dropped and counted unmatched.
pub const MAX_SAMPLES: usize = 16_384;

/// Predicted windows waiting to close at most (2 s at 100 Hz, as the aligner's history).
const MAX_OPEN: usize = 200;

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

/// A predicted window waiting for its samples.
#[derive(Debug, Clone)]
struct Open {
    start: i64,
    end: i64,
    window: msgs::PublishWindow,
}

/// Collects samples and turns them into one measured `BearingLoads` per predicted window
/// (module docs).
#[derive(Debug)]
pub struct SampleAssembler {
    planets: usize,
    frame_id: String,
    samples: VecDeque<MeasuredSample>,
    /// Per bearing ([`Bearing::index`]): the newest stamp seen.
    newest: Vec<Option<i64>>,
    open: VecDeque<Open>,
    /// The end of the last window closed: a sample stamped before it is too late.
    closed_until: i64,
    /// Samples that found no window: too late for theirs, in a skipped gap, or dropped from a
    /// full queue.
    pub unmatched: u64,
}

impl SampleAssembler {
    pub fn new(planets: usize, frame_id: &str) -> Self {
        SampleAssembler {
            planets,
            frame_id: frame_id.to_string(),
            samples: VecDeque::with_capacity(256),
            newest: vec![None; planets + 2],
            open: VecDeque::with_capacity(MAX_OPEN),
            closed_until: i64::MIN,
            unmatched: 0,
        }
    }

    /// Samples waiting for their window.
    pub fn waiting(&self) -> usize {
        self.samples.len()
    }

    /// Takes a validated sample.
    pub fn push(&mut self, s: MeasuredSample) {
        let i = s.bearing.index();
        if i >= self.newest.len() {
            self.unmatched += 1;
            return;
        }
        self.newest[i] = Some(self.newest[i].map_or(s.stamp, |n| n.max(s.stamp)));
        if s.stamp < self.closed_until {
            self.unmatched += 1;
            return;
        }
        if self.samples.len() == MAX_SAMPLES {
            self.samples.pop_front();
            self.unmatched += 1;
        }
        self.samples.push_back(s);
    }

    /// Takes a predicted window (its stamp and duration, from `bearing_loads`).
    pub fn add_window(&mut self, predicted: &msgs::BearingLoads) {
        let (start, end) = super::residuals::window_span(predicted);
        self.open.push_back(Open {
            start,
            end,
            window: predicted.window.clone(),
        });
    }

    /// The measured windows that are complete at clock time `now` [ns] (module docs), oldest
    /// first; a window without any sample gives none.
    pub fn close_ready(&mut self, now: i64) -> Vec<msgs::BearingLoads> {
        let mut out = Vec::new();
        while let Some(w) = self.open.front() {
            let complete = self.newest.iter().flatten().all(|&n| n >= w.end);
            if !(complete || now >= w.end.saturating_add(GRACE) || self.open.len() > MAX_OPEN) {
                break;
            }
            let Some(w) = self.open.pop_front() else {
                break;
            };
            let mut taken = Vec::new();
            let mut keep = VecDeque::with_capacity(self.samples.len());
            for s in self.samples.drain(..) {
                if s.stamp >= w.end {
                    keep.push_back(s);
                } else if s.stamp >= w.start {
                    taken.push(s);
                } else {
                    self.unmatched += 1; // before this window: in a skipped gap
                }
            }
            self.samples = keep;
            self.closed_until = w.end;
            if !taken.is_empty() {
                out.push(self.assemble(&w, &taken));
            }
        }
        out
    }

    /// The measured `BearingLoads` of window `w` from its samples: per bearing the mean force
    /// vector (NaN unless every sample has a vector), and the mean, smallest, largest and rms
    /// magnitude; NaN for a bearing without samples. Stamped at the window's start, with its
    /// duration; `window.step_count` is the largest number of samples of any bearing.
    fn assemble(&self, w: &Open, samples: &[MeasuredSample]) -> msgs::BearingLoads {
        let nan = f64::NAN;
        // Per bearing: the number of samples, the mean force (NaN unless every sample has one)
        // and the magnitudes' mean, min, peak and rms (NaN without samples).
        let load = |b: Bearing| -> (usize, [f64; 2], [f64; 4]) {
            let of: Vec<&MeasuredSample> = samples.iter().filter(|s| s.bearing == b).collect();
            if of.is_empty() {
                return (0, [nan; 2], [nan; 4]);
            }
            let n = of.len() as f64;
            let vectors: Option<Vec<[f64; 2]>> = of.iter().map(|s| s.force).collect();
            let mean = match vectors {
                Some(v) => [
                    v.iter().map(|f| f[0]).sum::<f64>() / n,
                    v.iter().map(|f| f[1]).sum::<f64>() / n,
                ],
                None => [nan; 2],
            };
            let mags = of.iter().map(|s| s.magnitude);
            (
                of.len(),
                mean,
                [
                    mags.clone().sum::<f64>() / n,
                    mags.clone().fold(f64::INFINITY, f64::min),
                    mags.clone().fold(0.0, f64::max),
                    (mags.map(|m| m * m).sum::<f64>() / n).sqrt(),
                ],
            )
        };
        let vector = |(n, mean, mags)| (n, bearing_load(mean, mags));
        let (ns, sun) = vector(load(Bearing::Sun));
        let (nc, carrier) = vector(load(Bearing::Carrier));
        let planets: Vec<(usize, PlanetBearingLoad)> = (0..self.planets)
            .map(|i| {
                let (n, mean, mags) = load(Bearing::Planet(i));
                (n, planet_load(mean, mags))
            })
            .collect();
        let most = planets.iter().map(|(n, _)| *n).fold(ns.max(nc), usize::max);
        msgs::BearingLoads {
            header: msgs::std_msgs::Header {
                stamp: msgs::builtin_interfaces::Time::from_nanos(w.start),
                frame_id: self.frame_id.clone(),
            },
            window: msgs::PublishWindow {
                step_count: u32::try_from(most).unwrap_or(u32::MAX),
                flags: 0,
                ..w.window.clone()
            },
            sun,
            carrier,
            planets: planets.into_iter().map(|(_, l)| l).collect(),
            load_sharing: Vec::new(),
            load_sharing_peak: Vec::new(),
            overload_sharing: nan,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use msgs::builtin_interfaces::{Duration, Time};

    fn predicted(start_ms: i64) -> msgs::BearingLoads {
        msgs::BearingLoads {
            header: msgs::std_msgs::Header {
                stamp: Time::from_nanos(start_ms * 1_000_000),
                frame_id: "gearbox".into(),
            },
            window: msgs::PublishWindow {
                duration: Duration::from_nanos(10_000_000),
                step_count: 200,
                step_size: Duration::from_nanos(50_000),
                first_step: 7,
                flags: 0,
            },
            planets: vec![Default::default(); 2],
            ..Default::default()
        }
    }

    fn s(ms: f64, bearing: Bearing, force: Option<[f64; 2]>, magnitude: f64) -> MeasuredSample {
        MeasuredSample {
            stamp: (ms * 1e6) as i64,
            bearing,
            force,
            magnitude,
        }
    }

    /// Reference: the window statistics by hand: samples (3, 4) and (6, 8) N have magnitudes 5
    /// and 10 N: mean vector (4.5, 6), mean 7.5, min 5, peak 10, rms sqrt((25 + 100) / 2).
    #[test]
    fn samples_average_over_the_window_containing_their_stamps() {
        let mut a = SampleAssembler::new(2, "gearbox");
        a.push(s(1.0, Bearing::Sun, Some([3.0, 4.0]), 5.0));
        a.push(s(6.0, Bearing::Sun, Some([6.0, 8.0]), 10.0));
        a.push(s(2.0, Bearing::Planet(1), None, 900.0));
        // The next window's sample: the sun has a newer stamp, the planet not yet.
        a.push(s(11.0, Bearing::Sun, Some([0.0, 1.0]), 1.0));
        a.add_window(&predicted(0));
        assert!(
            a.close_ready(12_000_000).is_empty(),
            "planet 2 may still come"
        );
        a.push(s(10.5, Bearing::Planet(1), None, 800.0));
        let out = a.close_ready(12_000_000);
        assert_eq!(out.len(), 1);
        let m = &out[0];
        assert_eq!(m.header.stamp, Time::from_nanos(0));
        assert_eq!(m.header.frame_id, "gearbox");
        assert_eq!(m.window.duration, Duration::from_nanos(10_000_000));
        assert_eq!((m.window.step_count, m.window.first_step), (2, 7));
        assert_eq!((m.sun.mean_force.x, m.sun.mean_force.y), (4.5, 6.0));
        assert_eq!(m.sun.mean_magnitude, 7.5);
        assert_eq!((m.sun.min_magnitude, m.sun.peak_magnitude), (5.0, 10.0));
        assert!((m.sun.rms_magnitude - (62.5f64).sqrt()).abs() < 1e-12);
        // A magnitude alone: no components.
        assert!(m.planets[1].mean_radial_force.is_nan());
        assert!(m.planets[1].mean_tangential_force.is_nan());
        assert_eq!(m.planets[1].mean_magnitude, 900.0);
        // Not measured: NaN, and no load sharing.
        assert!(m.carrier.mean_magnitude.is_nan() && m.planets[0].peak_magnitude.is_nan());
        assert!(m.load_sharing.is_empty() && m.overload_sharing.is_nan());
        assert_eq!(a.waiting(), 2);
        // A sample of the closed window comes too late.
        a.push(s(9.0, Bearing::Sun, Some([1.0, 1.0]), 2f64.sqrt()));
        assert_eq!(a.unmatched, 1);
    }

    #[test]
    fn a_window_closes_after_the_grace_when_a_bearing_stopped() {
        let mut a = SampleAssembler::new(2, "gearbox");
        a.push(s(1.0, Bearing::Carrier, Some([1.0, 0.0]), 1.0));
        a.push(s(2.0, Bearing::Planet(0), Some([0.0, 2.0]), 2.0));
        a.push(s(12.0, Bearing::Planet(0), Some([0.0, 2.0]), 2.0));
        a.add_window(&predicted(0));
        assert!(a.close_ready(10_000_000 + GRACE - 1).is_empty());
        let out = a.close_ready(10_000_000 + GRACE);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].carrier.mean_force.x, 1.0);
        // A window without samples gives no measurement.
        a.add_window(&predicted(10));
        a.add_window(&predicted(20));
        let out = a.close_ready(40_000_000 + GRACE);
        assert_eq!(out.len(), 1, "only the window with planet 1's 12 ms sample");
        assert_eq!(out[0].header.stamp, Time::from_nanos(10_000_000));
    }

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
