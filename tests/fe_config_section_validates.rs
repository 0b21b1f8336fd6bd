//! TEST GOAL: the `fe:` section of the configuration is optional (defaults equal the presets'
//! values), rejects unknown fields, and `validate()` names each out-of-range field with its
//! valid range (DESIGN.md §6: the exact message is asserted).

use gearbox_twin::config::{ConfigError, FeSettings, GearboxConfig, OH58_4PLANET_YAML, PlaneModel};
use gearbox_twin::units::Length;

#[test]
fn presets_carry_the_default_fe_section() {
    let cfg = GearboxConfig::default_preset();
    assert_eq!(cfg.fe, FeSettings::default());
    assert_eq!(cfg.fe.plane, PlaneModel::Strain);
    // Without the section the defaults apply.
    let text = OH58_4PLANET_YAML.split("\nfe:\n").next().unwrap();
    let cfg = GearboxConfig::from_yaml_str(text).unwrap();
    assert_eq!(cfg.fe, FeSettings::default());
}

#[test]
fn out_of_range_fe_fields_are_named_with_their_range() {
    let mut cfg = GearboxConfig::default_preset();
    cfg.fe.elements_along_flank = 1;
    cfg.fe.contact_depth = Length(5e-3);
    let errors = cfg.validate().unwrap_err();
    assert_eq!(
        errors,
        vec![
            ConfigError::OutOfRange {
                field: "fe.elements_along_flank".into(),
                value: "1".into(),
                range: "an integer in [2, 128]".into(),
            },
            ConfigError::OutOfRange {
                field: "fe.contact_depth".into(),
                value: "0.005 m".into(),
                range: "0 m < contact_depth ≤ 0.003 m".into(),
            },
        ]
    );
    assert_eq!(
        errors[0].to_string(),
        "config field `fe.elements_along_flank` = 1 is out of range: valid range is an integer in [2, 128]"
    );
}

#[test]
fn unknown_fe_field_is_rejected() {
    let text = OH58_4PLANET_YAML.replace(
        "  refined_teeth: 3",
        "  refined_teeth: 3\n  element_size: 1 mm",
    );
    let errors = GearboxConfig::from_yaml_str(&text).unwrap_err();
    assert!(
        matches!(&errors[0], ConfigError::Parse { field, message } if field == "fe.element_size" && message.contains("unknown field `element_size`")),
        "{errors:?}"
    );
}
