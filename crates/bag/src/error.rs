//! What can go wrong writing or reading a bag, naming the file, the topic and the record.

use std::fmt;
use std::path::PathBuf;

/// A bag could not be written or read. Every variant names the file; those about one message
/// name its topic and its index among the file's messages (file order, from 0).
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    #[error("{path}: cannot {action}: {source}", path = .path.display())]
    Io {
        path: PathBuf,
        action: &'static str,
        source: std::io::Error,
    },
    #[error("{path}: MCAP {action} failed{topic}: {source}", path = .path.display(), topic = on_topic(.topic))]
    Mcap {
        path: PathBuf,
        action: &'static str,
        topic: Option<String>,
        source: mcap::McapError,
    },
    #[error("{path}: the bag directory exists and is not empty; choose a new one", path = .path.display())]
    Exists { path: PathBuf },
    #[error("{path}: topic name `{topic}` is not a valid ROS 2 topic name: {why}", path = .path.display())]
    TopicName {
        path: PathBuf,
        topic: String,
        why: &'static str,
    },
    #[error("{path}: topic {topic} was added already, with type {existing}", path = .path.display())]
    DuplicateTopic {
        path: PathBuf,
        topic: String,
        existing: String,
    },
    #[error("{path}: topic {topic}: this handle belongs to another BagWriter", path = .path.display())]
    ForeignHandle { path: PathBuf, topic: String },
    #[error("{path}: topic {topic}: cannot encode message #{index}: {source}", path = .path.display())]
    Encode {
        path: PathBuf,
        topic: String,
        index: u64,
        source: gearbox_msgs::CdrError,
    },
    #[error("{path}: the bag was finished already or a write failed before", path = .path.display())]
    Finished { path: PathBuf },
    #[error("{path}: not an MCAP file: {what}", path = .path.display())]
    NotMcap { path: PathBuf, what: String },
    #[error("{path}: record #{record} at byte {offset}: {what}", path = .path.display())]
    Corrupt {
        path: PathBuf,
        record: u64,
        offset: u64,
        what: String,
    },
    #[error("{path}: metadata.yaml: {what}", path = .path.display())]
    Metadata { path: PathBuf, what: String },
    /// metadata.yaml (or the directory listing) names a file that is not inside the bag
    /// directory: an absolute path, a `..`, or a symlink that leads out. Never opened.
    #[error("{path}: `{listed}` is not a file inside the bag directory ({why}); a bag's files must be named by a relative path with no `..` and must not be symlinks out of it", path = .path.display())]
    OutsideBag {
        path: PathBuf,
        listed: String,
        why: String,
    },
    #[error("{path}: no MCAP file to read: {what}", path = .path.display())]
    NoFiles { path: PathBuf, what: String },
    #[error("{path}: topic {topic}: message #{index} has type {found}, not {expected}", path = .path.display())]
    WrongType {
        path: PathBuf,
        topic: String,
        index: u64,
        found: String,
        expected: &'static str,
    },
    #[error("{path}: topic {topic}: message #{index}: the bag's schema of {type_name} is not ours ({difference}); not decoded", path = .path.display())]
    ForeignSchema {
        path: PathBuf,
        topic: String,
        index: u64,
        type_name: String,
        difference: String,
    },
    #[error("{path}: topic {topic}: message #{index} uses message encoding `{encoding}`, not cdr", path = .path.display())]
    Encoding {
        path: PathBuf,
        topic: String,
        index: u64,
        encoding: String,
    },
    #[error("{path}: topic {topic}: message #{index}: {source}", path = .path.display())]
    Decode {
        path: PathBuf,
        topic: String,
        index: u64,
        source: gearbox_msgs::CdrError,
    },
}

fn on_topic(topic: &Option<String>) -> String {
    topic
        .as_ref()
        .map(|t| format!(" on topic {t}"))
        .unwrap_or_default()
}

