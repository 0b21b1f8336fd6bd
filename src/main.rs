//! `gearbox-twin`: command-line entry point.

mod cli;

use clap::{Args, Parser, Subcommand};
use gearbox_twin::config::{GearboxConfig, OH58_3PLANET_YAML, OH58_4PLANET_YAML, format_errors};
use gearbox_twin::geometry::{GearSet, report};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "gearbox-twin",
    version,
    about = "Real-time digital twin of a planetary gearbox (OH-58 planetary by default)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate and inspect configuration files.
    #[command(subcommand)]
    Config(ConfigCommand),
    /// Print the derived gear geometry, meshes, planet phasing and kinematics; draw the profiles.
    Geometry(GeometryArgs),
    /// Run the dynamic model at the configuration's operating point; write steps.csv and summary.json.
    Simulate(SimulateArgs),
    /// The ROS 2 message definitions (package gearbox_twin_msgs).
    #[command(subcommand)]
    Msgs(MsgsCommand),
    /// Build (or load from cache) the FE influence tables; print mesh statistics and the
    /// pitch-point stiffness and root stress against ISO 6336; draw a mesh and a stress field.
    Fe(FeArgs),
    /// Reproduce the paper's parametric study: every error case at 25 and 50 µm (4 planets)
    /// and 25 µm (3 planets); writes results.csv and report.md with every finding checked.
    Study(StudyArgs),
    /// The real-time tier's accuracy budget: nominal, planet tangential and planet runout
    /// cases against the reference tier, smaller time steps and a finer FE mesh; writes
    /// report.md, report.json and figures. Exit 3 when a real-time-vs-reference check fails.
    Verify(VerifyArgs),
    /// Run the twin as a ROS 2 node (topics under its namespace; see README "Run the node").
    Run(RunArgs),
    /// Feed a bag's inputs through the twin as fast as possible (deterministic) and write the
    /// predictions as a bag (DIR/predictions).
    Replay(ReplayArgs),
    /// Publish a bag's topics over DDS at the recorded rate (or ×k), with /clock.
    Play(PlayArgs),
    /// Make SYNTHETIC measured bearing loads from a reference run's bag (a load-sensor model:
    /// bandwidth and noise), with its operating points, for testing replay and compare.
    Measure(MeasureArgs),
    /// Identify the manufacturing errors from a bag's inputs and measured bearing loads: each
    /// with a standard deviation, or "not identifiable" with the evidence; report.md and
    /// report.json. Exit 0 done, 1 input error, 2 usage error, 3 an error outside its tolerance.
    Identify(IdentifyArgs),
    /// Inspect and repair rosbag2 MCAP bags (`info`, `recover`).
    #[command(subcommand)]
    Bag(cli::bag::BagCommand),
    /// Compare predicted with measured bearing loads (two bags, or one twice): per bearing
    /// RMSE, normalised RMSE, peak error, correlation and lag; report.md, report.json and
    /// plots; exit 0 pass, 1 input error, 2 usage error, 3 threshold breached (docs/compare.md).
    Compare(Box<gearbox_twin::record::compare::cli::CompareArgs>),
    /// Natural frequencies and mode shapes of the model linearised about its mean operating
    /// state (Lin & Parker's lumped model), classified as rotational, translational or planet
    /// modes with their multiplicity; the config's `modes:` section overrides its parameters.
    Modes(ModesArgs),
}

#[derive(Args)]
struct ModesArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// FE table cache directory (default as for `fe`); used only when the FE supplies a value.
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
}

/// `gearbox-twin modes` (src/modes).
fn run_modes(args: ModesArgs) -> Result<(), Failure> {
    use gearbox_twin::{fe::cache, modes};
    let cfg = load(&args.config)?;
    let set = GearSet::new(&cfg).map_err(|e| Failure(format!("error: {e}")))?;
    // The FE tables only when the modal model takes a default from them.
    let tables = if modes::needs_tables(&cfg, &set) {
        let dir = args.cache_dir.unwrap_or_else(cache::default_dir);
        let (tables, _) =
            cache::load_or_compute(&cfg, &set, &dir).map_err(|e| Failure(format!("error: {e}")))?;
        Some(tables)
    } else {
        None
    };
    let analysis = modes::run(&cfg, tables.as_ref()).map_err(|e| Failure(format!("error: {e}")))?;
    if args.json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&analysis)?));
    } else {
        emit(&modes::report::table(&analysis));
    }
    Ok(())
}

#[derive(Args)]
struct VerifyArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Recorded carrier revolutions per run (after the study's settling time), in (0, 50].
    #[arg(long, value_name = "R", default_value_t = 1.0)]
    revolutions: f64,
    /// Skip the finer FE mesh (its tables take about a minute to compute the first time).
    #[arg(long)]
    no_mesh: bool,
    /// Worker threads, 1 to 256 (default: the available cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "verify")]
    out: PathBuf,
}

