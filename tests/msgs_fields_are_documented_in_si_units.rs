//! TEST GOAL: every field of gearbox_twin_msgs says what it means, and every floating-point
//! field its unit, as DESIGN.md §4 requires (SI units, meaning in comments).
//!
//! Reference: the project's own convention: units in square brackets, `[-]` for ratios.
//! Tolerance: none; the list of allowed units is the SI set the twin uses.

use gearbox_twin::msgs::{MESSAGES, PACKAGE};

const UNITS: &[&str] = &[
    "[m]", "[N]", "[N*m]", "[Pa]", "[s]", "[rad/s]", "[rad]", "[-]",
];

#[test]
fn every_field_has_a_comment_and_every_float_field_an_si_unit() {
    let mut missing = Vec::new();
    for m in MESSAGES.iter().filter(|m| m.package == PACKAGE) {
        for f in m.fields {
            if f.doc.trim().is_empty() {
                missing.push(format!("{}.{}: no comment", m.name, f.name));
            } else if f.idl_type.starts_with("double") && !UNITS.iter().any(|u| f.doc.contains(u)) {
                missing.push(format!("{}.{}: no unit among {UNITS:?}", m.name, f.name));
            }
        }
        assert!(
            !m.definition.is_empty() && m.definition.starts_with('#'),
            "{}: file comment",
            m.name
        );
    }
    assert!(
        missing.is_empty(),
        "undocumented fields:\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_stamped_message_has_a_std_msgs_header_first() {
    for m in MESSAGES.iter().filter(|m| m.package == PACKAGE) {
        if let Some(h) = m.field("header") {
            assert_eq!(h.msg_type, "std_msgs/Header", "{}", m.name);
            assert_eq!(m.fields[0].name, "header", "{}: header comes first", m.name);
        }
    }
    for name in [
        "OperatingPoint",
        "ManufacturingErrors",
        "BearingLoads",
        "CriticalStress",
        "BearingLoadWaveform",
        "LoadResiduals",
        "TwinStatus",
        "EstimatedErrors",
    ] {
        let m = MESSAGES
            .iter()
            .find(|m| m.package == PACKAGE && m.name == name)
            .unwrap_or_else(|| panic!("{name} missing"));
        assert!(
            m.field("header").is_some(),
            "{name}: topic messages are stamped"
        );
    }
}

/// Issue 18 item 10, one time convention (docs/ros.md "Time"): an instant is a
/// `builtin_interfaces/Time` and a span a `builtin_interfaces/Duration`; no field holds a time
/// as float64 seconds (the unit `[s]` on a float field), and a Time or Duration field carries no
/// unit of its own.
#[test]
fn every_time_is_a_builtin_interfaces_time_or_duration() {
    let mut wrong = Vec::new();
    for m in MESSAGES.iter().filter(|m| m.package == PACKAGE) {
        for f in m.fields {
            let float = f.idl_type.starts_with("double") || f.idl_type.starts_with("float");
            if float && (f.doc.contains("[s]") || f.doc.contains("[ns]")) {
                wrong.push(format!("{}.{}: a time as {}", m.name, f.name, f.msg_type));
            }
            let time = f.msg_type.starts_with("builtin_interfaces/");
            if time && f.doc.contains("[s]") {
                wrong.push(format!(
                    "{}.{}: a {} with a unit",
                    m.name, f.name, f.msg_type
                ));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Issue 18 item 10, one frame per message (docs/ros.md "Frames"): a vector field says it is in
/// the header's frame_id, and no field tags an element with a frame of its own (the former
/// `BearingLoad.frame`, which mixed the fixed frame and the planets' pin frames under one
/// frame_id).
#[test]
fn every_vector_is_in_the_header_frame() {
    let mut wrong = Vec::new();
    for m in MESSAGES.iter().filter(|m| m.package == PACKAGE) {
        for f in m.fields {
            if f.msg_type.starts_with("geometry_msgs/") && !f.doc.contains("header's frame_id") {
                wrong.push(format!(
                    "{}.{}: a vector not said to be in the header's frame_id",
                    m.name, f.name
                ));
            }
            if f.name == "frame" || f.name.ends_with("_frame") {
                wrong.push(format!("{}.{}: a per-element frame", m.name, f.name));
            }
        }
        if m.constants.iter().any(|c| c.name.starts_with("FRAME_")) {
            wrong.push(format!("{}: FRAME_* constants", m.name));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
