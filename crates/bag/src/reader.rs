//! [`BagReader`]: the messages of a rosbag2 bag directory or a bare MCAP file, ours or another
//! writer's, finished or cut off by a crash.
//!
//! Files are read by streaming their records from the start (one chunk in memory at a time),
//! not through the summary, so a file without one (a recorder killed with SIGKILL) reads like
//! any other up to its cut, which is reported as a [`BagWarning::Truncated`] with the bytes
//! lost. The messages kept (of all topics, or of those chosen in [`ReadOptions`]) are held in
//! memory and yielded in log-time order.

use super::error::{BagError, BagWarning};
use super::inside::file_in_bag;
use super::metadata::{self, ReadMetadata};
use super::scan::{ChannelDef, ScannedMessage, scan_file};
use super::schema;
use gearbox_msgs::{
    self as msgs, MESSAGE_ENCODING, MessageInfo, RosMessage, SCHEMA_ENCODING, from_cdr,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How a topic's schema relates to the types generated from `msg/`.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[serde(tag = "state", content = "detail", rename_all = "snake_case")]
pub enum SchemaCheck {
    /// Our type, and the schema text is exactly ours.
    Ours,
    /// Our type name, printed differently (comments, defaults, names) but the same wire layout.
    Compatible,
    /// Our type name, but the bag stores no `ros2msg` schema to check.
    Unverified,
    /// Our type name with another layout: typed decoding refuses it.
    Differs(String),
    /// A type this build does not know (raw bytes only).
    Unknown,
}

/// A topic as a bag's channel describes it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicInfo {
    pub name: String,
    /// Schema name, `pkg/msg/Type`.
    pub type_name: String,
    /// `ros2msg` (or `ros2idl`, or empty without a schema).
    pub schema_encoding: String,
    pub schema: Vec<u8>,
    /// `cdr` for ROS 2 bags.
    pub message_encoding: String,
    /// The channel metadata `offered_qos_profiles` (YAML text), empty if absent.
    pub offered_qos_profiles: String,
    /// Our generated type of that name, if any.
    pub known: Option<&'static MessageInfo>,
    pub check: SchemaCheck,
}

impl TopicInfo {
    fn new(channel: &ChannelDef) -> Self {
        let known = msgs::find(&channel.type_name);
        let check = match known {
            None => SchemaCheck::Unknown,
            Some(_) if channel.schema_encoding != SCHEMA_ENCODING => SchemaCheck::Unverified,
            Some(info) => {
                let text = String::from_utf8_lossy(&channel.schema);
                if text == info.schema {
                    SchemaCheck::Ours
                } else {
                    match schema::compare(info.ros_name, info.schema, &text) {
                        Ok(()) => SchemaCheck::Compatible,
                        Err(d) => SchemaCheck::Differs(d),
                    }
                }
            }
        };
        TopicInfo {
            name: channel.topic.clone(),
            type_name: channel.type_name.clone(),
            schema_encoding: channel.schema_encoding.clone(),
            schema: channel.schema.clone(),
            message_encoding: channel.message_encoding.clone(),
            offered_qos_profiles: channel
                .metadata
                .get("offered_qos_profiles")
                .cloned()
                .unwrap_or_default(),
            known,
            check,
        }
    }

    /// Whether messages of this topic are `T` on the wire (name and layout).
    pub fn is<T: RosMessage>(&self) -> bool {
        same_type(&self.type_name, T::INFO)
            && !matches!(self.check, SchemaCheck::Differs(_) | SchemaCheck::Unknown)
            && self.message_encoding == MESSAGE_ENCODING
    }
}

fn same_type(name: &str, info: &MessageInfo) -> bool {
    msgs::find(name).is_some_and(|m| m.ros_name == info.ros_name)
}

/// One recorded message.
#[derive(Debug, Clone, PartialEq)]
pub struct BagMessage {
    pub topic: Arc<TopicInfo>,
    /// The file it is in.
    pub file: Arc<Path>,
    /// Its index among the messages of its file, in file order, from 0.
    pub index: u64,
    /// Receive (record) time, ns since the epoch.
    pub log_time: u64,
    /// Publish time (the message stamp for our recorder), ns since the epoch.
    pub publish_time: u64,
    pub sequence: u32,
    /// CDR with its 4-byte encapsulation header.
    pub data: Vec<u8>,
}

