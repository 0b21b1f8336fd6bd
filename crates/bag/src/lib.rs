//! Recording and reading ROS 2 bags: MCAP inside rosbag2 bag directories (DESIGN.md §5).
//!
//! - [`BagWriter`] writes `DIR/<dirname>_0.mcap` (profile `ros2`, `ros2msg` schemas with their
//!   dependencies, `cdr` messages, channel metadata `offered_qos_profiles`, zstd chunks cut by
//!   size or log time and flushed to the OS when cut) and, on finish, the summary, the `rosbag2`
//!   metadata record and `DIR/metadata.yaml` (format 9), so that `ros2 bag`, Foxglove and
//!   rosbags read it. log_time is the receive/record time, publish_time the message stamp.
//! - [`BagReader`] reads a bag directory or a bare `.mcap` file, ours or another writer's, by
//!   streaming records (a file without summary reads up to its cut), and yields the messages in
//!   log-time order with typed decoding ([`BagMessage::decode`]) that refuses foreign schemas.
//! - [`recover`] rewrites a bag whose recorder died into a finished one; [`BagInfo`] is
//!   `gearbox-twin bag info`.
//!
//! ```no_run
//! use gearbox_bag::{BagReader, BagWriter, QosProfile};
//! use gearbox_msgs::OperatingPoint;
//! let mut bag = BagWriter::create("run1")?;
//! let topic = bag.add_topic::<OperatingPoint>("/gearbox/operating_point", &QosProfile::default())?;
//! bag.write(&topic, 1_700_000_000_000_000_000, &OperatingPoint::default())?;
//! bag.finish()?;
//! let bag = BagReader::open("run1")?;
//! let ops = bag.decode_topic::<OperatingPoint>("/gearbox/operating_point")?;
//! assert_eq!(ops.len(), 1);
//! # Ok::<(), gearbox_bag::BagError>(())
//! ```

mod error;
mod info;
mod inside;
pub mod metadata;
pub mod qos;
mod reader;
mod recover;
pub mod rihs;
mod scan;
pub mod schema;
mod writer;

pub use error::{BagError, BagWarning};
pub use info::{BagInfo, TopicSummary, stamp_text};
pub use inside::file_in_bag;
pub use qos::{QosProfile, qos_yaml};
pub use reader::{
    BagMessage, BagReader, FileReport, ReadOptions, SchemaCheck, TopicEntry, TopicInfo,
};
pub use recover::{RecoverReport, recover};
pub use writer::{BagOptions, BagWriter, LIBRARY, PROFILE, RawTopic, Topic, check_topic_name};
