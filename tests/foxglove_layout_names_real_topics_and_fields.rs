//! TEST GOAL (issue 18 item 11): the Foxglove layout shipped in docs/foxglove/ shows what the
//! twin publishes. Reference: the twin's topic set (record::recorder::topics, the types the
//! node publishes them with) and the message definitions generated from msg/ (field names and
//! types, msgs::MessageInfo): every panel in the layout's mosaic tree has a configuration and
//! every configuration is placed; every message path of a Plot or StateTransitions panel
//! (Foxglove's syntax `/topic.field[index].field`) names a twin topic and resolves, field by
//! field, to a numeric or boolean leaf (indices only on array fields); every topic a panel
//! names is one of the twin's. Exact.

use gearbox_twin::msgs::{self, RosMessage};
use gearbox_twin::record::recorder::topics;
use serde_json::Value;
use std::collections::BTreeSet;

/// The twin's topics (relative to its namespace, as the layout shows a root-namespace twin)
/// and their types.
fn twin_topics() -> Vec<(String, &'static msgs::MessageInfo)> {
    use msgs::diagnostic_msgs::DiagnosticArray;
    vec![
        (
            format!("/{}", topics::BEARING_LOADS),
            msgs::BearingLoads::INFO,
        ),
        (
            format!("/{}", topics::CRITICAL_STRESS),
            msgs::CriticalStress::INFO,
        ),
        (
            format!("/{}", topics::WAVEFORM),
            msgs::BearingLoadWaveform::INFO,
        ),
        (format!("/{}", topics::RESIDUALS), msgs::LoadResiduals::INFO),
        (format!("/{}", topics::STATUS), msgs::TwinStatus::INFO),
        (topics::DIAGNOSTICS.to_string(), DiagnosticArray::INFO),
    ]
}

const NUMERIC: [&str; 12] = [
    "float64", "float32", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64",
    "bool", "byte",
];

/// Resolves `path` (after the topic) against `info`; the leaf's `.msg` type, or why not.
fn resolve(info: &msgs::MessageInfo, path: &str) -> Result<String, String> {
    let mut info = info;
    let mut parts = path.split('.').peekable();
    while let Some(part) = parts.next() {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, Some(rest.trim_end_matches(']'))),
            None => (part, None),
        };
        let field = info
            .fields
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| format!("{} has no field `{name}`", info.ros_name))?;
        let is_array = field.msg_type.contains('[');
        if let Some(i) = index {
            if !is_array {
                return Err(format!("`{name}` is not an array"));
            }
            i.parse::<usize>()
                .map_err(|_| format!("`{name}[{i}]`: not an index"))?;
        } else if is_array && parts.peek().is_some() {
            return Err(format!("`{name}` is an array: index it"));
        }
        let base = field.msg_type.split('[').next().unwrap();
        if parts.peek().is_none() {
            return Ok(base.to_string());
        }
        let ty = if base.contains('/') {
            base.to_string()
        } else {
            format!("{}/{base}", info.package)
        };
        let (pkg, name) = ty.split_once('/').unwrap();
        info =
            msgs::find(&format!("{pkg}/msg/{name}")).ok_or_else(|| format!("type {ty} unknown"))?;
    }
    Err("empty path".into())
}

fn panels(node: &Value, out: &mut BTreeSet<String>) {
    match node {
        Value::String(id) => {
            out.insert(id.clone());
        }
        Value::Object(o) => {
            for key in ["first", "second"] {
                panels(o.get(key).expect("a split has first and second"), out);
            }
        }
        other => panic!("layout node {other}"),
    }
}

#[test]
fn every_panel_and_message_path_of_the_layout_is_real() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/foxglove/gearbox_twin.json"
    );
    let layout: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let configs = layout["configById"].as_object().expect("configById");
    let mut placed = BTreeSet::new();
    panels(&layout["layout"], &mut placed);
    let configured: BTreeSet<String> = configs.keys().cloned().collect();
    assert_eq!(placed, configured, "panels placed vs configured");

    let known = twin_topics();
    let mut checked = 0;
    for (id, config) in configs {
        let mut paths: Vec<&str> = config["paths"]
            .as_array()
            .map(|a| a.iter().map(|p| p["value"].as_str().unwrap()).collect())
            .unwrap_or_default();
        for key in ["topicPath", "topicToRender"] {
            if let Some(t) = config[key].as_str() {
                paths.push(t);
            }
        }
        assert!(!paths.is_empty(), "{id}: shows nothing");
        for p in paths {
            let (topic, fields) = match p.find('.') {
                Some(i) => (&p[..i], Some(&p[i + 1..])),
                None => (p, None),
            };
            let (_, info) = known
                .iter()
                .find(|(t, _)| t == topic)
                .unwrap_or_else(|| panic!("{id}: `{topic}` is not a twin topic"));
            if let Some(fields) = fields {
                let leaf = resolve(info, fields).unwrap_or_else(|e| panic!("{id}: {p}: {e}"));
                assert!(
                    NUMERIC.contains(&leaf.as_str()),
                    "{id}: {p} is a {leaf}, not a number to plot"
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} paths checked");
}
