//! TEST GOAL: the derived gear geometry (generating rack and profile shifts computed from the
//! configuration, DESIGN.md §3) reproduces the OH-58 data of the paper's Table 1, its profiles
//! have the involute property, the fillets join the flanks smoothly, and the meshes are tight.
//! References: Table 1 of the paper (the root diameters, which the generating tools cut, to
//! 0.05 mm as the issue sets: the table lists them to 0.01 mm; the outer diameters of sun and
//! planet and the ring's minor diameter are configuration inputs, blank dimensions, so they are
//! checked against the configuration, not counted as reproduced); the base pitch of Table 1's
//! operating modules and pressure angles, π·m_w·cos α_w of each mesh (their 1.5e-4 disagreement
//! as the tolerance), and measured on the drawn profiles as the normal distance between two
//! successive flanks; involute geometry (normal tangent to the base circle); the meshes'
//! backlash measured on the drawn profiles, not from the formula that derived the shifts.

mod common;

use common::*;
use gearbox_twin::config::GearboxConfig;
use gearbox_twin::geometry::{GearKind, Segment};
use std::f64::consts::PI;

/// Extreme radii of the sampled outline (not the radii stored in the gear).
fn outline_radii(gear: &gearbox_twin::geometry::Gear) -> (f64, f64) {
    let radii: Vec<f64> = gear.outline(60).iter().map(|p| p[0].hypot(p[1])).collect();
    let min = radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let max = radii.iter().cloned().fold(0.0, f64::max);
    (min, max)
}

#[test]
fn every_generated_table1_diameter_is_reproduced_within_0_05_mm() {
    let set = gear_set(&four_planet());
    let tol = 0.05e-3;
    let (sun_min, _) = outline_radii(&set.sun);
    let (planet_min, _) = outline_radii(&set.planet);
    let (_, ring_max) = outline_radii(&set.ring);
    // The root diameters come out of simulating the tools (the sun-planet difference of the
    // listed roots fixes x_s - x_p; each root itself, and the ring's, is generated).
    let cases = [
        ("sun root", 2.0 * sun_min, 70.55e-3),
        ("planet root", 2.0 * planet_min, 91.54e-3),
        ("ring root", 2.0 * ring_max, 284.1e-3),
    ];
    for (name, got, table) in cases {
        assert!(
            (got - table).abs() <= tol,
            "{name}: {:.4} mm vs Table 1 {:.4} mm",
            got * 1e3,
            table * 1e3
        );
    }
}

#[test]
fn blank_diameters_are_cut_where_the_configuration_puts_them() {
    // Not a reproduction of Table 1 (these are the configuration's values, copied from it):
    // the drawn outline's tips and the ring's minor circle lie where configured.
    let cfg = four_planet();
    let set = gear_set(&cfg);
    let (_, sun_max) = outline_radii(&set.sun);
    let (_, planet_max) = outline_radii(&set.planet);
    let (ring_min, _) = outline_radii(&set.ring);
    for (name, got, configured) in [
        ("sun outer", 2.0 * sun_max, 84.07e-3),
        ("planet outer", 2.0 * planet_max, 105.0e-3),
        ("ring minor", 2.0 * ring_min, 271.8e-3),
    ] {
        assert!(
            (got - configured).abs() < 1e-9,
            "{name}: {:.6} mm drawn vs {:.6} mm configured",
            got * 1e3,
            configured * 1e3
        );
    }
}

#[test]
fn generating_rack_is_9_diametral_pitch_and_reference_diameters_are_round_inches() {
    // DESIGN.md §3: a 9 DP, 22.5° rack makes the sun and ring reference diameters 3 in and 11 in.
    // The module is derived from the meshes' base pitch (given to 4 digits): 1e-4 relative.
    let set = gear_set(&four_planet());
    assert!(
        (set.rack.diametral_pitch - 9.0).abs() < 9.0 * 1e-4,
        "DP = {}",
        set.rack.diametral_pitch
    );
    assert!((2.0 * set.sun.reference_radius / 0.0254 - 3.0).abs() < 3e-4);
    assert!((2.0 * set.ring.reference_radius / 0.0254 - 11.0).abs() < 11e-4);
    // Tight meshes: profile shifts near DESIGN.md's x_s = 0.40, x_p = 0.12, x_r = −0.35 (its
    // stated sums, to their 3 digits).
    let tight = gear_set(&zero_backlash());
    assert!((tight.sun.profile_shift + tight.planet.profile_shift - 0.5225).abs() < 0.005);
    assert!((tight.ring.profile_shift - tight.planet.profile_shift + 0.476).abs() < 0.005);
    assert!(
        (tight.sun.profile_shift - 0.40).abs() < 0.01
            && (tight.planet.profile_shift - 0.12).abs() < 0.01
    );
}