#[derive(Args)]
struct StudyArgs {
    /// Which planet counts: 3, 4 or all.
    #[arg(long, default_value = "all", value_parser = ["3", "4", "all"])]
    planets: String,
    /// Contact model: realtime, or reference (several contact strips per tooth pair;
    /// offline, 100–200× slower).
    #[arg(long, default_value = "realtime", value_parser = ["realtime", "reference"])]
    tier: String,
    /// Time step of the model [s], in [1e-6, 1e-3]; default 5e-5 s. The study always
    /// integrates with HHT-α (not the presets' SDIRK3 at 1e-4 s): the scheme and step its
    /// accuracy budget was measured at. There, against the 1e-6 s sweep, the planet means are
    /// within 0.02% but the sun's third mesh harmonic is 33% low (docs/model.md).
    #[arg(long, value_name = "S")]
    time_step: Option<f64>,
    /// Worker threads, 1 to 256 (default: the available cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Skip the sensitivity runs (the whole study again for each variant of the carrier's
    /// mass and support, which the paper does not give; report.md's last table).
    #[arg(long)]
    no_sensitivity: bool,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

#[derive(Args)]
struct ReplayArgs {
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

#[derive(Args)]
struct IdentifyArgs {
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

#[derive(Args)]
struct MeasureArgs {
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

#[derive(Args)]
struct PlayArgs {
    /// The bag: a rosbag2 directory or an .mcap file.
    bag: PathBuf,
    /// Playback rate: 1 is the recorded rate, 2 twice as fast, in (0, 100].
    #[arg(long, default_value_t = 1.0)]
    rate: f64,
    /// Send each message this long (bag time, s) before /clock reaches its log time, so that
    /// a node under use_sim_time has every input when it computes the steps after it; in
    /// [0, 1].
    #[arg(long, default_value_t = 0.02, value_name = "S")]
    lead: f64,
    /// /clock messages per second of bag time, in [1, 10000].
    #[arg(long, default_value_t = 1000.0, value_name = "HZ")]
    clock_rate: f64,
    /// Wait this long (wall s) for subscribers to be discovered before the first message, in
    /// [0, 60].
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    wait: f64,
    /// Only these topics (repeatable; default every topic of a type this build knows).
    #[arg(long = "topic", value_name = "NAME")]
    topics: Vec<String>,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// ROS-2-style params YAML file (`/**: ros__parameters: ...`).
    #[arg(long, value_name = "FILE")]
    params_file: Option<PathBuf>,
    /// Namespace of the node and its topics, e.g. /plant1.
    #[arg(long, value_name = "NS", default_value = "/")]
    namespace: String,
    /// Node name.
    #[arg(long, value_name = "NAME", default_value = gearbox_twin::node::NODE_NAME)]
    name: String,
    /// Drive the twin from the embedded profile (ramp to 1620 rpm, 1412 N·m) and print a live
    /// one-line summary.
    #[arg(long)]
    demo: bool,
    /// FE table cache directory (default as for `fe`).
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
    /// Record inputs and outputs into this rosbag2 directory (MCAP, zstd; must not exist).
    #[arg(long, value_name = "DIR")]
    record: Option<PathBuf>,
    /// With --record: start the bag's next MCAP file when the open one spans this many seconds
    /// (as `ros2 bag record -d`), an integer in [0, 86400], 0 = never. Each file is finished
    /// when it is closed, and the recorder's index memory is freed with it.
    #[arg(long, value_name = "SECONDS", default_value_t = 300,
          value_parser = clap::value_parser!(u64).range(0..=86_400))]
    max_bag_duration: u64,
    /// With --record: start the bag's next MCAP file when the open one reaches this many bytes
    /// (as `ros2 bag record -b`): 0 = no limit, else in [1048576, 1099511627776].
    #[arg(long, value_name = "BYTES", default_value_t = 0, value_parser = bag_size)]
    max_bag_size: u64,
    /// Serve the published topics (bearing_loads, critical_stress, bearing_load_waveform,
    /// residuals, status, /diagnostics, estimated_errors) to Foxglove over the Foxglove
    /// WebSocket protocol on IP:PORT (default 127.0.0.1:8765, loopback), as CDR with their
    /// ros2msg schemas: a live view without any ROS install (docs/ros.md, "Foxglove"). Port 0:
    /// the OS picks one (printed at start).
    #[arg(long, value_name = "ADDR", num_args = 0..=1,
          default_missing_value = gearbox_twin::node::live_view::DEFAULT_ADDR)]
    foxglove: Option<String>,
    /// The ROS arguments: every `--ros-args ... [--]` set of the command line (split out before
    /// clap parses the rest; gearbox_twin::node::args).
    #[arg(skip)]
    ros_args: Vec<String>,
}

