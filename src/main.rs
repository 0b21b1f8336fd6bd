//! `gearbox-twin`: command-line entry point.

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
    /// Inspect and repair rosbag2 MCAP bags (`info`, `recover`).
    #[command(subcommand)]
    Bag(gearbox_twin::bag::cli::BagCommand),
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
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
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
        Err(Failure(format!(
            "error: --{name} = {value}: valid range is {range}"
        )))
    }
}

fn simulate(args: SimulateArgs) -> Result<(), Failure> {
    use gearbox_twin::errors::ErrorsFile;
    use gearbox_twin::fe::cache;
    let cfg = load(&args.config)?;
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
    let interactive = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let progress = |f: f64| {
        if interactive {
            let width = 40;
            let done = (f * width as f64).round() as usize;
            eprint!(
                "\r[{}{}] {:>3.0}%",
                "#".repeat(done),
                " ".repeat(width - done.min(width)),
                f * 100.0
            );
            if f >= 1.0 {
                eprintln!();
            }
        }
    };
    let options = gearbox_twin::simulate::SimulateOptions {
        settle,
        duration,
        profile,
    };
    let summary = gearbox_twin::simulate::run(&cfg, &tables, &errors, options, &args.out, progress)
        .map_err(|e| Failure(format!("error: {e}")))?;
    emit(&gearbox_twin::simulate::table(&summary));
    emit(&format!(
        "wrote {}/steps.csv and {}/summary.json\n",
        args.out.display(),
        args.out.display()
    ));
    Ok(())
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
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
        Command::Bag(command) => run_bag(&command),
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
            let files = gearbox_twin::msgs::export::export_package(&dir)?;
            println!(
                "wrote ROS 2 interface package {} ({} files) to {}",
                gearbox_twin::msgs::PACKAGE,
                files.len(),
                dir.display()
            );
            Ok(())
        }
    }
}

/// `gearbox-twin bag …` (src/bag/cli.rs).
fn run_bag(command: &gearbox_twin::bag::cli::BagCommand) -> Result<(), Failure> {
    emit(&gearbox_twin::bag::cli::run(command).map_err(Failure)?);
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(message)) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}
