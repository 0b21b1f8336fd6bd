//! `gearbox-twin compare PREDICTED MEASURED`: reads the two bags, finds the topics, runs
//! [`run_compare`](gearbox_twin::monitor::compare::run_compare) and maps the outcome to the exit codes of
//! docs/compare.md.

use super::emit;
use gearbox_twin::bag::{BagError, BagReader, BagWarning, TopicInfo};
use gearbox_twin::monitor::compare::{
    CompareError, CompareOptions, CompareReport, CompareSetup, CompareThresholds, EXIT_INPUT,
    EXIT_USAGE, ThresholdsFile,
};
use gearbox_twin::msgs::{BearingLoads, RosMessage};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The predicted topic's name under a namespace.
pub const PREDICTED_SUFFIX: &str = "bearing_loads";
/// The measured topic's name under a namespace.
pub const MEASURED_SUFFIX: &str = "measured/bearing_loads";

/// Compare predicted with measured bearing loads; exit 0 within the thresholds, 3 when one is
/// breached, 1 when the input cannot be compared, 2 on a usage error (docs/compare.md).
#[derive(Debug, Clone, clap::Args)]
pub struct CompareArgs {
    /// Bag (rosbag2 directory or .mcap file) with the predicted `BearingLoads`.
    pub predicted: PathBuf,
    /// Bag with the measured `BearingLoads` (may be the same bag as PREDICTED).
    pub measured: PathBuf,
    /// Write report.md, report.json and the plots (SVG + PNG) into DIR; without it only the
    /// table is printed.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Namespace of the topics: predicted `<NS>/bearing_loads`, measured
    /// `<NS>/measured/bearing_loads`. Default: found by type and suffix.
    #[arg(long, value_name = "NS")]
    pub namespace: Option<String>,
    /// The predicted topic (overrides --namespace).
    #[arg(long, value_name = "TOPIC")]
    pub predicted_topic: Option<String>,
    /// The measured topic (overrides --namespace).
    #[arg(long, value_name = "TOPIC")]
    pub measured_topic: Option<String>,
    /// Thresholds YAML file (planet_nrmse, sun_nrmse, carrier_nrmse, load_sharing_rmse,
    /// min_correlation, max_abs_lag with its unit); flags override it.
    #[arg(long, value_name = "FILE")]
    pub thresholds: Option<PathBuf>,
    /// Largest normalised RMSE of the sun, carrier and planet bearings [-] (default 0.05).
    #[arg(long, value_name = "X")]
    pub max_nrmse: Option<f64>,
    /// Largest normalised RMSE of the planet bearings [-] (over --max-nrmse).
    #[arg(long, value_name = "X")]
    pub max_planet_nrmse: Option<f64>,
    /// Largest normalised RMSE of the sun bearing [-] (over --max-nrmse).
    #[arg(long, value_name = "X")]
    pub max_sun_nrmse: Option<f64>,
    /// Largest normalised RMSE of the carrier bearing [-] (over --max-nrmse).
    #[arg(long, value_name = "X")]
    pub max_carrier_nrmse: Option<f64>,
    /// Largest RMSE of each planet's load sharing [-] (default 0.02).
    #[arg(long, value_name = "X")]
    pub max_ls_rmse: Option<f64>,
    /// Smallest correlation of planet loads and load sharing [-] (default: not checked).
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    pub min_correlation: Option<f64>,
    /// Largest |lag| of planet loads and load sharing [s] (default: not checked).
    #[arg(long, value_name = "S")]
    pub max_abs_lag: Option<f64>,
    /// Lag search range, ± this [s].
    #[arg(long, value_name = "S", default_value_t = CompareOptions::default().max_lag)]
    pub lag_range: f64,
    /// Fewest aligned samples to compare (and per bearing for its metrics).
    #[arg(long, value_name = "N", default_value_t = CompareOptions::default().min_samples)]
    pub min_samples: usize,
    /// Load normalising the sun and carrier RMSE [N]; default the mean planet load.
    #[arg(long, value_name = "N")]
    pub reference_load: Option<f64>,
    /// Keep predicted windows flagged settling or quarantined (left out by default).
    #[arg(long)]
    pub include_flagged: bool,
    /// Exit 0, not 4, when no threshold could be checked (every bearing not measured or with
    /// too few finite samples); the verdict still says NOTHING JUDGED.
    #[arg(long)]
    pub allow_nothing_judged: bool,
}

