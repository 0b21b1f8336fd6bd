//! Generates the ROS 2 message types from the `.msg` files: the single source of truth.
//!
//! Reads `msg/*.msg` (package `gearbox_twin_msgs`) and `msg/std/<package>/*.msg` (the standard
//! messages they and the node use) and writes `$OUT_DIR/msgs_generated.rs`, which
//! `src/lib.rs` includes: per package a module with one serde struct per message (fields in
//! definition order, types by the ROS IDL mapping, so that CDR is the ROS wire format), its
//! constants, and its `RosMessage` impl carrying the ROS name, the `.msg` text and the complete
//! MCAP `ros2msg` schema text. A malformed definition stops the build with a message that names
//! the file, line and field.

use gearbox_msg_parse as parse;
use parse::{Array, BaseType, MsgDef, MsgParseError, MsgSet, Primitive};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The package of the `.msg` files directly in `msg/`.
const OWN_PACKAGE: &str = "gearbox_twin_msgs";

/// The member rosidl adds to a message without fields (IDL structs cannot be empty); it is on
/// the wire as one byte, so we add it too.
const EMPTY_MEMBER: &str = "structure_needs_at_least_one_member";

fn main() {
    // The `.msg` files live at the workspace root (`msg/`), two levels above this crate.
    let manifest =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let root = manifest
        .parent()
        .and_then(Path::parent)
        .expect("crates/msgs lies two levels below the workspace root")
        .to_path_buf();
    println!("cargo:rerun-if-changed={}", root.join("msg").display());
    println!("cargo:rerun-if-changed=build.rs");

    let set = match load(&root) {
        Ok(set) => set,
        Err(e) => {
            // One clear line naming file, line and field, instead of a panic backtrace.
            eprintln!("error: {e}");
            println!("cargo:warning=invalid .msg definition: {e}");
            std::process::exit(1);
        }
    };
    let code = generate(&set);
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"))
        .join("msgs_generated.rs");
    std::fs::write(&out, code).unwrap_or_else(|e| panic!("cannot write {}: {e}", out.display()));
}

/// Every `.msg` file of one directory, sorted by name, parsed as `package`.
fn load_dir(root: &Path, dir: &Path, package: &str, set: &mut MsgSet) -> Result<(), MsgParseError> {
    let io = |e: std::io::Error| MsgParseError::Io {
        file: dir.display().to_string(),
        message: e.to_string(),
    };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .collect::<Result<Vec<_>, _>>()
        .map_err(io)?
        .into_iter()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "msg"))
        .collect();
    paths.sort();
    for path in paths {
        let rel = path
            .strip_prefix(root)
            .unwrap_or(&path)
            .display()
            .to_string();
        let text = std::fs::read_to_string(&path).map_err(|e| MsgParseError::Io {
            file: rel.clone(),
            message: e.to_string(),
        })?;
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        set.insert(parse::parse_msg(package, name, &rel, &text)?)?;
    }
    Ok(())
}

