//! `gearbox-twin identify`: manufacturing errors from measured loads (src/monitor/identify, docs/identify.md).

use super::{ConfigArg, Failure, emit, load};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct IdentifyArgs {
    /// The bag: a rosbag2 directory or an .mcap file with operating points and measured
    /// bearing loads under one namespace.
    bag: PathBuf,
    #[command(flatten)]
    config: ConfigArg,
    /// ROS-2-style params YAML file, as for `run` (the model's solver.* and damping.*).
    #[arg(long, value_name = "FILE")]
    params_file: Option<PathBuf>,
    /// Namespace of the input topics (found from the bag when it has one twin).
    #[arg(long, value_name = "NS")]
    namespace: Option<String>,
    /// Tolerance bands (YAML, e.g. `planet_tangential: 20 um`, `default: 50 um`,
    /// `confidence: 0.95`): exit 3 when an error is outside its band with confidence.
    #[arg(long, value_name = "FILE")]
    tolerances: Option<PathBuf>,
    /// Output directory (must not exist): report.md, report.json.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// FE table cache directory (default as for `fe`).
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
    /// Leave out the windows within this time of the first operating point [s] (start-up).
    #[arg(long, default_value_t = 0.1, value_name = "S")]
    skip: f64,
    /// Largest standard deviation of an error fitted alone for it to count as identifiable [m].
    #[arg(long, default_value_t = 1e-6, value_name = "M")]
    resolution: f64,
    /// χ² improvement (in units of the reduced χ²) an error must bring to be selected.
    #[arg(long, default_value_t = 25.0, value_name = "X")]
    detection: f64,
    /// The model's own error as a fraction of each feature's nominal value, added in
    /// quadrature to the measured noise floor.
    #[arg(long, default_value_t = 1e-3, value_name = "X")]
    model_error: f64,
    /// The model's error in its response to errors, as a fraction of each feature's measured
    /// change from nominal, added in quadrature too.
    #[arg(long, default_value_t = 0.03, value_name = "X")]
    response_error: f64,
    /// Threads for the model runs of the sensitivities (default: the cores, at most 2).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Do not estimate the calibration unknowns (bearing stiffnesses, damping, a floating
    /// carrier's mass): one model run fewer each.
    #[arg(long)]
    no_calibration: bool,
    /// Largest relative standard deviation of a calibration unknown for it to count as
    /// identifiable (0.05: ±15% at 3σ).
    #[arg(long, default_value_t = 0.05, value_name = "X")]
    relative_resolution: f64,
    /// Do not write the plots of measured against predicted loads.
    #[arg(long)]
    no_plots: bool,
}

/// `gearbox-twin identify` (src/monitor/identify/cli.rs): 0 done, 1 input error, 2 usage error, 3 an
/// error outside its tolerance with confidence.
pub fn run(args: IdentifyArgs) -> Result<ExitCode, Failure> {
    use gearbox_twin::monitor::identify::{IdentifyOptions, cli};
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get().min(2)));
    let options = IdentifyOptions {
        skip: args.skip,
        resolution: args.resolution,
        detection: args.detection,
        model_error: args.model_error,
        response_error: args.response_error,
        threads,
        calibrate: !args.no_calibration,
        relative_resolution: args.relative_resolution,
    };
    if let Err(e) = options.validate() {
        eprintln!("error: {e}");
        return Ok(ExitCode::from(e.exit_code()));
    }
    let config = load(&args.config)?;
    let run = cli::IdentifyArgs {
        bag: args.bag,
        config,
        params_file: args.params_file,
        namespace: args.namespace,
        tolerances: args.tolerances,
        out: args.out,
        cache_dir: args
            .cache_dir
            .unwrap_or_else(gearbox_twin::fe::cache::default_dir),
        options,
        plots: !args.no_plots,
    };
    match cli::run(&run) {
        Ok(outcome) => {
            emit(&outcome.text);
            Ok(ExitCode::from(outcome.exit_code()))
        }
        Err(e) => {
            eprintln!("error: {e}");
            Ok(ExitCode::from(e.exit_code()))
        }
    }
}
