//! [`BagWriter`]: a rosbag2 bag directory of MCAP files (`<name>_0.mcap`, split into
//! `<name>_1.mcap`, … by size or duration as `ros2 bag record -b / -d` splits) and
//! `metadata.yaml`.
//!
//! The topics and messages are written here; opening, closing and splitting the files and
//! writing `metadata.yaml` are in `files`.

use super::error::BagError;
use super::metadata::{BagMetadata, FileInformation, TopicMetadata, TopicWithMessageCount};
use super::qos::{QosProfile, parse_qos, qos_yaml};
use gearbox_msgs::{MESSAGE_ENCODING, RosMessage, SCHEMA_ENCODING, to_cdr};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

mod files;

pub(crate) use files::write_metadata_yaml;
use files::{Tally, flush_chunk, open_mcap};

/// The MCAP header's `library`: this program and the MCAP library that wrote the file.
pub const LIBRARY: &str = concat!(
    "gearbox-twin/",
    env!("CARGO_PKG_VERSION"),
    "; mcap-rust/0.26"
);

/// The MCAP profile of ROS 2 bags.
pub const PROFILE: &str = "ros2";

/// How chunks are cut and files split. A chunk is written (compressed, indexed and handed to
/// the OS) when its uncompressed size reaches `chunk_size` or its messages span
/// `chunk_duration_ns` of log time, so a recorder killed with SIGKILL loses at most the open
/// chunk. When a chunk is cut and the file has reached `max_file_bytes` or its messages span
/// `max_file_duration_ns`, the file is finished (summary, index, footer) and the next one
/// opened: the MCAP writer keeps one index entry per chunk in memory until its file is
/// finished, so splitting is what bounds a long recording's memory, and each file stays a size
/// that readers (which hold a file's messages in memory) can open.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BagOptions {
    /// Uncompressed bytes per chunk (default 768 KiB, the C++ MCAP writer's and rosbag2's
    /// default: the writer keeps an index entry per chunk until the file is finished, so
    /// larger chunks keep a long recording's memory smaller; the recorder's 0.5 s flush still
    /// bounds what a SIGKILL loses).
    pub chunk_size: u64,
    /// Log-time span of a chunk in ns (default 1 s).
    pub chunk_duration_ns: u64,
    /// zstd level (0 = zstd's default, 3).
    pub compression_level: u32,
    /// Split when a file reaches this many bytes on disk (0: no limit; rosbag2's
    /// `max_bagfile_size`).
    pub max_file_bytes: u64,
    /// Split when a file's messages span this much log time [ns] (0: no limit; rosbag2's
    /// `max_bagfile_duration`).
    pub max_file_duration_ns: u64,
}

impl Default for BagOptions {
    fn default() -> Self {
        BagOptions {
            chunk_size: 768 * 1024,
            chunk_duration_ns: 1_000_000_000,
            compression_level: 0,
            max_file_bytes: 0,
            max_file_duration_ns: 0,
        }
    }
}

/// A topic of a [`BagWriter`] carrying messages of type `T`.
#[derive(Debug)]
pub struct Topic<T> {
    raw: RawTopic,
    _type: PhantomData<fn(&T)>,
}

impl<T> Clone for Topic<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Topic<T> {}

impl<T> Topic<T> {
    /// The untyped handle (for [`BagWriter::write_raw`]).
    pub fn raw(&self) -> RawTopic {
        self.raw
    }
}

/// A topic of a [`BagWriter`] written as raw CDR bytes (e.g. replayed from another bag).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawTopic {
    writer: u64,
    slot: usize,
    channel: u16,
}

/// Where a typed message's stamp is, for `publish_time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stamp {
    /// First field is a `std_msgs/Header` or `builtin_interfaces/Time`: CDR bytes 4..12.
    Leading,
    None,
}

