//! The ROS 2 node (`gearbox-twin run`): ros2-client over rustdds, no ROS installation.
//!
//! Topics (DESIGN.md §4), relative to the node's namespace:
//! - in ([`input_qos`]): `operating_point` (or, with the `input_source` parameter
//!   `joint_states`, `sensor_msgs/JointState` on `joint_states`), `measured/bearing_loads`,
//!   `measured/load_samples` and, with `measured.wrench_topics`, `geometry_msgs/WrenchStamped`
//!   on `measured/wrench/<bearing>` each have a reliable
//!   and a best-effort reader (volatile, keep-last 100; [`input::InputReader`]), so that
//!   best-effort (sensor-data) writers match and reliable writers keep reliable delivery;
//!   `manufacturing_errors` is a reliable reader (volatile, keep-last 10), because an error set
//!   must not be lost: it matches reliable writers, volatile or transient-local, and a
//!   best-effort writer of error sets is refused (RELIABILITY) and reported. Every writer on an
//!   input topic whose offered QoS an input reader cannot accept is reported on `/diagnostics`
//!   (`<node>: qos`, WARN) while it exists ([`qos_mismatches`]);
//! - out: `bearing_loads`, `critical_stress`, `residuals`, `status` (reliable, keep-last 10),
//!   `bearing_load_waveform` (reliable, keep-last 10), `/diagnostics` (reliable, keep-last 10;
//!   at 1 Hz and at once when an input is rejected, at most once a second beyond that:
//!   [`diagnostics::RejectionLimiter`]); each input topic is taken at most
//!   [`input::MAX_TAKES_PER_POLL`] samples between two polls of the model;
//! - with `--foxglove ADDR`, the same outputs over the Foxglove WebSocket protocol
//!   ([`live_view`]; never waited on by the twin thread);
//! - `/rosout` logging, `/parameter_events`, the six parameter services ([`params`]: with our
//!   descriptions, read-only flags and ranges), `/clock` (rosgraph_msgs/Clock, best-effort) under
//!   `use_sim_time`, read by [`clock`] (ros2-client's own reader has the wrong type).
//!
//! Threads: the node's tokio runtime (`ros2`, [`runtime`]: SIGINT / SIGTERM, ros2-client's spinner
//! for discovery and `/clock`, the parameter services), the twin thread (`twin`), which owns the
//! [`Engine`] (the real model), polls the inputs between windows, paces against the clock and
//! publishes, and, with `--record`, the recorder thread (`recorder`, [`recording`]), which writes
//! the bag: the twin thread hands it each message through a bounded queue
//! ([`recording::QUEUE_MESSAGES`] messages, [`recording::QUEUE_BYTES`] bytes) and never waits on it
//! or on the disk; a full queue drops the message and counts it (`recording_dropped` on `<node>:
//! recording`). The live estimator has its own thread (`identify.enabled`). With `--foxglove`, a
//! forwarding thread and the Foxglove SDK's tokio runtime serve the live view ([`live_view`]), fed
//! by the twin thread without waiting and stopped with it. The main thread waits for the twin
//! thread, which ends when a signal sets the runtime's stop flag; on shutdown the recorder writes
//! what is queued and finishes and syncs the bag before exit.

pub mod args;
pub mod clock;
pub mod diagnostics;
pub mod discovery;
pub mod export;
pub mod input;
pub mod live_view;
pub mod log;
pub mod params;
pub mod play;
pub mod recording;
pub mod runtime;

use crate::config::GearboxConfig;
use crate::fe::{cache, tables::Tables};
use crate::geometry::GearSet;
use crate::monitor::identify::live::{LiveInput, LiveReport};
use crate::msgs::{self, RosMessage};
use crate::record::recorder::{RecordSet, TwinRecorder};
use crate::twin::input::InputError;
use crate::twin::measured::Bearing;
use crate::twin::params::InputSource;
use crate::twin::params::{ParamChange, ParamSet, ParamValue, use_sim_time};
use crate::twin::{Engine, Progress, TwinError, WindowOutputs, demo};
use crate::twin_log;
use recording::Record;
use ros2_client::log::LogLevel;
use ros2_client::{
    Context, Name, Node, NodeName, NodeOptions, ParameterValue, Publisher, QosProfile,
    Subscription,
    qos::{History, WhenFull},
};
use std::path::PathBuf;

/// How the node resolves its topic names: expanded under its namespace and name, then through
/// the `--ros-args` remap rules ([`args::RosArgs::topic`]).
pub struct Names {
    pub node: String,
    pub namespace: String,
    pub ros_args: args::RosArgs,
}

impl Names {
    /// The absolute name of topic `path` (relative to the namespace, `~/`, or absolute).
    pub fn absolute(&self, path: &str) -> String {
        self.ros_args.topic(path, &self.node, &self.namespace)
    }

    /// [`Self::absolute`] as a ros2-client name.
    pub fn resolve(&self, path: &str) -> Result<Name, NodeError> {
        topic_name("/", &self.absolute(path))
    }

    /// The DDS topic (`rt/...`) of topic `path`.
    pub fn dds(&self, path: &str) -> String {
        format!("rt{}", self.absolute(path))
    }
}
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

/// Default node name.
pub const NODE_NAME: &str = "gearbox_twin";

/// What `gearbox-twin run` was asked to do.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub config: GearboxConfig,
    /// Params YAML files (`--params-file`) and `-p` values, applied in this order
    /// ([`args::ParamSource`]).
    pub params: Vec<args::ParamSource>,
    /// Namespace, e.g. `/` or `/plant1` (after `-r __ns:=`).
    pub namespace: String,
    /// Node name (after `-r __node:=`).
    pub node_name: String,
    /// The `--ros-args` remap rules: topic names are resolved through them.
    pub ros_args: args::RosArgs,
    /// Drive the twin from the embedded profile and print a live summary line.
    pub demo: bool,
    /// FE table cache directory.
    pub cache_dir: PathBuf,
    /// Record inputs and outputs into this bag directory (`run --record DIR`).
    pub record: Option<PathBuf>,
    /// How the recording's chunks are cut and its files split.
    pub record_options: crate::bag::BagOptions,
    /// Serve the published topics to Foxglove on this address (`run --foxglove ADDR`;
    /// [`live_view`]).
    pub foxglove: Option<std::net::SocketAddr>,
}

/// Why the node could not start.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error("ROS_DOMAIN_ID = `{0}`: valid range is an integer in [0, 232]")]
    DomainId(String),
    #[error("{0}")]
    Discovery(String),
    #[error("invalid node name or namespace `{0}`: {1}")]
    Name(String, String),
    #[error("DDS: {0}")]
    Dds(String),
    #[error("{0}")]
    Params(String),
    #[error("FE tables: {0}")]
    Fe(String),
    #[error(transparent)]
    Twin(#[from] TwinError),
    #[error("geometry: {0}")]
    Geometry(String),
    #[error("--record: {0}")]
    Record(String),
    /// `--foxglove`: the server could not start (the message names the address).
    #[error("{0}")]
    Foxglove(String),
}

fn dds<E: std::fmt::Debug>(e: E) -> NodeError {
    NodeError::Dds(format!("{e:?}"))
}

/// The DDS domain from `ROS_DOMAIN_ID` (0 when unset or empty).
pub fn domain_id() -> Result<u16, NodeError> {
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(s) if !s.trim().is_empty() => match s.trim().parse::<u16>() {
            Ok(id) if id <= 232 => Ok(id),
            _ => Err(NodeError::DomainId(s)),
        },
        _ => Ok(0),
    }
}

fn to_ros(v: &ParamValue) -> ParameterValue {
    match v {
        ParamValue::Integer(i) => ParameterValue::Integer(*i),
        ParamValue::Double(d) => ParameterValue::Double(*d),
        ParamValue::String(s) => ParameterValue::String(s.clone()),
        ParamValue::DoubleArray(a) => ParameterValue::DoubleArray(a.clone()),
        ParamValue::Bool(b) => ParameterValue::Boolean(*b),
    }
}

