//! The [`SampleAssembler`]: load samples kept until their predicted window closes, then
//! averaged per bearing into one measured `BearingLoads` per window.

use super::{Bearing, MeasuredSample};
use crate::window::{bearing_load, planet_load};
use gearbox_msgs::{self as msgs, PlanetBearingLoad};
use std::collections::VecDeque;

/// Clock time after a window's end [ns] at which it closes even when a bearing seen before has
/// sent nothing newer (a sensor that stopped or lost samples): 0.25 s.
pub const GRACE: i64 = 250_000_000;

/// Samples kept waiting for their window at most: 2 s of six bearings at 1 kHz, beyond the
/// stamp lead (2 s) of every input; the oldest beyond it is dropped and counted unmatched.
pub const MAX_SAMPLES: usize = 16_384;

/// Predicted windows waiting to close at most (2 s at 100 Hz, as the aligner's history).
const MAX_OPEN: usize = 200;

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
        let (start, end) = crate::residuals::window_span(predicted);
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
}