/// A failed `compare`: the message names what and the valid choices.
#[derive(Debug, thiserror::Error)]
pub enum CompareCliError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error(
        "{bag}: no topic {topic} ({role}); the bag's {type_name} topics: {candidates}; all its topics: {all}",
        bag = .bag.display(),
        type_name = BearingLoads::INFO.ros_name,
        candidates = list(.candidates),
        all = list(.all)
    )]
    MissingTopic {
        bag: PathBuf,
        role: &'static str,
        topic: String,
        candidates: Vec<String>,
        all: Vec<String>,
    },
    #[error(
        "{bag}: topic {topic} ({role}) has type {found}, not {expected}; the bag's {expected} topics: {candidates}",
        bag = .bag.display(),
        expected = BearingLoads::INFO.ros_name,
        candidates = list(.candidates)
    )]
    WrongType {
        bag: PathBuf,
        role: &'static str,
        topic: String,
        found: String,
        candidates: Vec<String>,
    },
    #[error(
        "{bag}: no {role} topic: no {type_name} topic named `<namespace>/{suffix}`; the bag's {type_name} topics: {candidates}; all its topics: {all}; choose one with --{role}-topic",
        bag = .bag.display(),
        type_name = BearingLoads::INFO.ros_name,
        candidates = list(.candidates),
        all = list(.all)
    )]
    NoCandidate {
        bag: PathBuf,
        role: &'static str,
        suffix: &'static str,
        candidates: Vec<String>,
        all: Vec<String>,
    },
    #[error(
        "{bag}: the {role} topic is ambiguous: candidates {candidates}; choose with --namespace or --{role}-topic",
        bag = .bag.display(),
        candidates = list(.candidates)
    )]
    Ambiguous {
        bag: PathBuf,
        role: &'static str,
        candidates: Vec<String>,
    },
    #[error("--thresholds {path}: {what}", path = .path.display())]
    ThresholdsFile { path: PathBuf, what: String },
    #[error("--{flag} = {value}: {what}")]
    Flag {
        flag: &'static str,
        value: String,
        what: String,
    },
    #[error(transparent)]
    Compare(#[from] CompareError),
}

