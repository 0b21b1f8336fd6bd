//! Aggregation of the model's steps over one publish window into the `BearingLoads`,
//! `CriticalStress` and `BearingLoadWaveform` messages.
//!
//! Bearing loads are the force of the body on its bearing, i.e. minus the model's
//! `BearingForce` on its member (msg/BearingLoad.msg). Sun and carrier are vectors in the
//! gearbox's fixed frame (the header's frame_id); planets are scalar components along their pin
//! (radial outward through the pin, tangential in the direction of positive rotation;
//! msg/PlanetBearingLoad.msg), which turn with the carrier, so a steady planet load has steady
//! components. Internally a planet's `[f64; 2]` is `[radial, tangential]`.

use gearbox_core::fe::tables::Flank;
use gearbox_core::model::{BearingForce, GearStress, StepOutput, StressExtreme};
use gearbox_msgs::{self as msgs, builtin_interfaces::Duration, geometry_msgs::Vector3};

/// Running statistics of one bearing's load over a window.
#[derive(Debug, Clone, Default)]
struct LoadStats {
    sum: [f64; 2],
    sum_mag: f64,
    sum_sq: f64,
    min: f64,
    peak: f64,
    x: Vec<f64>,
    y: Vec<f64>,
}

impl LoadStats {
    fn with_capacity(n: usize) -> Self {
        LoadStats {
            min: f64::INFINITY,
            x: Vec::with_capacity(n),
            y: Vec::with_capacity(n),
            ..Default::default()
        }
    }
    fn clear(&mut self) {
        self.sum = [0.0; 2];
        self.sum_mag = 0.0;
        self.sum_sq = 0.0;
        self.min = f64::INFINITY;
        self.peak = 0.0;
        self.x.clear();
        self.y.clear();
    }
    fn add(&mut self, v: [f64; 2]) {
        let m = v[0].hypot(v[1]);
        self.sum[0] += v[0];
        self.sum[1] += v[1];
        self.sum_mag += m;
        self.sum_sq += m * m;
        self.min = self.min.min(m);
        self.peak = self.peak.max(m);
        self.x.push(v[0]);
        self.y.push(v[1]);
    }
    /// Mean vector and magnitude statistics: ([mean x, mean y], [mean, min, peak, rms]).
    fn stats(&self) -> ([f64; 2], [f64; 4]) {
        let n = self.x.len().max(1) as f64;
        (
            [self.sum[0] / n, self.sum[1] / n],
            [
                self.sum_mag / n,
                if self.x.is_empty() { 0.0 } else { self.min },
                self.peak,
                (self.sum_sq / n).sqrt(),
            ],
        )
    }
    /// The load of the sun or the carrier: a vector in the fixed frame.
    fn message(&self) -> msgs::BearingLoad {
        let (mean, mags) = self.stats();
        bearing_load(mean, mags)
    }
    /// The load of a planet, whose samples are `[radial, tangential]`.
    fn planet_message(&self) -> msgs::PlanetBearingLoad {
        let (mean, mags) = self.stats();
        planet_load(mean, mags)
    }
    fn series(&self) -> msgs::BearingForceSeries {
        msgs::BearingForceSeries {
            x: self.x.clone(),
            y: self.y.clone(),
        }
    }
    fn planet_series(&self) -> msgs::PlanetForceSeries {
        msgs::PlanetForceSeries {
            radial: self.x.clone(),
            tangential: self.y.clone(),
        }
    }
}

/// The load of the sun or the carrier from its window mean vector `[x, y]` in the fixed frame
/// and its magnitudes `[mean, min, peak, rms]` [N]; z is 0 (NaN with a NaN vector: not
/// measured).
pub fn bearing_load([x, y]: [f64; 2], [mean, min, peak, rms]: [f64; 4]) -> msgs::BearingLoad {
    let z = if x.is_nan() { f64::NAN } else { 0.0 };
    msgs::BearingLoad {
        mean_force: Vector3 { x, y, z },
        mean_magnitude: mean,
        min_magnitude: min,
        peak_magnitude: peak,
        rms_magnitude: rms,
    }
}

