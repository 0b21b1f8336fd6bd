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

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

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

fn is_valid_package_or_field_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some('a'..='z'))
        && chars.all(|c| matches!(c, 'a'..='z' | '0'..='9' | '_'))
        && !s.contains("__")
        && !s.ends_with('_')
}

fn is_valid_message_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some('A'..='Z')) && chars.all(|c| c.is_ascii_alphanumeric())
}

/// rosidl's `^[A-Z]([A-Z0-9_]?[A-Z0-9]+)*$`: upper case, digits, single inner underscores.
fn is_valid_constant_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some('A'..='Z'))
        && chars.all(|c| matches!(c, 'A'..='Z' | '0'..='9' | '_'))
        && !s.contains("__")
        && !s.ends_with('_')
}

/// Rust keywords (2024 edition, strict and reserved): a field so named is written `r#name`.
const RUST_KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "do", "dyn",
    "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl", "in", "let",
    "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref", "return",
    "static", "struct", "trait", "true", "try", "type", "typeof", "unsafe", "unsized", "use",
    "virtual", "where", "while", "yield",
];

/// The Rust identifier of a field (raw when it is a keyword).
pub fn rust_field_name(name: &str) -> String {
    if RUST_KEYWORDS.contains(&name) {
        format!("r#{name}")
    } else {
        name.to_string()
    }
}

/// Splits a line into code and comment at the first `#` outside quotes.
fn split_comment(line: &str) -> (&str, Option<&str>) {
    let mut quote: Option<char> = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '#') => return (&line[..i], Some(&line[i + 1..])),
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            _ => {}
        }
    }
    (line, None)
}

/// A comment's text without the `#` and one leading space.
fn comment_text(c: &str) -> &str {
    c.strip_prefix(' ').unwrap_or(c).trim_end()
}

struct LineCtx<'a> {
    file: &'a str,
    line: usize,
}

impl LineCtx<'_> {
    fn syntax(&self, message: impl Into<String>) -> MsgParseError {
        MsgParseError::Syntax {
            file: self.file.to_string(),
            line: self.line,
            message: message.into(),
        }
    }
    fn field(&self, field: &str, message: impl Into<String>) -> MsgParseError {
        MsgParseError::Field {
            file: self.file.to_string(),
            line: self.line,
            field: field.to_string(),
            message: message.into(),
        }
    }
    fn constant(&self, constant: &str, message: impl Into<String>) -> MsgParseError {
        MsgParseError::Constant {
            file: self.file.to_string(),
            line: self.line,
            constant: constant.to_string(),
            message: message.into(),
        }
    }
}

fn parse_bound(s: &str) -> Option<u32> {
    s.parse::<u32>().ok().filter(|&n| n > 0)
}

