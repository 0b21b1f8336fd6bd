//! Measured loads as sensors give them: one bearing's force (vector or magnitude) at one
//! instant, from `geometry_msgs/WrenchStamped` (one topic per bearing) or the twin's own
//! `MeasuredBearingLoads` (msg/MeasuredBearingLoads.msg). The [`SampleAssembler`] averages the
//! samples of each bearing over each predicted publish window into a `BearingLoads` (NaN for
//! what no sample gave), which then takes the same path as a message on
//! `measured/bearing_loads`: the residual aligner (src/twin/residuals.rs), the recording and the
//! live estimator. So measured loads no longer have to fill the model's window fields.
//!
//! When is a window's set of samples complete? Samples of different bearings come on different
//! topics, each late by its own latency. A predicted window closes once every bearing that has
//! sent a sample so far has sent one stamped at or after the window's end (each topic is in
//! stamp order), or, for a bearing that stopped, once the clock is [`GRACE`] past the window's
//! end. A sample of a window already closed is counted as unmatched (`residuals_unmatched`).

use super::input::InputError;
use crate::msgs::{self, BearingLoad, MeasuredBearingLoad as M};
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
    /// The force in the bearing's frame [N] (x, y), when the sensor gives a vector.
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

/// The sample of a `WrenchStamped` on `bearing`'s topic `topic`: force x and y in the
/// bearing's frame (global for sun and carrier, the pin frame for a planet), finite; force z
/// and the torque are ignored (the model is plane: they are not compared, whatever they are).
/// `stamp` is the header stamp, or the receipt time when it is zero.
pub fn sample_from_wrench(
    msg: &msgs::geometry_msgs::WrenchStamped,
    bearing: Bearing,
    topic: &'static str,
    stamp: i64,
) -> Result<MeasuredSample, InputError> {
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
/// finite (a magnitude >= 0).
pub fn samples_from_loads(
    msg: &msgs::MeasuredBearingLoads,
    planets: usize,
    stamp: i64,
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
                let x = finite_force(TOPIC, &format!("loads[{k}].force.x"), l.force.x)?;
                let y = finite_force(TOPIC, &format!("loads[{k}].force.y"), l.force.y)?;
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
        let load = |b: Bearing| {
            let frame = match b {
                Bearing::Planet(_) => BearingLoad::FRAME_PLANET_PIN,
                _ => BearingLoad::FRAME_GLOBAL,
            };
            let of: Vec<&MeasuredSample> = samples.iter().filter(|s| s.bearing == b).collect();
            if of.is_empty() {
                return (
                    0,
                    BearingLoad {
                        frame,
                        mean_force: msgs::geometry_msgs::Vector3 {
                            x: nan,
                            y: nan,
                            z: nan,
                        },
                        mean_magnitude: nan,
                        min_magnitude: nan,
                        peak_magnitude: nan,
                        rms_magnitude: nan,
                    },
                );
            }
            let n = of.len() as f64;
            let vectors: Option<Vec<[f64; 2]>> = of.iter().map(|s| s.force).collect();
            let mean_force = match vectors {
                Some(v) => msgs::geometry_msgs::Vector3 {
                    x: v.iter().map(|f| f[0]).sum::<f64>() / n,
                    y: v.iter().map(|f| f[1]).sum::<f64>() / n,
                    z: 0.0,
                },
                None => msgs::geometry_msgs::Vector3 {
                    x: nan,
                    y: nan,
                    z: nan,
                },
            };
            let mags = of.iter().map(|s| s.magnitude);
            (
                of.len(),
                BearingLoad {
                    frame,
                    mean_force,
                    mean_magnitude: mags.clone().sum::<f64>() / n,
                    min_magnitude: mags.clone().fold(f64::INFINITY, f64::min),
                    peak_magnitude: mags.clone().fold(0.0, f64::max),
                    rms_magnitude: (mags.map(|m| m * m).sum::<f64>() / n).sqrt(),
                },
            )
        };
        let (ns, sun) = load(Bearing::Sun);
        let (nc, carrier) = load(Bearing::Carrier);
        let planets: Vec<(usize, BearingLoad)> = (0..self.planets)
            .map(|i| load(Bearing::Planet(i)))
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
                step_size: 5e-5,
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
        assert_eq!(m.sun.frame, BearingLoad::FRAME_GLOBAL);
        // A magnitude alone: no vector.
        assert!(m.planets[1].mean_force.x.is_nan());
        assert_eq!(m.planets[1].mean_magnitude, 900.0);
        assert_eq!(m.planets[1].frame, BearingLoad::FRAME_PLANET_PIN);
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
            wrench: msgs::geometry_msgs::Wrench {
                force: msgs::geometry_msgs::Vector3 {
                    x: 3.0,
                    y: f64::NAN,
                    // z and torque are ignored, whatever they are.
                    z: f64::INFINITY,
                },
                ..Default::default()
            },
            ..Default::default()
        };
        let e = sample_from_wrench(&w, Bearing::Sun, "measured/wrench/sun", 0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "measured/wrench/sun: field `wrench.force.y` = NaN N: valid range is a finite force \
             [N]; the last valid input stays in force"
        );
        let mut ok = w.clone();
        ok.wrench.force.y = 4.0;
        ok.wrench.torque.z = f64::NAN;
        let got = sample_from_wrench(&ok, Bearing::Planet(2), "measured/wrench/planet_3", 5);
        assert_eq!(
            got.map(|s| (s.force, s.magnitude)),
            Ok((Some([3.0, 4.0]), 5.0))
        );
        let entry = |bearing, planet, quantity, magnitude| M {
            bearing,
            planet,
            quantity,
            force: Default::default(),
            magnitude,
        };
        let loads = |l: Vec<M>| msgs::MeasuredBearingLoads {
            loads: l,
            ..Default::default()
        };
        let e = samples_from_loads(&loads(vec![]), 4, 0).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.range.as_str()),
            ("loads", "1 to 6 entries (sun, carrier, 4 planets)")
        );
        let e = samples_from_loads(&loads(vec![entry(2, 4, 1, 1.0)]), 4, 0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "measured/load_samples: field `loads[0].planet` = 4: valid range is 0 <= planet < 4 \
             (0-based: planet 1 is 0); the last valid input stays in force"
        );
        let e = samples_from_loads(&loads(vec![entry(7, 0, 1, 1.0)]), 4, 0).unwrap_err();
        assert_eq!(e.field, "loads[0].bearing");
        let e = samples_from_loads(&loads(vec![entry(0, 0, 1, -1.0)]), 4, 0).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.range.as_str()),
            ("loads[0].magnitude", "a finite magnitude >= 0 N")
        );
        let e = samples_from_loads(&loads(vec![entry(0, 0, 9, 1.0)]), 4, 0).unwrap_err();
        assert_eq!(e.field, "loads[0].quantity");
        let e = samples_from_loads(&loads(vec![entry(1, 0, 1, 1.0), entry(1, 3, 1, 2.0)]), 4, 0)
            .unwrap_err();
        assert_eq!(e.field, "loads[1]");
        let got = samples_from_loads(&loads(vec![entry(2, 3, 1, 7.0), entry(0, 9, 1, 1.0)]), 4, 9)
            .unwrap();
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
    }
}
