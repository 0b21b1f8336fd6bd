//! TEST GOAL: the `modes:` config section is optional (the presets load unchanged, without
//! it), and a bad value in it is rejected with a message that names the field and its valid
//! range (issue 2's convention). Reference: the messages themselves, exact.

mod common;

use common::*;
use gearbox_twin::config::{GearboxConfig, OH58_3PLANET_YAML, OH58_4PLANET_YAML};
use gearbox_twin::drivers::modes::{self, Hold};

fn errors(section: &str) -> Vec<String> {
    let text = format!("{OH58_4PLANET_YAML}\nmodes:\n{section}");
    GearboxConfig::from_yaml_str(&text)
        .expect_err("must be rejected")
        .iter()
        .map(|e| e.to_string())
        .collect()
}

#[test]
fn presets_have_no_modes_section_and_parse_as_before() {
    for text in [OH58_4PLANET_YAML, OH58_3PLANET_YAML] {
        assert!(!text.contains("modes:"));
        let cfg = GearboxConfig::from_yaml_str(text).unwrap();
        assert!(cfg.modes.is_empty());
    }
    // An empty section is the same as none.
    assert_eq!(with_modes("  {}\n"), four_planet());
}

#[test]
fn out_of_range_values_name_the_field_and_range() {
    assert_eq!(
        errors("  mesh_stiffness: {sun_planet: -5e8 N/m}\n"),
        [
            "config field `modes.mesh_stiffness.sun_planet` = -500000000 N/m is out of range: valid range is > 0 N/m"
        ]
    );
    assert_eq!(
        errors("  pressure_angles: {ring_planet: 50 deg}\n"),
        [
            "config field `modes.pressure_angles.ring_planet` = 50.0000° is out of range: valid range is (0°, 45°)"
        ]
    );
    assert_eq!(
        errors("  supports: {ring: {translational: -1 N/m, torsional: -2 N*m/rad}}\n"),
        [
            "config field `modes.supports.ring.translational` = -1 N/m is out of range: valid range is ≥ 0 N/m",
            "config field `modes.supports.ring.torsional` = -2 N*m/rad is out of range: valid range is ≥ 0 N*m/rad"
        ]
    );
    assert_eq!(
        errors("  masses: {planet: {mass: 0 kg}}\n"),
        ["config field `modes.masses.planet.mass` = 0 kg is out of range: valid range is > 0 kg"]
    );
    assert_eq!(
        errors("  planet_angles: [0 deg, 400 deg]\n"),
        ["config field `modes.planet_angles[1]` = 400 is out of range: valid range is [0°, 360°)"]
    );
    assert_eq!(
        errors("  planet_angles: []\n"),
        [
            "config field `modes.planet_angles` = 0 planets is out of range: valid range is 1 to 12 planets"
        ]
    );
    assert_eq!(
        errors("  planet_angles: [0 deg, 120 deg, 120 deg]\n"),
        [
            "config field `modes.planet_angles[2]`: 120.0000° repeats `modes.planet_angles[1]`; the angles must be distinct"
        ]
    );
}

#[test]
fn malformed_values_and_unknown_fields_name_the_field() {
    // The section's line in the file (the preset, a blank line, `modes:`).
    let line = OH58_4PLANET_YAML.lines().count() + 3;
    assert_eq!(
        errors("  supports: {sun: rigid}\n"),
        [format!(
            "config field `modes.supports.sun`: `rigid`: expected `fixed` or a map with `translational` and/or `torsional` at line {line} column 19"
        )]
    );
    assert_eq!(
        errors("  supports: {sun: {translational: stiff}}\n"),
        [format!(
            "config field `modes.supports.sun.translational`: expected `fixed` or a translational stiffness: `stiff` is not a translational stiffness: expected a number followed by a unit (N/m, N/mm, N/um, N/µm) at line {line} column 35"
        )]
    );
    assert_eq!(
        errors("  supports: {carrier: {torsional: 5}}\n"),
        [format!(
            "config field `modes.supports.carrier.torsional`: expected `fixed` or a torsional stiffness: `5` has no unit: a torsional stiffness needs one of N*m/rad, N·m/rad, N m/rad at line {line} column 35"
        )]
    );
    assert_eq!(
        errors("  mesh_stifness: {sun_planet: 5e8 N/m}\n"),
        [format!(
            "config field `modes.mesh_stifness`: unknown field `mesh_stifness`, expected one of `mesh_stiffness`, `pressure_angles`, `planet_angles`, `supports`, `masses` at line {line} column 3"
        )]
    );
    assert_eq!(
        errors("  supports: {sun: {translation: 1e8 N/m}}\n"),
        [format!(
            "config field `modes.supports.sun.translation`: unknown field `translation`, expected `translational` or `torsional` at line {line} column 20"
        )]
    );
}

#[test]
fn overrides_reach_the_modal_model_and_fixed_is_accepted_for_both_parts() {
    let cfg = with_modes(
        "  mesh_stiffness: {sun_planet: 5e8 N/m, ring_planet: 6e8 N/m}\n\
         \x20 supports:\n\
         \x20   ring: {translational: 1e8 N/m}\n\
         \x20   sun: fixed\n\
         \x20   planet: {torsional: fixed}\n\
         \x20 masses:\n\
         \x20   ring: {mass: 2 kg, polar_moment_of_inertia: 0.05 kg*m^2}\n\
         \x20   planet: {mass: 0.7 kg, polar_moment_of_inertia: 1e-3 kg*m^2}\n",
    );
    let set = gear_set(&cfg);
    // Nothing comes from the FE: the sun is held (its mass is not needed), the rest is given.
    assert!(!modes::needs_tables(&cfg, &set));
    let p = modes::parameters(&cfg, &set, None).unwrap();
    assert_eq!(p.sun_planet_stiffness, 5e8);
    assert_eq!(p.ring_planet_stiffness, 6e8);
    assert_eq!(p.ring.translational, Hold::Spring(1e8));
    // The part left out keeps the model's default: the ring's rotation held.
    assert_eq!(p.ring.torsional, Hold::Fixed);
    assert_eq!(
        (p.sun.translational, p.sun.torsional),
        (Hold::Fixed, Hold::Fixed)
    );
    assert_eq!(p.planet.torsional, Hold::Fixed);
    assert_eq!(
        p.planet.translational,
        Hold::Spring(cfg.bearings.planet.translational_stiffness.si())
    );
    assert_eq!(p.sun.mass, None);
    assert_eq!(
        p.sources["supports.ring"],
        "modes, else held at its rim (model)"
    );
    let a = modes::analyse(&cfg.name, &p).unwrap();
    // Ring x, y and each planet's radial and tangential coordinates (the presets hold the
    // carrier in translation too: bearings.carrier: fixed).
    assert_eq!(a.degrees_of_freedom, 2 + 2 * 4);
    // Without the override of a value that needs the FE, the error says which.
    let cfg = with_modes("  mesh_stiffness: {sun_planet: 5e8 N/m}\n");
    assert_eq!(
        modes::run(&cfg, None).unwrap_err().to_string(),
        "modes: `modes.mesh_stiffness.ring_planet` comes from the FE tables by default; give it in the config's `modes:` section or compute the tables"
    );
    let cfg = with_modes("  mesh_stiffness: {sun_planet: 5e8 N/m, ring_planet: 5e8 N/m}\n");
    assert_eq!(
        modes::run(&cfg, None).unwrap_err().to_string(),
        "modes: `modes.masses.sun.mass` is needed (that member moves) and was neither given nor available from the FE tables"
    );
}