/// The active flank's radial range [form circle, tip] (the ring's tip is its minor circle).
fn flank_range(g: &gearbox_twin::geometry::Gear) -> (f64, f64) {
    (
        g.form_radius.min(g.tip_radius),
        g.form_radius.max(g.tip_radius),
    )
}

/// The normal distance between two successive same-hand flanks of the drawn profile (teeth 0
/// and 1), measured from the point at radius `r0` of tooth 0's flank along that flank's normal,
/// the normal found by finite differences of the drawn flank (not from the code's normals or
/// radii); `None` when the normal leaves tooth 1's active flank.
fn drawn_normal_pitch(g: &gearbox_twin::geometry::Gear, r0: f64) -> Option<f64> {
    let flank = |tooth: usize, r: f64| {
        let p = g.profile.involute_point(r);
        let a = tooth as f64 * g.angular_pitch() + p.angle;
        [r * a.cos(), r * a.sin()]
    };
    let p0 = flank(0, r0);
    let h = 1e-7;
    let (a, b) = (flank(0, r0 - h), flank(0, r0 + h));
    let t = [b[0] - a[0], b[1] - a[1]];
    let n = [-t[1] / t[0].hypot(t[1]), t[0] / t[0].hypot(t[1])];
    // Tooth 1's flank crosses the normal line where the cross product changes sign.
    let cross = |r: f64| {
        let q = flank(1, r);
        (q[0] - p0[0]) * n[1] - (q[1] - p0[1]) * n[0]
    };
    let (lo_r, hi_r) = flank_range(g);
    let k = 400;
    let rs: Vec<f64> = (0..=k)
        .map(|i| lo_r + (hi_r - lo_r) * i as f64 / k as f64)
        .collect();
    let w = rs
        .windows(2)
        .find(|w| cross(w[0]).signum() != cross(w[1]).signum())?;
    let (mut lo, mut hi) = (w[0], w[1]);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if cross(mid).signum() == cross(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let q = flank(1, 0.5 * (lo + hi));
    Some((q[0] - p0[0]).hypot(q[1] - p0[1]))
}

#[test]
fn all_three_gears_have_table1s_base_pitch_on_the_drawn_profiles() {
    let set = gear_set(&four_planet());
    // Table 1: operating module and pressure angle of each mesh.
    let sun_planet = PI * 2.868e-3 * 24.6f64.to_radians().cos();
    let ring_planet = PI * 2.778e-3 * 20.19f64.to_radians().cos();
    assert!((sun_planet - ring_planet).abs() < 2e-4 * sun_planet);
    let table = 0.5 * (sun_planet + ring_planet);
    assert!(
        (set.base_pitch - table).abs() < 2e-4 * table,
        "base pitch {} m vs Table 1 {table} m",
        set.base_pitch
    );
    for g in [&set.sun, &set.planet, &set.ring] {
        let (a, b) = flank_range(g);
        let mut measured = 0;
        for i in 0..10 {
            let r0 = a + (0.05 + 0.1 * i as f64) * (b - a);
            let Some(pitch) = drawn_normal_pitch(g, r0) else {
                continue;
            };
            assert!(
                (pitch - table).abs() < 2e-4 * table,
                "{} at r = {:.3} mm: drawn normal pitch {:.6} mm vs Table 1 {:.6} mm",
                g.name,
                r0 * 1e3,
                pitch * 1e3,
                table * 1e3
            );
            measured += 1;
        }
        // The active flank is longer than a base pitch: several points have both ends on it.
        assert!(
            measured >= 3,
            "{}: only {measured} pitches measured",
            g.name
        );
    }
}

#[test]
fn involute_normals_are_tangent_to_the_base_circle() {
    let set = gear_set(&four_planet());
    for gear in [&set.sun, &set.planet, &set.ring] {
        let points = gear.profile.sample(80);
        let involute: Vec<_> = points
            .iter()
            .filter(|p| p.segment == Segment::Involute)
            .collect();
        assert!(involute.len() >= 70);
        for p in involute {
            // Distance from the centre to the normal line |P × n| must equal the base radius.
            let lever = (p.position[0] * p.normal[1] - p.position[1] * p.normal[0]).abs();
            assert!(
                ((lever - gear.base_radius) / gear.base_radius).abs() < 1e-9,
                "{} at r = {:.4} mm: {lever} vs {}",
                gear.name,
                p.radius * 1e3,
                gear.base_radius
            );
            // The normal must also be perpendicular to the sampled curve (independent of the formula).
            let h = 1e-6;
            let q = gear.profile.involute_point(p.radius + h).position;
            let o = gear.profile.involute_point(p.radius - h).position;
            let t = [q[0] - o[0], q[1] - o[1]];
            let cos = (t[0] * p.normal[0] + t[1] * p.normal[1]) / t[0].hypot(t[1]);
            assert!(
                cos.abs() < 1e-6,
                "{}: normal not perpendicular to the flank ({cos})",
                gear.name
            );
        }
    }
}

#[test]
fn fillet_joins_flank_and_root_with_continuous_tangent() {
    let set = gear_set(&four_planet());
    for gear in [&set.sun, &set.planet, &set.ring] {
        let start = gear.profile.fillet_point(0.0).expect("fillet start");
        let flank = gear.profile.involute_point(gear.form_radius);
        let gap =
            (start.position[0] - flank.position[0]).hypot(start.position[1] - flank.position[1]);
        assert!(
            gap < 1e-9,
            "{}: fillet starts {gap:e} m off the involute",
            gear.name
        );
        let turn = (start.normal[0] * flank.normal[1] - start.normal[1] * flank.normal[0])
            .asin()
            .abs();
        assert!(
            turn < 1e-6,
            "{}: tangent jumps by {turn:e} rad at the form circle",
            gear.name
        );

        let end = gear.profile.fillet_point(1.0).expect("fillet end");
        assert!(
            (end.radius - gear.root_radius).abs() < 1e-9,
            "{}: fillet ends off the root circle",
            gear.name
        );
        let radial = [end.position[0] / end.radius, end.position[1] / end.radius];
        let turn = (end.normal[0] * radial[1] - end.normal[1] * radial[0]).abs();
        assert!(
            turn < 1e-6,
            "{}: fillet not tangent to the root circle ({turn:e})",
            gear.name
        );

        // The fillet is smooth in between: consecutive normals turn by small steps only.
        let points = gear.profile.sample(200);
        let fillet: Vec<_> = points
            .iter()
            .filter(|p| p.segment == Segment::Fillet)
            .collect();
        for w in fillet.windows(2) {
            let turn = (w[0].normal[0] * w[1].normal[1] - w[0].normal[1] * w[1].normal[0]).abs();
            assert!(turn < 0.05, "{}: fillet kinks by {turn} rad", gear.name);
        }
    }
}

#[test]
fn no_undercut_and_active_profiles_lie_on_the_involute() {
    let set = gear_set(&four_planet());
    for gear in [&set.sun, &set.planet] {
        assert!(
            gear.form_radius > gear.base_radius,
            "{}: involute starts below the base circle",
            gear.name
        );
        // Every fillet point stays below the form circle: the trochoid does not cut the flank.
        let max_fillet = gear
            .profile
            .sample(200)
            .iter()
            .filter(|p| p.segment == Segment::Fillet)
            .map(|p| p.radius)
            .fold(0.0, f64::max);
        assert!(
            max_fillet <= gear.form_radius * (1.0 + 1e-12),
            "{}: fillet rises above the form circle",
            gear.name
        );
    }
    let (sp, rp) = (&set.sun_planet, &set.ring_planet);
    // Planet: the sun's tip and the ring's tip both contact above the planet's form circle.
    assert!(sp.planet_start_of_active_profile > set.planet.form_radius);
    assert!(
        rp.planet_start_of_active_profile > set.planet.form_radius,
        "ring tip reaches the planet fillet"
    );
    // Sun: the planet's tip contacts above the sun's form circle.
    assert!(sp.mate_limit_of_active_profile > set.sun.form_radius);
    // Ring: the planet's tip contacts inside (below) the ring's form circle.
    assert_eq!(set.ring.kind, GearKind::Internal);
    assert!(
        rp.mate_limit_of_active_profile < set.ring.form_radius,
        "planet tip reaches the ring fillet"
    );
    for m in [sp, rp] {
        assert!(
            m.contact_ratio > 1.2 && m.contact_ratio < 2.0,
            "{}: contact ratio {}",
            m.name,
            m.contact_ratio
        );
    }
}

/// Normal gaps on the two flanks of planet 1's teeth facing the mate, measured on the drawn
/// outlines in the assembled position: (gap on one side, gap on the other).
fn flank_gaps(set: &gearbox_twin::geometry::GearSet, ring: bool) -> (f64, f64) {
    let p1 = &set.planets[0];
    let centre = [
        set.centre_distance * p1.angle.cos(),
        set.centre_distance * p1.angle.sin(),
    ];
    let planet = placed_outline(&set.planet, centre, p1.tooth_axis_angle, 300);
    let (mate, pitch_radius, material_left) = if ring {
        let rot = set.ring_space_axis_angle + set.ring.angular_pitch() / 2.0;
        (
            placed_outline(&set.ring, [0.0, 0.0], rot, 300),
            set.ring.base_radius / set.ring_planet.pressure_angle.cos(),
            false,
        )
    } else {
        (
            placed_outline(&set.sun, [0.0, 0.0], 0.0, 300),
            set.sun.base_radius / set.sun_planet.pressure_angle.cos(),
            true,
        )
    };
    // Only the mesh zone: within 8 mm of the pitch point on the x axis (planet 1 at 0°).
    let pitch_point = [pitch_radius, 0.0];
    let near = |p: &[f64; 2]| (p[0] - pitch_point[0]).hypot(p[1] - pitch_point[1]) < 8e-3;
    let (mut upper, mut lower) = (f64::INFINITY, f64::INFINITY);
    // The mate's boundary a little beyond the zone, so that every planet point finds its edge.
    let mate = edges_where(&mate, |q| {
        (q[0] - pitch_point[0]).hypot(q[1] - pitch_point[1]) < 11e-3
    });
    for p in planet.iter().filter(|p| near(p)) {
        let d = signed_distance(*p, &mate, material_left);
        if p[1] >= 0.0 {
            upper = upper.min(d)
        } else {
            lower = lower.min(d)
        }
    }
    (upper, lower)
}

#[test]
fn meshes_are_backlash_free_at_the_operating_centre_distance() {
    // Zero configured backlash: the planet touches the sun and the ring on both flanks at once
    // (no gap, no overlap) to within 0.2 µm, the polygon sampling error being far smaller.
    let set = gear_set(&zero_backlash());
    for ring in [false, true] {
        let (a, b) = flank_gaps(&set, ring);
        assert!(
            a.abs() < 0.2e-6 && b.abs() < 0.2e-6,
            "ring={ring}: flank gaps {a:e} m and {b:e} m"
        );
    }
}

#[test]
fn configured_backlash_appears_between_the_drawn_flanks() {
    // 0.1 mm circumferential backlash at the operating pitch circle = 0.1 mm · cos α_w normal
    // clearance, split between the two flanks; measured within 0.5 µm.
    // The preset has 0.1 mm in both meshes; give the ring mesh 0.06 mm to tell them apart.
    let text = preset_with(
        "operating_pressure_angle: 20.19 deg\n    backlash: 0.1 mm",
        "operating_pressure_angle: 20.19 deg\n    backlash: 0.06 mm",
    );
    let cfg = GearboxConfig::from_yaml_str(&text).expect("config with backlash");
    let set = gear_set(&cfg);
    for (ring, backlash, alpha) in [
        (false, 0.1e-3, set.sun_planet.pressure_angle),
        (true, 0.06e-3, set.ring_planet.pressure_angle),
    ] {
        let (a, b) = flank_gaps(&set, ring);
        let normal = backlash * alpha.cos();
        assert!(
            a > 0.0 && b > 0.0,
            "ring={ring}: a flank overlaps ({a:e}, {b:e})"
        );
        assert!(
            (a + b - normal).abs() < 0.5e-6,
            "ring={ring}: gaps {a:e} + {b:e} vs {normal:e}"
        );
    }
}

#[test]
fn tooth_thickness_follows_the_involute_function() {
    // Closed form: s(r) = 2r(ψ_b − inv α(r)) with ψ_b from the reference thickness
    // m0(π/2 + 2x tan α0); checked at the reference circle (1e-12 relative).
    let set = gear_set(&four_planet());
    let (m0, a0) = (set.rack.module, set.rack.pressure_angle);
    for gear in [&set.sun, &set.planet] {
        let s = gear
            .tooth_thickness(gear.reference_radius)
            .expect("reference circle on the flank");
        let expected = m0 * (PI / 2.0 + 2.0 * gear.profile_shift * a0.tan());
        assert!(
            (s - expected).abs() < 1e-12,
            "{}: {s} vs {expected}",
            gear.name
        );
    }
    // The ring's teeth: space width m0(π/2 + 2 x_r tan α0) at the reference circle.
    let r = &set.ring;
    let s = r
        .tooth_thickness(r.reference_radius)
        .expect("ring reference circle on the flank");
    let space = m0 * (PI / 2.0 + 2.0 * r.profile_shift * a0.tan());
    assert!((s + space - PI * m0).abs() < 1e-12);
    // Outside the flank there is no thickness.
    assert!(set.sun.tooth_thickness(set.sun.tip_radius * 1.01).is_none());
}