impl BagMessage {
    /// Decodes the message as `T`, after checking that its topic carries `T` (type name and
    /// wire layout). A foreign schema is an error for this message only.
    pub fn decode<T: RosMessage>(&self) -> Result<T, BagError> {
        let topic = &self.topic;
        if !same_type(&topic.type_name, T::INFO) {
            return Err(BagError::WrongType {
                path: self.file.to_path_buf(),
                topic: topic.name.clone(),
                index: self.index,
                found: topic.type_name.clone(),
                expected: T::INFO.ros_name,
            });
        }
        if let SchemaCheck::Differs(difference) = &topic.check {
            return Err(BagError::ForeignSchema {
                path: self.file.to_path_buf(),
                topic: topic.name.clone(),
                index: self.index,
                type_name: topic.type_name.clone(),
                difference: difference.clone(),
            });
        }
        if topic.message_encoding != MESSAGE_ENCODING {
            return Err(BagError::Encoding {
                path: self.file.to_path_buf(),
                topic: topic.name.clone(),
                index: self.index,
                encoding: topic.message_encoding.clone(),
            });
        }
        from_cdr::<T>(&self.data).map_err(|source| BagError::Decode {
            path: self.file.to_path_buf(),
            topic: topic.name.clone(),
            index: self.index,
            source,
        })
    }
}

/// What was found in one MCAP file.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct FileReport {
    pub path: PathBuf,
    pub size: u64,
    /// Messages in the file (all topics, also those not kept).
    pub messages: u64,
    /// The file ends with a summary, footer and magic: it was finished.
    pub finished: bool,
    /// Bytes after the last readable record (0 for a finished file).
    pub lost_bytes: u64,
    /// The `library` of its MCAP header.
    pub library: String,
    pub profile: String,
    /// First and last log time of its messages [ns since the epoch], if it has any.
    pub log_time_range: Option<(u64, u64)>,
}

/// Per topic: what it is and how many messages it has.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicEntry {
    pub info: Arc<TopicInfo>,
    /// Messages read (kept or not).
    pub count: u64,
}

/// Which messages to keep and how strict to be.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// Keep only these topics (all when `None`); the others are counted, not held.
    pub topics: Option<Vec<String>>,
    /// Skip chunks whose content is damaged (CRC, decompression) with a warning instead of
    /// failing: what `recover` does.
    pub skip_corrupt: bool,
}

/// A bag read into memory: files, topics, messages in log-time order and warnings.
#[derive(Debug, Clone)]
pub struct BagReader {
    path: PathBuf,
    metadata: Option<ReadMetadata>,
    files: Vec<FileReport>,
    topics: Vec<TopicEntry>,
    messages: Vec<BagMessage>,
    warnings: Vec<BagWarning>,
}