/// Something a reader noticed that does not stop it: the bag is read, but not all of it is
/// what a finished recording would be.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BagWarning {
    /// The file ends inside a record (a recorder killed mid-chunk): everything from `offset`
    /// on (`lost_bytes`) is unreadable; the messages before it are kept.
    Truncated {
        path: PathBuf,
        record: u64,
        offset: u64,
        lost_bytes: u64,
        what: String,
    },
    /// The data section is complete but the summary (index, statistics) is missing or cut.
    NoSummary { path: PathBuf },
    /// A chunk whose framing is intact but whose content is damaged was skipped (recovery).
    SkippedChunk {
        path: PathBuf,
        record: u64,
        offset: u64,
        bytes: u64,
        what: String,
    },
    /// The bag holds no message.
    Empty { path: PathBuf },
    /// The bag directory has no metadata.yaml; its `.mcap` files were read instead.
    NoMetadata { path: PathBuf },
    /// metadata.yaml disagrees with the files.
    MetadataMismatch { path: PathBuf, what: String },
    /// A message's log (record) time is earlier than the previous one on its topic; the
    /// reader yields messages sorted by log time.
    LogTimeBackwards {
        path: PathBuf,
        topic: String,
        index: u64,
        log_time: u64,
        previous: u64,
        /// How many messages of the topic in this file went backwards.
        count: u64,
    },
    /// A message's stamp (publish time) is earlier than the previous one on its topic.
    StampBackwards {
        path: PathBuf,
        topic: String,
        index: u64,
        publish_time: u64,
        previous: u64,
        /// How many messages of the topic in this file went backwards.
        count: u64,
    },
    /// A topic whose type we do not know, or whose schema differs from ours: it is read, but
    /// typed decoding of it fails.
    ForeignSchema {
        path: PathBuf,
        topic: String,
        type_name: String,
        what: String,
    },
}

impl fmt::Display for BagWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BagWarning::Truncated {
                path,
                record,
                offset,
                lost_bytes,
                what,
            } => write!(
                f,
                "{}: truncated at record #{record} (byte {offset}): {what}; the last {lost_bytes} bytes are lost, the messages before them are kept",
                path.display()
            ),
            BagWarning::NoSummary { path } => write!(
                f,
                "{}: no summary (the recorder did not finish); read by streaming, `gearbox-twin bag recover` rewrites it",
                path.display()
            ),
            BagWarning::SkippedChunk {
                path,
                record,
                offset,
                bytes,
                what,
            } => write!(
                f,
                "{}: record #{record} (byte {offset}, {bytes} bytes) skipped: {what}",
                path.display()
            ),
            BagWarning::Empty { path } => write!(f, "{}: the bag holds no message", path.display()),
            BagWarning::NoMetadata { path } => write!(
                f,
                "{}: no metadata.yaml; reading the .mcap files in the directory",
                path.display()
            ),
            BagWarning::MetadataMismatch { path, what } => {
                write!(
                    f,
                    "{}: metadata.yaml disagrees with the files: {what}",
                    path.display()
                )
            }
            BagWarning::LogTimeBackwards {
                path,
                topic,
                index,
                log_time,
                previous,
                count,
            } => write!(
                f,
                "{}: topic {topic}: message #{index} was logged at {log_time} ns, before the previous one ({previous} ns), {count} such in all; messages are yielded in log-time order",
                path.display()
            ),
            BagWarning::StampBackwards {
                path,
                topic,
                index,
                publish_time,
                previous,
                count,
            } => write!(
                f,
                "{}: topic {topic}: message #{index} is stamped {publish_time} ns, before the previous one ({previous} ns): stamps out of order ({count} such in all)",
                path.display()
            ),
            BagWarning::ForeignSchema {
                path,
                topic,
                type_name,
                what,
            } => write!(
                f,
                "{}: topic {topic} ({type_name}): {what}; typed decoding of it will fail",
                path.display()
            ),
        }
    }
}
