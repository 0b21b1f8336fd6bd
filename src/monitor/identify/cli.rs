//! `gearbox-twin identify BAG --out DIR`: the command's driver (main.rs maps its flags here).
//! Exit codes: 0 done (and every error inside its tolerance or undecided), 1 input error, 2
//! usage error, 3 an error outside its tolerance with confidence.

use super::{IdentifyError, IdentifyOptions, data, report, tolerances};
use crate::bag::BagReader;
use crate::config::GearboxConfig;
use crate::geometry::GearSet;
use crate::twin::params::ParamSet;
use std::path::{Path, PathBuf};

/// The command's arguments.
#[derive(Debug, Clone)]
pub struct IdentifyArgs {
    pub bag: PathBuf,
    pub config: GearboxConfig,
    pub params_file: Option<PathBuf>,
    pub namespace: Option<String>,
    pub tolerances: Option<PathBuf>,
    pub out: PathBuf,
    pub cache_dir: PathBuf,
    pub options: IdentifyOptions,
    /// Write the plots of measured against predicted loads (`fit_*.svg`, `.png`).
    pub plots: bool,
}

/// What the command did.
#[derive(Debug)]
pub struct Outcome {
    pub text: String,
    pub breached: bool,
}

impl Outcome {
    pub fn exit_code(&self) -> u8 {
        if self.breached { 3 } else { 0 }
    }
}

/// Runs the command; writes DIR/report.md and DIR/report.json only once everything is known.
pub fn run(args: &IdentifyArgs) -> Result<Outcome, IdentifyError> {
    args.options.validate()?;
    if args.out.exists() {
        return Err(IdentifyError::Usage(format!(
            "--out {}: exists; give a new directory",
            args.out.display()
        )));
    }
    let tol = match &args.tolerances {
        Some(p) => Some(tolerances::Tolerances::from_file(p).map_err(IdentifyError::Input)?),
        None => None,
    };
    let set = GearSet::new(&args.config).map_err(|e| IdentifyError::Input(e.to_string()))?;
    let planets = set.planets.len();
    let mut params = ParamSet::new(&args.config, planets, set.sun.teeth, set.ring.teeth);
    let bag = BagReader::open(&args.bag)?;
    let namespace = crate::record::inputs::input_namespace(&bag, args.namespace.as_deref())?;
    if let Some(path) = &args.params_file {
        params
            .apply_file(path, crate::node::NODE_NAME, &namespace)
            .map_err(|e| IdentifyError::Input(e.to_string()))?;
    }
    let cfg = params.model.applied_to(&args.config);
    let measured = data::read(&bag, Some(&namespace), planets)?;
    let tables = crate::node::tables(&cfg, &args.cache_dir)
        .map_err(|e| IdentifyError::Input(e.to_string()))?;
    let (id, _) = super::identify(&cfg, &tables, &measured, &args.options, None)?;
    let estimates = report::estimates(&id, args.options.resolution);
    let calibration = report::calibration(&id, &cfg, args.options.relative_resolution);
    let verdict = tol.as_ref().map(|t| t.judge(&estimates));
    let torque = id
        .solution
        .results
        .iter()
        .find(|r| r.param.kind == super::Kind::TorqueScale)
        .map(|r| (r.value, r.sigma));
    let doc = report::Document {
        bag: args.bag.display().to_string(),
        namespace: &measured.namespace,
        provenance: &measured.provenance,
        method: report::METHOD,
        windows: id.windows,
        span_s: id.span,
        model_runs: id.runs,
        features: id.solution.features,
        harmonics: &id.regressors,
        noise_floor_n: id.noise.iter().map(|(c, s)| (c.field(), *s)).collect(),
        chi2_nominal: id.solution.chi2_nominal,
        chi2: id.solution.chi2,
        dof: id.solution.dof,
        sigma_scale: id.solution.scale,
        gauss_newton_iterations: id.solution.iterations,
        selected: &id.solution.selected,
        torque_scale: torque,
        estimates: &estimates,
        calibration: &calibration,
        tolerances: verdict.as_ref(),
        plots: Vec::new(),
    };
    let mut plot_note = None;
    write_all(&args.out, |dir| {
        let mut doc = doc;
        if args.plots {
            let (files, note) = super::plots::write(&id, &measured.namespace, dir)
                .map_err(|e| format!("plots: {e}"))?;
            doc.plots = files;
            plot_note = note;
        }
        let md = report::markdown(&doc);
        let json = serde_json::to_string_pretty(&doc).map_err(|e| format!("report.json: {e}"))?;
        Ok(vec![
            ("report.md".to_string(), md),
            ("report.json".to_string(), json + "\n"),
        ])
    })?;
    let mut text = summary(&estimates, &calibration, &id);
    if let Some(n) = plot_note {
        text.push_str(&format!("note: {n}\n"));
    }
    if let Some(v) = &verdict {
        text.push_str(&v.text());
    }
    text.push_str(&format!(
        "wrote {}/report.md and report.json{}\n",
        args.out.display(),
        if args.plots {
            " and the plots fit_*.svg / fit_*.png"
        } else {
            ""
        }
    ));
    Ok(Outcome {
        text,
        breached: verdict.as_ref().is_some_and(|v| v.breached()),
    })
}

