//! Parsing one `.msg` file ([`parse_msg`]): comments and documentation, field types and
//! bounds, constants and defaults checked against their types, and the Rust field names.

use crate::{
    Array, BaseType, Constant, Field, FieldType, MsgDef, MsgParseError, Primitive, TypeRef,
};
use std::collections::BTreeMap;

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
}
