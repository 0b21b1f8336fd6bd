//! The command line: its argument structures and their runners, one file per subcommand
//! (`main.rs` parses and routes); here what they share: the failure type, the configuration
//! flag, output, flag checks and the progress bar.

pub mod bag;
pub mod compare;
pub mod config;
pub mod fe;
pub mod geometry;
pub mod identify;
pub mod measure;
pub mod modes;
pub mod msgs;
pub mod play;
pub mod replay;
pub mod run;
pub mod simulate;
pub mod study;
pub mod verify;

use clap::Args;
use gearbox_twin::config::{GearboxConfig, OH58_4PLANET_YAML};
use gearbox_twin::geometry::{GearSet, report};
use std::path::PathBuf;

/// A command's failure: what went wrong, one message per problem; `main` prints each as
/// `error: …` (the prefix is added there, once) and exits 1.
pub struct Failure(pub Vec<String>);

impl Failure {
    /// One message.
    pub fn new(message: impl Into<String>) -> Self {
        Failure(vec![message.into()])
    }
}

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure(vec![e.to_string()])
    }
}

#[derive(Args)]
pub struct ConfigArg {
    /// Gearbox configuration (YAML); default: the embedded OH-58 four-planet preset.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
}

pub fn load(arg: &ConfigArg) -> Result<GearboxConfig, Failure> {
    let parsed = match &arg.config {
        Some(path) => GearboxConfig::from_file(path),
        None => GearboxConfig::from_yaml_str(OH58_4PLANET_YAML),
    };
    parsed.map_err(|errors| Failure(errors.iter().map(ToString::to_string).collect()))
}

/// Writes to stdout; a closed pipe (`| head`) ends the output quietly instead of panicking.
pub fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().write_all(text.as_bytes());
}

pub fn print_geometry(set: &GearSet, json: bool) -> Result<(), Failure> {
    if json {
        emit(&format!("{}\n", serde_json::to_string_pretty(set)?));
    } else {
        emit(&report::table(set));
    }
    Ok(())
}

/// Largest `--threads` [-]: 256, more than the cores of any machine this runs on; each worker
/// holds a model and its tables.
pub const MAX_THREADS: usize = 256;

/// Checks `--threads`: an integer in [1, [`MAX_THREADS`]].
pub fn threads_flag(value: Option<usize>) -> Result<Option<usize>, Failure> {
    match value {
        Some(t) if !(1..=MAX_THREADS).contains(&t) => Err(Failure::new(format!(
            "--threads = {t}: valid range is an integer in [1, {MAX_THREADS}]"
        ))),
        t => Ok(t),
    }
}

/// A progress bar on stderr (indicatif; drawn only when stderr is a terminal, so nothing
/// reaches pipes and logs): call with the fraction done, 0…1; it finishes at 1.
pub fn progress_bar() -> impl Fn(f64) + Sync {
    const STEPS: u64 = 1000;
    let bar = indicatif::ProgressBar::new(STEPS).with_style(
        indicatif::ProgressStyle::with_template("[{bar:40}] {percent:>3}% {elapsed} (eta {eta})")
            .expect("a valid template")
            .progress_chars("#> "),
    );
    move |f: f64| {
        bar.set_position((f.clamp(0.0, 1.0) * STEPS as f64).round() as u64);
        if f >= 1.0 {
            bar.finish();
        }
    }
}

/// The runtime of the DDS commands (`run`, `play`): from here on SIGINT and SIGTERM stop them
/// cleanly instead of ending the process.
pub fn start_runtime() -> Result<gearbox_twin::node::runtime::Runtime, Failure> {
    gearbox_twin::node::runtime::Runtime::start()
        .map_err(|e| Failure::new(format!("the node's runtime: {e}")))
}
