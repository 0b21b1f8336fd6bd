//! `gearbox-twin replay BAG`: a bag's inputs fed through the same [`Engine`] and model as the
//! node, as fast as possible, with the bag's time line as the clock; the predictions are
//! written as a bag.
//!
//! Inputs are the twin's three input topics under one namespace (`<ns>/operating_point`,
//! `<ns>/manufacturing_errors`, `<ns>/measured/bearing_loads`), found by type and name in any
//! ROS 2 MCAP bag (ours or another tool's). Each message is handed to the engine at its log
//! (receive) time, before the engine computes the steps that end at or after that time, as
//! a live node that had it in time would; the engine itself only looks at the messages'
//! stamps (see [`crate::twin`]), so a live node fed by `play` computes the same windows.
//!
//! Deterministic: the same bag, configuration and parameters give byte-identical output. The
//! recorded status therefore carries no wall-clock timings (step_time_mean/max are 0), and
//! replay never skips ahead (`max_lag` is infinite: the clock is the bag's, not the wall's).
//! A rejected input is counted and reported, as the node would, and the replay goes on.

use crate::bag::{BagError, BagMessage, BagReader, BagWarning};
use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::msgs::{self, RosMessage};
use crate::record::inputs::{InputTopicsError, input_namespace};
use crate::record::recorder::{RecordSet, TwinRecorder, qualified, topics};
use crate::twin::input::InputError;
use crate::twin::params::ParamSet;
use crate::twin::{Engine, Progress, TwinError, WindowOutputs};
use std::path::{Path, PathBuf};

/// Why a replay could not run.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error(transparent)]
    Twin(#[from] TwinError),
    #[error(transparent)]
    Inputs(#[from] InputTopicsError),
}

/// What a replay did.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ReplayReport {
    pub bag: PathBuf,
    /// The namespace of the input topics.
    pub namespace: String,
    /// Input messages read, per topic (relative name).
    pub operating_points: u64,
    pub error_sets: u64,
    pub measured: u64,
    /// Inputs the engine rejected (the diagnostics the node would have published).
    pub rejected: Vec<String>,
    /// Windows computed and written.
    pub windows: u64,
    pub steps: u64,
    pub quarantined_steps: u64,
    /// Residuals computed (measured loads aligned with a window).
    pub residuals: u64,
    /// Bag time covered [ns]: first and last input.
    pub time_range: Option<(u64, u64)>,
    /// Warnings of the bag reader (e.g. a file without summary read up to its cut).
    pub warnings: Vec<String>,
}

/// One input message of the bag, decoded.
enum Input {
    OperatingPoint(msgs::OperatingPoint),
    Errors(msgs::ManufacturingErrors),
    Measured(msgs::BearingLoads),
}

/// Which input `m` is, decoded; `None` for the bag's other topics; an undecodable message
/// is the rejection the node would report.
fn input(m: &BagMessage, names: &[String; 3]) -> Option<Result<Input, InputError>> {
    fn undecodable<T: RosMessage>(topic: &'static str, e: BagError) -> InputError {
        InputError {
            topic,
            field: "(whole message)".into(),
            value: format!("undecodable ({e})"),
            range: format!("a {} message", T::INFO.ros_name),
        }
    }
    let name = &m.topic.name;
    Some(if *name == names[0] {
        m.decode()
            .map(Input::OperatingPoint)
            .map_err(|e| undecodable::<msgs::OperatingPoint>("operating_point", e))
    } else if *name == names[1] {
        m.decode()
            .map(Input::Errors)
            .map_err(|e| undecodable::<msgs::ManufacturingErrors>("manufacturing_errors", e))
    } else if *name == names[2] {
        m.decode()
            .map(Input::Measured)
            .map_err(|e| undecodable::<msgs::BearingLoads>("measured/bearing_loads", e))
    } else {
        return None;
    })
}