/// Parses a type as written (`float64[]`, `string<=8`, `std_msgs/Header`, `BearingLoad[4]`).
/// The error message says what is wrong with it; the caller adds file, line and field.
fn parse_type(text: &str, package: &str) -> Result<FieldType, String> {
    let (base_text, array) = match text.find('[') {
        None => (text, Array::Single),
        Some(open) => {
            let inner = text[open + 1..]
                .strip_suffix(']')
                .ok_or_else(|| format!("type `{text}`: an array suffix must end with `]`"))?;
            let array = if inner.is_empty() {
                Array::Unbounded
            } else if let Some(n) = inner.strip_prefix("<=") {
                Array::Bounded(parse_bound(n).ok_or_else(|| {
                    format!("type `{text}`: array bound `{n}` must be a positive integer")
                })?)
            } else {
                let n = parse_bound(inner).ok_or_else(|| {
                    format!("type `{text}`: array size `{inner}` must be a positive integer")
                })?;
                if n > 32 {
                    return Err(format!(
                        "type `{text}`: fixed arrays longer than 32 are not supported by this \
                         generator (serde derives arrays up to 32); use `[<={n}]`"
                    ));
                }
                Array::Fixed(n)
            };
            (&text[..open], array)
        }
    };
    let base = if let Some(p) = Primitive::from_msg_name(base_text) {
        BaseType::Primitive(p)
    } else if let Some(n) = base_text.strip_prefix("string<=") {
        BaseType::BoundedString(parse_bound(n).ok_or_else(|| {
            format!("type `{text}`: string bound `{n}` must be a positive integer")
        })?)
    } else if base_text == "wstring" || base_text.starts_with("wstring<=") {
        return Err(format!(
            "type `{text}`: wide strings are not supported by this generator"
        ));
    } else if base_text == "time" || base_text == "duration" {
        return Err(format!(
            "type `{text}` is ROS 1; use builtin_interfaces/Time or builtin_interfaces/Duration"
        ));
    } else if let Some((pkg, name)) = base_text.split_once('/') {
        if !is_valid_package_or_field_name(pkg) || !is_valid_message_name(name) {
            return Err(format!(
                "type `{text}`: expected `package/Type` with a package name [a-z][a-z0-9_]* \
                 and a type name [A-Z][A-Za-z0-9]*"
            ));
        }
        BaseType::Message(TypeRef {
            package: pkg.to_string(),
            name: name.to_string(),
        })
    } else if is_valid_message_name(base_text) {
        BaseType::Message(TypeRef {
            package: package.to_string(),
            name: base_text.to_string(),
        })
    } else {
        return Err(format!(
            "unknown type `{text}`: not a primitive type, `Type` or `package/Type`"
        ));
    };
    Ok(FieldType { base, array })
}

/// A value of a primitive type: (Rust expression, canonical text as rosidl prints it).
fn parse_value(p: Primitive, text: &str) -> Result<(String, String), String> {
    let text = text.trim();
    if text.is_empty() {
        return Err("the value is missing".to_string());
    }
    match p {
        Primitive::Bool => match text.to_ascii_lowercase().as_str() {
            "true" | "1" => Ok(("true".into(), "true".into())),
            "false" | "0" => Ok(("false".into(), "false".into())),
            _ => Err(format!(
                "`{text}` is not a bool value (true, false, 1 or 0)"
            )),
        },
        Primitive::Float32 | Primitive::Float64 => {
            let v: f64 = text
                .parse()
                .map_err(|_| format!("`{text}` is not a {} value", p.msg_name()))?;
            let ty = p.rust_name();
            let rust = if v.is_nan() {
                format!("{ty}::NAN")
            } else if v.is_infinite() {
                format!("{}{ty}::INFINITY", if v < 0.0 { "-" } else { "" })
            } else {
                format!("{v:?}")
            };
            Ok((rust, format!("{v:?}")))
        }
        Primitive::String => {
            let inner = ['"', '\'']
                .iter()
                .find_map(|q| text.strip_prefix(*q).and_then(|t| t.strip_suffix(*q)))
                .ok_or_else(|| format!("string value {text} must be in quotes"))?;
            if inner.contains(['\\', '"', '\'']) {
                return Err(format!(
                    "string value {text}: escapes and inner quotes are not supported by this generator"
                ));
            }
            Ok((format!("{inner:?}"), inner.to_string()))
        }
        int => {
            let (lo, hi) = int.int_range().ok_or("not an integer type")?;
            let v: i128 = text
                .parse()
                .map_err(|_| format!("`{text}` is not an integer"))?;
            if v < lo || v > hi {
                return Err(format!(
                    "{v} is out of range for {}: valid range is [{lo}, {hi}]",
                    int.msg_name()
                ));
            }
            Ok((v.to_string(), v.to_string()))
        }
    }
}

