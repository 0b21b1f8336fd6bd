//! `gearbox-twin simulate`: the model offline at a constant or scripted operating point.

use super::{ConfigArg, Failure, emit, load, progress_bar};
use clap::Args;
use gearbox_twin::geometry::GearSet;
use std::path::PathBuf;

#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Manufacturing errors (YAML with units, e.g. `planet_tangential: [25 um]`).
    #[arg(long, value_name = "FILE")]
    errors: Option<PathBuf>,
    /// Scripted operating point: CSV with the header `time_s,sun_speed_rad_s,sun_torque_N_m`,
    /// linearly interpolated from model time 0 (a step is two rows at one time); default the
    /// configuration's constant operating point.
    #[arg(long, value_name = "FILE")]
    profile: Option<PathBuf>,
    /// Recorded duration [s]; default one carrier revolution, or to the profile's last point.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Settling time before recording [s].
    #[arg(long, value_name = "S", default_value_t = 0.03)]
    settle: f64,
    /// Contact model: realtime, or reference (several contact strips per tooth pair;
    /// offline, 100–200× slower). Default: the configuration's `solver.tier`.
    #[arg(long, value_parser = ["realtime", "reference"])]
    tier: Option<String>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Do not write DIR/bag (the inputs and the 100 Hz window outputs as a rosbag2 MCAP bag).
    #[arg(long)]
    no_bag: bool,
    /// ROS time of model time 0 in DIR/bag: a UTC time as RFC 3339 (2026-12-18T00:00:00Z) or
    /// seconds since the Unix epoch; default 0 (the bag starts in 1970).
    #[arg(long, value_name = "TIME")]
    start_time: Option<String>,
}

/// Checks a duration flag: finite, in (0, 60] s (settling may be 0).
fn duration_flag(name: &str, value: f64, allow_zero: bool) -> Result<f64, Failure> {
    let ok = value.is_finite() && value <= 60.0 && (value > 0.0 || (allow_zero && value == 0.0));
    if ok {
        Ok(value)
    } else {
        let range = if allow_zero {
            "0 s ≤ value ≤ 60 s"
        } else {
            "0 s < value ≤ 60 s"
        };
        Err(Failure::new(format!(
            "--{name} = {value}: valid range is {range}"
        )))
    }
}

pub fn run(args: SimulateArgs) -> Result<(), Failure> {
    use gearbox_twin::fe::cache;
    use gearbox_twin::manufacturing::ErrorsFile;
    let mut cfg = load(&args.config)?;
    if let Some(tier) = &args.tier {
        cfg.solver.tier = tier
            .parse()
            .map_err(|e| Failure::new(format!("--tier {e}")))?;
    }
    let set = GearSet::new(&cfg)?;
    let errors = match &args.errors {
        Some(path) => ErrorsFile::from_file(path)?.to_errors(set.sun.teeth, set.ring.teeth),
        None => Default::default(),
    };
    let profile = match &args.profile {
        Some(path) => Some(
            gearbox_twin::drivers::simulate::OperatingProfile::from_csv(path)
                .map_err(|e| Failure::new(format!("--profile {e}")))?,
        ),
        None => None,
    };
    let settle = duration_flag("settle", args.settle, true)?;
    let default_duration = match &profile {
        Some(p) if p.end() > settle => p.end() - settle,
        _ => set.kinematics.carrier_period,
    };
    let duration = duration_flag("duration", args.duration.unwrap_or(default_duration), false)?;
    let (tables, source) = cache::load_or_compute(&cfg, &set, &cache::default_dir())?;
    eprintln!("FE tables: {source:?}");
    let progress = progress_bar();
    let start_time_ns = match &args.start_time {
        Some(t) => gearbox_twin::drivers::simulate::parse_start_time(t)?,
        None => 0,
    };
    let options = gearbox_twin::drivers::simulate::SimulateOptions {
        settle,
        duration,
        profile,
        bag: !args.no_bag,
        start_time_ns,
    };
    let summary =
        gearbox_twin::drivers::simulate::run(&cfg, &tables, &errors, options, &args.out, progress)?;
    emit(&gearbox_twin::drivers::simulate::table(&summary));
    emit(&format!(
        "wrote {}/steps.csv, {}/summary.json{}\n",
        args.out.display(),
        args.out.display(),
        if args.no_bag {
            String::new()
        } else {
            format!(" and the bag {}/bag", args.out.display())
        }
    ));
    Ok(())
}
