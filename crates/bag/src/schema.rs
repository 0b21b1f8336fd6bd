//! Whether a bag's `ros2msg` schema describes the same wire layout as one of our types.
//!
//! Foreign writers (rosbag2, rosbags, Foxglove) print the same definition differently: comments,
//! defaults, constants, `Header` for `std_msgs/Header`, `pkg/msg/Type` for `pkg/Type`, bounded
//! strings and arrays. Only the field sequence (type and name, recursively) decides the CDR
//! layout, so that is what is compared.

use std::collections::{BTreeMap, BTreeSet};

/// One field as it matters on the wire: normalised type (`float64`, `std_msgs/Header[]`,
/// `float64[3]`) and name.
type Fields = Vec<(String, String)>;

const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring",
];

fn normalise_type(ty: &str, package: &str) -> String {
    let (base, array) = match ty.find('[') {
        Some(i) => (&ty[..i], &ty[i..]),
        None => (ty, ""),
    };
    // `[<=N]` is an unbounded sequence on the wire; `string<=N` a string.
    let array = if array.starts_with("[<=") {
        "[]"
    } else {
        array
    };
    let base = base.split("<=").next().unwrap_or(base);
    let base = match base {
        "char" | "byte" => "uint8".to_string(),
        "Header" => "std_msgs/Header".to_string(),
        b if PRIMITIVES.contains(&b) => b.to_string(),
        b => match b.split('/').collect::<Vec<_>>().as_slice() {
            [p, "msg", n] => format!("{p}/{n}"),
            [p, n] => format!("{p}/{n}"),
            _ => format!("{package}/{b}"),
        },
    };
    format!("{base}{array}")
}

fn package_of(name: &str) -> &str {
    name.split('/').next().unwrap_or("")
}

fn short_name(name: &str) -> String {
    normalise_type(name, "")
}

/// The sections of a schema text: root type first, then each `MSG: pkg/Type` section.
fn sections(root: &str, text: &str) -> BTreeMap<String, Fields> {
    let mut out = BTreeMap::new();
    let mut current = short_name(root);
    let mut fields = Fields::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let trimmed = line.trim();
        if trimmed.len() >= 3 && trimmed.chars().all(|c| c == '=') {
            out.insert(std::mem::take(&mut current), std::mem::take(&mut fields));
            if let Some(next) = lines.next() {
                let name = next.trim().trim_start_matches("MSG:").trim();
                current = short_name(name);
            }
            continue;
        }
        let code = trimmed.split('#').next().unwrap_or("").trim();
        let Some(ty) = code.split_whitespace().next() else {
            continue;
        };
        let rest = code[ty.len()..].trim_start();
        let name_len = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        let (field, after) = rest.split_at(name_len);
        // `TYPE NAME=VALUE` or `TYPE NAME = VALUE`: a constant, not on the wire.
        if field.is_empty() || after.trim_start().starts_with('=') {
            continue;
        }
        let package = package_of(&current).to_string();
        fields.push((normalise_type(ty, &package), field.to_string()));
    }
    out.insert(current, fields);
    out
}

/// `Ok` when `theirs` (the schema text a bag stores for type `name`) lays out the wire like
/// `ours`; otherwise the first difference. Definitions missing from `theirs` are not checked.
pub fn compare(name: &str, ours: &str, theirs: &str) -> Result<(), String> {
    let ours_sections = sections(name, ours);
    let theirs_sections = sections(name, theirs);
    let mut todo = vec![short_name(name)];
    let mut seen = BTreeSet::new();
    while let Some(ty) = todo.pop() {
        if !seen.insert(ty.clone()) {
            continue;
        }
        let (Some(a), Some(b)) = (ours_sections.get(&ty), theirs_sections.get(&ty)) else {
            continue;
        };
        if a.len() != b.len() {
            return Err(format!(
                "{ty} has {} fields in the bag's schema, {} in ours",
                b.len(),
                a.len()
            ));
        }
        for (i, (fa, fb)) in a.iter().zip(b).enumerate() {
            if fa != fb {
                return Err(format!(
                    "{ty} field {i} is `{} {}` in the bag's schema, `{} {}` in ours",
                    fb.0, fb.1, fa.0, fa.1
                ));
            }
            let base = fa.0.split('[').next().unwrap_or("");
            if base.contains('/') {
                todo.push(base.to_string());
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use gearbox_msgs::{OperatingPoint, RosMessage};

    #[test]
    fn reprinted_schemas_match_and_changed_layouts_do_not() {
        let ours = OperatingPoint::INFO.schema;
        let name = OperatingPoint::INFO.ros_name;
        assert_eq!(compare(name, ours, ours), Ok(()));
        // Comments and constants dropped, `Header` shortened, `/msg/` added: same layout.
        let reprinted: String = ours
            .lines()
            .map(|l| l.split('#').next().unwrap_or("").trim_end())
            .map(|l| l.replace("std_msgs/Header header", "Header header"))
            .map(|l| {
                l.replace(
                    "MSG: builtin_interfaces/Time",
                    "MSG: builtin_interfaces/msg/Time",
                )
            })
            .collect::<Vec<_>>()
            .join("\n");
        assert_eq!(compare(name, ours, &reprinted), Ok(()));
        let changed = ours.replacen("float64 input_torque", "float32 input_torque", 1);
        let err = compare(name, ours, &changed).expect_err("float32 is another layout");
        assert!(err.contains("float32 input_torque"), "{err}");
        let time = ours.replacen("uint32 nanosec", "int64 nanosec", 1);
        let err = compare(name, ours, &time).expect_err("dependency changed");
        assert!(err.starts_with("builtin_interfaces/Time field 1"), "{err}");
    }
}
