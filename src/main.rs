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
    /// The ROS 2 message definitions (package gearbox_twin_msgs).
    #[command(subcommand)]
    Msgs(MsgsCommand),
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

fn print_geometry(set: &GearSet, json: bool) -> Result<(), Failure> {
    if json {
        println!("{}", serde_json::to_string_pretty(set)?);
    } else {
        print!("{}", report::table(set));
    }
    Ok(())
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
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

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(message)) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}