/// The load of a planet from its window mean `[radial, tangential]` and its magnitudes `[mean,
/// min, peak, rms]` [N].
pub fn planet_load(
    [radial, tangential]: [f64; 2],
    [mean, min, peak, rms]: [f64; 4],
) -> msgs::PlanetBearingLoad {
    msgs::PlanetBearingLoad {
        mean_radial_force: radial,
        mean_tangential_force: tangential,
        mean_magnitude: mean,
        min_magnitude: min,
        peak_magnitude: peak,
        rms_magnitude: rms,
    }
}

/// Extremes of one gear's fillet stress over a window.
#[derive(Debug, Clone, Copy)]
struct StressStats {
    tensile: Option<(StressExtreme, f64)>,
    compressive: Option<(StressExtreme, f64)>,
}

impl StressStats {
    const EMPTY: StressStats = StressStats {
        tensile: None,
        compressive: None,
    };
    fn add(&mut self, s: &GearStress, offset: f64) {
        let t = s.max_tensile;
        if t.value > 0.0 && self.tensile.is_none_or(|(e, _)| t.value > e.value) {
            self.tensile = Some((t, offset));
        }
        let c = s.max_compressive;
        if c.value < 0.0 && self.compressive.is_none_or(|(e, _)| c.value < e.value) {
            self.compressive = Some((c, offset));
        }
    }
    fn message(&self) -> msgs::GearStress {
        let flank = |f: Flank| match f {
            Flank::Positive => msgs::GearStress::FLANK_POSITIVE,
            Flank::Negative => msgs::GearStress::FLANK_NEGATIVE,
        };
        let part = |e: Option<(StressExtreme, f64)>| match e {
            Some((e, t)) => (
                e.value,
                u32::try_from(e.tooth).unwrap_or(u32::MAX),
                flank(e.flank),
                Duration::from_secs_f64(t),
            ),
            None => (0.0, 0, msgs::GearStress::FLANK_NONE, Duration::default()),
        };
        let (ts, tt, tf, to) = part(self.tensile);
        let (cs, ct, cf, co) = part(self.compressive);
        msgs::GearStress {
            max_tensile_stress: ts,
            max_tensile_tooth: tt,
            max_tensile_flank: tf,
            max_tensile_time_offset: to,
            max_compressive_stress: cs,
            max_compressive_tooth: ct,
            max_compressive_flank: cf,
            max_compressive_time_offset: co,
        }
    }
}

/// What a finished window holds besides its statistics.
#[derive(Debug, Clone)]
pub struct WindowMeta {
    /// Stamp of the window start (model time mapped onto ROS time) [ns].
    pub stamp: i64,
    /// Index of the first internal step.
    pub first_step: u64,
    /// Internal time step [s].
    pub step_size: f64,
    /// Model time the window spans [s] (its steps, including quarantined ones).
    pub duration: f64,
    /// FLAG_* bits.
    pub flags: u32,
    /// The global frame's name.
    pub frame_id: String,
}

/// The three per-window output messages.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowMessages {
    pub bearing_loads: msgs::BearingLoads,
    pub critical_stress: msgs::CriticalStress,
    pub waveform: msgs::BearingLoadWaveform,
}

/// Accumulates the steps of one window; buffers are sized once and reused.
#[derive(Debug, Clone)]
pub struct WindowAccumulator {
    planet_angles: Vec<f64>,
    sun: LoadStats,
    carrier: LoadStats,
    planets: Vec<LoadStats>,
    ls_sum: Vec<f64>,
    ls_peak: Vec<f64>,
    sun_stress: StressStats,
    ring_stress: StressStats,
    planet_stress: Vec<StressStats>,
    offsets: Vec<f64>,
}

