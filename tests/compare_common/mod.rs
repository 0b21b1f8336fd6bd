//! Helpers of the tests/compare_*.rs tests: synthetic predicted windows and measurements.
#![allow(dead_code)]

use gearbox_twin::msgs::builtin_interfaces::{Duration, Time};
use gearbox_twin::msgs::{BearingLoad, BearingLoads, PlanetBearingLoad, PublishWindow, std_msgs};

/// Jan 2 2024 03:04:05 UTC [ns].
pub const T0: i64 = 1_704_164_645_000_000_000;
/// The twin's publish window [ns] (10 ms).
pub const WINDOW_NS: i64 = 10_000_000;
pub const WINDOW: f64 = 0.01;
pub const PLANETS: usize = 4;

/// The values of one message: sun, carrier, planets [N] and load sharing [-] (`None`: the
/// field is left empty, as a sensor without it publishes).
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    pub sun: f64,
    pub carrier: f64,
    pub planets: Vec<f64>,
    pub load_sharing: Option<Vec<f64>>,
}

impl Values {
    /// Planet loads with load sharing computed from them (eq. 5 with the window means).
    pub fn from_planets(sun: f64, carrier: f64, planets: Vec<f64>) -> Values {
        let sum: f64 = planets.iter().sum();
        let ls = planets.iter().map(|p| p / sum).collect();
        Values {
            sun,
            carrier,
            planets,
            load_sharing: Some(ls),
        }
    }
}

fn load(m: f64) -> BearingLoad {
    BearingLoad {
        mean_magnitude: m,
        min_magnitude: m,
        peak_magnitude: m,
        rms_magnitude: m,
        ..Default::default()
    }
}

fn planet_load(m: f64) -> PlanetBearingLoad {
    PlanetBearingLoad {
        mean_magnitude: m,
        min_magnitude: m,
        peak_magnitude: m,
        rms_magnitude: m,
        ..Default::default()
    }
}

/// One message stamped `stamp_ns` with a window of `WINDOW_NS`.
pub fn message(stamp_ns: i64, v: &Values) -> BearingLoads {
    BearingLoads {
        header: std_msgs::Header {
            stamp: Time::from_nanos(stamp_ns),
            frame_id: "gearbox".into(),
        },
        window: PublishWindow {
            duration: Duration::from_nanos(WINDOW_NS),
            first_step: 0,
            step_count: 100,
            step_size: Duration::from_nanos(100_000),
            flags: 0,
        },
        sun: load(v.sun),
        carrier: load(v.carrier),
        planets: v.planets.iter().map(|&p| planet_load(p)).collect(),
        load_sharing: v.load_sharing.clone().unwrap_or_default(),
        load_sharing_peak: v.load_sharing.clone().unwrap_or_default(),
        overload_sharing: 1.0,
    }
}

/// Window centre of window k [s after T0].
pub fn centre(k: usize) -> f64 {
    (k as f64 + 0.5) * WINDOW
}

/// `n` predicted windows from T0, window k with the values `f(centre(k))`.
pub fn predicted(n: usize, f: impl Fn(f64) -> Values) -> Vec<BearingLoads> {
    (0..n)
        .map(|k| message(T0 + k as i64 * WINDOW_NS, &f(centre(k))))
        .collect()
}

/// `n` measurements, one per window stamped at its centre, with the values `f(centre(k))`.
pub fn measured(n: usize, f: impl Fn(f64) -> Values) -> Vec<BearingLoads> {
    (0..n)
        .map(|k| message(T0 + k as i64 * WINDOW_NS + WINDOW_NS / 2, &f(centre(k))))
        .collect()
}

/// The nominal 4-planet loads around 3000 N with a slow 5 Hz wave on each planet (so that
/// correlations are defined), phase-shifted per planet.
pub fn nominal(t: f64) -> Values {
    let planets = (0..PLANETS)
        .map(|i| 3000.0 + 150.0 * (2.0 * std::f64::consts::PI * 5.0 * t + i as f64).sin())
        .collect();
    Values::from_planets(
        20.0 + 5.0 * (2.0 * std::f64::consts::PI * 3.0 * t).sin(),
        35.0 + 4.0 * (2.0 * std::f64::consts::PI * 2.0 * t).cos(),
        planets,
    )
}

/// A deterministic standard normal generator (SplitMix64 + Box–Muller), so that statistical
/// tests give the same numbers on every run.
pub struct Normal {
    state: u64,
    spare: Option<f64>,
}

impl Normal {
    pub fn new(seed: u64) -> Self {
        Normal {
            state: seed,
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        // (0, 1]: never 0, so that ln is finite.
        ((z >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    pub fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let a = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * a.sin());
        r * a.cos()
    }
}