/// Parses one `.msg` file of `package`. `file` names it in errors.
pub fn parse_msg(
    package: &str,
    name: &str,
    file: &str,
    text: &str,
) -> Result<MsgDef, MsgParseError> {
    if !is_valid_package_or_field_name(package) {
        return Err(MsgParseError::PackageName {
            file: file.to_string(),
            name: package.to_string(),
        });
    }
    if !is_valid_message_name(name) {
        return Err(MsgParseError::MessageName {
            file: file.to_string(),
            name: name.to_string(),
        });
    }
    let mut def = MsgDef {
        package: package.to_string(),
        name: name.to_string(),
        file: file.to_string(),
        text: text.to_string(),
        doc: String::new(),
        fields: Vec::new(),
        constants: Vec::new(),
    };
    // The comment block being read, and whether it started on the first line (a file comment).
    let mut block: Vec<String> = Vec::new();
    let mut block_is_first = false;
    let mut seen_definition = false;
    let mut names: BTreeMap<String, usize> = BTreeMap::new();

    for (index, raw) in text.lines().enumerate() {
        let ctx = LineCtx {
            file,
            line: index + 1,
        };
        if let Some(col) = raw.find(|c: char| !c.is_ascii()) {
            return Err(ctx.syntax(format!(
                "non-ASCII character at column {}: keep definitions ASCII (rosidl writes .idl \
                 as ISO-8859-1, and other tools differ); write units as e.g. N*m",
                col + 1
            )));
        }
        let (code, comment) = split_comment(raw);
        let code = code.trim();
        if code.is_empty() {
            match comment {
                Some(c) => {
                    if block.is_empty() {
                        block_is_first = !seen_definition && def.doc.is_empty();
                    }
                    block.push(comment_text(c).to_string());
                }
                None => {
                    // A blank line ends a block: the first one documents the message.
                    if block_is_first && !seen_definition && def.doc.is_empty() {
                        def.doc = block.join("\n");
                    }
                    block.clear();
                    block_is_first = false;
                }
            }
            continue;
        }
        seen_definition = true;
        let mut doc_lines = std::mem::take(&mut block);
        block_is_first = false;
        if let Some(c) = comment {
            doc_lines.push(comment_text(c).to_string());
        }
        let doc = doc_lines.join("\n").trim().to_string();

        let (ty_text, rest) = code.split_once(char::is_whitespace).ok_or_else(|| {
            ctx.syntax(format!(
                "`{code}`: expected `TYPE name` or `TYPE NAME=value`"
            ))
        })?;
        let rest = rest.trim();

        if let Some((cname, value)) = rest.split_once('=') {
            let cname = cname.trim();
            if !is_valid_constant_name(cname) {
                return Err(ctx.constant(
                    cname,
                    "constant names must be upper case: [A-Z] then [A-Z0-9_], no `__` or trailing `_`",
                ));
            }
            let ty = match parse_type(ty_text, package) {
                Ok(FieldType {
                    base: BaseType::Primitive(p),
                    array: Array::Single,
                }) => p,
                Ok(_) => {
                    return Err(ctx.constant(
                        cname,
                        format!(
                            "type `{ty_text}`: constants must have a primitive, non-array type"
                        ),
                    ));
                }
                Err(message) => return Err(ctx.constant(cname, message)),
            };
            let (rust_value, canonical_value) =
                parse_value(ty, value).map_err(|m| ctx.constant(cname, m))?;
            if let Some(first) = names.insert(cname.to_string(), ctx.line) {
                return Err(ctx.constant(cname, format!("already defined on line {first}")));
            }
            def.constants.push(Constant {
                name: cname.to_string(),
                ty,
                rust_value,
                canonical_value,
                doc,
                line: ctx.line,
            });
            continue;
        }

        let (fname, default_text) = match rest.split_once(char::is_whitespace) {
            Some((n, d)) => (n, Some(d.trim())),
            None => (rest, None),
        };
        if !is_valid_package_or_field_name(fname) {
            return Err(ctx.field(
                fname,
                "field names must be lower snake case: [a-z] then [a-z0-9_], no `__` or trailing `_`",
            ));
        }
        if matches!(fname, "self" | "super" | "crate") {
            return Err(ctx.field(fname, "this name cannot be a Rust identifier, even raw"));
        }
        let ty = parse_type(ty_text, package).map_err(|m| ctx.field(fname, m))?;
        let default = match default_text {
            None => None,
            Some(d) => match (&ty.base, ty.array) {
                (BaseType::Primitive(p), Array::Single) => Some(
                    parse_value(*p, d)
                        .map_err(|m| ctx.field(fname, format!("default value: {m}")))?
                        .0,
                ),
                (BaseType::BoundedString(n), Array::Single) => {
                    let (rust, text) = parse_value(Primitive::String, d)
                        .map_err(|m| ctx.field(fname, format!("default value: {m}")))?;
                    if text.len() > *n as usize {
                        return Err(ctx.field(
                            fname,
                            format!("default value {d} is longer than the bound {n}"),
                        ));
                    }
                    Some(rust)
                }
                _ => {
                    return Err(ctx.field(
                        fname,
                        format!(
                            "default value `{d}`: only single primitive fields may have defaults \
                             in this generator"
                        ),
                    ));
                }
            },
        };
        if let Some(first) = names.insert(fname.to_string(), ctx.line) {
            return Err(ctx.field(fname, format!("already defined on line {first}")));
        }
        let default = default.map(|d| match ty.base {
            // A string literal becomes an owned String.
            BaseType::Primitive(Primitive::String) | BaseType::BoundedString(_) => {
                format!("String::from({d})")
            }
            _ => d,
        });
        def.fields.push(Field {
            name: fname.to_string(),
            ty,
            ty_text: ty_text.to_string(),
            default,
            doc,
            line: ctx.line,
        });
    }
    Ok(def)
}

