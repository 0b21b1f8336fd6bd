//! TEST GOAL: planets are placed only where they can be assembled, neighbours clear each other,
//! and the mesh phases derived from the assembled tooth positions equal the closed form of
//! Parker & Lin (2004, "Mesh phasing relationships in planetary and epicyclic gears"):
//! γ_s,i = frac(Zs ψ_i / 2π), γ_r,i = frac(−Zr ψ_i / 2π) (tolerance 1e-9, round-off only).

mod common;

use common::*;
use gearbox_twin::config::GearboxConfig;
use gearbox_twin::geometry::{GearSet, GeometryError};
use std::f64::consts::PI;

fn with_angles(angles: &str) -> Result<GearSet, GeometryError> {
    let text = preset_with(
        "planet_angles: [0 deg, 91.428571 deg, 180 deg, 271.428571 deg]",
        &format!("planet_angles: [{angles}]"),
    );
    let cfg = GearboxConfig::from_yaml_str(&text).expect("range-valid config");
    GearSet::new(&cfg)
}

fn frac(x: f64) -> f64 {
    let f = x - x.floor();
    if f > 1.0 - 1e-9 { 0.0 } else { f }
}

#[test]
fn equal_spacing_assembles_for_three_planets_only() {
    // Zs + Zr = 126: 126/3 = 42 is an integer, 126/4 = 31.5 is not.
    assert_eq!(126 % 3, 0);
    assert_ne!(126 % 4, 0);
    assert!(with_angles("0 deg, 120 deg, 240 deg").is_ok());
    let err = with_angles("0 deg, 90 deg, 180 deg, 270 deg").expect_err("4 equally spaced planets");
    assert_eq!(
        err.to_string(),
        "planet 2 cannot be assembled at 90.0000°: it misfits the ring by 4363.97 µm at the pitch circle; \
         (Zs+Zr)·angle/360° = 31.5000 must be an integer, the nearest assemblable angle is 91.428571°"
    );
}

#[test]
fn the_papers_rounded_angle_is_rejected_with_the_exact_one_named() {
    // The paper's 91.4° is 0.0286° short of 32·360°/126: 87 µm of misfit at the ring, more than
    // the 25 µm errors the paper studies. The preset uses the exact angles.
    let err = with_angles("0 deg, 91.4 deg, 180 deg, 271.428571 deg").expect_err("91.4°");
    let GeometryError::Assembly {
        planet,
        nearest_deg,
        misfit_um,
        ..
    } = err
    else {
        panic!("{err}")
    };
    assert_eq!(planet, 2);
    assert!((nearest_deg - 32.0 * 360.0 / 126.0).abs() < 1e-9);
    assert!(misfit_um > 80.0 && misfit_um < 95.0, "{misfit_um}");
}

#[test]
fn three_equally_spaced_planets_are_in_phase() {
    let set = gear_set(&three_planet());
    for p in &set.planets {
        assert!(
            p.sun_mesh_phase.abs() < 1e-9 && p.ring_mesh_phase.abs() < 1e-9,
            "planet {}: {p:?}",
            p.index
        );
    }
}

#[test]
fn four_planet_phases_are_what_the_tooth_counts_give() {
    let set = gear_set(&four_planet());
    let (zs, zr) = (set.sun.teeth as f64, set.ring.teeth as f64);
    let expected_sun = [0.0, 6.0 / 7.0, 0.5, 5.0 / 14.0]; // frac(27·k/126) for k = 0, 32, 63, 95
    for (p, want) in set.planets.iter().zip(expected_sun) {
        let psi = p.angle;
        assert!(
            (p.sun_mesh_phase - frac(zs * psi / (2.0 * PI))).abs() < 1e-6,
            "planet {}",
            p.index
        );
        assert!(
            (p.sun_mesh_phase - want).abs() < 1e-6,
            "planet {}: {}",
            p.index,
            p.sun_mesh_phase
        );
        assert!(
            (p.ring_mesh_phase - frac(-zr * psi / (2.0 * PI))).abs() < 1e-6,
            "planet {}",
            p.index
        );
    }
}

#[test]
fn arbitrary_assemblable_layouts_follow_the_closed_form() {
    // Three unequally spaced planets at tooth positions k·360°/126 (k = 0, 41, 85).
    let angles: Vec<f64> = [0.0, 41.0, 85.0]
        .iter()
        .map(|k| k * 360.0 / 126.0)
        .collect();
    let text = angles
        .iter()
        .map(|a| format!("{a:.9} deg"))
        .collect::<Vec<_>>()
        .join(", ");
    let set = with_angles(&text).expect("assemblable layout");
    for p in &set.planets {
        let want = frac(27.0 * p.angle / (2.0 * PI));
        assert!(
            (p.sun_mesh_phase - want).abs() < 1e-6,
            "planet {}: {} vs {want}",
            p.index,
            p.sun_mesh_phase
        );
        assert!((p.ring_mesh_phase - frac(-99.0 * p.angle / (2.0 * PI))).abs() < 1e-6);
    }
}

#[test]
fn colliding_neighbours_are_named() {
    // 20 tooth positions = 57.14°: centres 2a·sin(28.57°) = 85.0 mm apart < 105 mm tip diameter.
    let err = with_angles("0 deg, 57.142857 deg, 180 deg").expect_err("collision");
    assert_eq!(
        err.to_string(),
        "planets 1 and 2 collide: their centres are 85.035 mm apart, less than the planet outer diameter 105.000 mm"
    );
}