/// Replays `bag` (inputs under `namespace`, or found) through a twin of `cfg` with the
/// parameters `params`, writing the predictions (and the inputs, as the node records them)
/// into bag directory `out`. `on_window` sees every window (e.g. for a comparison),
/// `progress` the fraction of the bag's messages done.
#[allow(clippy::too_many_arguments)]
pub fn replay(
    bag: &BagReader,
    namespace: Option<&str>,
    cfg: &GearboxConfig,
    tables: &Tables,
    params: &ParamSet,
    out: &Path,
    mut on_window: impl FnMut(&WindowOutputs),
    mut progress: impl FnMut(f64),
) -> Result<ReplayReport, ReplayError> {
    let ns = input_namespace(bag, namespace)?;
    let names = [
        qualified(&ns, topics::OPERATING_POINT),
        qualified(&ns, topics::MANUFACTURING_ERRORS),
        qualified(&ns, topics::MEASURED),
    ];
    let mut settings = params.settings;
    // The clock is the bag's: replay computes every window instead of skipping ahead.
    settings.max_lag = f64::INFINITY;
    let model_cfg = params.model.applied_to(cfg);
    let inputs: Vec<&BagMessage> = bag
        .messages()
        .iter()
        .filter(|m| names.contains(&m.topic.name))
        .collect();
    let start = inputs.first().map(|m| m.log_time as i64).unwrap_or(0);
    let mut engine = Engine::new(&model_cfg, tables, settings, &params.frame_id, start)?;
    if params.errors != Default::default() {
        // Already validated by the parameter layer.
        let _ = engine.set_errors(&params.errors);
    }
    let mut rec = TwinRecorder::create(
        out,
        &ns,
        RecordSet {
            status: true,
            diagnostics: false,
        },
    )?;
    let mut report = ReplayReport {
        bag: bag.path().to_path_buf(),
        namespace: ns.clone(),
        operating_points: 0,
        error_sets: 0,
        measured: 0,
        rejected: Vec::new(),
        windows: 0,
        steps: 0,
        quarantined_steps: 0,
        residuals: 0,
        time_range: inputs
            .first()
            .zip(inputs.last())
            .map(|(a, b)| (a.log_time, b.log_time)),
        warnings: bag.warnings().iter().map(BagWarning::to_string).collect(),
    };
    // Computes and writes every window that ends before `until` [ns].
    let mut drain = |engine: &mut Engine,
                     rec: &mut TwinRecorder,
                     report: &mut ReplayReport,
                     until: i64|
     -> Result<(), ReplayError> {
        while let Progress::Window(mut w) = engine.advance(until) {
            // No wall-clock timings in a reproducible bag.
            w.status.step_time_mean = Default::default();
            w.status.step_time_max = Default::default();
            // Logged when the window completed, as the node records it.
            let b = &w.messages.bearing_loads;
            let end = b.header.stamp.to_nanos() + b.window.duration.to_nanos();
            rec.window(end, &w)?;
            report.windows += 1;
            report.residuals += w.residuals.len() as u64;
            on_window(&w);
        }
        Ok(())
    };
    let total = inputs.len().max(1);
    for (k, m) in inputs.iter().enumerate() {
        let now = m.log_time as i64;
        // The steps ending before the message arrived run without it.
        drain(&mut engine, &mut rec, &mut report, now - 1)?;
        let accepted = match input(m, &names) {
            Some(Ok(Input::OperatingPoint(op))) => {
                report.operating_points += 1;
                rec.operating_point(now, &op)?;
                engine.push_operating_point(&op, now).map(|_| ())
            }
            Some(Ok(Input::Errors(e))) => {
                report.error_sets += 1;
                rec.errors(now, &e)?;
                engine.push_errors(&e)
            }
            Some(Ok(Input::Measured(b))) => {
                report.measured += 1;
                rec.measured(now, &b)?;
                match engine.push_measured(b) {
                    Ok(Some(r)) => {
                        rec.residual(now, &r)?;
                        report.residuals += 1;
                        Ok(())
                    }
                    Ok(None) => Ok(()),
                    Err(e) => Err(e),
                }
            }
            Some(Err(e)) => {
                engine.reject(e.clone());
                Err(e)
            }
            None => Ok(()),
        };
        if let Err(e) = accepted {
            report
                .rejected
                .push(format!("{} at {}: {e}", m.topic.name, m.log_time));
        }
        if k % 64 == 0 {
            progress(k as f64 / total as f64);
        }
    }
    if let Some(last) = inputs.last() {
        drain(&mut engine, &mut rec, &mut report, last.log_time as i64)?;
    }
    let c = engine.counters();
    report.steps = c.steps;
    report.quarantined_steps = c.quarantined_steps;
    rec.finish()?;
    progress(1.0);
    Ok(report)
}

/// The report as a few lines of text.
pub fn summary(r: &ReplayReport) -> String {
    let span = r
        .time_range
        .map(|(a, b)| (b - a) as f64 * 1e-9)
        .unwrap_or(0.0);
    let mut s = format!(
        "replayed {} (namespace {}): {:.3} s of inputs, {} operating points, {} error sets, {} measured loads\n\
         computed {} steps in {} windows ({} quarantined steps), {} residuals\n",
        r.bag.display(),
        r.namespace,
        span,
        r.operating_points,
        r.error_sets,
        r.measured,
        r.steps,
        r.windows,
        r.quarantined_steps,
        r.residuals,
    );
    if !r.rejected.is_empty() {
        s.push_str(&format!("{} inputs rejected:\n", r.rejected.len()));
        for e in &r.rejected {
            s.push_str(&format!("  {e}\n"));
        }
    }
    s
}
