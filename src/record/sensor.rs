//! `gearbox-twin measure REFERENCE --out BAG`: synthetic measured bearing loads, for testing
//! pipelines, `replay` and `compare` where no test rig is at hand. They are NOT measurements:
//! a reference run's bearing force waveform (every internal step, from `simulate --out`,
//! `replay` or `run --record`) seen through a model of a load sensor on each bearing:
//!
//! - bandwidth: a first-order low-pass per force component, y += a (x − y) with
//!   a = 1 − exp(−2π f_c Δt) at the waveform's step Δt;
//! - noise: white Gaussian noise of standard deviation σ = `noise` × the run's mean planet
//!   bearing load on each component of each sample (seeded, so a bag is reproducible).
//!
//! Per window of the reference, the sensor samples give a measured `BearingLoads` with the
//! statistics the twin computes ([`bearing_loads_of_samples`]), stamped as the reference
//! window and logged at its end. The output bag holds the operating points (decimated to
//! `input_rate`) and `measured/bearing_loads`, and nothing of the reference's error set:
//! the twin that replays it does not know the gearbox's errors.

use super::inputs::{InputTopicsError, input_namespace};
use super::recorder::{qualified, topics};
use crate::bag::{BagError, BagReader, BagWriter, QosProfile};
use crate::msgs::{self, BearingLoadWaveform, OperatingPoint, RosMessage};
use crate::twin::window::bearing_loads_of_samples;
use std::path::Path;

/// The sensor and the inputs' rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    /// −3 dB bandwidth of each load sensor [Hz], in (0, 1e6].
    pub bandwidth: f64,
    /// Noise standard deviation per component, as a fraction of the mean planet load [-], in
    /// [0, 1].
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Operating points kept per second [Hz], in (0, 1e6] (the reference has one per step).
    pub input_rate: f64,
    /// The record starts this long after the reference's first operating point [s], in
    /// [0, 1e5] (default 0): the sensors run from the start (their filters and noise are the
    /// same), but the operating points and windows before it are left out, as a logger
    /// switched on later. A measurement that starts with the gear set turned from its
    /// assembly pose: after whole carrier revolutions the meshes are as at the start and the
    /// sun's and planets' tooth-0 axes have turned by whole pitches, so a runout along tooth 0
    /// is seen at another phase from the record's first operating point (docs/identify.md).
    pub start: f64,
}

impl Default for SensorModel {
    fn default() -> Self {
        SensorModel {
            bandwidth: 500.0,
            noise: 0.01,
            seed: 1,
            input_rate: 1000.0,
            start: 0.0,
        }
    }
}

impl SensorModel {
    /// Checks every field against its range; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let check = crate::record::check_option;
        check(
            "bandwidth",
            self.bandwidth,
            self.bandwidth > 0.0 && self.bandwidth <= 1e6,
            "0 < value <= 1e6 Hz",
        )?;
        check(
            "noise",
            self.noise,
            (0.0..=1.0).contains(&self.noise),
            "0 <= value <= 1",
        )?;
        check(
            "input-rate",
            self.input_rate,
            self.input_rate > 0.0 && self.input_rate <= 1e6,
            "0 < value <= 1e6 Hz",
        )?;
        check(
            "start",
            self.start,
            (0.0..=1e5).contains(&self.start),
            "0 <= value <= 1e5 s",
        )
    }
}

/// Why synthetic measurements could not be made.
#[derive(Debug, thiserror::Error)]
pub enum MeasureError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error(transparent)]
    Inputs(#[from] InputTopicsError),
    #[error("{0}")]
    Options(String),
    #[error(
        "{bag}: no {topic} ({type_name}) to measure from; record a reference with `simulate --out`, `replay` or `run --record`"
    )]
    NoWaveform {
        bag: std::path::PathBuf,
        topic: String,
        type_name: &'static str,
    },
}

/// What was written.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MeasureReport {
    pub namespace: String,
    pub windows: usize,
    pub operating_points: usize,
    /// The noise's standard deviation per component [N].
    pub noise_sigma: f64,
    /// The mean planet bearing load of the reference [N].
    pub mean_planet_load: f64,
}

/// splitmix64: a small, well-mixed generator; enough for reproducible sensor noise (also the
/// seeded noise of the identify tests and benchmark).
pub struct Noise(u64);

impl Noise {
    /// The generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1].
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// One sensor: the low-pass state of both components.
#[derive(Clone, Copy, Default)]
struct Channel {
    state: Option<[f64; 2]>,
}

impl Channel {
    fn sample(&mut self, x: [f64; 2], a: f64, sigma: f64, noise: &mut Noise) -> [f64; 2] {
        // Starts settled on the first value, as a sensor that has been on.
        let y = self.state.get_or_insert(x);
        y[0] += a * (x[0] - y[0]);
        y[1] += a * (x[1] - y[1]);
        [y[0] + sigma * noise.normal(), y[1] + sigma * noise.normal()]
    }
}

fn samples(s: &msgs::BearingForceSeries) -> impl Iterator<Item = [f64; 2]> + '_ {
    s.x.iter().zip(&s.y).map(|(&x, &y)| [x, y])
}

/// A planet's series as [radial, tangential].
fn planet_samples(s: &msgs::PlanetForceSeries) -> impl Iterator<Item = [f64; 2]> + '_ {
    s.radial.iter().zip(&s.tangential).map(|(&r, &t)| [r, t])
}

