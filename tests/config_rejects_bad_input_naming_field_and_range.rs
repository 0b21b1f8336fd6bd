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
        assert_eq!(cfg.solver.time_step.si(), 1e-4);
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
        [
            "config field `gears.face_width` = 0 m is out of range: valid range is a finite value in (0, 2] m"
        ]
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
        "time_step: 1e-4 s",
        "time_step: 0 s",
        1,
    );
    assert_eq!(
        errors(&text),
        [
            "config field `material.poissons_ratio` = 0.5 is out of range: valid range is [0, 0.5)",
            "config field `solver.time_step` = 0 s is out of range: valid range is a finite value in [1e-6, 0.001] s",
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

/// Issue 20, item 6: values that overflow on unit conversion or make no physical sense are
/// refused with the field and its one range (config::*_RANGE / MAX_*, each bound's reason in a
/// comment there): 1e306 GPa is inf Pa; 1e300 m of face width, 1e300 1/s of damping and
/// 1.5e-10 s of time step were "valid" and gave all-zero or flat loads, or were refused only
/// later by `run` with another range. Each bound itself is accepted (exact edges).
#[test]
fn overflowing_and_unphysical_values_are_refused_with_the_one_range() {
    for (from, to, expected) in [
        (
            "youngs_modulus: 207 GPa",
            "youngs_modulus: 1e306 GPa",
            "config field `material.youngs_modulus` = inf Pa is out of range: valid range is a finite value in [1e8, 1.2e12] Pa",
        ),
        (
            "face_width: 25.4 mm",
            "face_width: 1e300 m",
            "config field `gears.face_width` = 1e300 m is out of range: valid range is a finite value in (0, 2] m",
        ),
        (
            "mass_coefficient: 479 1/s",
            "mass_coefficient: 1e300 1/s",
            "config field `damping.mass_coefficient` = 1e300 1/s is out of range: valid range is a finite value in [0, 1e5] 1/s",
        ),
        (
            "time_step: 1e-4 s",
            "time_step: 1.5e-10 s",
            "config field `solver.time_step` = 1.5e-10 s is out of range: valid range is a finite value in [1e-6, 0.001] s",
        ),
        (
            "input_torque: 1412 N*m",
            "input_torque: 1e300 N*m",
            "config field `operating_point.input_torque` = 1e300 N*m is out of range: valid range is a finite value in [-10000, 10000] N*m",
        ),
        (
            "input_speed: 1620 rpm",
            "input_speed: 1e6 rad/s",
            "config field `operating_point.input_speed` = 1e6 rad/s is out of range: valid range is a finite value in [0, 10000] rad/s",
        ),
        (
            "density: 7595 kg/m^3",
            "density: 1e300 kg/m^3",
            "config field `material.density` = 1e300 kg/m^3 is out of range: valid range is a finite value in [100, 22600] kg/m^3",
        ),
    ] {
        let text = preset_with(from, to);
        assert_eq!(errors(&text), [expected.to_string()], "{to}");
    }
    // The edges are valid.
    for (from, to) in [
        ("time_step: 1e-4 s", "time_step: 1e-6 s"),
        ("time_step: 1e-4 s", "time_step: 1e-3 s"),
        ("mass_coefficient: 479 1/s", "mass_coefficient: 1e5 1/s"),
        ("youngs_modulus: 207 GPa", "youngs_modulus: 1200 GPa"),
        ("input_speed: 1620 rpm", "input_speed: 10000 rad/s"),
    ] {
        let text = preset_with(from, to);
        GearboxConfig::from_yaml_str(&text).unwrap_or_else(|e| panic!("{to}: {e:?}"));
    }
}

/// Issue 20, item 10: a config file is read with a stated maximum (files::MAX_YAML_FILE_BYTES,
/// 1 MiB), so an endless device file fails at once instead of filling memory, and YAML nested
/// deeper than files::MAX_YAML_DEPTH (64) is refused before the parser sees it (100 000
/// brackets took 44.6 s to be refused). The errors file and the thresholds file share the
/// reader; here the config and the errors file.
#[test]
fn huge_endless_and_deeply_nested_files_are_refused_before_parsing() {
    use gearbox_twin::files::{MAX_YAML_DEPTH, MAX_YAML_FILE_BYTES};
    use gearbox_twin::manufacturing::ErrorsFile;
    assert_eq!((MAX_YAML_FILE_BYTES, MAX_YAML_DEPTH), (1 << 20, 64));
    let e = GearboxConfig::from_file(std::path::Path::new("/dev/zero")).unwrap_err();
    assert_eq!(
        e[0].to_string(),
        "config file /dev/zero: it is larger than the maximum of 1048576 bytes for this kind of file"
    );
    let deep = format!("name: {}", "[".repeat(100_000));
    assert_eq!(
        errors(&deep),
        ["config field `(document)`: line 1: nested deeper than 64 levels (the maximum accepted)"]
    );
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("errors.yaml");
    std::fs::write(&file, format!("planet_tangential: {}", "[".repeat(100_000))).unwrap();
    let e = ErrorsFile::from_file(&file).unwrap_err();
    assert!(e.contains("nested deeper than 64 levels"), "{e}");
    let e = ErrorsFile::from_file(std::path::Path::new("/dev/zero")).unwrap_err();
    assert!(e.contains("maximum of 1048576 bytes"), "{e}");
}