/// A set of definitions whose message types all resolve: what the generator works from.
#[derive(Debug, Clone, Default)]
pub struct MsgSet {
    /// By `pkg/Type`.
    pub defs: BTreeMap<String, MsgDef>,
}

impl MsgSet {
    /// Adds a definition; a second definition of the same type is an error.
    pub fn insert(&mut self, def: MsgDef) -> Result<(), MsgParseError> {
        let key = def.type_ref().to_string();
        if let Some(first) = self.defs.get(&key) {
            return Err(MsgParseError::Duplicate {
                type_name: key,
                first: first.file.clone(),
                second: def.file,
            });
        }
        self.defs.insert(key, def);
        Ok(())
    }

    /// Checks that every field's message type is defined and that no message contains itself.
    pub fn resolve(&self) -> Result<(), MsgParseError> {
        for def in self.defs.values() {
            for f in &def.fields {
                if let BaseType::Message(t) = &f.ty.base
                    && !self.defs.contains_key(&t.to_string())
                {
                    return Err(MsgParseError::UnknownType {
                        file: def.file.clone(),
                        line: f.line,
                        field: f.name.clone(),
                        type_name: f.ty_text.clone(),
                        known: self.defs.keys().cloned().collect::<Vec<_>>().join(", "),
                    });
                }
            }
        }
        for def in self.defs.values() {
            let mut path = vec![def.type_ref().to_string()];
            self.check_acyclic(def, &mut path)?;
        }
        Ok(())
    }

    fn check_acyclic(&self, def: &MsgDef, path: &mut Vec<String>) -> Result<(), MsgParseError> {
        for dep in def.dependencies() {
            let key = dep.to_string();
            if path.first() == Some(&key) {
                path.push(key.clone());
                return Err(MsgParseError::Recursive {
                    file: self.defs[&key].file.clone(),
                    type_name: key,
                    path: path.join(" -> "),
                });
            }
            if path.contains(&key) {
                continue; // a cycle not through the root: reported when its own root is checked
            }
            path.push(key.clone());
            self.check_acyclic(&self.defs[&key], path)?;
            path.pop();
        }
        Ok(())
    }