/// `--max-bag-size`: 0, or 1 MiB to 1 TiB.
fn bag_size(text: &str) -> Result<u64, String> {
    const RANGE: std::ops::RangeInclusive<u64> = (1 << 20)..=(1 << 40);
    let bytes: u64 = text
        .parse()
        .map_err(|_| format!("`{text}` is not an integer number of bytes"))?;
    if bytes == 0 || RANGE.contains(&bytes) {
        Ok(bytes)
    } else {
        Err(format!(
            "{bytes} bytes: valid is 0 (no limit) or [{}, {}]",
            RANGE.start(),
            RANGE.end()
        ))
    }
}

/// A ROS 2 name's rule (rcl's validation): tokens of letters, digits and `_`, not starting
/// with a digit, separated by single `/`. `Err` says which token breaks which part of it.
fn ros_name_error(value: &str, namespace: bool) -> Option<String> {
    let body = if namespace {
        value.trim_start_matches('/')
    } else {
        value
    };
    if body.is_empty() {
        return (!namespace).then(|| "it is empty".to_string());
    }
    if !namespace && body.contains('/') {
        return Some("a node name has no `/`".into());
    }
    for token in body.split('/') {
        let Some(first) = token.chars().next() else {
            return Some("it has an empty token (`//` or a trailing `/`)".into());
        };
        if first.is_ascii_digit() {
            return Some(format!("token `{token}` starts with a digit"));
        }
        if let Some(c) = token
            .chars()
            .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
        {
            return Some(format!("token `{token}` has the character `{c}`"));
        }
    }
    None
}

fn run_node(args: RunArgs) -> Result<(), Failure> {
    const RULE: &str =
        "valid are tokens of ASCII letters, digits and `_` that do not start with a digit";
    if let Some(why) = ros_name_error(&args.namespace, true) {
        return Err(Failure(format!(
            "error: --namespace `{}`: {why}; {RULE}, separated by `/` (e.g. /plant1)",
            args.namespace
        )));
    }
    if let Some(why) = ros_name_error(&args.name, false) {
        return Err(Failure(format!(
            "error: --name `{}`: {why}; {RULE} (one token, e.g. gearbox_twin)",
            args.name
        )));
    }
    // docs/record.md: the directory must not exist (an empty one too, as `ros2 bag record -o`).
    if let Some(dir) = &args.record
        && std::fs::symlink_metadata(dir).is_ok()
    {
        return Err(Failure(format!(
            "error: --record {}: exists; give a directory that does not exist (it is created)",
            dir.display()
        )));
    }
    let ros_args = gearbox_twin::node::args::parse(&args.ros_args)
        .map_err(|e| Failure(format!("error: --ros-args: {e}")))?;
    let foxglove = match &args.foxglove {
        Some(text) => Some(
            gearbox_twin::node::live_view::parse_addr(text)
                .map_err(|e| Failure(format!("error: {e}")))?,
        ),
        None => None,
    };
    let cfg = load(&args.config)?;
    let runtime = start_runtime()?;
    let namespace = if args.namespace.is_empty() {
        "/".to_string()
    } else if args.namespace.starts_with('/') {
        args.namespace
    } else {
        format!("/{}", args.namespace)
    };
    // rcl: `__node` and `__ns` rules replace the name and the namespace the node was given;
    // a `NODE:__ns:=` rule is matched against the name after `__node`.
    let node_name = ros_args.node_name(&args.name);
    let namespace = ros_args.namespace(&node_name, &namespace);
    // `--params-file` first, then the ROS arguments' files and values in their order.
    let mut params: Vec<_> = args
        .params_file
        .into_iter()
        .map(gearbox_twin::node::args::ParamSource::File)
        .collect();
    params.extend(ros_args.params.iter().cloned());
    let opts = gearbox_twin::node::RunOptions {
        config: cfg,
        params,
        namespace,
        node_name,
        ros_args,
        demo: args.demo,
        cache_dir: args
            .cache_dir
            .unwrap_or_else(gearbox_twin::fe::cache::default_dir),
        record: args.record,
        record_options: gearbox_twin::bag::BagOptions {
            max_file_duration_ns: args.max_bag_duration * 1_000_000_000,
            max_file_bytes: args.max_bag_size,
            ..Default::default()
        },
        foxglove,
    };
    gearbox_twin::node::run(opts, &runtime).map_err(|e| Failure(format!("error: {e}")))
}

