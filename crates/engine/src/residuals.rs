//! Residuals: measured bearing loads (topic `measured/bearing_loads`) aligned by stamp with
//! the predicted window whose span contains the measurement's stamp, published as measured −
//! predicted, absolute and normalised, with alarm flags (msg/LoadResiduals.msg).

use gearbox_msgs as msgs;
use std::collections::VecDeque;

/// Alarm thresholds and normalisation (parameters `residuals.*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResidualSettings {
    /// Alarm when |normalised mean-magnitude residual| exceeds this [-], > 0 (default 0.1).
    pub threshold: f64,
    /// Alarm when |load sharing residual| of a planet exceeds this [-], > 0 (default 0.02).
    pub load_sharing_threshold: f64,
    /// Load that normalises the residuals [N], ≥ 0; 0 (default) uses the predicted mean
    /// planet bearing load of the window.
    pub reference_load: f64,
}

impl Default for ResidualSettings {
    fn default() -> Self {
        ResidualSettings {
            threshold: 0.1,
            load_sharing_threshold: 0.02,
            reference_load: 0.0,
        }
    }
}

/// How many predicted windows are kept for alignment, and how many measurements wait for a
/// window not yet computed (both about 2 s at 100 Hz).
const HISTORY: usize = 200;
const PENDING: usize = 200;

/// Predicted windows and measurements waiting for theirs.
#[derive(Debug, Default)]
pub struct ResidualAligner {
    predicted: VecDeque<msgs::BearingLoads>,
    pending: VecDeque<msgs::BearingLoads>,
    /// Measurements dropped: older than the kept history, or in a gap between windows.
    pub unmatched: u64,
}

/// The span `[start, end)` of a predicted window in ns: `[header.stamp, header.stamp +
/// window.duration)` (msg/PublishWindow.msg).
pub fn window_span(p: &msgs::BearingLoads) -> (i64, i64) {
    let start = p.header.stamp.to_nanos();
    (start, start + p.window.duration.to_nanos())
}

/// The alignment rule of measured with predicted loads, shared by the live residuals and the
/// offline comparison (`record::compare`): a measurement stamped `stamp_ns` belongs to the
/// predicted window whose span contains it, start included, end excluded (windows tile model
/// time, so at most one does).
pub fn window_contains(p: &msgs::BearingLoads, stamp_ns: i64) -> bool {
    let (start, end) = window_span(p);
    stamp_ns >= start && stamp_ns < end
}

impl ResidualAligner {
    /// Records a predicted window; returns the residuals of the waiting measurements it covers.
    pub fn add_predicted(
        &mut self,
        predicted: &msgs::BearingLoads,
        settings: &ResidualSettings,
    ) -> Vec<msgs::LoadResiduals> {
        if self.predicted.len() == HISTORY {
            self.predicted.pop_front();
        }
        self.predicted.push_back(predicted.clone());
        let (_, end) = window_span(predicted);
        let mut out = Vec::new();
        let mut keep = VecDeque::with_capacity(self.pending.len());
        for m in self.pending.drain(..) {
            let t = m.header.stamp.to_nanos();
            if window_contains(predicted, t) {
                out.push(residual(&m, predicted, settings));
            } else if t >= end {
                keep.push_back(m);
            } else {
                self.unmatched += 1; // fell into a skipped gap
            }
        }
        self.pending = keep;
        out
    }

    /// Takes a validated measurement: its residual if its window has been computed, else it
    /// waits for that window.
    pub fn add_measured(
        &mut self,
        measured: msgs::BearingLoads,
        settings: &ResidualSettings,
    ) -> Option<msgs::LoadResiduals> {
        let t = measured.header.stamp.to_nanos();
        if let Some(p) = self.predicted.iter().rev().find(|p| window_contains(p, t)) {
            return Some(residual(&measured, p, settings));
        }
        let newest_end = self.predicted.back().map(|p| window_span(p).1);
        if newest_end.is_none_or(|e| t >= e) {
            if self.pending.len() == PENDING {
                self.pending.pop_front();
                self.unmatched += 1;
            }
            self.pending.push_back(measured);
        } else {
            self.unmatched += 1;
        }
        None
    }
}

/// Measured − predicted of the magnitudes: (mean, peak, normalised mean, alarm).
fn magnitudes(m: [f64; 2], p: [f64; 2], reference: f64, threshold: f64) -> (f64, f64, f64, bool) {
    let mean = m[0] - p[0];
    let normalized = mean / reference;
    // NaN (not measured) never alarms.
    (mean, m[1] - p[1], normalized, normalized.abs() > threshold)
}

/// The residual of the sun or the carrier: its vector in the fixed frame.
fn bearing(
    m: &msgs::BearingLoad,
    p: &msgs::BearingLoad,
    reference: f64,
    threshold: f64,
) -> msgs::BearingResidual {
    let (mean, peak, normalized, alarm) = magnitudes(
        [m.mean_magnitude, m.peak_magnitude],
        [p.mean_magnitude, p.peak_magnitude],
        reference,
        threshold,
    );
    msgs::BearingResidual {
        mean_force: msgs::geometry_msgs::Vector3 {
            x: m.mean_force.x - p.mean_force.x,
            y: m.mean_force.y - p.mean_force.y,
            z: 0.0,
        },
        mean_magnitude: mean,
        peak_magnitude: peak,
        normalized_mean_magnitude: normalized,
        alarm,
    }
}