/// The estimated errors and the count of the others, for the terminal.
fn summary(
    estimates: &[report::ErrorEstimate],
    calibration: &[report::CalibrationEstimate],
    id: &super::Identification,
) -> String {
    use super::solve::Status;
    let sol = &id.solution;
    let mut s = format!(
        "identify: {} windows ({:.2} s), {} features, {} model runs; χ² {:.1} → {:.1} ({:.0} dof)\n",
        id.windows, id.span, sol.features, id.runs, sol.chi2_nominal, sol.chi2, sol.dof
    );
    let est: Vec<_> = estimates
        .iter()
        .filter(|e| e.status == Status::Estimated)
        .collect();
    if est.is_empty() {
        s.push_str("no error detected\n");
    }
    for e in est {
        s.push_str(&format!("  {}: {}\n", e.description, e.verdict));
    }
    let zero = estimates
        .iter()
        .filter(|e| e.status == Status::ConsistentWithZero)
        .count();
    let not: Vec<&str> = estimates
        .iter()
        .filter(|e| e.status == Status::NotIdentifiable)
        .map(|e| e.name.as_str())
        .collect();
    s.push_str(&format!("  {zero} other errors consistent with zero"));
    if !not.is_empty() {
        s.push_str(&format!("; not identifiable: {}", not.join(", ")));
    }
    s.push('\n');
    for c in calibration {
        s.push_str(&format!("  {}: {}\n", c.description, c.verdict));
    }
    s
}

/// Writes the files `make(dir)` writes or returns (name, text) into a fresh directory `out`,
/// via a sibling temporary one, so an error leaves nothing half written.
fn write_all(
    out: &Path,
    make: impl FnOnce(&Path) -> Result<Vec<(String, String)>, String>,
) -> Result<(), IdentifyError> {
    let io = |what: &Path, e: std::io::Error| {
        IdentifyError::Input(format!("--out {}: {e}", what.display()))
    };
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "identify".into());
    let tmp = out.with_file_name(format!(".{name}.partial"));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| io(&tmp, e))?;
    let files = match make(&tmp) {
        Ok(f) => f,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(IdentifyError::Input(format!(
                "--out {}: {e}",
                out.display()
            )));
        }
    };
    for (f, text) in &files {
        let p = tmp.join(f);
        if let Err(e) = std::fs::write(&p, text) {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(io(&p, e));
        }
    }
    std::fs::rename(&tmp, out).map_err(|e| {
        let _ = std::fs::remove_dir_all(&tmp);
        io(out, e)
    })
}
