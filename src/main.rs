//! `gearbox-twin`: command-line entry point. It parses the command line and routes each
//! subcommand to its runner in `cli` (one file per subcommand), which returns its exit code or
//! a `Failure`, printed here as `error: …`.

mod cli;

use clap::{Parser, Subcommand};
use cli::Failure;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "gearbox-twin",
    version,
    about = "Real-time digital twin of a planetary gearbox (OH-58 planetary by default)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate and inspect configuration files.
    #[command(subcommand)]
    Config(cli::config::ConfigCommand),
    /// Print the derived gear geometry, meshes, planet phasing and kinematics; draw the profiles.
    Geometry(cli::geometry::GeometryArgs),
    /// Run the dynamic model at the configuration's operating point; write steps.csv and summary.json.
    Simulate(cli::simulate::SimulateArgs),
    /// The ROS 2 message definitions (package gearbox_twin_msgs).
    #[command(subcommand)]
    Msgs(cli::msgs::MsgsCommand),
    /// Build (or load from cache) the FE influence tables; print mesh statistics and the
    /// pitch-point stiffness and root stress against ISO 6336; draw a mesh and a stress field.
    Fe(cli::fe::FeArgs),
    /// Reproduce the paper's parametric study: every error case at 25 and 50 µm (4 planets)
    /// and 25 µm (3 planets); writes results.csv and report.md with every finding checked.
    Study(cli::study::StudyArgs),
    /// The real-time tier's accuracy budget: nominal, planet tangential and planet runout
    /// cases against the reference tier, smaller time steps and a finer FE mesh; writes
    /// report.md, report.json and figures. Exit 3 when a real-time-vs-reference check fails.
    Verify(cli::verify::VerifyArgs),
    /// Run the twin as a ROS 2 node (topics under its namespace; see README "Run the node").
    Run(cli::run::RunArgs),
    /// Feed a bag's inputs through the twin as fast as possible (deterministic) and write the
    /// predictions as a bag (DIR/predictions).
    Replay(cli::replay::ReplayArgs),
    /// Publish a bag's topics over DDS at the recorded rate (or ×k), with /clock.
    Play(cli::play::PlayArgs),
    /// Make SYNTHETIC measured bearing loads from a reference run's bag (a load-sensor model:
    /// bandwidth and noise), with its operating points, for testing replay and compare.
    Measure(cli::measure::MeasureArgs),
    /// Identify the manufacturing errors from a bag's inputs and measured bearing loads: each
    /// with a standard deviation, or "not identifiable" with the evidence; report.md and
    /// report.json. Exit 0 done, 1 input error, 2 usage error, 3 an error outside its tolerance.
    Identify(cli::identify::IdentifyArgs),
    /// Inspect and repair rosbag2 MCAP bags (`info`, `recover`).
    #[command(subcommand)]
    Bag(cli::bag::BagCommand),
    /// Compare predicted with measured bearing loads (two bags, or one twice): per bearing
    /// RMSE, normalised RMSE, peak error, correlation and lag; report.md, report.json and
    /// plots; exit 0 pass, 1 input error, 2 usage error, 3 threshold breached (docs/compare.md).
    Compare(Box<cli::compare::CompareArgs>),
    /// Natural frequencies and mode shapes of the model linearised about its mean operating
    /// state (Lin & Parker's lumped model), classified as rotational, translational or planet
    /// modes with their multiplicity; the config's `modes:` section overrides its parameters.
    Modes(cli::modes::ModesArgs),
}

/// Runs a command; the exit code of one that finished (0, or a verdict such as compare's 3).
fn run(cli: Cli) -> Result<ExitCode, Failure> {
    let done = match cli.command {
        // Their own exit codes: a breached threshold (3) is not a failure to run.
        Command::Compare(args) => return Ok(cli::compare::run(&args)),
        Command::Verify(args) => return cli::verify::run(args),
        Command::Replay(args) => return cli::replay::run(args),
        Command::Identify(args) => return cli::identify::run(args),
        Command::Simulate(args) => cli::simulate::run(args),
        Command::Config(command) => cli::config::run(command),
        Command::Geometry(args) => cli::geometry::run(args),
        Command::Msgs(command) => cli::msgs::run(command),
        Command::Fe(args) => cli::fe::run(args),
        Command::Study(args) => cli::study::run(args),
        Command::Run(args) => cli::run::run(args),
        Command::Play(args) => cli::play::run(args),
        Command::Measure(args) => cli::measure::run(args),
        Command::Bag(command) => cli::bag::run(&command),
        Command::Modes(args) => cli::modes::run(args),
    };
    done.map(|()| ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    // ROS arguments (`--ros-args ... [--]`, rcl's syntax) are for `run` only; they are taken
    // out before clap sees the command line.
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let (mut cli, ros, had_ros_args) = if argv.iter().any(|a| a == "--ros-args") {
        let argv: Vec<String> = argv
            .iter()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        let (own, ros) = gearbox_twin::node::args::split(&argv);
        (Cli::parse_from(own), ros, true)
    } else {
        (Cli::parse_from(argv), Vec::new(), false)
    };
    match &mut cli.command {
        Command::Run(run) => run.ros_args = ros,
        _ if had_ros_args => {
            eprintln!("error: --ros-args: only `gearbox-twin run` takes ROS arguments");
            return ExitCode::from(2);
        }
        _ => {}
    }
    match run(cli) {
        Ok(code) => code,
        Err(Failure(messages)) => {
            for message in messages {
                eprintln!("error: {message}");
            }
            ExitCode::FAILURE
        }
    }
}