#[derive(Debug, Clone)]
struct TopicState {
    name: String,
    type_name: String,
    qos: String,
    /// REP 2011 `RIHS01_…` when the type is ours (same schema text), else empty.
    hash: String,
    count: u64,
    /// What each file of a split bag declares again, under the same ids (the handles keep the
    /// channel id).
    schema_encoding: String,
    schema: Vec<u8>,
    schema_id: u16,
    channel_id: u16,
    channel_metadata: BTreeMap<String, String>,
}

static NEXT_WRITER: AtomicU64 = AtomicU64::new(1);

/// Writes a rosbag2 bag directory: `DIR/<dirname>_0.mcap`, `_1.mcap`, … when split (profile
/// `ros2`, `ros2msg` schemas, `cdr` messages, channel metadata `offered_qos_profiles`, zstd
/// chunks, summary and indexes) and, on [`finish`](Self::finish), `DIR/metadata.yaml`.
///
/// ```no_run
/// use gearbox_bag::{BagWriter, QosProfile};
/// use gearbox_msgs::OperatingPoint;
/// let mut bag = BagWriter::create("run1")?;
/// let op = bag.add_topic::<OperatingPoint>("/gearbox/operating_point", &QosProfile::default())?;
/// bag.write(&op, 1_700_000_000_000_000_000, &OperatingPoint::default())?;
/// bag.finish()?;
/// # Ok::<(), gearbox_bag::BagError>(())
/// ```
pub struct BagWriter {
    dir: PathBuf,
    stem: String,
    /// The open file: its path, its name in the directory, its tally.
    file: PathBuf,
    file_name: String,
    file_tally: Tally,
    /// The files finished before it (a split bag).
    finished_files: Vec<FileInformation>,
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    id: u64,
    options: BagOptions,
    topics: Vec<TopicState>,
    by_name: BTreeMap<String, usize>,
    chunk_bytes: u64,
    chunk_start: Option<u64>,
    bag_tally: Tally,
    /// `custom_data` of metadata.yaml: what made the bag (rosbag2's free-form key-value map).
    custom_data: BTreeMap<String, String>,
}

impl std::fmt::Debug for BagWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BagWriter")
            .field("file", &self.file)
            .field("count", &self.bag_tally.count)
            .finish_non_exhaustive()
    }
}

/// Checks a fully qualified ROS 2 topic name: `/` then `/`-separated tokens of `[A-Za-z0-9_]`
/// that do not start with a digit.
pub fn check_topic_name(name: &str) -> Result<(), &'static str> {
    let Some(rest) = name.strip_prefix('/') else {
        return Err("it must start with `/` (fully qualified)");
    };
    if rest.is_empty() {
        return Err("it has no name after `/`");
    }
    for token in rest.split('/') {
        if token.is_empty() {
            return Err("it has an empty token (`//` or a trailing `/`)");
        }
        if !token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err("tokens may only contain letters, digits and `_`");
        }
        if token.starts_with(|c: char| c.is_ascii_digit()) {
            return Err("a token may not start with a digit");
        }
    }
    Ok(())
}

impl BagWriter {
    /// Creates the bag directory `dir` (which must not exist or be empty) with default options.
    pub fn create(dir: impl AsRef<Path>) -> Result<Self, BagError> {
        Self::create_with(dir, BagOptions::default())
    }

    /// Creates the bag directory `dir` (which must not exist or be empty).
    pub fn create_with(dir: impl AsRef<Path>, options: BagOptions) -> Result<Self, BagError> {
        let dir = dir.as_ref().to_path_buf();
        let stem = dir
            .canonicalize()
            .ok()
            .or_else(|| std::path::absolute(&dir).ok())
            .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or_else(|| "bag".to_string());
        Self::create_named(&dir, &stem, options)
    }

