//! `gearbox-twin config`: validate a configuration file, print a preset.

use super::{ConfigArg, Failure, load, print_geometry};
use clap::Subcommand;
use gearbox_twin::config::{OH58_3PLANET_YAML, OH58_4PLANET_YAML};
use gearbox_twin::geometry::GearSet;
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum ConfigCommand {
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

pub fn run(command: ConfigCommand) -> Result<(), Failure> {
    match command {
        ConfigCommand::Check { file, json } => {
            let cfg = load(&ConfigArg {
                config: Some(file.clone()),
            })?;
            let set = GearSet::new(&cfg)?;
            if !json {
                println!("{}: valid ({})\n", file.display(), cfg.name);
            }
            print_geometry(&set, json)
        }
        ConfigCommand::Preset { name } => {
            let text = match name.as_str() {
                "oh58-4planet" => OH58_4PLANET_YAML,
                "oh58-3planet" => OH58_3PLANET_YAML,
                other => {
                    return Err(Failure::new(format!(
                        "unknown preset `{other}`: valid presets are oh58-4planet, oh58-3planet"
                    )));
                }
            };
            print!("{text}");
            Ok(())
        }
    }
}
