//! `gearbox-twin measure`: synthetic measured loads from a reference run (src/record/sensor.rs).

use super::{Failure, emit};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct MeasureArgs {
    /// The reference run's bag (from `simulate --out`, `replay` or `run --record`): its
    /// bearing_load_waveform and operating_point topics.
    reference: PathBuf,
    /// Namespace of the reference's topics (found when it has one twin).
    #[arg(long, value_name = "NS")]
    namespace: Option<String>,
    /// Sensor bandwidth (-3 dB, first order) [Hz].
    #[arg(long, default_value_t = 500.0, value_name = "HZ")]
    bandwidth: f64,
    /// Noise standard deviation per force component, as a fraction of the mean planet load.
    #[arg(long, default_value_t = 0.01)]
    noise: f64,
    /// Seed of the noise (the same seed gives the same bag).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Operating points kept per second [Hz].
    #[arg(long, default_value_t = 1000.0, value_name = "HZ")]
    input_rate: f64,
    /// Start the record this long after the reference's first operating point [s] (at the
    /// first window from there): the sensors run from the start, the logger from here.
    #[arg(long, default_value_t = 0.0, value_name = "S")]
    start: f64,
    /// What made the reference, recorded in the new bag's metadata.yaml `custom_data` as
    /// `gearbox_twin.KEY: VALUE` (repeatable), e.g. `--provenance tier=reference`.
    #[arg(long, value_name = "KEY=VALUE")]
    provenance: Vec<String>,
    /// The bag to write (a new rosbag2 directory).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

pub fn run(args: MeasureArgs) -> Result<(), Failure> {
    use gearbox_twin::record::sensor;
    let model = sensor::SensorModel {
        bandwidth: args.bandwidth,
        noise: args.noise,
        seed: args.seed,
        input_rate: args.input_rate,
        start: args.start,
    };
    model.validate()?;
    let provenance = args
        .provenance
        .iter()
        .map(|p| match p.split_once('=') {
            Some((k, v)) if !k.trim().is_empty() => {
                Ok((format!("gearbox_twin.{}", k.trim()), v.trim().to_string()))
            }
            _ => Err(Failure::new(format!(
                "--provenance `{p}`: expected KEY=VALUE with a non-empty KEY"
            ))),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let bag = gearbox_twin::bag::BagReader::open(&args.reference)?;
    let r = sensor::measure(
        &bag,
        args.namespace.as_deref(),
        &model,
        &provenance,
        &args.out,
    )?;
    emit(&format!(
        "wrote {}: {} windows of SYNTHETIC measured loads (bandwidth {} Hz, noise σ = {:.1} N = {} × mean planet load {:.1} N, seed {}), {} operating points, namespace {}\n",
        args.out.display(),
        r.windows,
        model.bandwidth,
        r.noise_sigma,
        model.noise,
        r.mean_planet_load,
        model.seed,
        r.operating_points,
        r.namespace
    ));
    Ok(())
}
