//! Parser of ROS 2 `.msg` interface definitions, and the rosbag2 `ros2msg` schema text.
//!
//! A crate of its own so that it serves twice: as the build dependency of `gearbox-msgs`, whose
//! `build.rs` generates the Rust types and schema text from `msg/`, and at run time as
//! `gearbox_msgs::parse`, where the bag reader reads foreign definitions. It uses only `std`
//! and `thiserror`.
//!
//! The accepted language is the ROS 2 `.msg` format as `rosidl_adapter` reads it: one field
//! (`TYPE name [default]`) or constant (`TYPE NAME=value`) per line, `#` comments, primitive
//! types, `string<=N`, `pkg/Type` or same-package `Type`, and `[]`, `[N]`, `[<=N]` arrays.
//! What this generator does not support (wide strings, array defaults, string escapes, fixed
//! arrays longer than 32, which serde cannot derive) is rejected with a message, never guessed.
//! Definitions must be ASCII: `rosidl_adapter` writes its `.idl` as ISO-8859-1.
//!
//! Here: the error and the definition types; the parser is in `parse`, the resolved set and
//! its schema text in `set`.

use std::collections::BTreeSet;
use std::fmt;

mod parse;
mod set;

pub use parse::{parse_msg, rust_field_name};
pub use set::MsgSet;

/// A malformed or inconsistent definition. Every variant names the file, and where it applies
/// the line and the field or constant.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MsgParseError {
    #[error("cannot read {file}: {message}")]
    Io { file: String, message: String },
    #[error("{file}: message name `{name}` is not valid: it must match [A-Z][A-Za-z0-9]*")]
    MessageName { file: String, name: String },
    #[error(
        "{file}: package name `{name}` is not valid: it must match [a-z][a-z0-9_]* without `__` or a trailing `_`"
    )]
    PackageName { file: String, name: String },
    #[error("{file}:{line}: {message}")]
    Syntax {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{file}:{line}: field `{field}`: {message}")]
    Field {
        file: String,
        line: usize,
        field: String,
        message: String,
    },
    #[error("{file}:{line}: constant `{constant}`: {message}")]
    Constant {
        file: String,
        line: usize,
        constant: String,
        message: String,
    },
    #[error(
        "{file}:{line}: field `{field}` has type `{type_name}`, which is not defined (known types: {known})"
    )]
    UnknownType {
        file: String,
        line: usize,
        field: String,
        type_name: String,
        known: String,
    },
    #[error("{type_name} is defined twice: in {first} and in {second}")]
    Duplicate {
        type_name: String,
        first: String,
        second: String,
    },
    #[error("{file}: {type_name} contains itself through {path}; ROS messages cannot be recursive")]
    Recursive {
        file: String,
        type_name: String,
        path: String,
    },
}

/// A ROS 2 primitive type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Primitive {
    Bool,
    Byte,
    Char,
    Int8,
    Uint8,
    Int16,
    Uint16,
    Int32,
    Uint32,
    Int64,
    Uint64,
    Float32,
    Float64,
    String,
}

impl Primitive {
    const ALL: [Primitive; 14] = [
        Primitive::Bool,
        Primitive::Byte,
        Primitive::Char,
        Primitive::Int8,
        Primitive::Uint8,
        Primitive::Int16,
        Primitive::Uint16,
        Primitive::Int32,
        Primitive::Uint32,
        Primitive::Int64,
        Primitive::Uint64,
        Primitive::Float32,
        Primitive::Float64,
        Primitive::String,
    ];

    /// The name in `.msg` files.
    pub fn msg_name(self) -> &'static str {
        match self {
            Primitive::Bool => "bool",
            Primitive::Byte => "byte",
            Primitive::Char => "char",
            Primitive::Int8 => "int8",
            Primitive::Uint8 => "uint8",
            Primitive::Int16 => "int16",
            Primitive::Uint16 => "uint16",
            Primitive::Int32 => "int32",
            Primitive::Uint32 => "uint32",
            Primitive::Int64 => "int64",
            Primitive::Uint64 => "uint64",
            Primitive::Float32 => "float32",
            Primitive::Float64 => "float64",
            Primitive::String => "string",
        }
    }

    /// The IDL type that `rosidl_adapter` maps it to (what `rosidl_parser` reports).
    pub fn idl_name(self) -> &'static str {
        match self {
            Primitive::Bool => "boolean",
            Primitive::Byte => "octet",
            // ROS 2 defines char as an unsigned 8-bit integer, not an IDL char.
            Primitive::Char => "uint8",
            Primitive::Float32 => "float",
            Primitive::Float64 => "double",
            other => other.msg_name(),
        }
    }

    /// The Rust type whose serde/CDR encoding is the ROS one (the mapping of ros2-client's
    /// `msggen`): CDR puts no type information on the wire, so the width and signedness are
    /// what must match.
    pub fn rust_name(self) -> &'static str {
        match self {
            Primitive::Bool => "bool",
            Primitive::Byte | Primitive::Char | Primitive::Uint8 => "u8",
            Primitive::Int8 => "i8",
            Primitive::Int16 => "i16",
            Primitive::Uint16 => "u16",
            Primitive::Int32 => "i32",
            Primitive::Uint32 => "u32",
            Primitive::Int64 => "i64",
            Primitive::Uint64 => "u64",
            Primitive::Float32 => "f32",
            Primitive::Float64 => "f64",
            Primitive::String => "String",
        }
    }

    fn from_msg_name(name: &str) -> Option<Primitive> {
        Primitive::ALL.into_iter().find(|p| p.msg_name() == name)
    }

    /// Integer range, for the integer types.
    fn int_range(self) -> Option<(i128, i128)> {
        Some(match self {
            Primitive::Byte | Primitive::Char | Primitive::Uint8 => (0, u8::MAX as i128),
            Primitive::Int8 => (i8::MIN as i128, i8::MAX as i128),
            Primitive::Int16 => (i16::MIN as i128, i16::MAX as i128),
            Primitive::Uint16 => (0, u16::MAX as i128),
            Primitive::Int32 => (i32::MIN as i128, i32::MAX as i128),
            Primitive::Uint32 => (0, u32::MAX as i128),
            Primitive::Int64 => (i64::MIN as i128, i64::MAX as i128),
            Primitive::Uint64 => (0, u64::MAX as i128),
            _ => return None,
        })
    }
}