    /// The complete `ros2msg` schema of a message as rosbag2 writes it into MCAP
    /// (`LocalMessageDefinitionSource::get_full_text`): the message's own text, then each
    /// dependency not yet written, depth first and in `pkg/Type` byte order at every level,
    /// each as `\n`, a line of 80 `=`, `MSG: pkg/Type` and its text.
    /// Call after [`MsgSet::resolve`]; an unresolved dependency is left out.
    pub fn schema_text(&self, root: &str) -> String {
        let mut seen = BTreeSet::new();
        let mut out = String::new();
        if let Some(def) = self.defs.get(root) {
            self.append_schema(def, &mut seen, &mut out);
        }
        out
    }

    fn append_schema(&self, def: &MsgDef, seen: &mut BTreeSet<String>, out: &mut String) {
        out.push_str(&def.text);
        for dep in def.dependencies() {
            let key = dep.to_string();
            if let Some(dep_def) = self.defs.get(&key)
                && seen.insert(key.clone())
            {
                out.push('\n');
                out.push_str(&"=".repeat(80));
                out.push_str("\nMSG: ");
                out.push_str(&key);
                out.push('\n');
                self.append_schema(dep_def, seen, out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<MsgDef, MsgParseError> {
        parse_msg("demo_msgs", "Demo", "msg/Demo.msg", text)
    }

    fn error(text: &str) -> String {
        match parse(text) {
            Ok(def) => panic!("expected an error, parsed {def:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn parses_fields_constants_defaults_and_docs() {
        let def = parse(
            "# A demo.\n\n# Possible values.\nuint8 MODE_A=0\nuint8 MODE_B = 2 # trailing\n\n\
             # The header.\nstd_msgs/Header header\nfloat64[] values  # per planet [m]\n\
             Other[3] others\nstring<=8 label \"ab\"\nint32 count -4\nbool[<=2] flags\n",
        )
        .expect("valid definition");
        assert_eq!(def.doc, "A demo.");
        assert_eq!(def.constants.len(), 2);
        assert_eq!(def.constants[1].name, "MODE_B");
        assert_eq!(def.constants[1].canonical_value, "2");
        assert_eq!(def.constants[1].doc, "trailing");
        let names: Vec<_> = def.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(
            names,
            ["header", "values", "others", "label", "count", "flags"]
        );
        assert_eq!(def.fields[0].doc, "The header.");
        assert_eq!(def.fields[1].doc, "per planet [m]");
        assert_eq!(def.fields[1].ty.idl_string(), "double[]");
        assert_eq!(def.fields[1].ty.rust_string(), "Vec<f64>");
        assert_eq!(def.fields[2].ty.idl_string(), "demo_msgs/msg/Other[3]");
        assert_eq!(
            def.fields[2].ty.rust_string(),
            "[super::demo_msgs::Other; 3]"
        );
        assert_eq!(def.fields[3].ty.idl_string(), "string<=8");
        assert_eq!(
            def.fields[3].default.as_deref(),
            Some("String::from(\"ab\")")
        );
        assert_eq!(def.fields[4].default.as_deref(), Some("-4"));
        assert_eq!(def.fields[5].ty.idl_string(), "boolean[<=2]");
        let deps: Vec<_> = def.dependencies().iter().map(|t| t.to_string()).collect();
        assert_eq!(deps, ["demo_msgs/Other", "std_msgs/Header"]);
    }

    #[test]
    fn errors_name_the_file_line_and_field() {
        assert_eq!(
            error("float64 x\nfloat65 y\n"),
            "msg/Demo.msg:2: field `y`: unknown type `float65`: not a primitive type, `Type` or `package/Type`"
        );
        assert_eq!(
            error("float64 Speed\n"),
            "msg/Demo.msg:1: field `Speed`: field names must be lower snake case: [a-z] then [a-z0-9_], no `__` or trailing `_`"
        );
        assert_eq!(
            error("float64 x\nfloat64 x\n"),
            "msg/Demo.msg:2: field `x`: already defined on line 1"
        );
        assert_eq!(
            error("uint8 big=300\n"),
            "msg/Demo.msg:1: constant `big`: constant names must be upper case: [A-Z] then [A-Z0-9_], no `__` or trailing `_`"
        );
        assert_eq!(
            error("\n\nuint8 BIG=300\n"),
            "msg/Demo.msg:3: constant `BIG`: 300 is out of range for uint8: valid range is [0, 255]"
        );
        assert_eq!(
            error("float64[0] x\n"),
            "msg/Demo.msg:1: field `x`: type `float64[0]`: array size `0` must be a positive integer"
        );
        assert_eq!(
            error("float64[40] x\n"),
            "msg/Demo.msg:1: field `x`: type `float64[40]`: fixed arrays longer than 32 are not supported by this generator (serde derives arrays up to 32); use `[<=40]`"
        );
        assert_eq!(
            error("time t\n"),
            "msg/Demo.msg:1: field `t`: type `time` is ROS 1; use builtin_interfaces/Time or builtin_interfaces/Duration"
        );
        assert_eq!(
            error("float64\n"),
            "msg/Demo.msg:1: `float64`: expected `TYPE name` or `TYPE NAME=value`"
        );
        assert_eq!(
            error("bool b maybe\n"),
            "msg/Demo.msg:1: field `b`: default value: `maybe` is not a bool value (true, false, 1 or 0)"
        );
        assert_eq!(
            error("# torque [N\u{b7}m]\nfloat64 t\n"),
            "msg/Demo.msg:1: non-ASCII character at column 12: keep definitions ASCII (rosidl writes .idl as ISO-8859-1, and other tools differ); write units as e.g. N*m"
        );
        let e = parse_msg("demo_msgs", "bad_name", "msg/bad_name.msg", "").map(|_| ());
        assert_eq!(
            e.map_err(|e| e.to_string()),
            Err("msg/bad_name.msg: message name `bad_name` is not valid: it must match [A-Z][A-Za-z0-9]*".to_string())
        );
    }

    #[test]
    fn a_set_rejects_unknown_types_duplicates_and_recursion() {
        let mut set = MsgSet::default();
        set.insert(parse_msg("p", "A", "msg/A.msg", "B b\n").expect("valid"))
            .expect("new");
        assert_eq!(
            set.resolve().map_err(|e| e.to_string()),
            Err(
                "msg/A.msg:1: field `b` has type `B`, which is not defined (known types: p/A)"
                    .to_string()
            )
        );
        set.insert(parse_msg("p", "B", "msg/B.msg", "p/A[] back\n").expect("valid"))
            .expect("new");
        assert_eq!(
            set.resolve().map_err(|e| e.to_string()),
            Err("msg/A.msg: p/A contains itself through p/A -> p/B -> p/A; ROS messages cannot be recursive".to_string())
        );
        let again = parse_msg("p", "B", "msg/other/B.msg", "").expect("valid");
        assert_eq!(
            set.insert(again).map_err(|e| e.to_string()),
            Err("p/B is defined twice: in msg/B.msg and in msg/other/B.msg".to_string())
        );
    }

    #[test]
    fn schema_text_follows_rosbag2() {
        // rosbag2 LocalMessageDefinitionSource::get_full_text: own text first, then each
        // dependency once, depth first, sorted at each level, after "\n", 80 '=' and "MSG: ".
        let mut set = MsgSet::default();
        for (name, text) in [("Top", "q/Z z\nMid m\nMid[] ms\n"), ("Mid", "q/Z z\n")] {
            set.insert(parse_msg("p", name, "f", text).expect("valid"))
                .expect("new");
        }
        set.insert(parse_msg("q", "Z", "f", "int8 v\n").expect("valid"))
            .expect("new");
        set.resolve().expect("resolves");
        let sep = "=".repeat(80);
        assert_eq!(
            set.schema_text("p/Top"),
            format!(
                "q/Z z\nMid m\nMid[] ms\n\n{sep}\nMSG: p/Mid\nq/Z z\n\n{sep}\nMSG: q/Z\nint8 v\n"
            )
        );
    }
}
