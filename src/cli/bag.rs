//! The `gearbox-twin bag` subcommands, defined here so that `main.rs` only routes to them.

use super::{Failure, emit};
use gearbox_twin::bag::{BagInfo, BagReader, recover};
use std::path::PathBuf;

/// `gearbox-twin bag …`: inspect and repair rosbag2 MCAP bags.
#[derive(Debug, clap::Subcommand)]
pub enum BagCommand {
    /// Like `ros2 bag info`: files, duration, start and end, message count, per-topic type,
    /// count and serialization format; warnings (truncation, foreign schemas, stamps).
    Info {
        /// Bag directory or .mcap file.
        bag: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Rewrite a bag whose recorder died (no summary, a cut last chunk, damaged chunks) into a
    /// finished bag with summary and metadata.yaml; the originals are kept as *.orig.
    Recover {
        /// Bag directory or .mcap file.
        bag: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Runs a `bag` subcommand and prints what it found.
pub fn run(command: &BagCommand) -> Result<(), Failure> {
    emit(&text(command)?);
    Ok(())
}

/// What a `bag` subcommand prints.
fn text(command: &BagCommand) -> Result<String, Failure> {
    match command {
        BagCommand::Info { bag, json } => {
            let reader = BagReader::open(bag)?;
            let info = BagInfo::of(&reader);
            if *json {
                serde_json::to_string_pretty(&info)
                    .map(|s| s + "\n")
                    .map_err(Failure::from)
            } else {
                Ok(info.to_text())
            }
        }
        BagCommand::Recover { bag, json } => {
            let report = recover(bag)?;
            if *json {
                return serde_json::to_string_pretty(&report)
                    .map(|s| s + "\n")
                    .map_err(Failure::from);
            }
            let mut out = String::new();
            for w in &report.warnings {
                out.push_str(&format!("warning: {w}\n"));
            }
            match &report.output {
                None => out.push_str(&format!(
                    "{}: finished and whole, nothing to recover ({} messages)\n",
                    bag.display(),
                    report.messages
                )),
                Some(output) => out.push_str(&format!(
                    "recovered {} messages into {} ({} bytes lost at the cut, {} damaged records skipped); originals kept as {}\n",
                    report.messages,
                    output.display(),
                    report.lost_bytes,
                    report.skipped_records,
                    report
                        .backups
                        .iter()
                        .map(|b| b.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            }
            Ok(out)
        }
    }
}
