//! rosbag2's `metadata.yaml` (bag format version 9, as Jazzy and later write it for MCAP
//! storage): what `ros2 bag info`, `ros2 bag play` and rosbags read before opening the files.

use super::qos::QosProfile;
use serde::Serialize;
use std::path::Path;

/// The format version written; readers accept 1 to 9.
pub const VERSION: u32 = 9;

/// The ROS 2 distribution whose conventions the bags follow (`ros_distro`): Jazzy's bag format
/// and type hashes (RIHS01 in the channel metadata), the rosidl the message tests check
/// against.
pub const ROS_DISTRO: &str = "jazzy";

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Nanoseconds {
    pub nanoseconds: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SinceEpoch {
    pub nanoseconds_since_epoch: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TopicMetadata {
    pub name: String,
    /// `pkg/msg/Type`.
    #[serde(rename = "type")]
    pub type_name: String,
    pub serialization_format: String,
    pub offered_qos_profiles: Vec<QosProfile>,
    /// REP 2011 `RIHS01_…` hash; empty when unknown.
    pub type_description_hash: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TopicWithMessageCount {
    pub topic_metadata: TopicMetadata,
    pub message_count: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileInformation {
    pub path: String,
    pub starting_time: SinceEpoch,
    pub duration: Nanoseconds,
    pub message_count: u64,
}

/// `rosbag2_bagfile_information`, fields in rosbag2's order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BagMetadata {
    pub version: u32,
    pub storage_identifier: String,
    pub duration: Nanoseconds,
    pub starting_time: SinceEpoch,
    pub message_count: u64,
    pub topics_with_message_count: Vec<TopicWithMessageCount>,
    /// Empty: MCAP compresses its chunks itself (rosbag2's file/message compression is off).
    pub compression_format: String,
    pub compression_mode: String,
    pub relative_file_paths: Vec<String>,
    pub files: Vec<FileInformation>,
    pub custom_data: Option<std::collections::BTreeMap<String, String>>,
    pub ros_distro: String,
}

#[derive(Serialize)]
struct Document<'a> {
    rosbag2_bagfile_information: &'a BagMetadata,
}

impl BagMetadata {
    /// The metadata of a bag of `files` (in order) holding `topics`: the bag's start, duration
    /// and message count are the files'.
    pub fn of_files(
        topics: Vec<TopicWithMessageCount>,
        files: Vec<FileInformation>,
        custom_data: Option<std::collections::BTreeMap<String, String>>,
    ) -> Self {
        let spans = files.iter().filter(|f| f.message_count > 0).map(|f| {
            let start = f.starting_time.nanoseconds_since_epoch;
            (start, start + f.duration.nanoseconds)
        });
        let (start, end) = spans
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
            .unwrap_or((0, 0));
        BagMetadata {
            version: VERSION,
            storage_identifier: "mcap".to_string(),
            duration: Nanoseconds {
                nanoseconds: end - start,
            },
            starting_time: SinceEpoch {
                nanoseconds_since_epoch: start,
            },
            message_count: files.iter().map(|f| f.message_count).sum(),
            topics_with_message_count: topics,
            compression_format: String::new(),
            compression_mode: String::new(),
            relative_file_paths: files.iter().map(|f| f.path.clone()).collect(),
            files,
            custom_data,
            ros_distro: ROS_DISTRO.to_string(),
        }
    }

    /// The `metadata.yaml` text.
    pub fn to_yaml(&self) -> Result<String, String> {
        serde_yaml_ng::to_string(&Document {
            rosbag2_bagfile_information: self,
        })
        .map_err(|e| e.to_string())
    }

    /// The text of the MCAP metadata record `rosbag2` / `serialized_metadata` (rosbag2 stores
    /// the bag information there too, without the top-level key).
    pub fn to_inner_yaml(&self) -> Result<String, String> {
        serde_yaml_ng::to_string(self).map_err(|e| e.to_string())
    }
}

/// What a reader takes from a `metadata.yaml`, whoever wrote it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReadMetadata {
    pub version: u64,
    pub storage_identifier: String,
    pub relative_file_paths: Vec<String>,
    pub message_count: Option<u64>,
    pub ros_distro: String,
    /// (topic, type, serialization format, message count).
    pub topics: Vec<(String, String, String, u64)>,
}

/// Reads the metadata.yaml at `path` (the caller has checked it is a file inside the bag, see
/// [`super::file_in_bag`]); at most [`gearbox_core::files::MAX_YAML_FILE_BYTES`], nesting screened.
pub fn read_file(path: &Path) -> Result<ReadMetadata, String> {
    let text = gearbox_core::files::read_text(path, gearbox_core::files::MAX_YAML_FILE_BYTES)?;
    gearbox_core::files::check_yaml_nesting(&text)?;
    let doc: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&text).map_err(|e| format!("not YAML: {e}"))?;
    let info = doc
        .get("rosbag2_bagfile_information")
        .ok_or("no `rosbag2_bagfile_information` mapping")?;
    let version = info
        .get("version")
        .and_then(|v| v.as_u64())
        .ok_or("`version` is missing or not an integer")?;
    if !(1..=VERSION as u64).contains(&version) {
        return Err(format!(
            "format version {version} is not supported (1 to {VERSION})"
        ));
    }
    let storage_identifier = info
        .get("storage_identifier")
        .and_then(|v| v.as_str())
        .ok_or("`storage_identifier` is missing")?
        .to_string();
    let relative_file_paths = info
        .get("relative_file_paths")
        .and_then(|v| v.as_sequence())
        .ok_or("`relative_file_paths` is missing or not a list")?
        .iter()
        .map(|p| p.as_str().map(str::to_string))
        .collect::<Option<Vec<_>>>()
        .ok_or("`relative_file_paths` has an entry that is not a string")?;
    let mut topics = Vec::new();
    if let Some(list) = info
        .get("topics_with_message_count")
        .and_then(|v| v.as_sequence())
    {
        for (i, t) in list.iter().enumerate() {
            let meta = t
                .get("topic_metadata")
                .ok_or_else(|| format!("topics_with_message_count[{i}]: no topic_metadata"))?;
            let field = |k: &str| {
                meta.get(k)
                    .and_then(|v| v.as_str())
                    .map(str::to_string)
                    .ok_or_else(|| format!("topics_with_message_count[{i}]: no `{k}`"))
            };
            topics.push((
                field("name")?,
                field("type")?,
                field("serialization_format")?,
                t.get("message_count").and_then(|v| v.as_u64()).unwrap_or(0),
            ));
        }
    }
    Ok(ReadMetadata {
        version,
        storage_identifier,
        relative_file_paths,
        message_count: info.get("message_count").and_then(|v| v.as_u64()),
        ros_distro: info
            .get("ros_distro")
            .and_then(|v| v.as_str())
            .unwrap_or("")
            .to_string(),
        topics,
    })
}
