//! `gearbox-twin verify`: the real-time tier's accuracy budget (src/drivers/verify, docs/verify.md).

use super::{ConfigArg, Failure, emit, load, progress_bar, threads_flag};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct VerifyArgs {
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

/// Largest `--revolutions` of `verify` [carrier revolutions per run]: 50. A revolution is
/// 0.17 s of model time at 1620 rpm; the finest verify case (dt/8) takes ~14 000 steps per
/// revolution and keeps each step's outputs, so 50 revolutions is ~0.7 M steps and ~100 MB
/// per run, minutes on 2 cores. 1e9 asked for a 13.8 TB allocation.
pub const MAX_REVOLUTIONS: f64 = 50.0;

/// Checks `--revolutions`: finite, in (0, [`MAX_REVOLUTIONS`]].
pub fn revolutions_flag(value: f64) -> Result<f64, Failure> {
    if value.is_finite() && value > 0.0 && value <= MAX_REVOLUTIONS {
        Ok(value)
    } else {
        Err(Failure::new(format!(
            "--revolutions = {value}: valid range is 0 < value ≤ {MAX_REVOLUTIONS} carrier revolutions"
        )))
    }
}

pub fn run(args: VerifyArgs) -> Result<ExitCode, Failure> {
    use gearbox_twin::drivers::verify;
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
    )?;
    let out = &args.out;
    std::fs::create_dir_all(out).map_err(|e| Failure::new(format!("{}: {e}", out.display())))?;
    let write = |name: &str, text: &str| {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| Failure::new(format!("{}: {e}", path.display())))
    };
    let (figures, warning) = verify::report::write_figures(&v, out)?;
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