/// A reference to another message type.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct TypeRef {
    pub package: String,
    pub name: String,
}

impl fmt::Display for TypeRef {
    /// `pkg/Type`: the form in `.msg` files and in the `MSG:` lines of a ros2msg schema.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.package, self.name)
    }
}

/// The element type of a field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BaseType {
    Primitive(Primitive),
    /// `string<=N`: the bound is not on the wire (CDR encodes it as a string).
    BoundedString(u32),
    Message(TypeRef),
}

/// Whether, and how, a field is an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Array {
    Single,
    /// `T[]`: a CDR sequence (u32 length, then the elements).
    Unbounded,
    /// `T[<=N]`: on the wire exactly like `T[]`.
    Bounded(u32),
    /// `T[N]`: N elements, no length on the wire.
    Fixed(u32),
}

/// The type of a field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldType {
    pub base: BaseType,
    pub array: Array,
}

impl FieldType {
    /// The spelling `rosidl_parser` reports, made canonical by `scripts/check_msgs_rosidl.py`:
    /// IDL primitive names, `pkg/msg/Type`, `T[]`, `T[N]`, `T[<=N]`, `string<=N`.
    pub fn idl_string(&self) -> String {
        let base = match &self.base {
            BaseType::Primitive(p) => p.idl_name().to_string(),
            BaseType::BoundedString(n) => format!("string<={n}"),
            BaseType::Message(t) => format!("{}/msg/{}", t.package, t.name),
        };
        match self.array {
            Array::Single => base,
            Array::Unbounded => format!("{base}[]"),
            Array::Bounded(n) => format!("{base}[<={n}]"),
            Array::Fixed(n) => format!("{base}[{n}]"),
        }
    }

    /// The Rust type, with message types as paths `super::pkg::Type` (the generated code puts
    /// every package in a sibling module).
    pub fn rust_string(&self) -> String {
        let base = match &self.base {
            BaseType::Primitive(p) => p.rust_name().to_string(),
            BaseType::BoundedString(_) => "String".to_string(),
            BaseType::Message(t) => format!("super::{}::{}", t.package, t.name),
        };
        match self.array {
            Array::Single => base,
            Array::Unbounded | Array::Bounded(_) => format!("Vec<{base}>"),
            Array::Fixed(n) => format!("[{base}; {n}]"),
        }
    }
}

/// One field of a message.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub name: String,
    pub ty: FieldType,
    /// The type as written in the file (`float64[]`, `std_msgs/Header`).
    pub ty_text: String,
    /// A Rust expression of the default value, when the file gives one.
    pub default: Option<String>,
    /// The comment lines directly above the field and its trailing comment.
    pub doc: String,
    pub line: usize,
}

/// One constant of a message.
#[derive(Debug, Clone, PartialEq)]
pub struct Constant {
    pub name: String,
    pub ty: Primitive,
    /// A Rust expression of the value.
    pub rust_value: String,
    /// The value as Python's `str()` prints what `rosidl_parser` parsed (for the cross-check).
    pub canonical_value: String,
    pub doc: String,
    pub line: usize,
}

/// A parsed `.msg` file.
#[derive(Debug, Clone, PartialEq)]
pub struct MsgDef {
    pub package: String,
    pub name: String,
    /// Where it came from, for messages (e.g. `msg/OperatingPoint.msg`).
    pub file: String,
    /// The file's text, unchanged: what rosbag2 puts into a schema.
    pub text: String,
    /// The file-level comment (the first comment block, when a blank line ends it).
    pub doc: String,
    pub fields: Vec<Field>,
    pub constants: Vec<Constant>,
}

impl MsgDef {
    /// `pkg/msg/Type`: the ROS name (MCAP schema name, `ros2 topic` type).
    pub fn ros_name(&self) -> String {
        format!("{}/msg/{}", self.package, self.name)
    }

    /// `pkg/Type`.
    pub fn type_ref(&self) -> TypeRef {
        TypeRef {
            package: self.package.clone(),
            name: self.name.clone(),
        }
    }

    /// The message types the fields use, each once, in byte order of `pkg/Type` (the order of
    /// rosbag2's `std::set`).
    pub fn dependencies(&self) -> BTreeSet<TypeRef> {
        self.fields
            .iter()
            .filter_map(|f| match &f.ty.base {
                BaseType::Message(t) => Some(t.clone()),
                _ => None,
            })
            .collect()
    }
}