impl BagReader {
    /// Reads a bag directory (by its metadata.yaml, or its `.mcap` files without one) or a
    /// bare `.mcap` file.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, BagError> {
        Self::open_with(path, &ReadOptions::default())
    }

    /// [`open`](Self::open) with options.
    pub fn open_with(path: impl AsRef<Path>, options: &ReadOptions) -> Result<Self, BagError> {
        let path = path.as_ref().to_path_buf();
        let mut warnings = Vec::new();
        let (metadata, files) = bag_files(&path, &mut warnings)?;
        let mut reader = BagReader {
            path: path.clone(),
            metadata,
            files: Vec::new(),
            topics: Vec::new(),
            messages: Vec::new(),
            warnings,
        };
        let mut topic_ids: BTreeMap<(String, String, Vec<u8>, String), usize> = BTreeMap::new();
        for file in &files {
            let scan = scan_file(file, options.skip_corrupt)?;
            reader.warnings.extend(scan.warnings);
            let file_arc: Arc<Path> = Arc::from(file.as_path());
            // Channel id → topic entry (topics of the same name, type and schema are merged).
            let mut slot_of = BTreeMap::new();
            for (id, channel) in &scan.channels {
                let key = (
                    channel.topic.clone(),
                    channel.type_name.clone(),
                    channel.schema.clone(),
                    channel.message_encoding.clone(),
                );
                let slot = *topic_ids.entry(key).or_insert_with(|| {
                    let info = Arc::new(TopicInfo::new(channel));
                    if let SchemaCheck::Differs(what) = &info.check {
                        reader.warnings.push(BagWarning::ForeignSchema {
                            path: file.clone(),
                            topic: info.name.clone(),
                            type_name: info.type_name.clone(),
                            what: format!("the schema differs from ours: {what}"),
                        });
                    }
                    reader.topics.push(TopicEntry { info, count: 0 });
                    reader.topics.len() - 1
                });
                slot_of.insert(*id, slot);
            }
            let mut order = OrderCheck::default();
            for m in scan.messages {
                let Some(&slot) = slot_of.get(&m.channel) else {
                    continue;
                };
                let entry = &mut reader.topics[slot];
                entry.count += 1;
                order.check(file, &entry.info.name, &m);
                let keep = options
                    .topics
                    .as_ref()
                    .is_none_or(|t| t.iter().any(|n| *n == entry.info.name));
                if keep {
                    reader.messages.push(BagMessage {
                        topic: entry.info.clone(),
                        file: file_arc.clone(),
                        index: m.index,
                        log_time: m.log_time,
                        publish_time: m.publish_time,
                        sequence: m.sequence,
                        data: m.data,
                    });
                }
            }
            reader.warnings.extend(order.warnings());
            reader.files.push(scan.report);
        }
        // Stable: messages of equal log time keep their file order.
        reader.messages.sort_by_key(|m| m.log_time);
        let total: u64 = reader.files.iter().map(|f| f.messages).sum();
        if total == 0 {
            reader
                .warnings
                .push(BagWarning::Empty { path: path.clone() });
        }
        if let Some(meta) = &reader.metadata
            && let Some(expected) = meta.message_count
            && expected != total
        {
            reader.warnings.push(BagWarning::MetadataMismatch {
                path: path.join("metadata.yaml"),
                what: format!("it says {expected} messages, the files hold {total}"),
            });
        }
        Ok(reader)
    }

    /// The bag directory or file opened.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// metadata.yaml, if the bag has one.
    pub fn metadata(&self) -> Option<&ReadMetadata> {
        self.metadata.as_ref()
    }

    pub fn files(&self) -> &[FileReport] {
        &self.files
    }

    pub fn topics(&self) -> &[TopicEntry] {
        &self.topics
    }

    /// The topic called `name` (the first, if the bag has it with several types).
    pub fn topic(&self, name: &str) -> Option<&TopicEntry> {
        self.topics.iter().find(|t| t.info.name == name)
    }

    /// Kept messages in log-time order.
    pub fn messages(&self) -> &[BagMessage] {
        &self.messages
    }

    /// Takes the messages out.
    pub fn into_messages(self) -> Vec<BagMessage> {
        self.messages
    }

    pub fn warnings(&self) -> &[BagWarning] {
        &self.warnings
    }

    /// Messages in all files (kept or not).
    pub fn message_count(&self) -> u64 {
        self.files.iter().map(|f| f.messages).sum()
    }

    /// First and last log time of the kept messages (ns), if any.
    pub fn time_range(&self) -> Option<(u64, u64)> {
        Some((
            self.messages.first()?.log_time,
            self.messages.last()?.log_time,
        ))
    }

    /// Every message of `topic` decoded as `T`, in log-time order, with its log time.
    pub fn decode_topic<T: RosMessage>(&self, topic: &str) -> Result<Vec<(u64, T)>, BagError> {
        self.messages
            .iter()
            .filter(|m| m.topic.name == topic)
            .map(|m| Ok((m.log_time, m.decode::<T>()?)))
            .collect()
    }
}