#[derive(Args)]
struct SimulateArgs {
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

#[derive(Subcommand)]
enum MsgsCommand {
    /// Write DIR as a ROS 2 interface package (package.xml, CMakeLists.txt, msg/) for colcon.
    Export {
        /// The package directory to write, e.g. ~/ws/src/gearbox_twin_msgs.
        dir: PathBuf,
    },
}

#[derive(Subcommand)]
enum ConfigCommand {
    /// Validate FILE and print the quantities derived from it.
    Check {
        /// Gearbox configuration (YAML).
        file: PathBuf,
        /// Print the derived quantities as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print an embedded preset (`oh58-4planet`, the default, or `oh58-3planet`).
    Preset {
        #[arg(default_value = "oh58-4planet")]
        name: String,
    },
}

#[derive(Args)]
struct ConfigArg {
    /// Gearbox configuration (YAML); default: the embedded OH-58 four-planet preset.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
}

#[derive(Args)]
struct GeometryArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Write an SVG drawing of sun, planets and ring in mesh.
    #[arg(long, value_name = "OUT")]
    svg: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct FeArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Gear to draw (sun, planet or ring).
    #[arg(long, default_value = "sun")]
    gear: String,
    /// Write an SVG of the gear's mesh to OUT and of a loaded tooth's stress field next to it.
    #[arg(long, value_name = "OUT")]
    svg: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Cache directory (default: $GEARBOX_TWIN_CACHE, $XDG_CACHE_HOME/gearbox-twin or ~/.cache/gearbox-twin).
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
}

fn run_fe(args: FeArgs) -> Result<(), Failure> {
    use gearbox_twin::fe::{self, tables::GearId};
    let cfg = load(&args.config)?;
    let set = GearSet::new(&cfg).map_err(|e| Failure(format!("error: {e}")))?;
    let id = match args.gear.as_str() {
        "sun" => GearId::Sun,
        "planet" => GearId::Planet,
        "ring" => GearId::Ring,
        other => {
            return Err(Failure(format!(
                "unknown gear `{other}`: valid gears are sun, planet, ring"
            )));
        }
    };
    let dir = args.cache_dir.unwrap_or_else(fe::cache::default_dir);
    let start = std::time::Instant::now();
    let (tables, source) =
        fe::cache::load_or_compute(&cfg, &set, &dir).map_err(|e| Failure(format!("error: {e}")))?;
    let seconds = start.elapsed().as_secs_f64();
    let summary = fe::report::summary(
        &cfg,
        &set,
        &tables,
        source == fe::cache::Source::Cache,
        seconds,
    );
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print!("{}", fe::report::table(&summary));
    }
    if let Some(out) = args.svg {
        let gear = id.gear(&set);
        let mut model = fe::tables::GearModel::new(gear, &cfg.fe, fe::tables::plane_material(&cfg))
            .map_err(|e| Failure(format!("error: {e}")))?;
        let mesh_svg = fe::svg::draw(&model.mesh, 2, None, &format!("{} mesh", gear.name));
        let pitch = match id {
            GearId::Ring => set.ring_planet.pressure_angle,
            _ => set.sun_planet.pressure_angle,
        };
        let r_pitch = gear.base_radius / pitch.cos();
        let force = fe::report::operating_force(&cfg, &set) / set.face_width;
        let u = model
            .unit_load_solution(fe::Flank::Positive, r_pitch)
            .map_err(|e| Failure(format!("error: {e}")))?;
        let stress: Vec<f64> = model
            .element_principal_stress(&u)
            .iter()
            .map(|s| s * force)
            .collect();
        let stress_svg = fe::svg::draw(
            &model.mesh,
            1,
            Some(&stress),
            &format!(
                "{}: major principal stress, {:.0} N/mm at the pitch point of tooth 0",
                gear.name,
                force * 1e-3
            ),
        );
        let stress_out = out.with_file_name(format!(
            "{}-stress.svg",
            out.file_stem()
                .map(|s| s.to_string_lossy())
                .unwrap_or_default()
        ));
        for (path, text) in [(&out, mesh_svg), (&stress_out, stress_svg)] {
            std::fs::write(path, text)
                .map_err(|e| Failure(format!("cannot write {}: {e}", path.display())))?;
            if !args.json {
                println!("wrote {}", path.display());
            }
        }
    }
    Ok(())
}

/// A command's failure: the message to print and the exit code.
struct Failure(String);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure(e.to_string())
    }
}

fn load(arg: &ConfigArg) -> Result<GearboxConfig, Failure> {
    let parsed = match &arg.config {
        Some(path) => GearboxConfig::from_file(path),
        None => GearboxConfig::from_yaml_str(OH58_4PLANET_YAML),
    };
    parsed.map_err(|errors| Failure(format_errors(&errors)))
}

/// Writes to stdout; a closed pipe (`| head`) ends the output quietly instead of panicking.
fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().write_all(text.as_bytes());
}

fn print_geometry(set: &GearSet, json: bool) -> Result<(), Failure> {
    if json {
        emit(&format!("{}\n", serde_json::to_string_pretty(set)?));
    } else {
        emit(&report::table(set));
    }
    Ok(())
}

/// Largest `--revolutions` of `verify` [carrier revolutions per run]: 50. A revolution is
/// 0.17 s of model time at 1620 rpm; the finest verify case (dt/8) takes ~14 000 steps per
/// revolution and keeps each step's outputs, so 50 revolutions is ~0.7 M steps and ~100 MB
/// per run, minutes on 2 cores. 1e9 asked for a 13.8 TB allocation.
const MAX_REVOLUTIONS: f64 = 50.0;
/// Largest `--threads` [-]: 256, more than the cores of any machine this runs on; each worker
/// holds a model and its tables.
const MAX_THREADS: usize = 256;