/// The residual of a planet: its components along the pin.
fn planet(
    m: &msgs::PlanetBearingLoad,
    p: &msgs::PlanetBearingLoad,
    reference: f64,
    threshold: f64,
) -> msgs::PlanetBearingResidual {
    let (mean, peak, normalized, alarm) = magnitudes(
        [m.mean_magnitude, m.peak_magnitude],
        [p.mean_magnitude, p.peak_magnitude],
        reference,
        threshold,
    );
    msgs::PlanetBearingResidual {
        mean_radial_force: m.mean_radial_force - p.mean_radial_force,
        mean_tangential_force: m.mean_tangential_force - p.mean_tangential_force,
        mean_magnitude: mean,
        peak_magnitude: peak,
        normalized_mean_magnitude: normalized,
        alarm,
    }
}

/// Measured − predicted for one aligned pair.
pub fn residual(
    measured: &msgs::BearingLoads,
    predicted: &msgs::BearingLoads,
    s: &ResidualSettings,
) -> msgs::LoadResiduals {
    let n = predicted.planets.len().max(1) as f64;
    let auto = predicted
        .planets
        .iter()
        .map(|p| p.mean_magnitude)
        .sum::<f64>()
        / n;
    let reference = if s.reference_load > 0.0 {
        s.reference_load
    } else {
        auto.max(1.0)
    };
    let sun = bearing(&measured.sun, &predicted.sun, reference, s.threshold);
    let carrier = bearing(
        &measured.carrier,
        &predicted.carrier,
        reference,
        s.threshold,
    );
    let planets: Vec<_> = measured
        .planets
        .iter()
        .zip(&predicted.planets)
        .map(|(m, p)| planet(m, p, reference, s.threshold))
        .collect();
    let load_sharing: Vec<f64> = if measured.load_sharing.is_empty() {
        vec![f64::NAN; predicted.load_sharing.len()]
    } else {
        measured
            .load_sharing
            .iter()
            .zip(&predicted.load_sharing)
            .map(|(m, p)| m - p)
            .collect()
    };
    let alarm = sun.alarm
        || carrier.alarm
        || planets.iter().any(|p| p.alarm)
        || load_sharing
            .iter()
            .any(|r| r.abs() > s.load_sharing_threshold);
    msgs::LoadResiduals {
        header: predicted.header.clone(),
        window: predicted.window.clone(),
        measured_stamp: measured.header.stamp.clone(),
        reference_load: reference,
        threshold: s.threshold,
        load_sharing_threshold: s.load_sharing_threshold,
        sun,
        carrier,
        planets,
        load_sharing,
        overload_sharing: measured.overload_sharing - predicted.overload_sharing,
        alarm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use msgs::builtin_interfaces::{Duration, Time};

    fn loads(stamp_ms: i64, planet: f64) -> msgs::BearingLoads {
        let b = |m: f64| msgs::BearingLoad {
            mean_magnitude: m,
            peak_magnitude: m,
            ..Default::default()
        };
        let planet_load = |m: f64| msgs::PlanetBearingLoad {
            mean_magnitude: m,
            peak_magnitude: m,
            mean_radial_force: m / 2.0,
            ..Default::default()
        };
        msgs::BearingLoads {
            header: msgs::std_msgs::Header {
                stamp: Time::from_nanos(stamp_ms * 1_000_000),
                frame_id: String::new(),
            },
            window: msgs::PublishWindow {
                duration: Duration::from_nanos(10_000_000),
                step_count: 100,
                ..Default::default()
            },
            sun: b(10.0),
            carrier: b(20.0),
            planets: vec![planet_load(planet), planet_load(1000.0)],
            load_sharing: vec![planet / (planet + 1000.0), 1000.0 / (planet + 1000.0)],
            load_sharing_peak: vec![],
            overload_sharing: 1.0,
        }
    }

    #[test]
    fn measurements_align_with_the_window_containing_their_stamp() {
        let s = ResidualSettings::default();
        let mut a = ResidualAligner::default();
        // A measurement ahead of the model waits for its window.
        assert!(a.add_measured(loads(25, 1200.0), &s).is_none());
        assert!(a.add_predicted(&loads(0, 1000.0), &s).is_empty());
        assert!(a.add_predicted(&loads(10, 1000.0), &s).is_empty());
        let r = a.add_predicted(&loads(20, 1000.0), &s);
        assert_eq!(r.len(), 1);
        let r = &r[0];
        assert_eq!(r.header.stamp, Time::from_nanos(20_000_000));
        assert_eq!(r.measured_stamp, Time::from_nanos(25_000_000));
        assert_eq!(r.reference_load, 1000.0);
        assert_eq!(r.planets[0].mean_magnitude, 200.0);
        assert_eq!(r.planets[0].mean_radial_force, 100.0);
        assert!((r.planets[0].normalized_mean_magnitude - 0.2).abs() < 1e-12);
        assert!(r.planets[0].alarm && !r.planets[1].alarm && r.alarm);
        // A measurement of a computed window is answered at once, with its own window.
        let r = a.add_measured(loads(9, 1010.0), &s).unwrap();
        assert_eq!(r.header.stamp, Time::from_nanos(0));
        assert!(!r.planets[0].alarm);
        // The load sharing residual alarms on its own threshold (0.02).
        assert!(r.load_sharing[0] > 0.0 && r.load_sharing[0] < 0.01 && !r.alarm);
        let tight = ResidualSettings {
            load_sharing_threshold: 0.001,
            ..s
        };
        assert!(a.add_measured(loads(9, 1010.0), &tight).unwrap().alarm);
        // A configured reference load normalises instead of the predicted planet mean.
        let fixed = ResidualSettings {
            reference_load: 4000.0,
            ..s
        };
        let r = a.add_measured(loads(15, 1200.0), &fixed).unwrap();
        assert!((r.planets[0].normalized_mean_magnitude - 0.05).abs() < 1e-12);
        assert!(!r.planets[0].alarm);
        // Before the history: dropped and counted.
        assert!(a.add_measured(loads(-50, 1.0), &s).is_none());
        assert_eq!(a.unmatched, 1);
    }
}
