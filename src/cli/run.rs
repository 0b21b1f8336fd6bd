//! `gearbox-twin run`: the twin as a ROS 2 node (src/node, docs/ros.md).

use super::{ConfigArg, Failure, load, start_runtime};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct RunArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// ROS-2-style params YAML file (`/**: ros__parameters: ...`).
    #[arg(long, value_name = "FILE")]
    params_file: Option<PathBuf>,
    /// Namespace of the node and its topics, e.g. /plant1.
    #[arg(long, value_name = "NS", default_value = "/")]
    namespace: String,
    /// Node name.
    #[arg(long, value_name = "NAME", default_value = gearbox_twin::node::NODE_NAME)]
    name: String,
    /// Drive the twin from the embedded profile (ramp to 1620 rpm, 1412 N·m) and print a live
    /// one-line summary.
    #[arg(long)]
    demo: bool,
    /// FE table cache directory (default as for `fe`).
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
    /// Record inputs and outputs into this rosbag2 directory (MCAP, zstd; must not exist).
    #[arg(long, value_name = "DIR")]
    record: Option<PathBuf>,
    /// With --record: start the bag's next MCAP file when the open one spans this many seconds
    /// (as `ros2 bag record -d`), an integer in [0, 86400], 0 = never. Each file is finished
    /// when it is closed, and the recorder's index memory is freed with it.
    #[arg(long, value_name = "SECONDS", default_value_t = 300,
          value_parser = clap::value_parser!(u64).range(0..=86_400))]
    max_bag_duration: u64,
    /// With --record: start the bag's next MCAP file when the open one reaches this many bytes
    /// (as `ros2 bag record -b`): 0 = no limit, else in [1048576, 1099511627776].
    #[arg(long, value_name = "BYTES", default_value_t = 0, value_parser = bag_size)]
    max_bag_size: u64,
    /// Serve the published topics (bearing_loads, critical_stress, bearing_load_waveform,
    /// residuals, status, /diagnostics, estimated_errors) to Foxglove over the Foxglove
    /// WebSocket protocol on IP:PORT (default 127.0.0.1:8765, loopback), as CDR with their
    /// ros2msg schemas: a live view without any ROS install (docs/ros.md, "Foxglove"). Port 0:
    /// the OS picks one (printed at start).
    #[arg(long, value_name = "ADDR", num_args = 0..=1,
          default_missing_value = gearbox_twin::node::live_view::DEFAULT_ADDR)]
    foxglove: Option<String>,
    /// The ROS arguments: every `--ros-args ... [--]` set of the command line (split out before
    /// clap parses the rest; gearbox_twin::node::args).
    #[arg(skip)]
    pub ros_args: Vec<String>,
}

/// `--max-bag-size`: 0, or 1 MiB to 1 TiB.
pub fn bag_size(text: &str) -> Result<u64, String> {
    const RANGE: std::ops::RangeInclusive<u64> = (1 << 20)..=(1 << 40);
    let bytes: u64 = text
        .parse()
        .map_err(|_| format!("`{text}` is not an integer number of bytes"))?;
    if bytes == 0 || RANGE.contains(&bytes) {
        Ok(bytes)
    } else {
        Err(format!(
            "{bytes} bytes: valid is 0 (no limit) or [{}, {}]",
            RANGE.start(),
            RANGE.end()
        ))
    }
}

/// A ROS 2 name's rule (rcl's validation): tokens of letters, digits and `_`, not starting
/// with a digit, separated by single `/`. `Err` says which token breaks which part of it.
pub fn ros_name_error(value: &str, namespace: bool) -> Option<String> {
    let body = if namespace {
        value.trim_start_matches('/')
    } else {
        value
    };
    if body.is_empty() {
        return (!namespace).then(|| "it is empty".to_string());
    }
    if !namespace && body.contains('/') {
        return Some("a node name has no `/`".into());
    }
    for token in body.split('/') {
        let Some(first) = token.chars().next() else {
            return Some("it has an empty token (`//` or a trailing `/`)".into());
        };
        if first.is_ascii_digit() {
            return Some(format!("token `{token}` starts with a digit"));
        }
        if let Some(c) = token
            .chars()
            .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
        {
            return Some(format!("token `{token}` has the character `{c}`"));
        }
    }
    None
}

pub fn run(args: RunArgs) -> Result<(), Failure> {
    const RULE: &str =
        "valid are tokens of ASCII letters, digits and `_` that do not start with a digit";
    if let Some(why) = ros_name_error(&args.namespace, true) {
        return Err(Failure::new(format!(
            "--namespace `{}`: {why}; {RULE}, separated by `/` (e.g. /plant1)",
            args.namespace
        )));
    }
    if let Some(why) = ros_name_error(&args.name, false) {
        return Err(Failure::new(format!(
            "--name `{}`: {why}; {RULE} (one token, e.g. gearbox_twin)",
            args.name
        )));
    }
    // docs/record.md: the directory must not exist (an empty one too, as `ros2 bag record -o`).
    if let Some(dir) = &args.record
        && std::fs::symlink_metadata(dir).is_ok()
    {
        return Err(Failure::new(format!(
            "--record {}: exists; give a directory that does not exist (it is created)",
            dir.display()
        )));
    }
    let ros_args = gearbox_twin::node::args::parse(&args.ros_args)
        .map_err(|e| Failure::new(format!("--ros-args: {e}")))?;
    let foxglove = match &args.foxglove {
        Some(text) => Some(gearbox_twin::node::live_view::parse_addr(text)?),
        None => None,
    };
    let cfg = load(&args.config)?;
    let runtime = start_runtime()?;
    let namespace = if args.namespace.is_empty() {
        "/".to_string()
    } else if args.namespace.starts_with('/') {
        args.namespace
    } else {
        format!("/{}", args.namespace)
    };
    // rcl: `__node` and `__ns` rules replace the name and the namespace the node was given;
    // a `NODE:__ns:=` rule is matched against the name after `__node`.
    let node_name = ros_args.node_name(&args.name);
    let namespace = ros_args.namespace(&node_name, &namespace);
    // `--params-file` first, then the ROS arguments' files and values in their order.
    let mut params: Vec<_> = args
        .params_file
        .into_iter()
        .map(gearbox_twin::node::args::ParamSource::File)
        .collect();
    params.extend(ros_args.params.iter().cloned());
    let opts = gearbox_twin::node::RunOptions {
        config: cfg,
        params,
        namespace,
        node_name,
        ros_args,
        demo: args.demo,
        cache_dir: args
            .cache_dir
            .unwrap_or_else(gearbox_twin::fe::cache::default_dir),
        record: args.record,
        record_options: gearbox_twin::bag::BagOptions {
            max_file_duration_ns: args.max_bag_duration * 1_000_000_000,
            max_file_bytes: args.max_bag_size,
            ..Default::default()
        },
        foxglove,
    };
    Ok(gearbox_twin::node::run(opts, &runtime)?)
}