    /// Creates `dir/<stem>_0.mcap` (`dir` must not exist or be empty).
    pub(crate) fn create_named(
        dir: &Path,
        stem: &str,
        options: BagOptions,
    ) -> Result<Self, BagError> {
        let io = |action, source| BagError::Io {
            path: dir.to_path_buf(),
            action,
            source,
        };
        match std::fs::read_dir(dir) {
            Ok(mut entries) => {
                if entries.next().is_some() {
                    return Err(BagError::Exists {
                        path: dir.to_path_buf(),
                    });
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                std::fs::create_dir_all(dir).map_err(|e| io("create the bag directory", e))?
            }
            Err(e) => return Err(io("read the bag directory", e)),
        }
        let file_name = format!("{stem}_0.mcap");
        let file = dir.join(&file_name);
        let mcap = open_mcap(&file, &options)?;
        Ok(BagWriter {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            file,
            file_name,
            file_tally: Tally::default(),
            finished_files: Vec::new(),
            mcap: Some(mcap),
            id: NEXT_WRITER.fetch_add(1, Ordering::Relaxed),
            options,
            topics: Vec::new(),
            by_name: BTreeMap::new(),
            chunk_bytes: 0,
            chunk_start: None,
            bag_tally: Tally::default(),
            custom_data: BTreeMap::new(),
        })
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The MCAP file being written.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Files of the bag so far, the open one included.
    pub fn file_count(&self) -> usize {
        self.finished_files.len() + 1
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.bag_tally.count
    }

    /// Adds topic `name` (fully qualified, e.g. `/gearbox/operating_point`) of type `T`, offered
    /// with `qos`.
    pub fn add_topic<T: RosMessage>(
        &mut self,
        name: &str,
        qos: &QosProfile,
    ) -> Result<Topic<T>, BagError> {
        let raw = self.add_raw_topic(
            name,
            T::INFO.ros_name,
            SCHEMA_ENCODING,
            T::INFO.schema.as_bytes(),
            &qos_yaml(std::slice::from_ref(qos)),
        )?;
        Ok(Topic {
            raw,
            _type: PhantomData,
        })
    }

    /// Adds a topic of CDR messages of any type: `type_name` (`pkg/msg/Type`), its schema
    /// (`schema_encoding` e.g. `ros2msg`, and text) and the `offered_qos_profiles` YAML text,
    /// as another bag stores them (see `TopicInfo`).
    pub fn add_raw_topic(
        &mut self,
        name: &str,
        type_name: &str,
        schema_encoding: &str,
        schema: &[u8],
        offered_qos_profiles: &str,
    ) -> Result<RawTopic, BagError> {
        check_topic_name(name).map_err(|why| BagError::TopicName {
            path: self.file.clone(),
            topic: name.to_string(),
            why,
        })?;
        if let Some(&slot) = self.by_name.get(name) {
            return Err(BagError::DuplicateTopic {
                path: self.file.clone(),
                topic: name.to_string(),
                existing: self.topics[slot].type_name.clone(),
            });
        }
        let file = self.file.clone();
        let mcap = self
            .mcap
            .as_mut()
            .ok_or_else(|| BagError::Finished { path: file.clone() })?;
        let err = |action, source| BagError::Mcap {
            path: file.clone(),
            action,
            topic: Some(name.to_string()),
            source,
        };
        let schema_id = mcap
            .add_schema(type_name, schema_encoding, schema)
            .map_err(|e| err("schema", e))?;
        let hash = type_hash(type_name, schema);
        let mut metadata = BTreeMap::from([(
            "offered_qos_profiles".to_string(),
            offered_qos_profiles.to_string(),
        )]);
        if !hash.is_empty() {
            // rosbag2 (Jazzy and later) stores the type hash in the channel metadata too.
            metadata.insert("topic_type_hash".to_string(), hash.clone());
        }
        let channel = mcap
            .add_channel(schema_id, name, MESSAGE_ENCODING, &metadata)
            .map_err(|e| err("channel", e))?;
        self.chunk_bytes += (schema.len() + offered_qos_profiles.len() + 64) as u64;
        let slot = self.topics.len();
        self.topics.push(TopicState {
            name: name.to_string(),
            type_name: type_name.to_string(),
            qos: offered_qos_profiles.to_string(),
            hash,
            count: 0,
            schema_encoding: schema_encoding.to_string(),
            schema: schema.to_vec(),
            schema_id,
            channel_id: channel,
            channel_metadata: metadata,
        });
        self.by_name.insert(name.to_string(), slot);
        Ok(RawTopic {
            writer: self.id,
            slot,
            channel,
        })
    }

    /// Writes `msg` on `topic`, received (logged) at `log_time_ns` (ns since the epoch); its
    /// publish time is its header stamp (first field `std_msgs/Header` or
    /// `builtin_interfaces/Time`), else `log_time_ns`.
    pub fn write<T: RosMessage>(
        &mut self,
        topic: &Topic<T>,
        log_time_ns: u64,
        msg: &T,
    ) -> Result<(), BagError> {
        let data = self.encode(topic, msg)?;
        let stamp = match leading_stamp::<T>() {
            Stamp::Leading => stamp_at_front(&data).unwrap_or(log_time_ns),
            Stamp::None => log_time_ns,
        };
        self.write_raw(&topic.raw, log_time_ns, stamp, &data)
    }

    /// Writes `msg` on `topic` with an explicit publish time.
    pub fn write_with_publish_time<T: RosMessage>(
        &mut self,
        topic: &Topic<T>,
        log_time_ns: u64,
        publish_time_ns: u64,
        msg: &T,
    ) -> Result<(), BagError> {
        let data = self.encode(topic, msg)?;
        self.write_raw(&topic.raw, log_time_ns, publish_time_ns, &data)
    }

    fn encode<T: RosMessage>(&self, topic: &Topic<T>, msg: &T) -> Result<Vec<u8>, BagError> {
        let state = self.state(&topic.raw)?;
        to_cdr(msg).map_err(|source| BagError::Encode {
            path: self.file.clone(),
            topic: state.name.clone(),
            index: state.count,
            source,
        })
    }

    fn state(&self, topic: &RawTopic) -> Result<&TopicState, BagError> {
        match self.topics.get(topic.slot) {
            Some(state) if topic.writer == self.id => Ok(state),
            _ => Err(BagError::ForeignHandle {
                path: self.file.clone(),
                topic: format!("#{}", topic.slot),
            }),
        }
    }

    /// Writes CDR bytes (with their encapsulation header) on `topic`.
    pub fn write_raw(
        &mut self,
        topic: &RawTopic,
        log_time_ns: u64,
        publish_time_ns: u64,
        cdr: &[u8],
    ) -> Result<(), BagError> {
        let sequence = self.state(topic)?.count as u32;
        // The hot path: no allocation unless it fails.
        let Some(mcap) = self.mcap.as_mut() else {
            return Err(BagError::Finished {
                path: self.file.clone(),
            });
        };
        let header = mcap::records::MessageHeader {
            channel_id: topic.channel,
            sequence,
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        mcap.write_to_known_channel(&header, cdr)
            .map_err(|source| BagError::Mcap {
                path: self.file.clone(),
                action: "message write",
                topic: Some(self.topics[topic.slot].name.clone()),
                source,
            })?;
        self.topics[topic.slot].count += 1;
        self.bag_tally.add(log_time_ns);
        self.file_tally.add(log_time_ns);
        // Opcode, length, channel, sequence, two times: 31 bytes before the data.
        self.chunk_bytes += 31 + cdr.len() as u64;
        let start = *self.chunk_start.get_or_insert(log_time_ns);
        if self.chunk_bytes >= self.options.chunk_size
            || log_time_ns.saturating_sub(start) >= self.options.chunk_duration_ns
        {
            self.flush()?;
        }
        Ok(())
    }

    /// Closes the open chunk (compressed, with its message index) and hands the file's bytes to
    /// the OS, so that a crash after it loses nothing written before; then splits the bag if
    /// the file has reached its size or duration ([`BagOptions`]). Cheap when no chunk is
    /// open; a recorder may call it on a timer.
    pub fn flush(&mut self) -> Result<(), BagError> {
        let Some(mcap) = self.mcap.as_mut() else {
            return Err(BagError::Finished {
                path: self.file.clone(),
            });
        };
        flush_chunk(mcap, &self.file)?;
        self.chunk_bytes = 0;
        self.chunk_start = None;
        if self.split_due()? {
            self.split()?;
        }
        Ok(())
    }

    /// Records `key: value` in the bag's `custom_data` (metadata.yaml), e.g. the command that
    /// made it; a later value of the same key replaces the earlier.
    pub fn set_custom_data(&mut self, key: &str, value: &str) {
        self.custom_data.insert(key.to_string(), value.to_string());
    }

    /// The bag's metadata as it stands.
    pub fn metadata(&self) -> BagMetadata {
        let mut files = self.finished_files.clone();
        files.push(self.file_tally.information(&self.file_name));
        let topics = self
            .topics
            .iter()
            .map(|t| TopicWithMessageCount {
                topic_metadata: TopicMetadata {
                    name: t.name.clone(),
                    type_name: t.type_name.clone(),
                    serialization_format: MESSAGE_ENCODING.to_string(),
                    offered_qos_profiles: parse_qos(&serde_yaml_ng::Value::String(t.qos.clone()))
                        .unwrap_or_default(),
                    type_description_hash: t.hash.clone(),
                },
                message_count: t.count,
            })
            .collect();
        BagMetadata::of_files(
            topics,
            files,
            (!self.custom_data.is_empty()).then(|| self.custom_data.clone()),
        )
    }

    /// Writes the last chunk, the summary and index, the `rosbag2` metadata record and
    /// `metadata.yaml`. Returns what was written.
    pub fn finish(mut self) -> Result<BagMetadata, BagError> {
        self.finish_in_place()
    }
}

/// REP 2011 `RIHS01_…` of `type_name` when it is one of ours with exactly our `schema` text,
/// else empty.
pub(crate) fn type_hash(type_name: &str, schema: &[u8]) -> String {
    gearbox_msgs::find(type_name)
        .filter(|info| info.schema.as_bytes() == schema)
        .map(super::rihs::type_hash)
        .unwrap_or_default()
}

impl Drop for BagWriter {
    /// A writer dropped without [`finish`](BagWriter::finish) (an error path, a panic elsewhere)
    /// still finishes the bag; failures are reported on stderr, never as a panic.
    fn drop(&mut self) {
        if self.mcap.is_some()
            && let Err(e) = self.finish_in_place()
        {
            eprintln!("warning: bag {} not finished: {e}", self.dir.display());
        }
    }
}

fn leading_stamp<T: RosMessage>() -> Stamp {
    match T::INFO.fields.first().map(|f| f.idl_type) {
        Some("std_msgs/msg/Header") | Some("builtin_interfaces/msg/Time") => Stamp::Leading,
        _ => Stamp::None,
    }
}

/// The stamp of a little-endian CDR message whose first field is a `Header` or a `Time`
/// (sec: int32 at body offset 0, nanosec: uint32 at 4), in ns since the epoch; `None` before
/// the epoch or if the bytes are too short.
pub(crate) fn stamp_at_front(cdr: &[u8]) -> Option<u64> {
    if cdr.get(..2)? != [0x00, 0x01] {
        return None;
    }
    let sec = i32::from_le_bytes(cdr.get(4..8)?.try_into().ok()?);
    let nanosec = u32::from_le_bytes(cdr.get(8..12)?.try_into().ok()?);
    u64::try_from(sec)
        .ok()
        .map(|s| s * 1_000_000_000 + nanosec as u64)
}