fn load(root: &Path) -> Result<MsgSet, MsgParseError> {
    let mut set = MsgSet::default();
    let msg = root.join("msg");
    load_dir(root, &msg, OWN_PACKAGE, &mut set)?;
    let std_dir = msg.join("std");
    let mut packages: Vec<PathBuf> = std::fs::read_dir(&std_dir)
        .map_err(|e| MsgParseError::Io {
            file: std_dir.display().to_string(),
            message: e.to_string(),
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    packages.sort();
    for dir in packages {
        let package = dir
            .file_name()
            .and_then(|s| s.to_str())
            .unwrap_or_default()
            .to_string();
        load_dir(root, &dir, &package, &mut set)?;
    }
    set.resolve()?;
    Ok(set)
}

/// A string literal of `s`.
fn lit(s: &str) -> String {
    format!("{s:?}")
}

/// A `#[doc]` attribute of `text`, with Markdown brackets escaped: the comments write units as
/// `[m]` and ranges as `[0, 1e9)`, which rustdoc would otherwise read as links.
fn doc_attr(indent: &str, text: &str) -> String {
    let text = text.trim();
    if text.is_empty() {
        return String::new();
    }
    let escaped = text.replace('[', "\\[").replace(']', "\\]");
    format!("{indent}#[doc = {}]\n", lit(&escaped))
}

/// An expression of type `base` for `RosMessage::sample`, from the `u64` expression `seed`
/// and the field's number `k` (so that every field differs).
fn sample_base(base: &BaseType, seed: &str, k: usize, field: &str) -> String {
    // Parenthesised only when compound, so that the generated code has no redundant parentheses.
    let seed_p = if seed.contains(' ') {
        format!("({seed})")
    } else {
        seed.to_string()
    };
    let seed = seed_p.as_str();
    match base {
        BaseType::Primitive(Primitive::Bool) => format!("({seed} + {k}) % 2 == 1"),
        BaseType::Primitive(p @ (Primitive::Float32 | Primitive::Float64)) => {
            format!("{seed} as {} * 0.5 + {k}.25", p.rust_name())
        }
        // Large values, so that all eight bytes are exercised (seed is already a u64).
        BaseType::Primitive(Primitive::Uint64) => {
            format!("(({seed} * 7 + {k}) % 100 + 1) * 1_000_000_007")
        }
        BaseType::Primitive(Primitive::Int64) => {
            format!("(({seed} * 7 + {k}) % 100 + 1) as i64 * 1_000_000_007")
        }
        BaseType::Primitive(Primitive::String) => format!("format!(\"{field}{{}}\", {seed})"),
        BaseType::BoundedString(n) => {
            format!("{{ let mut s = format!(\"{field}{{}}\", {seed}); s.truncate({n}); s }}")
        }
        BaseType::Primitive(p) => format!("(({seed} * 7 + {k}) % 100 + 1) as {}", p.rust_name()),
        BaseType::Message(t) => format!(
            "<super::{}::{} as super::RosMessage>::sample({seed} * 3 + {k})",
            t.package, t.name
        ),
    }
}

fn sample_field(f: &parse::Field, k: usize) -> String {
    match f.ty.array {
        Array::Single => sample_base(&f.ty.base, "seed", k, &f.name),
        // Sequences of 1 to 3 elements, so that lengths differ between fields and samples.
        Array::Unbounded => format!(
            "(0..(seed + {k}) % 3 + 1).map(|j: u64| {}).collect()",
            sample_base(&f.ty.base, "seed + j", k, &f.name)
        ),
        Array::Bounded(n) => format!(
            "(0..((seed + {k}) % 3 + 1).min({n})).map(|j: u64| {}).collect()",
            sample_base(&f.ty.base, "seed + j", k, &f.name)
        ),
        Array::Fixed(_) => format!(
            "std::array::from_fn(|j| {{ let j = j as u64; {} }})",
            sample_base(&f.ty.base, "seed + j", k, &f.name)
        ),
    }
}

fn generate_message(out: &mut String, set: &MsgSet, def: &MsgDef) {
    let ind = "    ";
    let mut fields = def.fields.clone();
    if fields.is_empty() {
        fields.push(parse::Field {
            name: EMPTY_MEMBER.to_string(),
            ty: parse::FieldType {
                base: BaseType::Primitive(Primitive::Uint8),
                array: Array::Single,
            },
            ty_text: "uint8".to_string(),
            default: None,
            doc: "Placeholder that ROS adds to a message without fields (one byte on the wire)."
                .to_string(),
            line: 0,
        });
    }
    let has_defaults = fields.iter().any(|f| f.default.is_some());

    let mut doc = def.doc.clone();
    let _ = write!(
        doc,
        "\n\nROS 2 message `{}`, generated from `{}`.",
        def.ros_name(),
        def.file
    );
    out.push_str(&doc_attr(ind, &doc));
    let derive_default = if has_defaults { "" } else { "Default, " };
    let _ = writeln!(
        out,
        "{ind}#[derive(Debug, Clone, PartialEq, {derive_default}serde::Serialize, serde::Deserialize)]"
    );
    let _ = writeln!(out, "{ind}pub struct {} {{", def.name);
    for f in &fields {
        let mut fdoc = f.doc.clone();
        let _ = write!(fdoc, "\n\nROS type `{}`.", f.ty_text);
        out.push_str(&doc_attr("        ", &fdoc));
        let _ = writeln!(
            out,
            "        pub {}: {},",
            parse::rust_field_name(&f.name),
            f.ty.rust_string()
        );
    }
    let _ = writeln!(out, "{ind}}}\n");

    if !def.constants.is_empty() {
        let _ = writeln!(out, "{ind}impl {} {{", def.name);
        for c in &def.constants {
            out.push_str(&doc_attr("        ", &c.doc));
            let ty = match c.ty {
                Primitive::String => "&'static str",
                p => p.rust_name(),
            };
            let _ = writeln!(
                out,
                "        pub const {}: {} = {};",
                c.name, ty, c.rust_value
            );
        }
        let _ = writeln!(out, "{ind}}}\n");
    }

    if has_defaults {
        let _ = writeln!(out, "{ind}impl Default for {} {{", def.name);
        let _ = writeln!(out, "        fn default() -> Self {{");
        let _ = writeln!(out, "            Self {{");
        for f in &fields {
            let value = f
                .default
                .clone()
                .unwrap_or_else(|| "Default::default()".to_string());
            let _ = writeln!(
                out,
                "                {}: {},",
                parse::rust_field_name(&f.name),
                value
            );
        }
        let _ = writeln!(out, "            }}\n        }}\n{ind}}}\n");
    }

    // RosMessage: names, texts, the field table the tests cross-check with rosidl, and samples.
    let deps: Vec<String> = def
        .dependencies()
        .iter()
        .map(|t| lit(&t.to_string()))
        .collect();
    let _ = writeln!(out, "{ind}impl super::RosMessage for {} {{", def.name);
    let _ = writeln!(
        out,
        "        const INFO: &'static super::MessageInfo = &super::MessageInfo {{"
    );
    let _ = writeln!(out, "            package: {},", lit(&def.package));
    let _ = writeln!(out, "            name: {},", lit(&def.name));
    let _ = writeln!(out, "            ros_name: {},", lit(&def.ros_name()));
    let _ = writeln!(out, "            source: {},", lit(&def.file));
    let _ = writeln!(out, "            definition: {},", lit(&def.text));
    let _ = writeln!(
        out,
        "            schema: {},",
        lit(&set.schema_text(&def.type_ref().to_string()))
    );
    let _ = writeln!(out, "            dependencies: &[{}],", deps.join(", "));
    let _ = writeln!(out, "            fields: &[");
    for f in &fields {
        let _ = writeln!(
            out,
            "                super::FieldInfo {{ name: {}, msg_type: {}, idl_type: {}, rust_type: {}, doc: {} }},",
            lit(&f.name),
            lit(&f.ty_text),
            lit(&f.ty.idl_string()),
            lit(&f.ty.rust_string().replace("super::", "")),
            lit(&f.doc)
        );
    }
    let _ = writeln!(out, "            ],");
    let _ = writeln!(out, "            constants: &[");
    for c in &def.constants {
        let _ = writeln!(
            out,
            "                super::ConstantInfo {{ name: {}, idl_type: {}, value: {}, doc: {} }},",
            lit(&c.name),
            lit(c.ty.idl_name()),
            lit(&c.canonical_value),
            lit(&c.doc)
        );
    }
    let _ = writeln!(out, "            ],");
    let _ = writeln!(out, "        }};\n");
    let _ = writeln!(out, "        fn sample(seed: u64) -> Self {{");
    let _ = writeln!(out, "            Self {{");
    for (i, f) in fields.iter().enumerate() {
        let _ = writeln!(
            out,
            "                {}: {},",
            parse::rust_field_name(&f.name),
            sample_field(f, i + 1)
        );
    }
    let _ = writeln!(out, "            }}\n        }}\n{ind}}}\n");
    let _ = writeln!(
        out,
        "{ind}impl ros2_client::Message for {} {{}}\n",
        def.name
    );
}

fn generate(set: &MsgSet) -> String {
    let mut out = String::from(
        "// @generated by build.rs from the .msg files under msg/; edit those, not this.\n\n",
    );
    let mut packages: Vec<&str> = set.defs.values().map(|d| d.package.as_str()).collect();
    packages.dedup();
    let mut all = Vec::new();
    let mut visits = Vec::new();
    for package in packages {
        let doc = if package == OWN_PACKAGE {
            format!("ROS 2 package `{package}`: the node's own messages (`msg/*.msg`).")
        } else {
            format!("ROS 2 package `{package}`: standard messages (`msg/std/{package}/`).")
        };
        out.push_str(&doc_attr("", &doc));
        let _ = writeln!(out, "pub mod {package} {{");
        for def in set.defs.values().filter(|d| d.package == package) {
            generate_message(&mut out, set, def);
            all.push(format!(
                "<{}::{} as RosMessage>::INFO",
                def.package, def.name
            ));
            visits.push(format!("visitor.visit::<{}::{}>();", def.package, def.name));
        }
        let _ = writeln!(out, "}}\n");
    }
    out.push_str("/// Every generated message, by `pkg/Type`.\n");
    let _ = writeln!(
        out,
        "pub const MESSAGES: &[&MessageInfo] = &[\n    {},\n];\n",
        all.join(",\n    ")
    );
    out.push_str(
        "/// Calls `visitor.visit::<T>()` for every generated message type `T`, in the order of\n",
    );
    out.push_str("/// [`MESSAGES`]: generic code over all types without a hand-written list.\n");
    let _ = writeln!(
        out,
        "pub fn visit_all<V: MessageVisitor>(visitor: &mut V) {{\n    {}\n}}",
        visits.join("\n    ")
    );
    out
}
