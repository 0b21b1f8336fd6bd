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
