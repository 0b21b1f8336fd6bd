//! `gearbox-twin modes`: the lumped modal model (src/drivers/modes, docs/modes.md).

use super::{ConfigArg, Failure, emit, load};
use clap::Args;
use gearbox_twin::geometry::GearSet;
use std::path::PathBuf;

#[derive(Args)]
pub struct ModesArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// FE table cache directory (default as for `fe`); used only when the FE supplies a value.
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
}

/// `gearbox-twin modes` (src/drivers/modes).
pub fn run(args: ModesArgs) -> Result<(), Failure> {
    use gearbox_twin::{drivers::modes, fe::cache};
    let cfg = load(&args.config)?;
    let set = GearSet::new(&cfg)?;
    // The FE tables only when the modal model takes a default from them.
    let tables = if modes::needs_tables(&cfg, &set) {
        let dir = args.cache_dir.unwrap_or_else(cache::default_dir);
        let (tables, _) = cache::load_or_compute(&cfg, &set, &dir)?;
        Some(tables)
    } else {
        None
    };
    let analysis = modes::run(&cfg, tables.as_ref())?;
    if args.json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&analysis)?));
    } else {
        emit(&modes::report::table(&analysis));
    }
    Ok(())
}
