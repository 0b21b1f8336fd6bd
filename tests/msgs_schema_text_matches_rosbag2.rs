//! TEST GOAL: each message's MCAP `ros2msg` schema text is the one rosbag2 would write.
//!
//! Reference: rosbag2 docs/message_definition_encoding.md and rosbag2_cpp
//! LocalMessageDefinitionSource::get_full_text: the message's own .msg text first, then every
//! transitive dependency exactly once (depth first, `pkg/Type` byte order at each level), each
//! after "\n", a line of exactly 80 '=' and "MSG: pkg/Type". Exact tolerance.

use gearbox_twin::msgs::{BearingLoads, MESSAGES, MessageInfo, RosMessage, find};
use std::collections::BTreeSet;

fn separator() -> String {
    "=".repeat(80)
}

/// Transitive dependencies of a message, from the field tables (not from the schema text).
fn transitive(info: &MessageInfo, out: &mut BTreeSet<&'static str>) {
    for dep in info.dependencies {
        if out.insert(dep) {
            transitive(
                find(dep).unwrap_or_else(|| panic!("{dep} not generated")),
                out,
            );
        }
    }
}

/// Splits a schema into (type, text) parts, the root first as ("", text).
fn split(schema: &str) -> Vec<(String, String)> {
    let marker = format!("\n{}\nMSG: ", separator());
    let mut parts = schema.split(marker.as_str());
    let mut out = vec![(String::new(), parts.next().unwrap_or_default().to_string())];
    for p in parts {
        let (name, text) = p.split_once('\n').expect("a type name line");
        out.push((name.to_string(), text.to_string()));
    }
    out
}

#[test]
fn every_schema_holds_its_definition_then_each_dependency_exactly_once() {
    for m in MESSAGES {
        let parts = split(m.schema);
        assert_eq!(
            parts[0].1, m.definition,
            "{}: the root text comes first, unchanged",
            m.ros_name
        );
        let mut deps = BTreeSet::new();
        transitive(m, &mut deps);
        let names: Vec<&str> = parts[1..].iter().map(|(n, _)| n.as_str()).collect();
        let unique: BTreeSet<&str> = names.iter().copied().collect();
        assert_eq!(
            unique.len(),
            names.len(),
            "{}: a dependency repeats: {names:?}",
            m.ros_name
        );
        assert_eq!(unique, deps, "{}: dependencies", m.ros_name);
        for (name, text) in &parts[1..] {
            let dep = find(name).unwrap_or_else(|| panic!("{name}"));
            assert_eq!(text, dep.definition, "{}: text of {name}", m.ros_name);
        }
        // Every separator line is exactly 80 '=' (no line of '=' of another length).
        for line in m.schema.lines().filter(|l| l.starts_with('=')) {
            assert_eq!(line, separator(), "{}", m.ros_name);
        }
        assert_eq!(m.ros_name, format!("{}/msg/{}", m.package, m.name));
    }
}

#[test]
fn bearing_loads_schema_is_ordered_as_rosbag2_orders_it() {
    let names: Vec<String> = split(BearingLoads::INFO.schema)[1..]
        .iter()
        .map(|(n, _)| n.clone())
        .collect();
    assert_eq!(
        names,
        [
            "gearbox_twin_msgs/BearingLoad",
            "geometry_msgs/Vector3",
            "gearbox_twin_msgs/PlanetBearingLoad",
            "gearbox_twin_msgs/PublishWindow",
            "builtin_interfaces/Duration",
            "std_msgs/Header",
            "builtin_interfaces/Time",
        ]
    );
    assert!(
        BearingLoads::INFO
            .schema
            .starts_with("# Bearing loads of the whole gear set")
    );
}

#[test]
fn a_message_without_dependencies_is_its_own_schema() {
    let time = find("builtin_interfaces/msg/Time").expect("Time");
    assert_eq!(time.schema, time.definition);
    assert!(time.dependencies.is_empty());
}
