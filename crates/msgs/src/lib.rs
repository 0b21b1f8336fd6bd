//! The node's ROS 2 messages, generated from `msg/` (DESIGN.md §4): one source of truth.
//!
//! `build.rs` parses `msg/*.msg` (package `gearbox_twin_msgs`) and the vendored standard
//! messages in `msg/std/` and generates, per ROS package, a module of serde structs whose field
//! order and types follow the ROS IDL mapping, so their CDR encoding (rustdds, used by
//! ros2-client, or [`to_cdr`]) is the ROS 2 wire format. Each type implements [`RosMessage`],
//! whose [`MessageInfo`] carries the ROS name, the `.msg` text and the complete MCAP `ros2msg`
//! schema text; [`MESSAGES`] lists them all and [`visit_all`] runs generic code over every type.
//!
//! How the other stages use them:
//! - `ros`: `node.create_topic(&name, T::INFO.type_name(), &qos)` then
//!   `node.create_publisher::<T>(..)` / `create_subscription::<T>(..)`; ros2-client encodes with
//!   the same rustdds CDR serializer as [`to_cdr`]. Standard types are here too
//!   ([`diagnostic_msgs::DiagnosticArray`], [`rosgraph_msgs::Clock`], [`std_msgs::Header`]);
//!   [`builtin_interfaces::Time`] converts from nanoseconds, seconds and ros2-client's times.
//! - `record`: an MCAP schema `{name: T::INFO.ros_name, encoding: SCHEMA_ENCODING, data:
//!   T::INFO.schema}`, channels with `message_encoding` [`MESSAGE_ENCODING`], and message data
//!   `to_cdr(&msg)` (with its encapsulation header, as rosbag2 stores it); reading is
//!   [`from_cdr`], or [`find`] by the schema name of a foreign bag.
//! - tests: `T::sample(seed)` gives a deterministic value with every field set.
//!
//! ```
//! use gearbox_msgs::{OperatingPoint, RosMessage, from_cdr, to_cdr};
//! let op = OperatingPoint { input_speed: 169.6, input_torque: 1412.0, ..Default::default() };
//! let bytes = to_cdr(&op)?; // what DDS carries and MCAP stores (`cdr` encoding)
//! assert_eq!(from_cdr::<OperatingPoint>(&bytes)?, op);
//! assert_eq!(OperatingPoint::INFO.ros_name, "gearbox_twin_msgs/msg/OperatingPoint");
//! assert!(OperatingPoint::INFO.schema.contains("MSG: std_msgs/Header"));
//! # Ok::<(), gearbox_msgs::CdrError>(())
//! ```

pub use gearbox_msg_parse as parse;
mod time;

use ros2_client::dds::rustdds::serialization::{
    RepresentationIdentifier, deserialize_from_cdr_with_rep_id, to_writer_with_rep_id,
};
use serde::{Serialize, de::DeserializeOwned};

include!(concat!(env!("OUT_DIR"), "/msgs_generated.rs"));

pub use gearbox_twin_msgs::*;

/// The ROS package of the node's own messages.
pub const PACKAGE: &str = "gearbox_twin_msgs";

/// What is known about a generated message type, from its definition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MessageInfo {
    /// ROS package, e.g. `gearbox_twin_msgs`.
    pub package: &'static str,
    /// Type name, e.g. `OperatingPoint`.
    pub name: &'static str,
    /// `pkg/msg/Type`: the MCAP schema name and the type `ros2 topic info` shows.
    pub ros_name: &'static str,
    /// The `.msg` file it was generated from, relative to the crate root.
    pub source: &'static str,
    /// The `.msg` file's text, unchanged.
    pub definition: &'static str,
    /// The complete `ros2msg` schema text for MCAP, as rosbag2 writes it: the definition,
    /// then every dependency's definition once, each after a line of 80 `=` and `MSG: pkg/Type`.
    pub schema: &'static str,
    /// The message types its fields use directly, as `pkg/Type`, sorted.
    pub dependencies: &'static [&'static str],
    /// The fields in definition (and wire) order.
    pub fields: &'static [FieldInfo],
    /// The constants.
    pub constants: &'static [ConstantInfo],
}

impl MessageInfo {
    /// The DDS type name ros2-client announces (`pkg::msg::dds_::Type_`) comes from this.
    pub fn type_name(&self) -> ros2_client::MessageTypeName {
        ros2_client::MessageTypeName::new(self.package, self.name)
    }

    /// The field called `name`.
    pub fn field(&self, name: &str) -> Option<&'static FieldInfo> {
        self.fields.iter().find(|f| f.name == name)
    }
}

/// One field of a generated message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldInfo {
    /// Name, as in the `.msg` file and the Rust struct (without `r#`).
    pub name: &'static str,
    /// Type as written in the `.msg` file, e.g. `float64[]`, `std_msgs/Header`.
    pub msg_type: &'static str,
    /// Type as rosidl's IDL names it, e.g. `double[]`, `std_msgs/msg/Header`.
    pub idl_type: &'static str,
    /// Rust type, e.g. `Vec<f64>`, `std_msgs::Header`.
    pub rust_type: &'static str,
    /// The field's comment in the `.msg` file (meaning and SI unit).
    pub doc: &'static str,
}

/// One constant of a generated message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConstantInfo {
    pub name: &'static str,
    /// Type as rosidl's IDL names it, e.g. `uint8`, `octet`.
    pub idl_type: &'static str,
    /// Value as text (integers in decimal, `true` / `false`).
    pub value: &'static str,
    pub doc: &'static str,
}