/// Rotates a fixed-frame vector into the axes at angle `phi` (x along the angle): for a planet
/// at `phi`, [radial, tangential].
fn to_frame(v: [f64; 2], phi: f64) -> [f64; 2] {
    let (s, c) = phi.sin_cos();
    [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
}

fn neg(f: &BearingForce) -> [f64; 2] {
    [-f.vector[0], -f.vector[1]]
}

impl WindowAccumulator {
    /// An accumulator for a gear set whose planet pins sit at `planet_angles` [rad] in the
    /// carrier frame, for windows of up to `capacity` steps (more grow the buffers).
    pub fn new(planet_angles: Vec<f64>, capacity: usize) -> Self {
        let n = planet_angles.len();
        WindowAccumulator {
            sun: LoadStats::with_capacity(capacity),
            carrier: LoadStats::with_capacity(capacity),
            planets: (0..n).map(|_| LoadStats::with_capacity(capacity)).collect(),
            ls_sum: vec![0.0; n],
            ls_peak: vec![0.0; n],
            sun_stress: StressStats::EMPTY,
            ring_stress: StressStats::EMPTY,
            planet_stress: vec![StressStats::EMPTY; n],
            offsets: Vec::with_capacity(capacity),
            planet_angles,
        }
    }

    /// Steps aggregated so far.
    pub fn len(&self) -> usize {
        self.offsets.len()
    }

    /// True before the first step of a window.
    pub fn is_empty(&self) -> bool {
        self.offsets.is_empty()
    }

    /// Starts a new window.
    pub fn clear(&mut self) {
        self.sun.clear();
        self.carrier.clear();
        self.planets.iter_mut().for_each(LoadStats::clear);
        self.ls_sum.iter_mut().for_each(|v| *v = 0.0);
        self.ls_peak.iter_mut().for_each(|v| *v = 0.0);
        self.sun_stress = StressStats::EMPTY;
        self.ring_stress = StressStats::EMPTY;
        self.planet_stress
            .iter_mut()
            .for_each(|s| *s = StressStats::EMPTY);
        self.offsets.clear();
    }

    /// Adds one step whose start is `offset` seconds after the window start.
    pub fn add(&mut self, out: &StepOutput, offset: f64) {
        self.offsets.push(offset);
        self.sun.add(neg(&out.sun));
        self.carrier.add(neg(&out.carrier));
        for (i, stats) in self.planets.iter_mut().enumerate() {
            let f = out.planets.get(i).map(neg).unwrap_or([0.0; 2]);
            stats.add(to_frame(f, out.carrier_angle + self.planet_angles[i]));
        }
        for (i, &ls) in out.load_sharing.iter().enumerate().take(self.ls_sum.len()) {
            self.ls_sum[i] += ls;
            self.ls_peak[i] = self.ls_peak[i].max(ls);
        }
        self.sun_stress.add(&out.sun_stress, offset);
        self.ring_stress.add(&out.ring_stress, offset);
        for (s, g) in self.planet_stress.iter_mut().zip(&out.planet_stress) {
            s.add(g, offset);
        }
    }

    /// The messages of the window so far.
    pub fn messages(&self, meta: &WindowMeta) -> WindowMessages {
        let steps = self.len();
        let header = msgs::std_msgs::Header {
            stamp: msgs::builtin_interfaces::Time::from_nanos(meta.stamp),
            frame_id: meta.frame_id.clone(),
        };
        let window = msgs::PublishWindow {
            duration: msgs::builtin_interfaces::Duration::from_secs_f64(meta.duration),
            first_step: meta.first_step,
            step_count: u32::try_from(steps).unwrap_or(u32::MAX),
            step_size: Duration::from_secs_f64(meta.step_size),
            flags: meta.flags,
        };
        let n = steps.max(1) as f64;
        let planets = self.planets.len();
        let load_sharing: Vec<f64> = self.ls_sum.iter().map(|s| s / n).collect();
        let overload = planets as f64 * self.ls_peak.iter().copied().fold(0.0, f64::max);
        WindowMessages {
            bearing_loads: msgs::BearingLoads {
                header: header.clone(),
                window: window.clone(),
                sun: self.sun.message(),
                carrier: self.carrier.message(),
                planets: self.planets.iter().map(LoadStats::planet_message).collect(),
                load_sharing,
                load_sharing_peak: self.ls_peak.clone(),
                overload_sharing: overload,
            },
            critical_stress: msgs::CriticalStress {
                header: header.clone(),
                window: window.clone(),
                sun: self.sun_stress.message(),
                ring: self.ring_stress.message(),
                planets: self
                    .planet_stress
                    .iter()
                    .map(StressStats::message)
                    .collect(),
            },
            waveform: msgs::BearingLoadWaveform {
                header,
                window,
                time_offset: self
                    .offsets
                    .iter()
                    .map(|&t| Duration::from_secs_f64(t))
                    .collect(),
                sun: self.sun.series(),
                carrier: self.carrier.series(),
                planets: self.planets.iter().map(LoadStats::planet_series).collect(),
            },
        }
    }
}

/// The `BearingLoads` of a window from sampled forces, e.g. of a sensor (sun and carrier as
/// vectors in the fixed frame, planets as [radial, tangential]; one sample per step, the same
/// number for every bearing), with the statistics and load sharing the twin computes.
pub fn bearing_loads_of_samples(
    header: msgs::std_msgs::Header,
    window: msgs::PublishWindow,
    sun: &[[f64; 2]],
    carrier: &[[f64; 2]],
    planets: &[Vec<[f64; 2]>],
) -> msgs::BearingLoads {
    let stats = |v: &[[f64; 2]]| {
        let mut s = LoadStats::with_capacity(v.len());
        v.iter().for_each(|&f| s.add(f));
        s
    };
    let n = planets.len();
    let steps = sun.len();
    let (mut ls_sum, mut ls_peak) = (vec![0.0; n], vec![0.0f64; n]);
    for k in 0..steps {
        let total: f64 = planets.iter().map(|p| p[k][0].hypot(p[k][1])).sum();
        for (i, p) in planets.iter().enumerate() {
            let ls = if total > 0.0 {
                p[k][0].hypot(p[k][1]) / total
            } else {
                0.0
            };
            ls_sum[i] += ls;
            ls_peak[i] = ls_peak[i].max(ls);
        }
    }
    let overload = n as f64 * ls_peak.iter().copied().fold(0.0, f64::max);
    msgs::BearingLoads {
        header,
        window,
        sun: stats(sun).message(),
        carrier: stats(carrier).message(),
        planets: planets.iter().map(|p| stats(p).planet_message()).collect(),
        load_sharing: ls_sum.iter().map(|s| s / steps.max(1) as f64).collect(),
        load_sharing_peak: ls_peak,
        overload_sharing: overload,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gearbox_core::contact::{LcpReport, LcpStatus};

    fn output(planet_forces: &[[f64; 2]], carrier_angle: f64, stress: f64) -> StepOutput {
        let bf = |v: [f64; 2]| BearingForce {
            vector: v,
            magnitude: v[0].hypot(v[1]),
        };
        let total: f64 = planet_forces.iter().map(|v| v[0].hypot(v[1])).sum();
        let gs = |v: f64, tooth: usize| GearStress {
            max_tensile: StressExtreme {
                value: v,
                tooth,
                flank: Flank::Negative,
            },
            max_compressive: StressExtreme {
                value: -2.0 * v,
                tooth: tooth + 1,
                flank: Flank::Positive,
            },
        };
        StepOutput {
            time: 0.0,
            sun: bf([1.0, -2.0]),
            carrier: bf([3.0, 4.0]),
            planets: planet_forces.iter().map(|&v| bf(v)).collect(),
            load_sharing: planet_forces
                .iter()
                .map(|v| v[0].hypot(v[1]) / total)
                .collect(),
            sun_mesh_load: vec![],
            ring_mesh_load: vec![],
            sun_mesh_pairs: vec![],
            ring_mesh_pairs: vec![],
            pairs_in_contact: 0,
            band_edge_loads: 0,
            coast_pairs_in_contact: 0,
            contact_candidates: 0,
            contact_incomplete: false,
            lcp_unknowns: 0,
            lcp_rounds: 1,
            sun_stress: gs(stress, 5),
            ring_stress: gs(0.0, 0),
            planet_stress: vec![gs(stress / 2.0, 1); planet_forces.len()],
            lcp: LcpReport {
                status: LcpStatus::Solved,
                iterations: 0,
                residual: 0.0,
                active: 0,
            },
            times: Default::default(),
            sun_angle: 0.0,
            carrier_angle,
            sun_twist: 0.0,
        }
    }

    #[test]
    fn statistics_frames_and_extremes_follow_the_message_definitions() {
        let angles = vec![0.0, std::f64::consts::FRAC_PI_2];
        let mut acc = WindowAccumulator::new(angles, 4);
        // Member forces along global -x: the bodies push their bearings along +x, which is
        // radial for planet 1 (pin at 0°) and -y of the pin frame for planet 2 (pin at 90°).
        acc.add(&output(&[[-3.0, 0.0], [-1.0, 0.0]], 0.0, 100.0), 0.0);
        acc.add(&output(&[[-5.0, 0.0], [-1.0, 0.0]], 0.0, 300.0), 1e-4);
        let m = acc.messages(&WindowMeta {
            stamp: 1_500_000_000,
            first_step: 7,
            step_size: 1e-4,
            duration: 2e-4,
            flags: msgs::PublishWindow::FLAG_SETTLING,
            frame_id: "gearbox".into(),
        });
        let b = &m.bearing_loads;
        assert_eq!(b.header.stamp.sec, 1);
        assert_eq!(b.header.stamp.nanosec, 500_000_000);
        assert_eq!(b.window.step_count, 2);
        assert_eq!(b.window.first_step, 7);
        assert_eq!(b.window.duration.nanosec, 200_000);
        assert_eq!(b.window.step_size.nanosec, 100_000);
        // Sun: minus the member force [1, -2].
        assert_eq!((b.sun.mean_force.x, b.sun.mean_force.y), (-1.0, 2.0));
        // Planet 1 at 0°: body on bearing = +3, +5 along x = radial.
        let p1 = &b.planets[0];
        assert!(
            (p1.mean_radial_force - 4.0).abs() < 1e-12 && p1.mean_tangential_force.abs() < 1e-12
        );
        assert_eq!((p1.min_magnitude, p1.peak_magnitude), (3.0, 5.0));
        assert!((p1.rms_magnitude - 17f64.sqrt()).abs() < 1e-12);
        // Planet 2 at 90°: +1 along the fixed x is against the direction of positive rotation
        // at its pin: tangential -1.
        let p2 = &b.planets[1];
        assert!(
            (p2.mean_tangential_force + 1.0).abs() < 1e-12 && p2.mean_radial_force.abs() < 1e-12
        );
        // LS: (3/4 + 5/6) / 2, peak 5/6; overload = 2 · 5/6.
        assert!((b.load_sharing[0] - (0.75 + 5.0 / 6.0) / 2.0).abs() < 1e-12);
        assert!((b.load_sharing.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((b.overload_sharing - 2.0 * 5.0 / 6.0).abs() < 1e-12);
        // Stress: the second step holds the extremes; ring had none.
        let s = &m.critical_stress;
        assert_eq!(s.sun.max_tensile_stress, 300.0);
        assert_eq!(s.sun.max_tensile_tooth, 5);
        assert_eq!(s.sun.max_tensile_flank, msgs::GearStress::FLANK_NEGATIVE);
        assert_eq!(s.sun.max_tensile_time_offset.nanosec, 100_000);
        assert_eq!(s.sun.max_compressive_stress, -600.0);
        assert_eq!(s.sun.max_compressive_tooth, 6);
        assert_eq!(s.ring.max_tensile_flank, msgs::GearStress::FLANK_NONE);
        // Waveform: every step.
        assert_eq!(
            m.waveform.time_offset,
            vec![Duration::from_nanos(0), Duration::from_nanos(100_000)]
        );
        assert_eq!(m.waveform.planets[0].radial, vec![3.0, 5.0]);
        // The same samples as a sensor would give them: the same loads.
        let series = |f: &msgs::BearingForceSeries| -> Vec<[f64; 2]> {
            f.x.iter().zip(&f.y).map(|(&x, &y)| [x, y]).collect()
        };
        let w = &m.waveform;
        let sampled = bearing_loads_of_samples(
            b.header.clone(),
            b.window.clone(),
            &series(&w.sun),
            &series(&w.carrier),
            &w.planets
                .iter()
                .map(|p| {
                    p.radial
                        .iter()
                        .zip(&p.tangential)
                        .map(|(&r, &t)| [r, t])
                        .collect()
                })
                .collect::<Vec<_>>(),
        );
        assert_eq!(&sampled, b);
        acc.clear();
        assert!(acc.is_empty());
    }
}