fn list(v: &[String]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

impl CompareCliError {
    /// [`EXIT_USAGE`] for bad flags and thresholds, [`EXIT_INPUT`] for the rest.
    pub fn exit_code(&self) -> u8 {
        match self {
            CompareCliError::ThresholdsFile { .. } | CompareCliError::Flag { .. } => EXIT_USAGE,
            CompareCliError::Compare(e) => e.exit_code(),
            _ => EXIT_INPUT,
        }
    }
}

/// What a successful run prints and returns.
#[derive(Debug)]
pub struct CompareOutcome {
    pub report: CompareReport,
    /// The table, the verdict and the files written.
    pub text: String,
    /// Bag warnings (truncation, stamps out of order…) and plot warnings, for stderr.
    pub warnings: Vec<String>,
    /// `--allow-nothing-judged`.
    pub allow_nothing_judged: bool,
}

impl CompareOutcome {
    /// 0 within the thresholds, 3 when one is breached, 4 when nothing could be judged
    /// (0 with `--allow-nothing-judged`).
    pub fn exit_code(&self) -> u8 {
        match self.report.exit_code() {
            gearbox_twin::monitor::compare::EXIT_NOTHING_JUDGED if self.allow_nothing_judged => {
                gearbox_twin::monitor::compare::EXIT_PASS
            }
            code => code,
        }
    }
}

/// `/plant1`, `plant1`, `/plant1/` → `/plant1`; `/` and `` → `` (topics at the root).
fn namespace_prefix(ns: &str) -> String {
    let trimmed = ns.trim_matches('/');
    if trimmed.is_empty() {
        String::new()
    } else {
        format!("/{trimmed}")
    }
}

/// The `BearingLoads` topics of a bag and all its topics (`name (type)`).
fn topics_of(bag: &BagReader) -> (Vec<String>, Vec<String>) {
    let loads = bag
        .topics()
        .iter()
        .filter(|t| t.info.is::<BearingLoads>())
        .map(|t| t.info.name.clone())
        .collect();
    let all = bag
        .topics()
        .iter()
        .map(|t| format!("{} ({})", t.info.name, t.info.type_name))
        .collect();
    (loads, all)
}

/// What a topic carries when it is not our `BearingLoads`, for the error message.
fn found_type(info: &TopicInfo) -> String {
    use gearbox_twin::bag::SchemaCheck;
    match &info.check {
        SchemaCheck::Differs(how) => {
            format!("{} with a schema that is not ours ({how})", info.type_name)
        }
        _ if info.message_encoding != gearbox_twin::msgs::MESSAGE_ENCODING => format!(
            "{} in message encoding `{}`",
            info.type_name, info.message_encoding
        ),
        _ if info.type_name.is_empty() => "no schema".to_string(),
        _ => info.type_name.clone(),
    }
}

/// The namespace of a topic found by its suffix (`/a/b/bearing_loads` → `/a/b`).
fn namespace_of<'a>(topic: &'a str, suffix: &str) -> &'a str {
    topic
        .strip_suffix(suffix)
        .map_or(topic, |ns| ns.trim_end_matches('/'))
}

/// The topic of `role` in `bag`: `explicit`, else `<namespace>/<suffix>`, else the only
/// `BearingLoads` topic ending in `/<suffix>` (predicted: not under `measured/`); among
/// several, the one in `prefer_namespace` if exactly one is.
fn resolve(
    bag: &BagReader,
    path: &Path,
    role: &'static str,
    explicit: Option<&str>,
    namespace: Option<&str>,
    prefer_namespace: Option<&str>,
) -> Result<String, CompareCliError> {
    let suffix = if role == "predicted" {
        PREDICTED_SUFFIX
    } else {
        MEASURED_SUFFIX
    };
    let (candidates, all) = topics_of(bag);
    let named = explicit
        .map(str::to_string)
        .or_else(|| namespace.map(|ns| format!("{}/{suffix}", namespace_prefix(ns))));
    if let Some(topic) = named {
        return match bag.topic(&topic) {
            None => Err(CompareCliError::MissingTopic {
                bag: path.to_path_buf(),
                role,
                topic,
                candidates,
                all,
            }),
            Some(t) if !t.info.is::<BearingLoads>() => Err(CompareCliError::WrongType {
                bag: path.to_path_buf(),
                role,
                topic,
                found: found_type(&t.info),
                candidates,
            }),
            Some(_) => Ok(topic),
        };
    }
    let found: Vec<String> = candidates
        .iter()
        .filter(|t| {
            let under_measured = t.ends_with(&format!("/{MEASURED_SUFFIX}"));
            t.ends_with(&format!("/{suffix}")) && (role == "measured" || !under_measured)
        })
        .cloned()
        .collect();
    match found.as_slice() {
        [] => Err(CompareCliError::NoCandidate {
            bag: path.to_path_buf(),
            role,
            suffix,
            candidates,
            all,
        }),
        [one] => Ok(one.clone()),
        several => {
            let preferred: Vec<&String> = prefer_namespace
                .map(|ns| {
                    several
                        .iter()
                        .filter(|t| namespace_of(t, suffix) == ns)
                        .collect()
                })
                .unwrap_or_default();
            match preferred.as_slice() {
                [one] => Ok((*one).clone()),
                _ => Err(CompareCliError::Ambiguous {
                    bag: path.to_path_buf(),
                    role,
                    candidates: several.to_vec(),
                }),
            }
        }
    }
}

