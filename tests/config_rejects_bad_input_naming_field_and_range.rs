//! TEST GOAL: bad configuration is rejected with a message that names the field and its valid
//! range (issue 2); the embedded presets are valid. Reference: the messages themselves, exact.

mod common;

use common::*;
use gearbox_twin::config::{GearboxConfig, OH58_3PLANET_YAML, OH58_4PLANET_YAML};
use gearbox_twin::geometry::GearSet;

fn errors(text: &str) -> Vec<String> {
    GearboxConfig::from_yaml_str(text)
        .expect_err("must be rejected")
        .iter()
        .map(|e| e.to_string())
        .collect()
}

#[test]
fn presets_are_valid_and_carry_the_papers_data() {
    for text in [OH58_4PLANET_YAML, OH58_3PLANET_YAML] {
        let cfg = GearboxConfig::from_yaml_str(text).expect("preset");
        GearSet::new(&cfg).expect("preset geometry");
        assert_eq!(cfg.bearings.planet.translational_stiffness.si(), 87.6e6);
        assert_eq!(cfg.damping.mass_coefficient.si(), 479.0);
        assert_eq!(cfg.damping.stiffness_coefficient.si(), 1.2e-7);
        assert_eq!(cfg.material.youngs_modulus.si(), 207e9);
        assert_eq!(cfg.gears.face_width.si(), 0.0254);
        assert_eq!(cfg.operating_point.input_torque.si(), 1412.0);
        assert_eq!(cfg.solver.time_step.si(), 5e-5);
    }
    assert_eq!(four_planet().layout.planet_angles.len(), 4);
    assert_eq!(three_planet().layout.planet_angles.len(), 3);
    assert_eq!(GearboxConfig::default_preset(), four_planet());
}

#[test]
fn negative_teeth() {
    let text = preset_with("  sun:\n    teeth: 27", "  sun:\n    teeth: -27");
    assert_eq!(
        errors(&text),
        ["config field `gears.sun.teeth` = -27 is out of range: valid range is an integer ≥ 6"]
    );
}

#[test]
fn zero_teeth() {
    let text = preset_with("  planet:\n    teeth: 35", "  planet:\n    teeth: 0");
    assert_eq!(
        errors(&text),
        ["config field `gears.planet.teeth` = 0 is out of range: valid range is an integer ≥ 6"]
    );
}

#[test]
fn zero_face_width() {
    let text = preset_with("face_width: 25.4 mm", "face_width: 0 mm");
    assert_eq!(
        errors(&text),
        ["config field `gears.face_width` = 0 m is out of range: valid range is > 0 m"]
    );
}

#[test]
fn missing_unit() {
    let text = preset_with("face_width: 25.4 mm", "face_width: 25.4");
    assert_eq!(
        errors(&text),
        [
            "config field `gears.face_width`: `25.4` has no unit: a length needs one of m, mm, um, µm, in at line 9 column 15"
        ]
    );
}

#[test]
fn wrong_unit() {
    let text = preset_with("youngs_modulus: 207 GPa", "youngs_modulus: 207 kg");
    let e = errors(&text);
    assert!(
        e[0].starts_with("config field `material.youngs_modulus`: unit `kg` is not a pressure unit: use one of Pa, kPa, MPa, GPa"),
        "{e:?}"
    );
}

#[test]
fn unknown_field() {
    let text = preset_with(
        "face_width: 25.4 mm\n",
        "face_width: 25.4 mm\n  helix_angle: 0 deg\n",
    );
    assert_eq!(
        errors(&text),
        [
            "config field `gears.helix_angle`: unknown field `helix_angle`, expected one of `face_width`, `sun`, `planet`, `ring` at line 10 column 3"
        ]
    );
}

#[test]
fn modules_and_pressure_angles_with_different_base_pitches() {
    let text = preset_with(
        "operating_pressure_angle: 20.19 deg",
        "operating_pressure_angle: 22 deg",
    );
    let cfg = GearboxConfig::from_yaml_str(&text).expect("each field is in range");
    let err = GearSet::new(&cfg).expect_err("base pitches differ");
    assert_eq!(
        err.to_string(),
        "config field `meshes.ring_planet.operating_pressure_angle`: the meshes have different base pitches: \
         π·m·cos α = 8.19230 mm (sun–planet) and 8.09185 mm (ring–planet) differ by 1.226%, valid range is at most 0.1%"
    );
}

#[test]
fn out_of_range_values_are_all_reported_at_once() {
    let text = preset_with("poissons_ratio: 0.3", "poissons_ratio: 0.5").replacen(
        "time_step: 5e-5 s",
        "time_step: 0 s",
        1,
    );
    assert_eq!(
        errors(&text),
        [
            "config field `material.poissons_ratio` = 0.5 is out of range: valid range is [0, 0.5)",
            "config field `solver.time_step` = 0 s is out of range: valid range is 0 s < time_step ≤ 1e-3 s",
        ]
    );
}

#[test]
fn inconsistent_diameters() {
    let text = preset_with("root_diameter: 70.55 mm", "root_diameter: 90 mm");
    assert_eq!(
        errors(&text),
        [
            "config field `gears.sun.root_diameter`: 90.0000 mm must be less than `gears.sun.outer_diameter` = 84.0700 mm"
        ]
    );
}

/// Torque of either sign (issue 15, item 7): a braking torque (coast flanks) is a valid
/// operating point; beyond the one bound, ±config::MAX_INPUT_TORQUE = ±10 000 N·m, or not
/// finite, it is rejected naming the field and that range.
#[test]
fn input_torque_of_either_sign_within_the_one_bound() {
    use gearbox_twin::config::MAX_INPUT_TORQUE;
    let braking = preset_with("input_torque: 1412 N*m", "input_torque: -1412 N*m");
    let cfg = GearboxConfig::from_yaml_str(&braking).expect("a braking torque is valid");
    assert_eq!(cfg.operating_point.input_torque.si(), -1412.0);
    let edge = preset_with("input_torque: 1412 N*m", "input_torque: -10000 N*m");
    assert!(GearboxConfig::from_yaml_str(&edge).is_ok());
    assert_eq!(MAX_INPUT_TORQUE, 10_000.0);
    for (value, shown) in [("-10001 N*m", "-10001"), ("20000 N*m", "20000")] {
        let text = preset_with("input_torque: 1412 N*m", &format!("input_torque: {value}"));
        assert_eq!(
            errors(&text),
            [format!(
                "config field `operating_point.input_torque` = {shown} N*m is out of range: \
                 valid range is a finite value in [-10000, 10000] N*m"
            )]
        );
    }
}