fn from_ros(v: &ParameterValue) -> Option<ParamValue> {
    Some(match v {
        ParameterValue::Integer(i) => ParamValue::Integer(*i),
        ParameterValue::Double(d) => ParamValue::Double(*d),
        ParameterValue::String(s) => ParamValue::String(s.clone()),
        ParameterValue::DoubleArray(a) => ParamValue::DoubleArray(a.clone()),
        ParameterValue::Boolean(b) => ParamValue::Bool(*b),
        ParameterValue::IntegerArray(a) => {
            ParamValue::DoubleArray(a.iter().map(|&i| i as f64).collect())
        }
        _ => return None,
    })
}

/// `value` of parameter `name` as ours, to check or apply; `None` for `use_sim_time`, which
/// ros2-client holds and applies itself.
pub(crate) fn ours(name: &str, value: &ParameterValue) -> Result<Option<ParamValue>, String> {
    if name == use_sim_time::NAME {
        return Ok(None);
    }
    from_ros(value)
        .map(Some)
        .ok_or_else(|| format!("parameter `{name}`: unsupported type"))
}

/// QoS of the node's output topics: reliable, volatile, keep-last 100, and a write never
/// waits. rustdds keeps a reliable writer's samples until every reliable reader has
/// acknowledged them, at most the history depth, and a write into a full window waits
/// (ros2-client's default: up to 100 ms). In the twin's loop that wait stalled the model
/// whenever a subscriber lagged ten samples behind, and the model skipped ahead (the soak's
/// 0.1 s skips beside a busy peer). So a write into a full window fails at once: the sample is
/// dropped and counted (`publications_dropped` on `<node>: engine`), and a depth of 100 (1 s
/// of windows) leaves a subscriber that much room to lag.
pub fn output_qos() -> QosProfile {
    qos()
        .reliability_reliable(WhenFull::Fail)
        .history(History::KeepLast { depth: 100 })
}

/// Reliable, volatile, keep-last 10 (a write waits up to 100 ms for a lagging reader): the
/// error-set input and `play`'s publishers, which must not lose a sample.
pub fn qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .history(History::KeepLast { depth: 10 })
}

/// The node's input topics with the default parameters, relative to its namespace (with
/// `input_source: joint_states`, `joint_states` replaces `operating_point`; with
/// `measured.wrench_topics`, `measured/wrench/<bearing>` come in addition).
pub const INPUT_TOPICS: [&str; 4] = [
    "operating_point",
    "manufacturing_errors",
    "measured/bearing_loads",
    crate::twin::measured::LOAD_SAMPLES_TOPIC,
];

/// QoS of the reader of input `topic` (one of the node's input topics).
///
/// Measurements (`operating_point`, `measured/bearing_loads`): best-effort, volatile,
/// keep-last 100, the QoS that every writer must be compatible with. A best-effort reader
/// matches both reliable and best-effort writers (DDS request/offer: a writer offers at least
/// what the reader requests), so sensor-data publishers match as well as reliable ones; beside
/// it a reliable reader serves the reliable writers without loss ([`input::InputReader`]). A
/// sample a best-effort writer loses is bridged by the input hold / interpolation (operating
/// point) or gives one residual less (measured loads). The depth covers a window's worth of
/// samples at high rates between two polls of the twin loop.
///
/// `manufacturing_errors`: reliable, volatile, keep-last 10. An error set is state, sent
/// rarely, and one that is lost leaves the model on the wrong errors until the next one
/// (DESIGN.md §4: "applied at the next step, reported back"), so the reader stays reliable and
/// a best-effort writer of error sets is refused and reported. It stays volatile: a
/// transient-local reader would refuse every volatile writer (the ROS default), and a volatile
/// reader matches transient-local writers too; the error set in force at start is the
/// `errors.*` parameters (params file), and `status` reports the set in force.
pub fn input_qos(topic: &str) -> QosProfile {
    if topic == "manufacturing_errors" {
        qos()
    } else {
        QosProfile::subscription_default().history(History::KeepLast { depth: 100 })
    }
}

/// The absolute name of topic `path` under `namespace` (an absolute `path` stays). Resolved
/// here because ros2-client 0.12 joins a relative name to the root namespace `/` as `rt//name`.
pub(crate) fn topic_name(namespace: &str, path: &str) -> Result<Name, NodeError> {
    let full = if path.starts_with('/') {
        path.to_string()
    } else {
        format!("{}/{path}", namespace.trim_end_matches('/'))
    };
    let (ns, base) = full.rsplit_once('/').unwrap_or(("", &full));
    let ns = if ns.is_empty() { "/" } else { ns };
    Name::new(ns, base).map_err(|e| NodeError::Name(full.clone(), format!("{e:?}")))
}

struct Outputs {
    bearing_loads: Publisher<msgs::BearingLoads>,
    critical_stress: Publisher<msgs::CriticalStress>,
    waveform: Publisher<msgs::BearingLoadWaveform>,
    residuals: Publisher<msgs::LoadResiduals>,
    status: Publisher<msgs::TwinStatus>,
    diagnostics: Publisher<msgs::diagnostic_msgs::DiagnosticArray>,
}

struct Inputs {
    /// With `input_source: operating_point`.
    operating_point: Option<input::InputReader<msgs::OperatingPoint>>,
    /// With `input_source: joint_states`, and the joint (`joint_state.joint_name`).
    joint_states: Option<(input::InputReader<msgs::sensor_msgs::JointState>, String)>,
    errors: Subscription<msgs::ManufacturingErrors>,
    errors_gaps: input::SequenceGaps,
    measured: input::InputReader<msgs::BearingLoads>,
    load_samples: input::InputReader<msgs::MeasuredBearingLoads>,
    /// With `measured.wrench_topics`: per bearing its topic and reader.
    wrenches: Vec<(
        Bearing,
        &'static str,
        input::InputReader<msgs::geometry_msgs::WrenchStamped>,
    )>,
    /// Every input topic with its message type, for the type and QoS checks.
    types: Vec<(&'static str, &'static msgs::MessageInfo)>,
}

fn publisher<T: RosMessage>(
    node: &mut Node,
    names: &Names,
    path: &str,
) -> Result<Publisher<T>, NodeError> {
    let topic = node
        .create_topic(&names.resolve(path)?, T::INFO.type_name(), &output_qos())
        .map_err(dds)?;
    node.create_publisher::<T>(&topic, None).map_err(dds)
}

fn subscription<T: RosMessage>(
    node: &mut Node,
    names: &Names,
    path: &str,
) -> Result<Subscription<T>, NodeError> {
    let qos = input_qos(path);
    let topic = node
        .create_topic(&names.resolve(path)?, T::INFO.type_name(), &qos)
        .map_err(dds)?;
    node.create_subscription::<T>(&topic, Some(qos))
        .map_err(dds)
}

/// The reader pair of measurement input `path` ([`input::InputReader`]): reliable (for
/// reliable writers) and best-effort ([`input_qos`], for the others).
fn input_reader<T: RosMessage + serde::de::DeserializeOwned + 'static>(
    node: &mut Node,
    names: &Names,
    path: &str,
) -> Result<input::InputReader<T>, NodeError> {
    let name = names.resolve(path)?;
    let best_effort = input_qos(path);
    let reliable = qos().history(History::KeepLast { depth: 100 });
    let topic = node
        .create_topic(&name, T::INFO.type_name(), &best_effort)
        .map_err(dds)?;
    let r = node
        .create_subscription::<T>(&topic, Some(reliable))
        .map_err(dds)?;
    let b = node
        .create_subscription::<T>(&topic, Some(best_effort))
        .map_err(dds)?;
    Ok(input::InputReader::new(r, b, names.dds(path)))
}

/// A writer on an input topic whose offered QoS the input's reader cannot accept (so DDS
/// never matches them and its samples never arrive).
#[derive(Debug, Clone, PartialEq)]
pub struct QosMismatch {
    /// The input topic, relative to the namespace.
    pub topic: &'static str,
    /// The remote writer's GUID.
    pub writer: String,
    /// The first incompatible policy (DDS QosPolicyId).
    pub policy: String,
    pub offered: String,
    pub requested: String,
}