/// The thresholds: defaults, then the file, then `--max-nrmse`, then the specific flags.
pub fn thresholds(args: &CompareArgs) -> Result<CompareThresholds, CompareCliError> {
    let mut t = CompareThresholds::default();
    if let Some(path) = &args.thresholds {
        let text = gearbox_twin::files::read_text(path, gearbox_twin::files::MAX_YAML_FILE_BYTES)
            .and_then(|t| gearbox_twin::files::check_yaml_nesting(&t).map(|()| t))
            .map_err(|what| CompareCliError::ThresholdsFile {
                path: path.clone(),
                what,
            })?;
        let file = ThresholdsFile::from_yaml_str(&text).map_err(|what| {
            CompareCliError::ThresholdsFile {
                path: path.clone(),
                what,
            }
        })?;
        t = file.apply(t);
        t.validate().map_err(|e| CompareCliError::ThresholdsFile {
            path: path.clone(),
            what: e.to_string(),
        })?;
    }
    if let Some(x) = args.max_nrmse {
        if !(x.is_finite() && x > 0.0) {
            return Err(CompareCliError::Flag {
                flag: "max-nrmse",
                value: x.to_string(),
                what: "valid range is finite and > 0".into(),
            });
        }
        t.planet_nrmse = x;
        t.sun_nrmse = x;
        t.carrier_nrmse = x;
    }
    let set = |slot: &mut f64, v: Option<f64>| {
        if let Some(v) = v {
            *slot = v;
        }
    };
    set(&mut t.planet_nrmse, args.max_planet_nrmse);
    set(&mut t.sun_nrmse, args.max_sun_nrmse);
    set(&mut t.carrier_nrmse, args.max_carrier_nrmse);
    set(&mut t.load_sharing_rmse, args.max_ls_rmse);
    t.min_correlation = args.min_correlation.or(t.min_correlation);
    t.max_abs_lag = args.max_abs_lag.or(t.max_abs_lag);
    t.validate().map_err(|e| match e {
        CompareError::Setting {
            field,
            value,
            valid,
        } => CompareCliError::Flag {
            flag: flag_of(field),
            value,
            what: format!("valid range is {valid}"),
        },
        other => CompareCliError::Compare(other),
    })?;
    Ok(t)
}

/// The flag that sets a thresholds field.
fn flag_of(field: &str) -> &'static str {
    match field {
        "planet_nrmse" => "max-planet-nrmse",
        "sun_nrmse" => "max-sun-nrmse",
        "carrier_nrmse" => "max-carrier-nrmse",
        "load_sharing_rmse" => "max-ls-rmse",
        "min_correlation" => "min-correlation",
        "max_abs_lag" => "max-abs-lag",
        "max_lag" => "lag-range",
        "min_samples" => "min-samples",
        "reference_load" => "reference-load",
        _ => "?",
    }
}

fn options(args: &CompareArgs) -> Result<CompareOptions, CompareCliError> {
    let mut o = CompareOptions {
        max_lag: args.lag_range,
        min_samples: args.min_samples,
        reference_load: args.reference_load.unwrap_or(0.0),
        ..CompareOptions::default()
    };
    if args.include_flagged {
        o.exclude_flags = 0;
    }
    o.validate().map_err(|e| match e {
        CompareError::Setting {
            field,
            value,
            valid,
        } => CompareCliError::Flag {
            flag: flag_of(field),
            value,
            what: format!("valid range is {valid}"),
        },
        other => CompareCliError::Compare(other),
    })?;
    Ok(o)
}

