//! `gearbox-twin msgs`: the ROS 2 message definitions (package gearbox_twin_msgs).

use super::Failure;
use clap::Subcommand;
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum MsgsCommand {
    /// Write DIR as a ROS 2 interface package (package.xml, CMakeLists.txt, msg/) for colcon.
    Export {
        /// The package directory to write, e.g. ~/ws/src/gearbox_twin_msgs.
        dir: PathBuf,
    },
}

pub fn run(command: MsgsCommand) -> Result<(), Failure> {
    match command {
        MsgsCommand::Export { dir } => {
            let files = gearbox_twin::node::export::export_package(&dir)?;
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