/// The metadata and the MCAP files of a bag directory or a bare file.
fn bag_files(
    path: &Path,
    warnings: &mut Vec<BagWarning>,
) -> Result<(Option<ReadMetadata>, Vec<PathBuf>), BagError> {
    let meta = std::fs::metadata(path).map_err(|source| BagError::Io {
        path: path.to_path_buf(),
        action: "open the bag",
        source,
    })?;
    if !meta.is_dir() {
        return Ok((None, vec![path.to_path_buf()]));
    }
    let md = match file_in_bag(path, "metadata.yaml")? {
        None => None,
        Some(file) => Some(
            metadata::read_file(&file).map_err(|what| BagError::Metadata {
                path: file.clone(),
                what,
            })?,
        ),
    };
    if let Some(md) = md {
        if md.storage_identifier != "mcap" {
            return Err(BagError::Metadata {
                path: path.join("metadata.yaml"),
                what: format!(
                    "storage `{}` is not supported, only mcap",
                    md.storage_identifier
                ),
            });
        }
        let mut files = Vec::new();
        for rel in &md.relative_file_paths {
            // Format ≤ 3 wrote `bagname/file`; the file is in the directory either way. Both
            // names pass the inside-the-bag rule (no absolute path, no `..`, no symlink out).
            let direct = file_in_bag(path, rel)?;
            let by_name = match (&direct, Path::new(rel).file_name()) {
                (None, Some(n)) => file_in_bag(path, &n.to_string_lossy())?,
                _ => None,
            };
            match direct.or(by_name) {
                Some(p) => files.push(p),
                None => {
                    return Err(BagError::NoFiles {
                        path: path.to_path_buf(),
                        what: format!("metadata.yaml lists {rel}, which does not exist"),
                    });
                }
            }
        }
        if files.is_empty() {
            return Err(BagError::NoFiles {
                path: path.to_path_buf(),
                what: "metadata.yaml lists no file".to_string(),
            });
        }
        return Ok((Some(md), files));
    }
    let mut files: Vec<PathBuf> = Vec::new();
    let listing = std::fs::read_dir(path).map_err(|source| BagError::Io {
        path: path.to_path_buf(),
        action: "list the bag directory",
        source,
    })?;
    for entry in listing.filter_map(|e| e.ok()) {
        let name = entry.file_name().to_string_lossy().into_owned();
        if !name.ends_with(".mcap") || name.len() == ".mcap".len() {
            continue;
        }
        // A `.mcap` entry that is a symlink out of the bag (or a FIFO, a device) is refused.
        if let Some(p) = file_in_bag(path, &name)? {
            files.push(p);
        }
    }
    if files.is_empty() {
        return Err(BagError::NoFiles {
            path: path.to_path_buf(),
            what: "no metadata.yaml and no .mcap file: an empty bag".to_string(),
        });
    }
    // rosbag2 numbers split files `name_0.mcap`, `name_1.mcap`, …: order by that number.
    files.sort_by_key(|p| {
        let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned());
        let number = stem
            .as_deref()
            .and_then(|s| s.rsplit('_').next())
            .and_then(|n| n.parse::<u64>().ok());
        (number, p.clone())
    });
    warnings.push(BagWarning::NoMetadata {
        path: path.to_path_buf(),
    });
    Ok((None, files))
}

/// Backwards log times and stamps per topic: the first of each, and how many.
#[derive(Default)]
struct OrderCheck {
    last: BTreeMap<String, (u64, u64)>,
    log: BTreeMap<String, (u64, u64, u64, u64, PathBuf)>,
    stamp: BTreeMap<String, (u64, u64, u64, u64, PathBuf)>,
}

impl OrderCheck {
    fn check(&mut self, file: &Path, topic: &str, m: &ScannedMessage) {
        if let Some(&(log, stamp)) = self.last.get(topic) {
            if m.log_time < log {
                self.log
                    .entry(topic.to_string())
                    .or_insert((m.index, m.log_time, log, 0, file.to_path_buf()))
                    .3 += 1;
            }
            if m.publish_time < stamp {
                self.stamp
                    .entry(topic.to_string())
                    .or_insert((m.index, m.publish_time, stamp, 0, file.to_path_buf()))
                    .3 += 1;
            }
        }
        self.last
            .insert(topic.to_string(), (m.log_time, m.publish_time));
    }

    fn warnings(self) -> Vec<BagWarning> {
        let log = self
            .log
            .into_iter()
            .map(
                |(topic, (index, t, previous, count, path))| BagWarning::LogTimeBackwards {
                    path,
                    topic,
                    index,
                    log_time: t,
                    previous,
                    count,
                },
            );
        let stamp = self
            .stamp
            .into_iter()
            .map(
                |(topic, (index, t, previous, count, path))| BagWarning::StampBackwards {
                    path,
                    topic,
                    index,
                    publish_time: t,
                    previous,
                    count,
                },
            );
        log.chain(stamp).collect()
    }
}
