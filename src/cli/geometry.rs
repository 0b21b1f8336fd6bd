//! `gearbox-twin geometry`: the derived gear geometry, meshes, phasing, kinematics; a drawing.

use super::{ConfigArg, Failure, load, print_geometry};
use clap::Args;
use gearbox_twin::geometry::GearSet;
use std::path::PathBuf;

#[derive(Args)]
pub struct GeometryArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Write an SVG drawing of sun, planets and ring in mesh.
    #[arg(long, value_name = "OUT")]
    svg: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: GeometryArgs) -> Result<(), Failure> {
    let cfg = load(&args.config)?;
    let set = GearSet::new(&cfg)?;
    print_geometry(&set, args.json)?;
    if let Some(out) = args.svg {
        std::fs::write(&out, gearbox_twin::geometry::svg::draw(&set))
            .map_err(|e| Failure::new(format!("cannot write {}: {e}", out.display())))?;
        if !args.json {
            println!("wrote {}", out.display());
        }
    }
    Ok(())
}
