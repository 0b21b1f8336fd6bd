//! `gearbox-twin fe`: the FE influence tables, their statistics against ISO 6336, drawings.

use super::{ConfigArg, Failure, load};
use clap::Args;
use gearbox_twin::geometry::GearSet;
use std::path::PathBuf;

#[derive(Args)]
pub struct FeArgs {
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

pub fn run(args: FeArgs) -> Result<(), Failure> {
    use gearbox_twin::fe::{self, tables::GearId};
    let cfg = load(&args.config)?;
    let set = GearSet::new(&cfg)?;
    let id = match args.gear.as_str() {
        "sun" => GearId::Sun,
        "planet" => GearId::Planet,
        "ring" => GearId::Ring,
        other => {
            return Err(Failure::new(format!(
                "unknown gear `{other}`: valid gears are sun, planet, ring"
            )));
        }
    };
    let dir = args.cache_dir.unwrap_or_else(fe::cache::default_dir);
    let start = std::time::Instant::now();
    let (tables, source) = fe::cache::load_or_compute(&cfg, &set, &dir)?;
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
        let mut model =
            fe::tables::GearModel::new(gear, &cfg.fe, fe::tables::plane_material(&cfg))?;
        let mesh_svg = fe::svg::draw(&model.mesh, 2, None, &format!("{} mesh", gear.name));
        let pitch = match id {
            GearId::Ring => set.ring_planet.pressure_angle,
            _ => set.sun_planet.pressure_angle,
        };
        let r_pitch = gear.base_radius / pitch.cos();
        let force = fe::report::operating_force(&cfg, &set) / set.face_width;
        let u = model.unit_load_solution(fe::Flank::Positive, r_pitch)?;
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
                .map_err(|e| Failure::new(format!("cannot write {}: {e}", path.display())))?;
            if !args.json {
                println!("wrote {}", path.display());
            }
        }
    }
    Ok(())
}
