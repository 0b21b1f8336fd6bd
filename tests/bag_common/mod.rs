//! Helpers of the tests/bag_*.rs tests: the project's Python and the independent bag check.
#![allow(dead_code)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The project's Python (.venv from scripts/setup, or GEARBOX_TWIN_PYTHON). Fails, never
/// skips, without it.
pub fn python() -> PathBuf {
    let python = std::env::var_os("GEARBOX_TWIN_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(".venv/bin/python3"));
    assert!(
        python.exists(),
        "{} not found: the bag checks need the project's Python environment with mcap, \
         mcap-ros2-support and rosbags; run scripts/setup, or set GEARBOX_TWIN_PYTHON",
        python.display()
    );
    python
}

/// Runs tests/py/check_bag.py with `args`; its stdout, after asserting success.
pub fn check_bag(args: &[&std::ffi::OsStr]) -> String {
    let out = Command::new(python())
        .arg(root().join("tests/py/check_bag.py"))
        .args(args)
        .output()
        .expect("runs tests/py/check_bag.py");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "check_bag.py {args:?} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// What the independent readers decoded from the bag directory `bag`.
pub fn independent_read(bag: &Path) -> Value {
    let text = check_bag(&["read".as_ref(), bag.as_os_str()]);
    serde_json::from_str(&text).expect("check_bag.py prints JSON")
}

/// Differences between our JSON value and an independent decoder's (numbers compared as f64,
/// bit for bit).
pub fn differences(ours: &Value, theirs: &Value, at: &str) -> Vec<String> {
    match (ours, theirs) {
        (Value::Object(a), Value::Object(b)) => {
            let mut out = Vec::new();
            for (k, va) in a {
                match b.get(k) {
                    Some(vb) => out.extend(differences(va, vb, &format!("{at}.{k}"))),
                    None => out.push(format!("{at}.{k}: missing from theirs")),
                }
            }
            for k in b.keys() {
                if !a.contains_key(k) {
                    out.push(format!("{at}.{k}: only in theirs"));
                }
            }
            out
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                return vec![format!("{at}: length {} != {}", a.len(), b.len())];
            }
            a.iter()
                .zip(b)
                .enumerate()
                .flat_map(|(i, (x, y))| differences(x, y, &format!("{at}[{i}]")))
                .collect()
        }
        (Value::Number(a), Value::Number(b)) => {
            let same = match (a.as_i64(), b.as_i64(), a.as_u64(), b.as_u64()) {
                (Some(x), Some(y), _, _) => x == y,
                (_, _, Some(x), Some(y)) => x == y,
                _ => a.as_f64().map(f64::to_bits) == b.as_f64().map(f64::to_bits),
            };
            if same {
                vec![]
            } else {
                vec![format!("{at}: {a} != {b}")]
            }
        }
        (a, b) if a == b => vec![],
        // serde_json writes a non-finite f64 as null; check_bag.py as its repr.
        (Value::Null, Value::String(s)) if ["nan", "inf", "-inf"].contains(&s.as_str()) => vec![],
        (a, b) => vec![format!("{at}: {a} != {b}")],
    }
}

/// Every message of `bag` decoded by our reader as (topic, log time, value as JSON), in log-time
/// order; every topic must be of a type this build knows.
pub fn our_values(bag: &Path) -> Vec<(String, u64, Value)> {
    use gearbox_twin::bag::{BagMessage, BagReader};
    use gearbox_twin::msgs::{MessageVisitor, RosMessage, visit_all};
    struct Decode<'a> {
        message: &'a BagMessage,
        value: Option<Value>,
    }
    impl MessageVisitor for Decode<'_> {
        fn visit<T: RosMessage>(&mut self) {
            if self.value.is_none() && self.message.topic.type_name == T::INFO.ros_name {
                let v: T = self.message.decode().expect("our reader decodes it");
                self.value = Some(serde_json::to_value(&v).expect("JSON"));
            }
        }
    }
    let reader = BagReader::open(bag).expect("our reader opens the bag");
    assert!(reader.warnings().is_empty(), "{:?}", reader.warnings());
    reader
        .messages()
        .iter()
        .map(|m| {
            let mut d = Decode {
                message: m,
                value: None,
            };
            visit_all(&mut d);
            let value = d
                .value
                .unwrap_or_else(|| panic!("{}: unknown type {}", m.topic.name, m.topic.type_name));
            (m.topic.name.clone(), m.log_time, value)
        })
        .collect()
}

/// Asserts that Python `mcap` + `mcap-ros2-support` and `rosbags` (tests/py/check_bag.py)
/// decode every message of `bag` to exactly our reader's values (numbers bit for bit); returns
/// how many messages were compared.
pub fn assert_independent_readers_agree(bag: &Path) -> usize {
    let ours = our_values(bag);
    let theirs = independent_read(bag);
    let mut failures = Vec::new();
    for reader in ["mcap", "rosbags"] {
        // mcap reads each file of a split bag on its own: its messages, file after file.
        let messages: Vec<Value> = if reader == "mcap" {
            theirs["mcap"]
                .as_array()
                .unwrap_or_else(|| panic!("mcap: no files in {theirs}"))
                .iter()
                .flat_map(|f| f["messages"].as_array().cloned().unwrap_or_default())
                .collect()
        } else {
            theirs["rosbags"]["messages"]
                .as_array()
                .cloned()
                .unwrap_or_else(|| panic!("{reader}: no messages in {theirs}"))
        };
        assert_eq!(messages.len(), ours.len(), "{reader}: message count");
        for (m, (topic, log_time, value)) in messages.iter().zip(&ours) {
            assert_eq!(m["topic"], *topic, "{reader}");
            assert_eq!(m["log_time"], *log_time, "{reader} {topic}");
            failures.extend(differences(
                value,
                &m["value"],
                &format!("{reader} {topic}"),
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    ours.len()
}
