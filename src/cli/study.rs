//! `gearbox-twin study`: the paper's parametric study (src/drivers/study, docs/study).

use super::{Failure, emit, progress_bar, threads_flag};
use clap::Args;
use gearbox_twin::config::{GearboxConfig, OH58_4PLANET_YAML};
use gearbox_twin::geometry::GearSet;
use std::path::PathBuf;

#[derive(Args)]
pub struct StudyArgs {
    /// Which planet counts: 3, 4 or all.
    #[arg(long, default_value = "all", value_parser = ["3", "4", "all"])]
    planets: String,
    /// Contact model: realtime, or reference (several contact strips per tooth pair;
    /// offline, 100–200× slower).
    #[arg(long, default_value = "realtime", value_parser = ["realtime", "reference"])]
    tier: String,
    /// Time step of the model [s], in [1e-6, 1e-3]; default 1e-5 s. The study always
    /// integrates with HHT-α (not the presets' SDIRK3 at 1e-4 s): the scheme and step its
    /// accuracy budget was measured at (scripts/study-sweep, docs/study/study_sweep.json).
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

pub fn run(args: StudyArgs) -> Result<(), Failure> {
    use gearbox_twin::config::OH58_3PLANET_YAML;
    use gearbox_twin::drivers::study;
    use gearbox_twin::fe::cache;
    let tier: gearbox_twin::config::Tier = args
        .tier
        .parse()
        .map_err(|e| Failure::new(format!("--tier {e}")))?;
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
            return Err(Failure::new(format!(
                "--time-step = {dt} s: valid range is a finite value in [{lo:e}, {hi:e}] s"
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
            .map_err(|e| Failure::new(format!("the embedded preset: {e:?}")))?;
        cfg.solver.tier = tier;
        let set = GearSet::new(&cfg)?;
        let (tables, _) = cache::load_or_compute(&cfg, &set, &cache::default_dir())?;
        configs.push((n, cfg, tables));
    }
    let cases = study::paper_cases(&counts);
    let bar = progress_bar();
    let results = study::run_study(&cases, &configs, options, threads, |done, total| {
        bar(done as f64 / total as f64)
    })?;
    let findings = study::findings::check_all(&results);
    let out = &args.out;
    std::fs::create_dir_all(out).map_err(|e| Failure::new(format!("{}: {e}", out.display())))?;
    let write = |name: &str, text: &str| {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| Failure::new(format!("{}: {e}", path.display())))
    };
    write("results.csv", &study::report::csv(&results))?;
    let (figures, warning) = study::figures::write_all(&results, out)?;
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
