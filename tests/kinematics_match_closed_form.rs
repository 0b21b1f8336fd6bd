//! TEST GOAL: planetary kinematics with the ring fixed, sun input, carrier output, against the
//! closed form ω_c = ω_s·Zs/(Zs+Zr), f_m = Zr·ω_c/2π (formulas.md) and DESIGN.md's numbers for
//! 1620 rpm: carrier 347.1 rpm, ratio 4.667, mesh frequency 572.8 Hz (±0.1%, the tolerance).

mod common;

use common::*;

const RPM: f64 = 2.0 * std::f64::consts::PI / 60.0;

#[test]
fn oh58_at_1620_rpm() {
    let set = gear_set(&four_planet());
    let k = set.kinematics;
    assert!((k.sun_speed / RPM - 1620.0).abs() < 1e-9);
    let close = |got: f64, want: f64| (got - want).abs() <= 1e-3 * want;
    assert!(
        close(k.carrier_speed / RPM, 347.1),
        "carrier {} rpm",
        k.carrier_speed / RPM
    );
    assert!(close(k.ratio, 4.667), "ratio {}", k.ratio);
    assert!(
        close(k.mesh_frequency, 572.8),
        "mesh frequency {} Hz",
        k.mesh_frequency
    );
}

#[test]
fn mesh_frequency_is_the_same_seen_from_sun_and_ring_and_planets_roll_without_slip() {
    let set = gear_set(&three_planet());
    let k = set.kinematics_at(200.0);
    let two_pi = 2.0 * std::f64::consts::PI;
    let from_sun = 27.0 * (k.sun_speed - k.carrier_speed) / two_pi;
    let from_ring = 99.0 * k.carrier_speed / two_pi;
    let from_planet = 35.0 * k.planet_speed_relative.abs() / two_pi;
    assert!((from_sun - from_ring).abs() < 1e-9 * from_ring);
    assert!((from_planet - from_ring).abs() < 1e-9 * from_ring);
    assert!((k.mesh_frequency - from_ring).abs() < 1e-9 * from_ring);
    // Stopped input: everything stands still.
    let k0 = set.kinematics_at(0.0);
    assert_eq!((k0.carrier_speed, k0.mesh_frequency), (0.0, 0.0));
}
