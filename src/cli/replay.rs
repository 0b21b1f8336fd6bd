//! `gearbox-twin replay`: a bag's inputs through the twin, and the comparison when it has measured loads.

use super::{ConfigArg, Failure, emit, load, progress_bar};
use clap::Args;
use gearbox_twin::geometry::GearSet;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct ReplayArgs {
    /// The bag: a rosbag2 directory or an .mcap file, with the twin's input topics.
    bag: PathBuf,
    #[command(flatten)]
    config: ConfigArg,
    /// ROS-2-style params YAML file, as for `run` (e.g. input_mode, errors.*).
    #[arg(long, value_name = "FILE")]
    params_file: Option<PathBuf>,
    /// Namespace of the input topics (found from the bag when it has one twin).
    #[arg(long, value_name = "NS")]
    namespace: Option<String>,
    /// Output directory (must not exist): predictions/ (a bag) and replay.json.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// FE table cache directory (default as for `fe`).
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
    /// With measured loads in the bag: thresholds YAML file for the comparison (as `compare`).
    #[arg(long, value_name = "FILE")]
    thresholds: Option<PathBuf>,
    /// With measured loads in the bag: largest normalised RMSE of every bearing [-] (0.05).
    #[arg(long, value_name = "X")]
    max_nrmse: Option<f64>,
    /// With measured loads in the bag: largest RMSE of each planet's load sharing [-] (0.02).
    #[arg(long, value_name = "X")]
    max_ls_rmse: Option<f64>,
    /// Exit 0, not 4, when the replay computed no window (no decodable operating point) or
    /// its comparison could check no threshold.
    #[arg(long)]
    allow_nothing_judged: bool,
}

/// `gearbox-twin replay`: exits 0, or 3 when the bag had measured loads and a comparison
/// threshold is breached (as `compare`).
pub fn run(args: ReplayArgs) -> Result<ExitCode, Failure> {
    use gearbox_twin::bag::BagReader;
    use gearbox_twin::drivers::replay;
    use gearbox_twin::twin::params::ParamSet;
    // The comparison's flags, checked before the replay runs.
    let compare = super::compare::CompareArgs {
        predicted: PathBuf::new(),
        measured: PathBuf::new(),
        out: Some(args.out.clone()),
        namespace: None,
        predicted_topic: None,
        measured_topic: None,
        thresholds: args.thresholds.clone(),
        max_nrmse: args.max_nrmse,
        max_planet_nrmse: None,
        max_sun_nrmse: None,
        max_carrier_nrmse: None,
        max_ls_rmse: args.max_ls_rmse,
        min_correlation: None,
        max_abs_lag: None,
        lag_range: gearbox_twin::monitor::compare::CompareOptions::default().max_lag,
        min_samples: gearbox_twin::monitor::compare::CompareOptions::default().min_samples,
        reference_load: None,
        include_flagged: false,
        allow_nothing_judged: args.allow_nothing_judged,
    };
    super::compare::thresholds(&compare)?;
    let cfg = load(&args.config)?;
    let set = GearSet::new(&cfg)?;
    let mut params = ParamSet::new(&cfg, set.planets.len(), set.sun.teeth, set.ring.teeth);
    let bag = BagReader::open(&args.bag)?;
    let namespace = gearbox_twin::record::inputs::input_namespace(&bag, args.namespace.as_deref())?;
    if let Some(path) = &args.params_file {
        params.apply_file(path, gearbox_twin::node::NODE_NAME, &namespace)?;
    }
    if args.out.exists() {
        return Err(Failure::new(format!(
            "--out {}: exists; give a new directory",
            args.out.display()
        )));
    }
    let cache_dir = args
        .cache_dir
        .unwrap_or_else(gearbox_twin::fe::cache::default_dir);
    let tables = gearbox_twin::node::tables(&cfg, &cache_dir)?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::new(format!("--out {}: {e}", args.out.display())))?;
    let predictions = args.out.join("predictions");
    // The predicted loads, for the comparison when the bag has measured ones.
    let mut predicted = Vec::new();
    let report = replay::replay(
        &bag,
        Some(&namespace),
        &cfg,
        &tables,
        &params,
        &predictions,
        |w| predicted.push(w.messages.bearing_loads.clone()),
        progress_bar(),
    )?;
    let json = args.out.join("replay.json");
    std::fs::write(&json, serde_json::to_string_pretty(&report)? + "\n")
        .map_err(|e| Failure::new(format!("{}: {e}", json.display())))?;
    emit(&replay::summary(&report));
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    emit(&format!(
        "wrote {} and {}\n",
        predictions.display(),
        json.display()
    ));
    if report.windows == 0 {
        // Nothing was computed (e.g. every operating point undecodable or rejected): a
        // replay that judged nothing does not pass (issue 20, item 9).
        let what = format!(
            "the replay computed no window ({} operating points read, {} inputs rejected): nothing was judged",
            report.operating_points,
            report.rejected.len()
        );
        if !args.allow_nothing_judged {
            eprintln!(
                "error: {what}; exit {} (--allow-nothing-judged accepts it)",
                gearbox_twin::monitor::compare::EXIT_NOTHING_JUDGED
            );
            return Ok(ExitCode::from(
                gearbox_twin::monitor::compare::EXIT_NOTHING_JUDGED,
            ));
        }
        eprintln!("warning: {what}; accepted (--allow-nothing-judged)");
    }
    if report.measured == 0 {
        return Ok(ExitCode::SUCCESS);
    }
    // Measured loads: compare them with the predictions, both already in memory (the
    // undecodable ones were reported as rejected inputs).
    let measured_topic = gearbox_twin::record::recorder::qualified(
        &report.namespace,
        gearbox_twin::record::recorder::topics::MEASURED,
    );
    let measured: Vec<gearbox_twin::msgs::BearingLoads> = bag
        .messages()
        .iter()
        .filter(|m| m.topic.name == measured_topic)
        .filter_map(|m| m.decode().ok())
        .collect();
    emit(&format!(
        "comparison of the predictions with the bag's measured loads (report in {}):\n",
        args.out.display()
    ));
    let sources = (
        format!("replay of {}", args.bag.display()),
        format!("{} topic {measured_topic}", args.bag.display()),
    );
    Ok(super::compare::print_outcome(super::compare::run_on(
        &compare, &predicted, &measured, sources,
    )))
}