/// Checks `--revolutions`: finite, in (0, [`MAX_REVOLUTIONS`]].
fn revolutions_flag(value: f64) -> Result<f64, Failure> {
    if value.is_finite() && value > 0.0 && value <= MAX_REVOLUTIONS {
        Ok(value)
    } else {
        Err(Failure(format!(
            "error: --revolutions = {value}: valid range is 0 < value ≤ {MAX_REVOLUTIONS} carrier revolutions"
        )))
    }
}

/// Checks `--threads`: an integer in [1, [`MAX_THREADS`]].
fn threads_flag(value: Option<usize>) -> Result<Option<usize>, Failure> {
    match value {
        Some(t) if !(1..=MAX_THREADS).contains(&t) => Err(Failure(format!(
            "error: --threads = {t}: valid range is an integer in [1, {MAX_THREADS}]"
        ))),
        t => Ok(t),
    }
}

/// Checks a duration flag: finite, in (0, 60] s (settling may be 0).
/// A progress bar on stderr when it is a terminal (nothing in pipes and logs): call with the
/// fraction done, 0…1.
fn progress_bar() -> impl Fn(f64) + Sync {
    let interactive = std::io::IsTerminal::is_terminal(&std::io::stderr());
    move |f: f64| {
        if interactive {
            let width = 40;
            let done = ((f * width as f64).round() as usize).min(width);
            eprint!(
                "\r[{}{}] {:>3.0}%",
                "#".repeat(done),
                " ".repeat(width - done),
                f * 100.0
            );
            if f >= 1.0 {
                eprintln!();
            }
        }
    }
}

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
        Err(Failure(format!(
            "error: --{name} = {value}: valid range is {range}"
        )))
    }
}