/// A message type generated from a `.msg` definition.
pub trait RosMessage:
    Serialize + DeserializeOwned + Clone + PartialEq + Default + std::fmt::Debug + Send + Sync + 'static
{
    /// Names, texts and layout of the type.
    const INFO: &'static MessageInfo;

    /// A deterministic instance in which every field differs from its default and sequences
    /// have 1 to 3 elements: for tests of encoders, recorders and readers.
    fn sample(seed: u64) -> Self;
}

/// Generic code run for every generated message type (see [`visit_all`]).
pub trait MessageVisitor {
    fn visit<T: RosMessage>(&mut self);
}

/// The generated message whose ROS name is `ros_name` (`pkg/msg/Type` or `pkg/Type`).
pub fn find(ros_name: &str) -> Option<&'static MessageInfo> {
    MESSAGES.iter().copied().find(|m| {
        m.ros_name == ros_name
            || ros_name
                .split_once('/')
                .is_some_and(|(p, n)| p == m.package && n == m.name)
    })
}

/// MCAP schema encoding of [`MessageInfo::schema`] (ros2 profile).
pub const SCHEMA_ENCODING: &str = "ros2msg";

/// MCAP message encoding of [`to_cdr`]'s output (ros2 profile).
pub const MESSAGE_ENCODING: &str = "cdr";

/// The encapsulation header that precedes a little-endian CDR message in DDS and in MCAP
/// (`cdr` message encoding): representation CDR_LE, options 0.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A message that could not be encoded or decoded, naming its type.
#[derive(Debug, thiserror::Error)]
pub enum CdrError {
    #[error("cannot encode {type_name} as CDR: {message}")]
    Encode {
        type_name: &'static str,
        message: String,
    },
    #[error("cannot decode {type_name} from {len} bytes of CDR: {message}")]
    Decode {
        type_name: &'static str,
        len: usize,
        message: String,
    },
    #[error(
        "cannot decode {type_name}: encapsulation header {header:02x?} is not CDR_LE or CDR_BE (XCDR1)"
    )]
    Encapsulation {
        type_name: &'static str,
        header: Vec<u8>,
    },
    #[error(
        "cannot decode {type_name}: {extra} bytes left after the message (at most 3 bytes of padding are allowed); is it another type?"
    )]
    Trailing {
        type_name: &'static str,
        extra: usize,
    },
}

/// Encodes a message as ROS 2 does on the wire: the CDR_LE encapsulation header, then the
/// message in XCDR1 (classic CDR) little endian, with the serializer rustdds publishes with.
pub fn to_cdr<T: RosMessage>(msg: &T) -> Result<Vec<u8>, CdrError> {
    let mut out = Vec::with_capacity(64);
    out.extend_from_slice(&CDR_LE_HEADER);
    to_writer_with_rep_id(&mut out, msg, RepresentationIdentifier::CDR_LE).map_err(|e| {
        CdrError::Encode {
            type_name: T::INFO.ros_name,
            message: e.to_string(),
        }
    })?;
    Ok(out)
}

/// Decodes a message with its encapsulation header (little or big endian classic CDR), as DDS
/// delivers it and MCAP stores it. Up to 3 trailing bytes (alignment padding some
/// implementations add) are accepted; more means the bytes are not this type.
pub fn from_cdr<T: RosMessage>(bytes: &[u8]) -> Result<T, CdrError> {
    let type_name = T::INFO.ros_name;
    let (header, body) = bytes.split_at_checked(4).ok_or_else(|| CdrError::Decode {
        type_name,
        len: bytes.len(),
        message: "shorter than the 4-byte encapsulation header".to_string(),
    })?;
    let rep = match [header[0], header[1]] {
        [0x00, 0x01] => RepresentationIdentifier::CDR_LE,
        [0x00, 0x00] => RepresentationIdentifier::CDR_BE,
        _ => {
            return Err(CdrError::Encapsulation {
                type_name,
                header: header.to_vec(),
            });
        }
    };
    let (msg, used) =
        deserialize_from_cdr_with_rep_id::<T>(body, rep).map_err(|e| CdrError::Decode {
            type_name,
            len: bytes.len(),
            message: e.to_string(),
        })?;
    let extra = body.len().saturating_sub(used);
    if extra > 3 {
        return Err(CdrError::Trailing { type_name, extra });
    }
    Ok(msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_ros_conventions() {
        // ROS name (MCAP schema name, `ros2 topic info`) and the DDS type name that ros2-client
        // announces, which a ROS 2 node must see to match our topics.
        let info = <BearingLoads as RosMessage>::INFO;
        assert_eq!(info.ros_name, "gearbox_twin_msgs/msg/BearingLoads");
        assert_eq!(
            info.type_name().dds_msg_type(),
            "gearbox_twin_msgs::msg::dds_::BearingLoads_"
        );
        assert_eq!(
            find("diagnostic_msgs/DiagnosticArray").map(|m| m.ros_name),
            Some("diagnostic_msgs/msg/DiagnosticArray")
        );
        assert_eq!(find("gearbox_twin_msgs/msg/Nope"), None);
        assert_eq!(diagnostic_msgs::DiagnosticStatus::STALE, 3);
        assert_eq!(MeasuredBearingLoad::BEARING_PLANET, 2);
    }
}
