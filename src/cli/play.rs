//! `gearbox-twin play`: a bag's topics over DDS with /clock (src/node/play.rs).

use super::{Failure, emit, start_runtime};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct PlayArgs {
    /// The bag: a rosbag2 directory or an .mcap file.
    bag: PathBuf,
    /// Playback rate: 1 is the recorded rate, 2 twice as fast, in (0, 100].
    #[arg(long, default_value_t = 1.0)]
    rate: f64,
    /// Send each message this long (bag time, s) before /clock reaches its log time, so that
    /// a node under use_sim_time has every input when it computes the steps after it; in
    /// [0, 1].
    #[arg(long, default_value_t = 0.02, value_name = "S")]
    lead: f64,
    /// /clock messages per second of bag time, in [1, 10000].
    #[arg(long, default_value_t = 1000.0, value_name = "HZ")]
    clock_rate: f64,
    /// Wait this long (wall s) for subscribers to be discovered before the first message, in
    /// [0, 60].
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    wait: f64,
    /// Only these topics (repeatable; default every topic of a type this build knows).
    #[arg(long = "topic", value_name = "NAME")]
    topics: Vec<String>,
}

pub fn run(args: PlayArgs) -> Result<(), Failure> {
    use gearbox_twin::node::play;
    let options = play::PlayOptions {
        rate: args.rate,
        lead: args.lead,
        clock_rate: args.clock_rate,
        wait: args.wait,
        topics: args.topics,
    };
    options.validate()?;
    let bag = gearbox_twin::bag::BagReader::open(&args.bag)?;
    let runtime = start_runtime()?;
    let report = play::play(&bag, &options, &runtime)?;
    emit(&report);
    Ok(())
}