fn simulate(args: SimulateArgs) -> Result<(), Failure> {
    use gearbox_twin::fe::cache;
    use gearbox_twin::manufacturing::ErrorsFile;
    let mut cfg = load(&args.config)?;
    if let Some(tier) = &args.tier {
        cfg.solver.tier = tier
            .parse()
            .map_err(|e| Failure(format!("error: --tier {e}")))?;
    }
    let set = GearSet::new(&cfg).map_err(|e| Failure(format!("error: {e}")))?;
    let errors = match &args.errors {
        Some(path) => ErrorsFile::from_file(path)
            .map_err(|e| Failure(format!("error: {e}")))?
            .to_errors(set.sun.teeth, set.ring.teeth),
        None => Default::default(),
    };
    let profile = match &args.profile {
        Some(path) => Some(
            gearbox_twin::simulate::OperatingProfile::from_csv(path)
                .map_err(|e| Failure(format!("error: --profile {e}")))?,
        ),
        None => None,
    };
    let settle = duration_flag("settle", args.settle, true)?;
    let default_duration = match &profile {
        Some(p) if p.end() > settle => p.end() - settle,
        _ => set.kinematics.carrier_period,
    };
    let duration = duration_flag("duration", args.duration.unwrap_or(default_duration), false)?;
    let (tables, source) = cache::load_or_compute(&cfg, &set, &cache::default_dir())
        .map_err(|e| Failure(format!("error: {e}")))?;
    eprintln!("FE tables: {source:?}");
    let progress = progress_bar();
    let start_time_ns = match &args.start_time {
        Some(t) => gearbox_twin::simulate::parse_start_time(t)
            .map_err(|e| Failure(format!("error: {e}")))?,
        None => 0,
    };
    let options = gearbox_twin::simulate::SimulateOptions {
        settle,
        duration,
        profile,
        bag: !args.no_bag,
        start_time_ns,
    };
    let summary = gearbox_twin::simulate::run(&cfg, &tables, &errors, options, &args.out, progress)
        .map_err(|e| Failure(format!("error: {e}")))?;
    emit(&gearbox_twin::simulate::table(&summary));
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

fn study(args: StudyArgs) -> Result<(), Failure> {
    use gearbox_twin::config::OH58_3PLANET_YAML;
    use gearbox_twin::fe::cache;
    use gearbox_twin::study;
    let tier: gearbox_twin::config::Tier = args
        .tier
        .parse()
        .map_err(|e| Failure(format!("error: --tier {e}")))?;
    // The flags first: a bad one must not wait for the FE tables.
    let threads = match threads_flag(args.threads)? {
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let mut options = study::StudyOptions::paper();
    if let Some(dt) = args.time_step {
        // The configuration's one range of the time step (config::TIME_STEP_RANGE).
        let (lo, hi) = gearbox_twin::config::TIME_STEP_RANGE;
        if !gearbox_twin::config::in_range(dt, (lo, hi)) {
            return Err(Failure(format!(
                "error: --time-step = {dt} s: valid range is a finite value in [{lo:e}, {hi:e}] s"
            )));
        }
        options.time_step = Some(dt);
    }
    let counts: Vec<usize> = match args.planets.as_str() {
        "3" => vec![3],
        "4" => vec![4],
        _ => vec![4, 3],
    };
    let mut configs = Vec::new();
    for &n in &counts {
        let yaml = if n == 3 {
            OH58_3PLANET_YAML
        } else {
            OH58_4PLANET_YAML
        };
        let mut cfg = GearboxConfig::from_yaml_str(yaml)
            .map_err(|e| Failure(format!("error: the embedded preset: {e:?}")))?;
        cfg.solver.tier = tier;
        let set = GearSet::new(&cfg).map_err(|e| Failure(format!("error: {e}")))?;
        let (tables, _) = cache::load_or_compute(&cfg, &set, &cache::default_dir())
            .map_err(|e| Failure(format!("error: {e}")))?;
        configs.push((n, cfg, tables));
    }
    let cases = study::paper_cases(&counts);
    let bar = progress_bar();
    let results = study::run_study(&cases, &configs, options, threads, |done, total| {
        bar(done as f64 / total as f64)
    })
    .map_err(|e| Failure(format!("error: {e}")))?;
    let findings = study::findings::check_all(&results);
    let out = &args.out;
    std::fs::create_dir_all(out).map_err(|e| Failure(format!("error: {}: {e}", out.display())))?;
    let write = |name: &str, text: &str| {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| Failure(format!("error: {}: {e}", path.display())))
    };
    write("results.csv", &study::report::csv(&results))?;
    let (figures, warning) =
        study::figures::write_all(&results, out).map_err(|e| Failure(format!("error: {e}")))?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let report = |sensitivity: Option<&study::sensitivity::Sensitivity>| {
        write(
            "report.md",
            &study::report::markdown(&results, &findings, sensitivity, &figures),
        )
    };
    // The study's own outputs are written before the variants run (three more studies: minutes
    // in the reference tier), and stay as they are if a variant fails.
    report(None)?;
    let sensitivity = if args.no_sensitivity {
        None
    } else {
        eprintln!(
            "sensitivity: the study again under {} variants of the carrier",
            study::sensitivity::VARIANTS.len()
        );
        let bar = progress_bar();
        match study::sensitivity::run(&cases, &configs, options, threads, |done, total| {
            bar(done as f64 / total as f64)
        }) {
            Ok(s) => {
                report(Some(&s))?;
                Some(s)
            }
            Err(e) => {
                eprintln!("warning: sensitivity: {e}; report.md has the study without it");
                None
            }
        }
    };
    let tally = study::findings::Tally::of(&findings);
    for f in &findings {
        emit(&format!(
            "{} {:<28} {}\n",
            f.verdict.mark(),
            f.id,
            f.evidence
        ));
        for check in f.open_checks() {
            emit(&format!("    {}\n", check.text));
        }
    }
    emit(&format!(
        "findings: {}; {} cases in {:.1} s on {threads} threads; wrote {}/results.csv and {}/report.md\n",
        tally.headline(),
        results.results.len(),
        results.wall,
        out.display(),
        out.display()
    ));
    for v in sensitivity.iter().flat_map(|s| &s.variants) {
        emit(&format!(
            "  with {}: {}\n",
            v.label,
            study::findings::Tally::of(&v.findings).headline()
        ));
    }
    Ok(())
}

fn verify(args: VerifyArgs) -> Result<ExitCode, Failure> {
    use gearbox_twin::verify;
    let cfg = load(&args.config)?;
    let mut options = verify::VerifyOptions::default();
    options.study.revolutions = revolutions_flag(args.revolutions)?;
    if args.no_mesh {
        options.mesh_refinement = None;
    }
    if let Some(t) = threads_flag(args.threads)? {
        options.threads = t;
    }
    let bar = progress_bar();
    let v = verify::run(
        &cfg,
        &gearbox_twin::fe::cache::default_dir(),
        &options,
        |done, total| bar(done as f64 / total as f64),
    )
    .map_err(|e| Failure(format!("error: {e}")))?;
    let out = &args.out;
    std::fs::create_dir_all(out).map_err(|e| Failure(format!("error: {}: {e}", out.display())))?;
    let write = |name: &str, text: &str| {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| Failure(format!("error: {}: {e}", path.display())))
    };
    let (figures, warning) =
        verify::report::write_figures(&v, out).map_err(|e| Failure(format!("error: {e}")))?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    write("report.md", &verify::report::markdown(&v, &figures))?;
    write("report.json", &verify::report::json(&v))?;
    let checks = verify::report::checks(&v);
    for c in &checks {
        emit(&format!(
            "{} {:<40} {:<24} {:>7.2}% (limit {:.0}%)\n",
            if c.holds { "✓" } else { "✗" },
            c.case,
            c.quantity,
            100.0 * c.relative,
            100.0 * c.limit
        ));
    }
    let held = checks.iter().filter(|c| c.holds).count();
    emit(&format!(
        "{held} of {} real-time-vs-reference checks hold; {} runs in {:.1} s; wrote {}/report.md\n",
        checks.len(),
        v.cases.len() * v.variants.len(),
        v.wall,
        out.display()
    ));
    Ok(if held == checks.len() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

/// Runs a command; the exit code of one that finished (0, or a verdict such as compare's 3).
fn run(cli: Cli) -> Result<ExitCode, Failure> {
    let done = match cli.command {
        // Its own exit codes: a breached threshold (3) is not a failure to run.
        Command::Compare(args) => return Ok(compare(&args)),
        Command::Simulate(args) => simulate(args),
        Command::Config(ConfigCommand::Check { file, json }) => {
            let cfg = load(&ConfigArg {
                config: Some(file.clone()),
            })?;
            let set = GearSet::new(&cfg).map_err(|e| Failure(format!("error: {e}")))?;
            if !json {
                println!("{}: valid ({})\n", file.display(), cfg.name);
            }
            print_geometry(&set, json)
        }
        Command::Config(ConfigCommand::Preset { name }) => {
            let text = match name.as_str() {
                "oh58-4planet" => OH58_4PLANET_YAML,
                "oh58-3planet" => OH58_3PLANET_YAML,
                other => {
                    return Err(Failure(format!(
                        "unknown preset `{other}`: valid presets are oh58-4planet, oh58-3planet"
                    )));
                }
            };
            print!("{text}");
            Ok(())
        }
        Command::Fe(args) => run_fe(args),
        Command::Study(args) => study(args),
        Command::Verify(args) => return verify(args),
        Command::Run(args) => run_node(args),
        Command::Replay(args) => return replay(args),
        Command::Play(args) => play(args),
        Command::Measure(args) => measure(args),
        Command::Identify(args) => return identify(args),
        Command::Bag(command) => run_bag(&command),
        Command::Modes(args) => run_modes(args),
        Command::Geometry(args) => {
            let cfg = load(&args.config)?;
            let set = GearSet::new(&cfg).map_err(|e| Failure(format!("error: {e}")))?;
            print_geometry(&set, args.json)?;
            if let Some(out) = args.svg {
                std::fs::write(&out, gearbox_twin::geometry::svg::draw(&set))
                    .map_err(|e| Failure(format!("cannot write {}: {e}", out.display())))?;
                if !args.json {
                    println!("wrote {}", out.display());
                }
            }
            Ok(())
        }
        Command::Msgs(MsgsCommand::Export { dir }) => {
            let files = gearbox_twin::node::export::export_package(&dir)?;
            println!(
                "wrote ROS 2 interface package {} ({} files) to {}",
                gearbox_twin::msgs::PACKAGE,
                files.len(),
                dir.display()
            );
            Ok(())
        }
    };
    done.map(|()| ExitCode::SUCCESS)
}

/// `gearbox-twin compare …` (src/record/compare/cli.rs): prints the table, the bag and plot
/// warnings on stderr, and returns 0 pass, 1 input error, 2 usage error, 3 breach.
fn compare(args: &gearbox_twin::record::compare::cli::CompareArgs) -> ExitCode {
    compare_outcome(gearbox_twin::record::compare::cli::run(args))
}

/// Prints a comparison's table (warnings on stderr); its exit code.
fn compare_outcome(
    outcome: Result<
        gearbox_twin::record::compare::cli::CompareOutcome,
        gearbox_twin::record::compare::cli::CompareCliError,
    >,
) -> ExitCode {
    match outcome {
        Ok(outcome) => {
            for w in &outcome.warnings {
                eprintln!("warning: {w}");
            }
            emit(&outcome.text);
            ExitCode::from(outcome.exit_code())
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// `gearbox-twin replay`: exits 0, or 3 when the bag had measured loads and a comparison
/// threshold is breached (as `compare`).
fn replay(args: ReplayArgs) -> Result<ExitCode, Failure> {
    use gearbox_twin::bag::BagReader;
    use gearbox_twin::record::replay;
    use gearbox_twin::twin::params::ParamSet;
    // The comparison's flags, checked before the replay runs.
    let compare = gearbox_twin::record::compare::cli::CompareArgs {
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
        lag_range: gearbox_twin::record::compare::CompareOptions::default().max_lag,
        min_samples: gearbox_twin::record::compare::CompareOptions::default().min_samples,
        reference_load: None,
        include_flagged: false,
        allow_nothing_judged: args.allow_nothing_judged,
    };
    gearbox_twin::record::compare::cli::thresholds(&compare)
        .map_err(|e| Failure(format!("error: {e}")))?;
    let cfg = load(&args.config)?;
    let set = GearSet::new(&cfg).map_err(|e| Failure(format!("error: {e}")))?;
    let mut params = ParamSet::new(&cfg, set.planets.len(), set.sun.teeth, set.ring.teeth);
    let bag = BagReader::open(&args.bag).map_err(|e| Failure(format!("error: {e}")))?;
    let namespace = replay::input_namespace(&bag, args.namespace.as_deref())
        .map_err(|e| Failure(format!("error: {e}")))?;
    if let Some(path) = &args.params_file {
        params
            .apply_file(path, gearbox_twin::node::NODE_NAME, &namespace)
            .map_err(|e| Failure(format!("error: {e}")))?;
    }
    if args.out.exists() {
        return Err(Failure(format!(
            "error: --out {}: exists; give a new directory",
            args.out.display()
        )));
    }
    let cache_dir = args
        .cache_dir
        .unwrap_or_else(gearbox_twin::fe::cache::default_dir);
    let tables =
        gearbox_twin::node::tables(&cfg, &cache_dir).map_err(|e| Failure(format!("error: {e}")))?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure(format!("error: --out {}: {e}", args.out.display())))?;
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
    )
    .map_err(|e| Failure(format!("error: {e}")))?;
    let json = args.out.join("replay.json");
    std::fs::write(&json, serde_json::to_string_pretty(&report)? + "\n")
        .map_err(|e| Failure(format!("error: {}: {e}", json.display())))?;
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
                gearbox_twin::record::compare::EXIT_NOTHING_JUDGED
            );
            return Ok(ExitCode::from(
                gearbox_twin::record::compare::EXIT_NOTHING_JUDGED,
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
    Ok(compare_outcome(gearbox_twin::record::compare::cli::run_on(
        &compare, &predicted, &measured, sources,
    )))
}

/// `gearbox-twin identify` (src/identify/cli.rs): 0 done, 1 input error, 2 usage error, 3 an
/// error outside its tolerance with confidence.
fn identify(args: IdentifyArgs) -> Result<ExitCode, Failure> {
    use gearbox_twin::identify::{IdentifyOptions, cli};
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

fn measure(args: MeasureArgs) -> Result<(), Failure> {
    use gearbox_twin::record::sensor;
    let model = sensor::SensorModel {
        bandwidth: args.bandwidth,
        noise: args.noise,
        seed: args.seed,
        input_rate: args.input_rate,
        start: args.start,
    };
    model
        .validate()
        .map_err(|e| Failure(format!("error: {e}")))?;
    let provenance = args
        .provenance
        .iter()
        .map(|p| match p.split_once('=') {
            Some((k, v)) if !k.trim().is_empty() => {
                Ok((format!("gearbox_twin.{}", k.trim()), v.trim().to_string()))
            }
            _ => Err(Failure(format!(
                "error: --provenance `{p}`: expected KEY=VALUE with a non-empty KEY"
            ))),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let bag = gearbox_twin::bag::BagReader::open(&args.reference)
        .map_err(|e| Failure(format!("error: {e}")))?;
    let r = sensor::measure(
        &bag,
        args.namespace.as_deref(),
        &model,
        &provenance,
        &args.out,
    )
    .map_err(|e| Failure(format!("error: {e}")))?;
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

fn play(args: PlayArgs) -> Result<(), Failure> {
    use gearbox_twin::node::play;
    let options = play::PlayOptions {
        rate: args.rate,
        lead: args.lead,
        clock_rate: args.clock_rate,
        wait: args.wait,
        topics: args.topics,
    };
    options
        .validate()
        .map_err(|e| Failure(format!("error: {e}")))?;
    let bag = gearbox_twin::bag::BagReader::open(&args.bag)
        .map_err(|e| Failure(format!("error: {e}")))?;
    let runtime = start_runtime()?;
    let report =
        play::play(&bag, &options, &runtime).map_err(|e| Failure(format!("error: {e}")))?;
    emit(&report);
    Ok(())
}

/// The runtime of the DDS commands (`run`, `play`): from here on SIGINT and SIGTERM stop them
/// cleanly instead of ending the process.
fn start_runtime() -> Result<gearbox_twin::node::runtime::Runtime, Failure> {
    gearbox_twin::node::runtime::Runtime::start()
        .map_err(|e| Failure(format!("error: the node's runtime: {e}")))
}

/// `gearbox-twin bag …` (src/bag/cli.rs).
fn run_bag(command: &cli::bag::BagCommand) -> Result<(), Failure> {
    emit(&cli::bag::run(command).map_err(Failure)?);
    Ok(())
}

fn main() -> ExitCode {
    // ROS arguments (`--ros-args ... [--]`, rcl's syntax) are for `run` only; they are taken
    // out before clap sees the command line.
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let (mut cli, ros, had_ros_args) = if argv.iter().any(|a| a == "--ros-args") {
        let argv: Vec<String> = argv
            .iter()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        let (own, ros) = gearbox_twin::node::args::split(&argv);
        (Cli::parse_from(own), ros, true)
    } else {
        (Cli::parse_from(argv), Vec::new(), false)
    };
    match &mut cli.command {
        Command::Run(run) => run.ros_args = ros,
        _ if had_ros_args => {
            eprintln!("error: --ros-args: only `gearbox-twin run` takes ROS arguments");
            return ExitCode::from(2);
        }
        _ => {}
    }
    match run(cli) {
        Ok(code) => code,
        Err(Failure(message)) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}