/// The messages of `topic`, by their header stamp (`run_compare` sorts them).
fn series(bag: &BagReader, topic: &str) -> Result<Vec<BearingLoads>, CompareCliError> {
    Ok(bag
        .decode_topic::<BearingLoads>(topic)?
        .into_iter()
        .map(|(_, m)| m)
        .collect())
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Runs `gearbox-twin compare`.
pub fn compare(args: &CompareArgs) -> Result<CompareOutcome, CompareCliError> {
    // Flags first: a usage error should not wait for the bags (`run_on` applies them).
    thresholds(args)?;
    options(args)?;
    let predicted_bag = BagReader::open(&args.predicted)?;
    let measured_owned;
    let measured_bag = if same_file(&args.predicted, &args.measured) {
        &predicted_bag
    } else {
        measured_owned = BagReader::open(&args.measured)?;
        &measured_owned
    };
    let predicted_topic = resolve(
        &predicted_bag,
        &args.predicted,
        "predicted",
        args.predicted_topic.as_deref(),
        args.namespace.as_deref(),
        None,
    )?;
    let predicted_ns = namespace_of(&predicted_topic, PREDICTED_SUFFIX).to_string();
    let measured_topic = resolve(
        measured_bag,
        &args.measured,
        "measured",
        args.measured_topic.as_deref(),
        args.namespace.as_deref(),
        Some(&predicted_ns),
    )?;
    let mut warnings: Vec<String> = Vec::new();
    let bag_warning = |w: &BagWarning| format!("{w}");
    warnings.extend(predicted_bag.warnings().iter().map(bag_warning));
    if !std::ptr::eq(measured_bag, &predicted_bag) {
        warnings.extend(measured_bag.warnings().iter().map(bag_warning));
    }
    let predicted = series(&predicted_bag, &predicted_topic)?;
    let measured = series(measured_bag, &measured_topic)?;
    let mut outcome = run_on(
        args,
        &predicted,
        &measured,
        (
            format!("{} topic {predicted_topic}", args.predicted.display()),
            format!("{} topic {measured_topic}", args.measured.display()),
        ),
    )?;
    warnings.append(&mut outcome.warnings);
    outcome.warnings = warnings;
    Ok(outcome)
}

/// The comparison of series already in memory (e.g. `replay`'s predictions), with the flags
/// of `args` (its bag paths and topics are not read); `sources` names (predicted, measured)
/// in the report.
pub fn run_on(
    args: &CompareArgs,
    predicted: &[BearingLoads],
    measured: &[BearingLoads],
    sources: (String, String),
) -> Result<CompareOutcome, CompareCliError> {
    let setup = CompareSetup {
        options: options(args)?,
        thresholds: thresholds(args)?,
        predicted_source: sources.0,
        measured_source: sources.1,
    };
    let report = gearbox_twin::monitor::compare::run_compare(
        predicted,
        measured,
        &setup,
        args.out.as_deref(),
    )?;
    let warnings = report.warnings.clone();
    let mut text = report.table();
    if let Some(out) = &args.out {
        text.push_str(&format!(
            "wrote {} into {}\n",
            report.files.join(", "),
            out.display()
        ));
    }
    Ok(CompareOutcome {
        report,
        text,
        warnings,
        allow_nothing_judged: args.allow_nothing_judged,
    })
}

/// `gearbox-twin compare …`: prints the table, the bag and plot warnings on stderr, and returns
/// 0 pass, 1 input error, 2 usage error, 3 breach.
pub fn run(args: &CompareArgs) -> ExitCode {
    print_outcome(compare(args))
}

/// Prints a comparison's table (warnings on stderr); its exit code.
pub fn print_outcome(outcome: Result<CompareOutcome, CompareCliError>) -> ExitCode {
    match outcome {
        Ok(outcome) => {
            for w in &outcome.warnings {
                eprintln!("warning: {w}");
            }
            emit(&outcome.text);
            ExitCode::from(outcome.exit_code())
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn namespaces_are_normalised_and_recovered_from_topics() {
        assert_eq!(namespace_prefix("plant1"), "/plant1");
        assert_eq!(namespace_prefix("/plant1/"), "/plant1");
        assert_eq!(namespace_prefix("/"), "");
        assert_eq!(namespace_prefix(""), "");
        assert_eq!(
            namespace_of("/a/b/measured/bearing_loads", MEASURED_SUFFIX),
            "/a/b"
        );
        assert_eq!(namespace_of("/bearing_loads", PREDICTED_SUFFIX), "");
        assert_eq!(namespace_of("/x/bearing_loads", PREDICTED_SUFFIX), "/x");
    }
}