/// Writes bag `out`: the reference's operating points and synthetic measured loads.
/// `provenance`: key-value pairs recorded in the bag's `custom_data` beside the sensor model's
/// own (what made the reference, e.g. its command, tier, time step and error set).
pub fn measure(
    reference: &BagReader,
    namespace: Option<&str>,
    sensor: &SensorModel,
    provenance: &[(String, String)],
    out: &Path,
) -> Result<MeasureReport, MeasureError> {
    sensor.validate().map_err(MeasureError::Options)?;
    let ns = input_namespace(reference, namespace)?;
    let wave_topic = qualified(&ns, topics::WAVEFORM);
    let waves = reference.decode_topic::<BearingLoadWaveform>(&wave_topic)?;
    if waves.is_empty() {
        return Err(MeasureError::NoWaveform {
            bag: reference.path().to_path_buf(),
            topic: wave_topic,
            type_name: BearingLoadWaveform::INFO.ros_name,
        });
    }
    let ops = reference.decode_topic::<OperatingPoint>(&qualified(&ns, topics::OPERATING_POINT))?;
    // The record starts with the first window at or after `start` from the first operating
    // point (so that its windows lie on the twin's grid from its first operating point).
    let origin = ops
        .first()
        .map_or(waves[0].1.header.stamp.to_nanos(), |(_, o)| {
            o.header.stamp.to_nanos()
        });
    let wanted = origin + (sensor.start * 1e9).round() as i64;
    let Some(cut) = waves
        .iter()
        .map(|(_, w)| w.header.stamp.to_nanos())
        .find(|&s| s >= wanted)
    else {
        return Err(MeasureError::Options(format!(
            "--start = {}: valid range is 0 <= value < the reference's duration (its last window starts {:.6} s after its first operating point)",
            sensor.start,
            (waves[waves.len() - 1].1.header.stamp.to_nanos() - origin) as f64 * 1e-9
        )));
    };
    let recorded = |w: &BearingLoadWaveform| w.header.stamp.to_nanos() >= cut;
    let (sum, count) = waves
        .iter()
        .filter(|(_, w)| recorded(w))
        .flat_map(|(_, w)| w.planets.iter().flat_map(planet_samples))
        .fold((0.0, 0usize), |(s, n), f| (s + f[0].hypot(f[1]), n + 1));
    let mean_planet_load = sum / count.max(1) as f64;
    let sigma = sensor.noise * mean_planet_load;

    let mut bag = BagWriter::create(out)?;
    bag.set_custom_data(
        "gearbox_twin.sensor",
        &format!(
            "synthetic: first-order {} Hz low-pass, white noise σ = {} × mean planet load ({sigma:.1} N), seed {}",
            sensor.bandwidth, sensor.noise, sensor.seed
        ),
    );
    for (key, value) in provenance {
        bag.set_custom_data(key, value);
    }
    let qos = QosProfile::reliable(10);
    let op_topic =
        bag.add_topic::<OperatingPoint>(&qualified(&ns, topics::OPERATING_POINT), &qos)?;
    let measured_topic =
        bag.add_topic::<msgs::BearingLoads>(&qualified(&ns, topics::MEASURED), &qos)?;
    // Operating points, decimated: the first, then the first at or after each period.
    let period = (1e9 / sensor.input_rate).round() as i64;
    let mut next = i64::MIN;
    let mut kept = Vec::new();
    for (t, op) in &ops {
        let stamp = op.header.stamp.to_nanos();
        if stamp >= next && stamp >= cut {
            kept.push((*t, op));
            next = stamp + period;
        }
    }
    // Merge both streams in log-time order.
    let mut noise = Noise(sensor.seed);
    let planets = waves[0].1.planets.len();
    let mut sun = Channel::default();
    let mut carrier = Channel::default();
    let mut planet = vec![Channel::default(); planets];
    let mut k = 0;
    for (_, w) in &waves {
        let dt = w.window.step_size.as_secs_f64();
        let a = 1.0 - (-std::f64::consts::TAU * sensor.bandwidth * dt).exp();
        let sun_s: Vec<_> = samples(&w.sun)
            .map(|f| sun.sample(f, a, sigma, &mut noise))
            .collect();
        let carrier_s: Vec<_> = samples(&w.carrier)
            .map(|f| carrier.sample(f, a, sigma, &mut noise))
            .collect();
        let planet_s: Vec<Vec<_>> = w
            .planets
            .iter()
            .zip(&mut planet)
            .map(|(s, c)| {
                planet_samples(s)
                    .map(|f| c.sample(f, a, sigma, &mut noise))
                    .collect()
            })
            .collect();
        if !recorded(w) {
            continue;
        }
        let mut window = w.window.clone();
        window.flags = 0;
        let m = bearing_loads_of_samples(w.header.clone(), window, &sun_s, &carrier_s, &planet_s);
        let end = (w.header.stamp.to_nanos() + w.window.duration.to_nanos()).max(0) as u64;
        while k < kept.len() && kept[k].0 <= end {
            bag.write(&op_topic, kept[k].0, kept[k].1)?;
            k += 1;
        }
        bag.write(&measured_topic, end, &m)?;
    }
    for (t, op) in &kept[k..] {
        bag.write(&op_topic, *t, *op)?;
    }
    bag.finish()?;
    Ok(MeasureReport {
        namespace: ns,
        windows: waves.iter().filter(|(_, w)| recorded(w)).count(),
        operating_points: kept.len(),
        noise_sigma: sigma,
        mean_planet_load,
    })
}
