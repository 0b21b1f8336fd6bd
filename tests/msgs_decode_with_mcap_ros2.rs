//! TEST GOAL: an independent ROS 2 CDR implementation, given only our MCAP `ros2msg` schema
//! text, decodes our bytes to our values and encodes our values to our bytes, for every type.
//!
//! Reference: Foxglove's mcap-ros2-support (PyPI, installed into .venv by scripts/setup), the
//! decoder Foxglove and the Python MCAP tools use for ros2msg/cdr channels. It proves the schema
//! text (separators, MSG lines, dependency set) and the CDR layout together. Exact tolerance:
//! byte-identical encodings, bit-identical floats. Fails (never skips) without the tooling.

use gearbox_twin::msgs::{MESSAGES, MessageVisitor, RosMessage, to_cdr, visit_all};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;

struct Cases(Vec<Value>);

impl MessageVisitor for Cases {
    fn visit<T: RosMessage>(&mut self) {
        for seed in [1, 2] {
            let msg = T::sample(seed);
            let hex: String = to_cdr(&msg)
                .expect("encodes")
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            self.0.push(json!({
                "name": T::INFO.ros_name,
                "schema": T::INFO.schema,
                "cdr": hex,
                "value": serde_json::to_value(&msg).expect("JSON form"),
            }));
        }
    }
}

fn python() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("GEARBOX_TWIN_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join(".venv/bin/python3"));
    assert!(
        python.exists(),
        "{} not found: this check needs the project's Python environment with mcap-ros2-support; \
         run scripts/setup, or set GEARBOX_TWIN_PYTHON",
        python.display()
    );
    python
}

#[test]
fn mcap_ros2_decodes_and_encodes_every_type_from_our_schema_text_as_we_do() {
    let mut cases = Cases(Vec::new());
    visit_all(&mut cases);
    let dir = tempfile::tempdir().expect("temp dir");
    let input = dir.path().join("cases.json");
    std::fs::write(&input, Value::Array(cases.0).to_string()).expect("write cases");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(python())
        .arg(root.join("scripts/check_msgs_mcap_ros2.py"))
        .arg(&input)
        .output()
        .expect("runs the mcap_ros2 check");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "mcap_ros2 check failed:\n{stdout}\n{stderr}"
    );
    assert!(
        stdout.contains(&format!(
            "mcap_ros2: {} messages checked, 0 failures",
            2 * MESSAGES.len()
        )),
        "{stdout}\n{stderr}"
    );
}