fn describe(q: &QosProfile) -> String {
    let r = match q.reliability {
        ros2_client::qos::Reliability::BestEffort => "best-effort",
        ros2_client::qos::Reliability::Reliable { .. } => "reliable",
    };
    let d = match q.durability {
        ros2_client::qos::Durability::Volatile => "volatile",
        ros2_client::qos::Durability::TransientLocal => "transient-local",
    };
    format!("{r}, {d}")
}

/// Every discovered writer on the input topics (each of the node's input topics with its DDS topic
/// name, after remapping) whose offered QoS an input reader ([`input_qos`]) cannot accept:
/// the check the DDS reader makes (rustdds `QosPolicies::compliance_failure_wrt`, offered
/// against requested, DDS 1.4 §2.2.3), made on the discovery data, so that it is reported for
/// as long as the writer exists.
pub fn qos_mismatches(context: &Context, inputs: &[(&'static str, String)]) -> Vec<QosMismatch> {
    use ros2_client::ros2::QosPolicies;
    let writers = context.domain_participant().discovered_writers();
    let mut out = Vec::new();
    for (topic, dds_name) in inputs {
        let (topic, dds_name) = (*topic, dds_name.as_str());
        let requested_profile = input_qos(topic);
        let requested = QosPolicies::from(&requested_profile);
        for w in writers
            .iter()
            .filter(|w| w.publication_topic_data.topic_name == dds_name)
        {
            let offered = w.publication_topic_data.qos();
            if let Some(policy) = offered.compliance_failure_wrt(&requested) {
                out.push(QosMismatch {
                    topic,
                    writer: format!("{:?}", w.writer_proxy.remote_writer_guid),
                    policy: format!("{policy:?}").to_uppercase(),
                    offered: describe(&QosProfile::from(&offered)),
                    requested: describe(&requested_profile),
                });
            }
        }
    }
    out
}

/// Publishes the `new_parameters` ParameterEvent of every declared parameter on
/// `/parameter_events`, as rclcpp does when a node declares its parameters at start (ros2-client
/// announces changes only). The writer is reliable and transient-local with depth 1, the topic's
/// QoS in ros2-client, so that a transient-local reader that joins later still gets it (a
/// volatile reader, like rclcpp's default, only when it was there at start); it must live as
/// long as the node.
fn announce_parameters(
    node: &mut Node,
    names: &Names,
) -> Result<Publisher<ros2_client::parameters::raw::ParameterEvent>, NodeError> {
    use ros2_client::parameters::raw;
    let qos = qos()
        .durability(ros2_client::qos::Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 });
    let topic = node
        .create_topic(
            &names.resolve("/parameter_events")?,
            ros2_client::MessageTypeName::new("rcl_interfaces", "ParameterEvent"),
            &qos,
        )
        .map_err(dds)?;
    let writer = node
        .create_publisher::<raw::ParameterEvent>(&topic, Some(qos))
        .map_err(dds)?;
    let mut names = node.list_parameters();
    names.sort();
    let new_parameters = names
        .into_iter()
        .filter_map(|name| {
            let value = node.get_parameter(&name)?;
            Some(raw::Parameter::from(ros2_client::Parameter { name, value }))
        })
        .collect();
    writer
        .publish(raw::ParameterEvent {
            stamp: ros2_client::builtin_interfaces::Time::now(),
            node: node.fully_qualified_name(),
            new_parameters,
            changed_parameters: Vec::new(),
            deleted_parameters: Vec::new(),
        })
        .map_err(dds)?;
    Ok(writer)
}

/// Loads (or computes) the FE tables of `cfg`.
pub fn tables(cfg: &GearboxConfig, dir: &std::path::Path) -> Result<Tables, NodeError> {
    let set = GearSet::new(cfg).map_err(|e| NodeError::Geometry(e.to_string()))?;
    cache::load_or_compute(cfg, &set, dir)
        .map(|(t, _)| t)
        .map_err(|e| NodeError::Fe(e.to_string()))
}

/// Applies the params files and `-p` values of `opts` to `params` as rcl and rclcpp merge
/// them; returns the `use_sim_time` given, if any. rcl files every value under its node-name
/// key (a file's section keys; `NODE` of `-p NODE:NAME:=VALUE`, `/**` without one), the keys in
/// the order they first appear on the command line, a later value of a name under the same key
/// replacing the earlier one in place; rclcpp then takes the keys that select the node
/// ([`crate::twin::params::node_key_matches`]) in that order, a later key's value over an
/// earlier one's. So `--params-file F -p publish_rate:=50` still takes F's `gearbox_twin:`
/// value when F also has a `/**` section (the `-p` value replaces `/**`'s, which comes first).
/// Each file must have a section for the node.
pub fn apply_params(params: &mut ParamSet, opts: &RunOptions) -> Result<Option<bool>, NodeError> {
    use crate::twin::params::{fully_qualified, node_key_matches, read_params_file};
    let fqn = fully_qualified(&opts.namespace, &opts.node_name);
    // Key, then (name, value, where it was given).
    type Entry = (String, serde_yaml_ng::Value, String);
    let mut merged: Vec<(String, Vec<Entry>)> = Vec::new();
    let mut put = |key: &str, name: &str, value: &serde_yaml_ng::Value, from: String| {
        let i = match merged.iter().position(|(k, _)| k == key) {
            Some(i) => i,
            None => {
                merged.push((key.to_string(), Vec::new()));
                merged.len() - 1
            }
        };
        let entries = &mut merged[i].1;
        match entries.iter_mut().find(|(n, _, _)| n == name) {
            Some(e) => (e.1, e.2) = (value.clone(), from),
            None => entries.push((name.to_string(), value.clone(), from)),
        }
    };
    for source in &opts.params {
        match source {
            args::ParamSource::File(path) => {
                let sections = read_params_file(path, &opts.node_name, &opts.namespace)
                    .map_err(|e| NodeError::Params(e.to_string()))?;
                for (key, values) in &sections {
                    for (name, value) in values {
                        put(key, name, value, format!("params file {}", path.display()));
                    }
                }
            }
            args::ParamSource::Value { node, name, value } => {
                let shown = match node {
                    Some(n) => format!("-p {n}:{name}:=..."),
                    None => format!("-p {name}:=..."),
                };
                put(node.as_deref().unwrap_or("/**"), name, value, shown)
            }
        }
    }
    let mut use_sim_time = None;
    for (key, values) in &merged {
        let ours = node_key_matches(key, &fqn)
            .map_err(|e| NodeError::Params(format!("-p {key}:...: {e}")))?;
        if !ours {
            continue;
        }
        for (name, value, from) in values {
            let (_, sim) = params
                .apply_values(value, &[name])
                .map_err(|e| NodeError::Params(format!("{from}: {e}")))?;
            use_sim_time = sim.or(use_sim_time);
        }
    }
    Ok(use_sim_time)
}

/// Runs the node until the runtime's stop flag is set (SIGINT / SIGTERM); the spinner and
/// the parameter services run on `runtime`.
pub fn run(opts: RunOptions, runtime: &runtime::Runtime) -> Result<(), NodeError> {
    let stop = runtime.stop();
    let domain = domain_id()?;
    let set = GearSet::new(&opts.config).map_err(|e| NodeError::Geometry(e.to_string()))?;
    let mut params = ParamSet::new(
        &opts.config,
        set.planets.len(),
        set.sun.teeth,
        set.ring.teeth,
    );
    let use_sim_time = apply_params(&mut params, &opts)?;
    let names = Names {
        node: opts.node_name.clone(),
        namespace: opts.namespace.clone(),
        ros_args: opts.ros_args.clone(),
    };
    let tables = Arc::new(tables(&opts.config, &opts.cache_dir)?);
    // Created before DDS starts, so that a bad directory fails the command at once.
    let recording = match &opts.record {
        Some(dir) => recording::Recording::on(
            TwinRecorder::create_with(
                dir,
                &opts.namespace,
                RecordSet {
                    status: true,
                    diagnostics: true,
                },
                opts.record_options,
            )
            .map_err(|e| NodeError::Record(e.to_string()))?,
        )
        .map_err(|e| NodeError::Record(format!("the recorder thread: {e}")))?,
        None => recording::Recording::off(),
    };
    // Also before DDS starts: an address in use fails the command at once.
    let foxglove = match opts.foxglove {
        Some(addr) => {
            let fqn = crate::twin::params::fully_qualified(&opts.namespace, &opts.node_name);
            let view = live_view::LiveView::start(addr, &names, params.identify.enabled, &fqn)?;
            if !addr.ip().is_loopback() {
                eprintln!(
                    "warning: --foxglove {addr}: not a loopback address; the live view has no \
                     authentication and anyone who reaches {} sees the twin's topics",
                    view.url()
                );
            }
            Some(view)
        }
        None => None,
    };

    let shared = Arc::new(Mutex::new(params.clone()));
    let (change_tx, change_rx) = mpsc::channel::<ParamChange>();
    let mut options = NodeOptions::new()
        .enable_rosout(true)
        // Served by `params` (ros2-client's own know no descriptors).
        .start_parameter_services(false);
    for (name, value) in params.values() {
        options = options.declare_parameter(name, to_ros(&value));
    }
    let check = Arc::clone(&shared);
    options = options.parameter_validator(Box::new(move |name, value| {
        let Some(v) = ours(name, value)? else {
            return Ok(());
        };
        let p = check
            .lock()
            .map_err(|_| "parameter store poisoned".to_string())?;
        p.check(name, &v).map(|_| ()).map_err(|e| e.to_string())
    }));
    let apply = Arc::clone(&shared);
    let change_tx = Mutex::new(change_tx);
    options = options.parameter_set_action(Box::new(move |name, value| {
        let Some(v) = ours(name, value)? else {
            return Ok(());
        };
        let mut p = apply
            .lock()
            .map_err(|_| "parameter store poisoned".to_string())?;
        let change = p.apply(name, &v).map_err(|e| e.to_string())?;
        if let Ok(tx) = change_tx.lock() {
            let _ = tx.send(change);
        }
        Ok(())
    }));

    for w in discovery::warnings() {
        eprintln!("warning: {w}");
    }
    let context = discovery::context(domain)?;
    let node_name = NodeName::new(&opts.namespace, &opts.node_name).map_err(|e| {
        NodeError::Name(
            format!("{}/{}", opts.namespace, opts.node_name),
            format!("{e:?}"),
        )
    })?;
    let mut node = context.new_node(node_name, options).map_err(dds)?;
    if let Some(sim) = use_sim_time {
        node.set_parameter(use_sim_time::NAME, ParameterValue::Boolean(sim))
            .map_err(NodeError::Params)?;
    }
    let outputs = Outputs {
        bearing_loads: publisher(&mut node, &names, "bearing_loads")?,
        critical_stress: publisher(&mut node, &names, "critical_stress")?,
        waveform: publisher(&mut node, &names, "bearing_load_waveform")?,
        residuals: publisher(&mut node, &names, "residuals")?,
        status: publisher(&mut node, &names, "status")?,
        diagnostics: publisher(&mut node, &names, "/diagnostics")?,
    };
    let mut types: Vec<(&'static str, &'static msgs::MessageInfo)> = vec![
        ("manufacturing_errors", msgs::ManufacturingErrors::INFO),
        ("measured/bearing_loads", msgs::BearingLoads::INFO),
        (
            crate::twin::measured::LOAD_SAMPLES_TOPIC,
            msgs::MeasuredBearingLoads::INFO,
        ),
    ];
    let (operating_point, joint_states) = match params.inputs.source {
        InputSource::OperatingPoint => {
            types.insert(0, ("operating_point", msgs::OperatingPoint::INFO));
            (
                Some(input_reader(&mut node, &names, "operating_point")?),
                None,
            )
        }
        InputSource::JointStates => {
            let topic = crate::twin::input::JOINT_STATES;
            types.insert(0, (topic, msgs::sensor_msgs::JointState::INFO));
            (
                None,
                Some((
                    input_reader(&mut node, &names, topic)?,
                    params.inputs.joint_name.clone(),
                )),
            )
        }
    };
    let mut wrenches = Vec::new();
    if params.inputs.wrench_topics {
        for b in Bearing::all(set.planets.len()) {
            // One name per bearing for the life of the process (InputError names its topic).
            let topic: &'static str = Box::leak(b.wrench_topic().into_boxed_str());
            types.push((topic, msgs::geometry_msgs::WrenchStamped::INFO));
            wrenches.push((b, topic, input_reader(&mut node, &names, topic)?));
        }
    }
    let inputs = Inputs {
        operating_point,
        joint_states,
        errors: subscription(&mut node, &names, "manufacturing_errors")?,
        errors_gaps: input::SequenceGaps::default(),
        measured: input_reader(&mut node, &names, "measured/bearing_loads")?,
        load_samples: input_reader(&mut node, &names, crate::twin::measured::LOAD_SAMPLES_TOPIC)?,
        wrenches,
        types,
    };
    let input_dds: Vec<(&'static str, String)> = inputs
        .types
        .iter()
        .map(|(t, _)| (*t, names.dds(t)))
        .collect();
    let log = log::Logger::new(&node);
    let identify = if params.identify.enabled {
        Some(start_identify(&mut node, &names, &opts, &params, &tables)?)
    } else {
        None
    };
    if let Some(i) = &identify {
        for e in [&i.state.tolerance_error, &i.state.error]
            .into_iter()
            .flatten()
        {
            twin_log!(log, LogLevel::Error, "gearbox_twin: identify: {e}");
            eprintln!("gearbox_twin: identify: {e}");
        }
    }
    // Kept for the node's life: a transient-local writer serves its event to late joiners.
    let _parameter_events = announce_parameters(&mut node, &names)?;
    let twin_clock = clock::TwinClock::new(&mut node, &names.resolve("/clock")?)?;
    let services = params::ParameterServices::new(&context, &node)?;
    let spinning = runtime.spawn(node.spinner().map_err(dds)?.spin());
    // Shared from here on with the parameter services' task on the runtime.
    let node = Arc::new(node);

    // Also on stderr, for whoever started the node in a terminal.
    let started = format!(
        "gearbox_twin: {} ({} planets), dt {:e} s, {} Hz windows, domain {domain}{}",
        opts.config.name,
        set.planets.len(),
        params.model.time_step,
        params.settings.publish_rate,
        if opts.demo { ", demo profile" } else { "" }
    );
    twin_log!(log, LogLevel::Info, "{started}");
    eprintln!("{started}");
    if let Some(v) = &foxglove {
        let text = format!(
            "gearbox_twin: Foxglove live view on {} (Foxglove WebSocket protocol, subprotocol \
             foxglove.sdk.v1; open it in Foxglove: Open connection -> Foxglove WebSocket)",
            v.url()
        );
        twin_log!(log, LogLevel::Info, "{text}");
        eprintln!("{text}");
    }
    let nominal_speed = opts.config.operating_point.input_speed.si();
    let scheme = opts.config.solver.scheme;
    let needed = crate::twin::steps_needed(scheme);
    if let Some(n) =
        crate::twin::steps_per_third_mesh_harmonic(&set, nominal_speed, params.model.time_step)
        && n < needed
    {
        let measured = match scheme {
            crate::config::Scheme::Sdirk3 => {
                "SDIRK3 gets the planet means within 0.03%, their peaks within 4% and the sun \
                 force (mean to 4 kHz, third harmonic) within 3% at 5.8 steps (1e-4 s); fewer \
                 steps were not measured"
            }
            crate::config::Scheme::Sdirk2 => {
                "SDIRK2 needs 23 steps (2.5e-5 s) for the sun's third harmonic within 5%"
            }
            crate::config::Scheme::Hht => {
                "HHT-alpha gets planet means within 0.1% and peaks within 4.5% at 11.6 steps \
                 (5e-5 s) and peaks within 7% at 5.8 (1e-4 s), but the sun force's third \
                 harmonic needs 1e-5 s for 5% (33% low at 5e-5 s); solver.scheme: sdirk3 \
                 gets it at 1e-4 s"
            }
        };
        let text = format!(
            "gearbox_twin: at dt {:e} s the bearing loads may not be converged: {n:.1} steps per \
             period of the third mesh harmonic at the configured {:.0} rpm. On the OH-58 sweep \
             against 1e-6 s (docs/model.md): {measured}. Set solver.time_step to {:.1e} s or \
             less",
            params.model.time_step,
            nominal_speed * 30.0 / std::f64::consts::PI,
            // The step count scales as 1/dt.
            params.model.time_step * n / needed
        );
        twin_log!(log, LogLevel::Warn, "{text}");
        eprintln!("{text}");
    }
    let (services_stop, services_stopped) = futures::channel::oneshot::channel::<()>();
    let serving = runtime.spawn({
        let node = Arc::clone(&node);
        let shared = Arc::clone(&shared);
        async move {
            services
                .serve(&node, &shared, async {
                    let _ = services_stopped.await;
                })
                .await
        }
    });
    let result = std::thread::scope(|s| {
        let twin = std::thread::Builder::new()
            .name("twin".into())
            .spawn_scoped(s, || {
                twin_loop(TwinLoop {
                    node: &node,
                    context: &context,
                    cfg: &opts.config,
                    tables: &tables,
                    identify,
                    params: &shared,
                    changes: change_rx,
                    outputs,
                    inputs,
                    clock: twin_clock,
                    qos: Vec::new(),
                    input_dds,
                    name: node.fully_qualified_name(),
                    hardware_id: params.hardware_id.clone(),
                    last_residual: None,
                    demo: opts.demo,
                    recording,
                    foxglove,
                    stop,
                })
            });
        match twin {
            Ok(handle) => handle
                .join()
                .unwrap_or_else(|_| Err(NodeError::Dds("the twin thread panicked".into()))),
            Err(e) => Err(NodeError::Dds(e.to_string())),
        }
    });
    let _ = services_stop.send(());
    let _ = futures::executor::block_on(serving);
    twin_log!(log, LogLevel::Info, "gearbox_twin: shutting down");
    node.stop_spinner();
    let _ = futures::executor::block_on(spinning);
    result
}

/// The live estimator of the node (`identify.enabled`): its thread, its topic and what
/// `/diagnostics` says of it.
struct IdentifyLink {
    estimator: Option<crate::monitor::identify::live::LiveEstimator>,
    publisher: Publisher<msgs::EstimatedErrors>,
    state: diagnostics::IdentifyState,
}

/// Starts the live estimator: its settings from the `identify.*` parameters, its tolerance
/// file read (a bad one is reported on `/diagnostics` and the estimate runs without bands).
fn start_identify(
    node: &mut Node,
    names: &Names,
    opts: &RunOptions,
    params: &ParamSet,
    tables: &Arc<Tables>,
) -> Result<IdentifyLink, NodeError> {
    use crate::monitor::identify::live::{LiveEstimator, LiveSettings};
    let mut state = diagnostics::IdentifyState::default();
    let p = &params.identify;
    let tolerances = if p.tolerances.is_empty() {
        None
    } else {
        match crate::monitor::identify::tolerances::Tolerances::from_file(std::path::Path::new(
            &p.tolerances,
        )) {
            Ok(t) => Some(t),
            Err(e) => {
                state.tolerance_error = Some(e);
                None
            }
        }
    };
    let settings = LiveSettings {
        window: p.window,
        period: p.period,
        retune: p.retune_fraction,
        tolerances,
        initial: Some((
            opts.config.operating_point.input_speed.si(),
            opts.config.operating_point.input_torque.si(),
        )),
        ..LiveSettings::default()
    };
    let cfg = params.model.applied_to(&opts.config);
    let estimator = match LiveEstimator::spawn(cfg, Arc::clone(tables), settings, &params.frame_id)
    {
        Ok(e) => Some(e),
        Err(e) => {
            state.error = Some(format!("the live estimator could not start: {e}"));
            None
        }
    };
    Ok(IdentifyLink {
        estimator,
        publisher: publisher(node, names, "estimated_errors")?,
        state,
    })
}

struct TwinLoop<'a> {
    node: &'a Node,
    context: &'a Context,
    cfg: &'a GearboxConfig,
    tables: &'a Tables,
    /// The live estimator, when `identify.enabled`.
    identify: Option<IdentifyLink>,
    params: &'a Mutex<ParamSet>,
    changes: mpsc::Receiver<ParamChange>,
    outputs: Outputs,
    inputs: Inputs,
    clock: clock::TwinClock,
    /// Writers on the inputs whose QoS the readers cannot accept (last check).
    qos: Vec<QosMismatch>,
    /// The input topics with their DDS topic names (after remapping).
    input_dds: Vec<(&'static str, String)>,
    /// The node's fully qualified name, which names its /diagnostics statuses.
    name: String,
    /// The `hardware_id` parameter.
    hardware_id: String,
    /// The latest residual, for `<name>: residuals`.
    last_residual: Option<msgs::LoadResiduals>,
    demo: bool,
    recording: recording::Recording,
    /// `--foxglove`: the live view, offered every published message.
    foxglove: Option<live_view::LiveView>,
    stop: &'a AtomicBool,
}

fn undecodable(topic: &'static str, type_name: &str, e: impl std::fmt::Display) -> InputError {
    InputError {
        topic,
        field: "(whole message)".into(),
        value: format!("undecodable ({e})"),
        range: format!("a {type_name} message"),
    }
}

fn publish<T: serde::Serialize>(p: &Publisher<T>, m: T, failures: &mut u64) {
    if p.publish(m).is_err() {
        *failures += 1;
    }
}

/// Publishes `m` with the output publisher that `which` picks, after offering it to the
/// Foxglove live view (if any; that never waits), both at ROS time `now`.
fn emit<T: RosMessage>(
    l: &mut TwinLoop<'_>,
    which: fn(&Outputs) -> &Publisher<T>,
    m: T,
    now: i64,
    failures: &mut u64,
) {
    if let Some(v) = &mut l.foxglove {
        v.offer(now, &m);
    }
    publish(which(&l.outputs), m, failures);
}

/// Publishes `/diagnostics` for `status` (with the recording's state, the QoS check and the
/// latest residual) and records it.
fn publish_diagnostics(
    l: &mut TwinLoop<'_>,
    engine: &Engine,
    status: &msgs::TwinStatus,
    now: i64,
    failures: &mut u64,
) {
    publish_diagnostics_with(l, engine, status, now, failures, None);
}

/// [`publish_diagnostics`], with the rejections held by the rate limit (if any) as the
/// `<name>: inputs` status: a WARN naming the newest one's field and range, even when a valid
/// input has cleared it from the engine since.
fn publish_diagnostics_with(
    l: &mut TwinLoop<'_>,
    engine: &Engine,
    status: &msgs::TwinStatus,
    now: i64,
    failures: &mut u64,
    held: Option<&diagnostics::HeldRejections>,
) {
    let (name, hw) = (l.name.as_str(), l.hardware_id.as_str());
    let mut d = engine.diagnostics(status, name, hw);
    let engine_status = format!("{name}: engine");
    for s in d.status.iter_mut().filter(|s| s.name == engine_status) {
        s.values.push(msgs::diagnostic_msgs::KeyValue {
            key: "publications_dropped".into(),
            value: failures.to_string(),
        });
    }
    if let Some(held) = held {
        let inputs = format!("{name}: inputs");
        for s in d.status.iter_mut().filter(|s| s.name == inputs) {
            diagnostics::show_held(s, held);
        }
    }
    d.status.extend(l.recording.status(name, hw));
    d.status.push(diagnostics::qos_status(name, hw, &l.qos));
    d.status.push(diagnostics::residual_status(
        name,
        hw,
        l.last_residual.as_ref(),
    ));
    if let Some(i) = &l.identify {
        d.status
            .push(diagnostics::identify_status(name, hw, &i.state));
    }
    if let Some(v) = &mut l.foxglove {
        d.status.push(v.status(name, hw));
    }
    let logger = log::Logger::new(l.node);
    if l.recording.is_on() {
        let notice = l.recording.send(Record::Diagnostics(now, d.clone()));
        recording_notice(&logger, notice);
    }
    emit(l, |o| &o.diagnostics, d, now, failures);
}

/// Keeps `r` as the latest residual; when its alarm state changes, `/diagnostics` says so at
/// once (and rosout, on an alarm), not only at the next 1 Hz publication.
fn residual_breach(
    l: &mut TwinLoop<'_>,
    engine: &Engine,
    r: &msgs::LoadResiduals,
    now: i64,
    failures: &mut u64,
) {
    let was = l.last_residual.as_ref().is_some_and(|p| p.alarm);
    l.last_residual = Some(r.clone());
    if r.alarm != was {
        let s = diagnostics::residual_status(&l.name, &l.hardware_id, Some(r));
        if r.alarm {
            twin_log!(
                log::Logger::new(l.node),
                LogLevel::Warn,
                "{}: {}",
                s.name,
                s.message
            );
        }
        let status = engine.status(now);
        publish_diagnostics(l, engine, &status, now, failures);
    }
}

/// Hands `input` to the live estimator, if any, without waiting (a full queue drops it).
fn feed_identify(l: &mut TwinLoop<'_>, input: LiveInput) {
    if let Some(i) = &mut l.identify
        && let Some(e) = &mut i.estimator
    {
        e.feed(input);
        i.state.dropped_windows = e.dropped_windows();
        i.state.dropped_inputs = e.dropped_inputs();
    }
}

/// Takes the live estimator's reports (never waits): publishes each estimate on
/// `estimated_errors`; when the tolerance breach starts or ends, `/diagnostics` (and rosout,
/// on a breach) say so at once.
fn poll_identify(l: &mut TwinLoop<'_>, engine: &Engine, now: i64, failures: &mut u64) {
    let mut changed = false;
    let mut warn = None;
    {
        let Some(i) = &mut l.identify else { return };
        let Some(e) = &i.estimator else { return };
        while let Some(r) = e.try_report() {
            match r {
                LiveReport::Estimate(mut est) => {
                    est.message.dropped_windows = e.dropped_windows();
                    let was = i.state.breached();
                    if let Some(v) = &mut l.foxglove {
                        v.offer(now, &est.message);
                    }
                    if i.publisher.publish(est.message.clone()).is_err() {
                        *failures += 1;
                    }
                    if l.recording.is_on() {
                        let record = Record::EstimatedErrors(now, Box::new(est.message.clone()));
                        recording_notice(&log::Logger::new(l.node), l.recording.send(record));
                    }
                    i.state.published += 1;
                    i.state.error = None;
                    i.state.message = est.summary();
                    i.state.last = Some(est);
                    if i.state.breached() != was {
                        changed = true;
                    }
                }
                LiveReport::State { message, error } => {
                    if error {
                        i.state.error = Some(message.clone());
                        warn = Some(message.clone());
                    }
                    i.state.message = message;
                }
                LiveReport::Sensitivity {
                    speed,
                    torque,
                    runs,
                    seconds,
                } => {
                    i.state.sensitivity = Some((speed, torque, runs, seconds));
                    i.state.error = None;
                    i.state.message = format!(
                        "sensitivities ready at {:.1} rpm, {torque:.1} N·m ({runs} model runs in {seconds:.1} s); the first estimate follows a whole window of measured loads",
                        speed * 30.0 / std::f64::consts::PI
                    );
                }
            }
        }
    }
    let logger = log::Logger::new(l.node);
    if let Some(w) = warn {
        twin_log!(logger, LogLevel::Error, "gearbox_twin: identify: {w}");
    }
    if changed {
        let name = l.name.clone();
        if let Some(i) = &l.identify
            && i.state.breached()
        {
            let s = diagnostics::identify_status(&name, &l.hardware_id, &i.state);
            twin_log!(logger, LogLevel::Warn, "{}: {}", s.name, s.message);
        }
        let status = engine.status(now);
        publish_diagnostics(l, engine, &status, now, failures);
    }
}

/// The measured windows that load samples completed: each is recorded on
/// `measured/bearing_loads` (what the twin compared with, so that `replay` and `compare` meet
/// it again), handed to the live estimator as a measured window, and its residual published.
fn assembled_windows(
    l: &mut TwinLoop<'_>,
    engine: &Engine,
    windows: Vec<crate::twin::Assembled>,
    now: i64,
    failures: &mut u64,
) {
    for (m, r) in windows {
        record(l, || Record::Measured(now, Box::new(m.clone())));
        if l.identify.is_some() {
            feed_identify(l, LiveInput::Measured(Box::new(m)));
        }
        if let Some(r) = r {
            record(l, || Record::Residual(now, Box::new(r.clone())));
            residual_breach(l, engine, &r, now, failures);
            emit(l, |o| &o.residuals, r, now, failures);
        }
    }
}

/// Hands the message `message()` makes to the recorder thread, when recording (it is made
/// only then), without waiting ([`recording::Recording::send`]: a full queue drops it and
/// counts it). A failure is logged once (recording stops, the twin goes on).
fn record(l: &mut TwinLoop<'_>, message: impl FnOnce() -> Record) {
    if l.recording.is_on() {
        let notice = l.recording.send(message());
        recording_notice(&log::Logger::new(l.node), notice);
    }
}

/// Logs what [`recording::Recording::send`] returned: a failure (once), or the first
/// message dropped because the recorder's queue was full (once; /diagnostics keeps the count).
fn recording_notice(logger: &log::Logger, notice: Option<recording::Notice>) {
    match notice {
        Some(recording::Notice::Failed(e)) => recording_failed(logger, &e),
        Some(recording::Notice::Dropping(text)) => {
            twin_log!(logger, LogLevel::Warn, "gearbox_twin: {text}");
            eprintln!("gearbox_twin: warning: {text}");
        }
        None => {}
    }
}

/// A recording that stopped: on rosout and, for whoever started the node in a terminal, on
/// stderr (once; /diagnostics keeps saying it).
fn recording_failed(logger: &log::Logger, e: &str) {
    twin_log!(logger, LogLevel::Error, "gearbox_twin: {e}");
    eprintln!("gearbox_twin: error: {e}");
}

fn twin_loop(mut l: TwinLoop<'_>) -> Result<(), NodeError> {
    let p = l
        .params
        .lock()
        .map(|p| p.clone())
        .map_err(|_| NodeError::Params("poisoned".into()))?;
    let build = |now: i64, p: &ParamSet| -> Result<Engine, NodeError> {
        let cfg = p.model.applied_to(l.cfg);
        let mut e = Engine::new(&cfg, l.tables, p.settings, &p.frame_id, now)?;
        if p.errors != Default::default() {
            e.set_errors(&p.errors)
                .map_err(|e| NodeError::Params(e.to_string()))?;
        }
        Ok(e)
    };
    let mut engine = build(l.clock.now(l.node), &p)?;
    let logger = log::Logger::new(l.node);
    let mut failures = 0u64;
    let mut last_diag = Instant::now() - Duration::from_secs(10);
    let mut last_summary = Instant::now();
    let mut last_now = l.clock.now(l.node);
    let demo_start = Instant::now();
    let mut next_demo = Instant::now();
    let mut last_status: Option<msgs::TwinStatus> = None;
    let mut last_window: Option<Box<WindowOutputs>> = None;
    let mut mismatch_reported: Vec<(String, String)> = Vec::new();
    let interactive = std::io::IsTerminal::is_terminal(&std::io::stderr());
    // A rejection goes to /diagnostics (and rosout) at once, before a later valid message
    // of the same topic clears it from the inputs status, unless another was reported less
    // than a second ago: then it is counted and reported with the others of that second
    // (diagnostics::RejectionLimiter), so that no input rate floods the outputs.
    let mut limiter = diagnostics::RejectionLimiter::default();
    let report = |l: &mut TwinLoop<'_>,
                  limiter: &mut diagnostics::RejectionLimiter,
                  engine: &Engine,
                  now: i64,
                  failures: &mut u64| {
        let Some(e) = engine.last_rejection() else {
            return;
        };
        if limiter.rejected(e, Instant::now()) == diagnostics::RejectionReport::Now {
            twin_log!(logger, LogLevel::Warn, "{e}");
            let status = engine.status(now);
            publish_diagnostics(l, engine, &status, now, failures);
        }
    };
    while !l.stop.load(Ordering::SeqCst) {
        let now = l.clock.now(l.node);
        // The clock went back (use_sim_time switched on, or a bag restarted): start again.
        if now < last_now - 1_000_000_000 {
            let p = l
                .params
                .lock()
                .map(|p| p.clone())
                .map_err(|_| NodeError::Params("poisoned".into()))?;
            engine = build(now, &p)?;
            twin_log!(
                logger,
                LogLevel::Warn,
                "gearbox_twin: the clock went back by {:.3} s; the twin restarts",
                (last_now - now) as f64 * 1e-9
            );
        }
        last_now = now;
        // Parameter changes.
        let mut rebuild_errors = false;
        while let Ok(change) = l.changes.try_recv() {
            let p = l
                .params
                .lock()
                .map(|p| p.clone())
                .map_err(|_| NodeError::Params("poisoned".into()))?;
            match change {
                ParamChange::Settings => engine.set_settings(p.settings),
                ParamChange::Model => {
                    engine.set_model_settings(p.model);
                    let cfg = Box::new(p.model.applied_to(l.cfg));
                    feed_identify(&mut l, LiveInput::Config(cfg));
                }
                ParamChange::Errors => rebuild_errors = true,
                ParamChange::Diagnostics => l.hardware_id = p.hardware_id.clone(),
                ParamChange::Startup => {}
            }
        }
        if rebuild_errors {
            let p = l
                .params
                .lock()
                .map(|p| p.errors.clone())
                .map_err(|_| NodeError::Params("poisoned".into()))?;
            let _ = engine.set_errors(&p);
        }
        // Inputs, recorded as received (a rejected one too: a replay meets it again). Under
        // use_sim_time the clock starts with the first /clock (ROS time 0 before it): until
        // then inputs wait in their queues, so that each is taken on the time line it is
        // stamped on.
        let clock_started = now > 0;
        if clock_started {
            // At most MAX_TAKES_PER_POLL per topic between two steps of the model, so
            // that no input rate starves it (the readers' keep-last depth drops the excess).
            for _ in 0..input::MAX_TAKES_PER_POLL {
                let Some(reader) = l.inputs.operating_point.as_mut() else {
                    break;
                };
                match reader.take(l.context) {
                    Ok(Some((m, _))) => {
                        record(&mut l, || Record::OperatingPoint(now, m.clone()));
                        if engine.push_operating_point(&m, now).is_err() {
                            report(&mut l, &mut limiter, &engine, now, &mut failures);
                        } else {
                            feed_identify(&mut l, LiveInput::operating_point(&m, now));
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        engine.reject(undecodable(
                            "operating_point",
                            msgs::OperatingPoint::INFO.ros_name,
                            e,
                        ));
                        report(&mut l, &mut limiter, &engine, now, &mut failures);
                    }
                }
            }
            // The JointState input (input_source: joint_states): the same operating point,
            // recorded on operating_point as the twin took it (the JointState as received too).
            for _ in 0..input::MAX_TAKES_PER_POLL {
                let Some((reader, joint)) = l.inputs.joint_states.as_mut() else {
                    break;
                };
                match reader.take(l.context) {
                    Ok(Some((m, _))) => {
                        let pushed = engine.push_joint_state(&m, joint, now);
                        record(&mut l, || Record::JointState(now, Box::new(m.clone())));
                        match pushed {
                            Ok(op) => {
                                record(&mut l, || Record::OperatingPoint(now, op.clone()));
                                feed_identify(&mut l, LiveInput::operating_point(&op, now));
                            }
                            Err(_) => report(&mut l, &mut limiter, &engine, now, &mut failures),
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        engine.reject(undecodable(
                            crate::twin::input::JOINT_STATES,
                            msgs::sensor_msgs::JointState::INFO.ros_name,
                            e,
                        ));
                        report(&mut l, &mut limiter, &engine, now, &mut failures);
                    }
                }
            }
            // At most MAX_TAKES_PER_POLL per topic between two steps of the model, so
            // that no input rate starves it (the readers' keep-last depth drops the excess).
            for _ in 0..input::MAX_TAKES_PER_POLL {
                match l.inputs.errors.take() {
                    Ok(Some((m, info))) => {
                        l.inputs.errors_gaps.note(&info);
                        record(&mut l, || Record::Errors(now, Box::new(m.clone())));
                        if engine.push_errors(&m).is_err() {
                            report(&mut l, &mut limiter, &engine, now, &mut failures);
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        engine.reject(undecodable(
                            "manufacturing_errors",
                            msgs::ManufacturingErrors::INFO.ros_name,
                            e,
                        ));
                        report(&mut l, &mut limiter, &engine, now, &mut failures);
                    }
                }
            }
            // At most MAX_TAKES_PER_POLL per topic between two steps of the model, so
            // that no input rate starves it (the readers' keep-last depth drops the excess).
            for _ in 0..input::MAX_TAKES_PER_POLL {
                match l.inputs.measured.take(l.context) {
                    Ok(Some((m, _))) => {
                        record(&mut l, || Record::Measured(now, Box::new(m.clone())));
                        let copy = l.identify.is_some().then(|| Box::new(m.clone()));
                        let pushed = engine.push_measured(m);
                        if let (Ok(_), Some(copy)) = (&pushed, copy) {
                            feed_identify(&mut l, LiveInput::Measured(copy));
                        }
                        match pushed {
                            Ok(Some(r)) => {
                                record(&mut l, || Record::Residual(now, Box::new(r.clone())));
                                residual_breach(&mut l, &engine, &r, now, &mut failures);
                                emit(&mut l, |o| &o.residuals, r, now, &mut failures);
                            }
                            Ok(None) => {}
                            Err(_) => report(&mut l, &mut limiter, &engine, now, &mut failures),
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        engine.reject(undecodable(
                            "measured/bearing_loads",
                            msgs::BearingLoads::INFO.ros_name,
                            e,
                        ));
                        report(&mut l, &mut limiter, &engine, now, &mut failures);
                    }
                }
            }
            // Load samples: WrenchStamped per bearing, MeasuredBearingLoads.
            for _ in 0..input::MAX_TAKES_PER_POLL {
                match l.inputs.load_samples.take(l.context) {
                    Ok(Some((m, _))) => {
                        record(&mut l, || Record::LoadSamples(now, Box::new(m.clone())));
                        match engine.push_load_samples(&m) {
                            Ok(w) => assembled_windows(&mut l, &engine, w, now, &mut failures),
                            Err(_) => report(&mut l, &mut limiter, &engine, now, &mut failures),
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        engine.reject(undecodable(
                            crate::twin::measured::LOAD_SAMPLES_TOPIC,
                            msgs::MeasuredBearingLoads::INFO.ros_name,
                            e,
                        ));
                        report(&mut l, &mut limiter, &engine, now, &mut failures);
                    }
                }
            }
            for k in 0..l.inputs.wrenches.len() {
                for _ in 0..input::MAX_TAKES_PER_POLL {
                    let (bearing, topic, reader) = &mut l.inputs.wrenches[k];
                    let (bearing, topic) = (*bearing, *topic);
                    match reader.take(l.context) {
                        Ok(Some((m, _))) => {
                            record(&mut l, || {
                                Record::Wrench(now, topic.to_string(), Box::new(m.clone()))
                            });
                            match engine.push_wrench(&m, bearing, topic) {
                                Ok(w) => assembled_windows(&mut l, &engine, w, now, &mut failures),
                                Err(_) => report(&mut l, &mut limiter, &engine, now, &mut failures),
                            }
                        }
                        Ok(None) => break,
                        Err(e) => {
                            engine.reject(undecodable(
                                topic,
                                msgs::geometry_msgs::WrenchStamped::INFO.ros_name,
                                e,
                            ));
                            report(&mut l, &mut limiter, &engine, now, &mut failures);
                        }
                    }
                }
            }
        }
        engine.set_lost_inputs(crate::twin::LostInputs {
            operating_points: l.inputs.operating_point.as_ref().map_or(0, |r| r.lost()),
            error_sets: l.inputs.errors_gaps.lost(),
            measured: l.inputs.measured.lost(),
            joint_states: l.inputs.joint_states.as_ref().map_or(0, |(r, _)| r.lost()),
            measured_samples: l.inputs.load_samples.lost()
                + l.inputs
                    .wrenches
                    .iter()
                    .map(|(_, _, r)| r.lost())
                    .sum::<u64>(),
        });
        if l.demo && clock_started && Instant::now() >= next_demo {
            let (w, m) = demo::operating_point(demo_start.elapsed().as_secs_f64());
            let op = msgs::OperatingPoint {
                header: msgs::std_msgs::Header {
                    stamp: msgs::builtin_interfaces::Time::from_nanos(now),
                    frame_id: String::new(),
                },
                input_speed: w,
                input_torque: m,
            };
            record(&mut l, || Record::OperatingPoint(now, op.clone()));
            if engine.push_operating_point(&op, now).is_ok() {
                feed_identify(&mut l, LiveInput::operating_point(&op, now));
            }
            next_demo += Duration::from_secs_f64(demo::PERIOD);
        }
        poll_identify(&mut l, &engine, now, &mut failures);
        if let Some(held) = limiter.due(Instant::now()) {
            twin_log!(logger, LogLevel::Warn, "{}", held.message());
            let status = engine.status(now);
            publish_diagnostics_with(&mut l, &engine, &status, now, &mut failures, Some(&held));
        }
        // Step.
        let sleep = match engine.advance(now) {
            Progress::Window(mut w) => {
                let measured = std::mem::take(&mut w.measured);
                let m = &w.messages;
                let f = &mut failures;
                emit(
                    &mut l,
                    |o| &o.bearing_loads,
                    m.bearing_loads.clone(),
                    now,
                    f,
                );
                emit(
                    &mut l,
                    |o| &o.critical_stress,
                    m.critical_stress.clone(),
                    now,
                    f,
                );
                emit(&mut l, |o| &o.waveform, m.waveform.clone(), now, f);
                emit(&mut l, |o| &o.status, w.status.clone(), now, f);
                for r in &w.residuals {
                    residual_breach(&mut l, &engine, r, now, f);
                    emit(&mut l, |o| &o.residuals, r.clone(), now, f);
                }
                last_status = Some(w.status.clone());
                // The window itself goes to the recorder thread; the demo's summary line
                // keeps a copy.
                if l.demo {
                    last_window = Some(w.clone());
                }
                record(&mut l, move || Record::Window(now, w));
                for m in measured {
                    if l.identify.is_some() {
                        feed_identify(&mut l, LiveInput::Measured(Box::new(m.clone())));
                    }
                    record(&mut l, move || Record::Measured(now, Box::new(m)));
                }
                None
            }
            Progress::Waiting { window_end } => Some(Duration::from_nanos(
                (window_end - now).clamp(0, 5_000_000) as u64,
            )),
            Progress::Idle => Some(Duration::from_millis(5)),
        };
        // Diagnostics at 1 Hz, and a check for publishers of another type on our inputs.
        if last_diag.elapsed() >= Duration::from_secs(1) {
            last_diag = Instant::now();
            for (topic, info) in l.inputs.types.clone() {
                let Some((_, dds_name)) = l.input_dds.iter().find(|(t, _)| *t == topic) else {
                    continue;
                };
                let dds_name = dds_name.clone();
                let expected = info.type_name().dds_msg_type();
                for t in l.context.discovered_topics() {
                    if t.name == dds_name
                        && t.type_name != expected
                        && !mismatch_reported.contains(&(t.name.clone(), t.type_name.clone()))
                    {
                        mismatch_reported.push((t.name.clone(), t.type_name.clone()));
                        let e = InputError {
                            topic,
                            field: "(message type)".into(),
                            value: t.type_name.clone(),
                            range: format!("{} ({expected})", info.ros_name),
                        };
                        engine.reject(e);
                        report(&mut l, &mut limiter, &engine, now, &mut failures);
                    }
                }
            }
            // Writers whose QoS the input readers refuse: reported while they exist, on
            // rosout once when they appear.
            let mismatches = qos_mismatches(l.context, &l.input_dds);
            for m in mismatches.iter().filter(|m| !l.qos.contains(m)) {
                twin_log!(
                    logger,
                    LogLevel::Warn,
                    "gearbox_twin: `{}`: writer {} offers incompatible QoS ({}): offered {}, \
                     requested {}; its samples never arrive",
                    m.topic,
                    m.writer,
                    m.policy,
                    m.offered,
                    m.requested
                );
            }
            l.qos = mismatches;
            let status = match (&last_status, engine.operating_point()) {
                (Some(s), _) if now - s.header.stamp.to_nanos() < 1_000_000_000 => s.clone(),
                _ => engine.status(now),
            };
            publish_diagnostics(&mut l, &engine, &status, now, &mut failures);
        }
        if l.demo
            && last_summary.elapsed() >= Duration::from_millis(if interactive { 250 } else { 1000 })
        {
            last_summary = Instant::now();
            if let Some(w) = &last_window {
                let line = summary_line(
                    w,
                    engine.operating_point().map(|s| (s.speed, s.torque)),
                    engine.epoch(),
                );
                if interactive {
                    eprint!("\r\x1b[K{line}");
                } else {
                    eprintln!("{line}");
                }
            }
        }
        if let Some(d) = sleep {
            std::thread::sleep(d.max(Duration::from_micros(200)));
        }
    }
    if l.demo && interactive {
        eprintln!();
    }
    if let Some(mut v) = l.foxglove.take() {
        v.shutdown();
    }
    if l.recording.is_on() {
        let dir = format!("recording to {}", l.recording.dir());
        let dropped = l.recording.dropped();
        match l.recording.finish() {
            Ok(None) if dropped > 0 => twin_log!(
                logger,
                LogLevel::Warn,
                "gearbox_twin: {dir} finished; {dropped} messages were dropped (the recorder's \
                 queue was full)"
            ),
            Ok(None) => twin_log!(logger, LogLevel::Info, "gearbox_twin: {dir} finished"),
            Ok(Some(failure)) => recording_failed(&logger, &failure),
            Err(e) => {
                twin_log!(
                    logger,
                    LogLevel::Error,
                    "gearbox_twin: finishing the bag: {e}"
                );
                return Err(NodeError::Record(e.to_string()));
            }
        }
    }
    Ok(())
}

/// The live one-line summary of `run --demo`: model time, real-time factor, operating point,
/// bearing loads, load sharing and state.
pub fn summary_line(w: &WindowOutputs, op: Option<(f64, f64)>, epoch: i64) -> String {
    let b = &w.messages.bearing_loads;
    let s = &w.status;
    let state = match s.state {
        msgs::TwinStatus::STATE_RUNNING => "RUNNING",
        msgs::TwinStatus::STATE_STALE => "STALE",
        msgs::TwinStatus::STATE_CATCHING_UP => "CATCHING_UP",
        msgs::TwinStatus::STATE_SKIPPED_AHEAD => "SKIPPED_AHEAD",
        msgs::TwinStatus::STATE_STARTING => "STARTING",
        _ => "FAULT",
    };
    let (w_in, m_in) = op.unwrap_or((0.0, 0.0));
    let planets: Vec<String> = b
        .planets
        .iter()
        .map(|p| format!("{:.2}", p.mean_magnitude * 1e-3))
        .collect();
    let ls: Vec<String> = b.load_sharing.iter().map(|v| format!("{v:.4}")).collect();
    format!(
        "t {:8.3} s | RTF {:.2} | {:6.1} rpm {:6.1} N·m | sun {:.2} kN carrier {:.2} kN planets [{}] kN | LS [{}] | sun σmax {:.0} MPa | {state} (skipped {} steps)",
        (s.model_time.to_nanos() - epoch) as f64 * 1e-9,
        s.real_time_factor,
        w_in * 30.0 / std::f64::consts::PI,
        m_in,
        b.sun.mean_magnitude * 1e-3,
        b.carrier.mean_magnitude * 1e-3,
        planets.join(" "),
        ls.join(" "),
        w.messages.critical_stress.sun.max_tensile_stress * 1e-6,
        s.skipped_steps,
    )
}
