//! TEST GOAL: mesh convergence of the sun's tables (issue 3): between the two finest density
//! levels used, the tooth compliance at the pitch point (structural part at depth h plus the
//! near field) changes by less than 1% and the largest fillet stress at the worst single-pair
//! load position by less than 2%. Levels scale every element count of the preset's `fe`
//! section by 1 and 1.5 (measured after issue 15's two-block sector mesh and diagonal
//! interpolation: 0.043% and 0.63% between them; the whole fillet's convergence is
//! tests/fe_fillet_stress_converges_along_the_whole_fillet.rs).

mod common;

use gearbox_twin::config::GearboxConfig;
use gearbox_twin::fe::report::max_fillet_stress;
use gearbox_twin::fe::tables::{Flank, FlankPoint, GearModel, LoadSpread, plane_material};
use gearbox_twin::geometry::GearSet;

#[test]
fn sun_compliance_and_fillet_stress_converge_with_the_mesh() {
    let cfg = GearboxConfig::default_preset();
    let set = GearSet::new(&cfg).unwrap();
    let material = plane_material(&cfg);
    let pitch = set.sun.base_radius * set.sun_planet.pressure_angle.tan();
    // Worst single-pair position of the sun (its highest point of single contact).
    let line = set.centre_distance * set.sun_planet.pressure_angle.sin();
    let lp = (set.planet.tip_radius.powi(2) - set.planet.base_radius.powi(2)).sqrt();
    let hpstc = line - lp + set.base_pitch;
    let a = 2.0e-4; // Hertz half-width at the operating load [m]
    let p = |roll| FlankPoint {
        flank: Flank::Positive,
        roll,
    };
    let mut results = Vec::new();
    for f in [1.0, 1.5] {
        let s = common::scaled_fe(&cfg.fe, f);
        let t = GearModel::new(&set.sun, &s, material)
            .unwrap()
            .tables(set.face_width)
            .unwrap();
        let c = t.flank_compliance(p(pitch), p(pitch), 0, LoadSpread::Hertz { half_width: a });
        let (sigma, _) = max_fillet_stress(&t, hpstc);
        println!(
            "level ×{f}: {} equations, compliance {c:.5e} m/N, fillet stress {sigma:.5e} Pa/N",
            t.equations
        );
        results.push((c, sigma));
    }
    let n = results.len();
    let (c1, s1) = results[n - 2];
    let (c2, s2) = results[n - 1];
    let dc = (c2 - c1).abs() / c2;
    let ds = (s2 - s1).abs() / s2;
    println!(
        "finest two levels: compliance {:.3}%, fillet stress {:.3}%",
        dc * 100.0,
        ds * 100.0
    );
    assert!(dc < 0.01, "compliance changes by {dc}");
    assert!(ds < 0.02, "fillet stress changes by {ds}");
}

/// TEST GOAL: the near-contact correction makes the tooth compliance independent of where the
/// FE takes over: with the FE displacement read at depth h = 0.6, 0.9 and 1.2 mm plus the
/// Weber–Banaschek approach between the surface and that depth, the pitch-point compliance of
/// the sun agrees within 1% (the structural part alone changes by ~8% over the same range).
#[test]
fn sun_compliance_does_not_depend_on_the_fe_depth() {
    let cfg = GearboxConfig::default_preset();
    let set = GearSet::new(&cfg).unwrap();
    let pitch = set.sun.base_radius * set.sun_planet.pressure_angle.tan();
    let p = |roll| FlankPoint {
        flank: Flank::Positive,
        roll,
    };
    let mut model = GearModel::new(&set.sun, &cfg.fe, plane_material(&cfg)).unwrap();
    let mut values = Vec::new();
    for h in [0.6e-3, 0.9e-3, 1.2e-3] {
        model.settings.contact_depth = gearbox_twin::units::Length(h);
        let t = model.tables(set.face_width).unwrap();
        let (c, s) = (
            t.flank_compliance(
                p(pitch),
                p(pitch),
                0,
                LoadSpread::Hertz { half_width: 2.0e-4 },
            ),
            t.structural_compliance(p(pitch), p(pitch), 0),
        );
        println!(
            "h = {:.1} mm: compliance {c:.5e} m/N (structural {s:.5e})",
            h * 1e3
        );
        values.push(c);
    }
    let (lo, hi) = values
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(
        (hi - lo) / hi < 0.01,
        "compliance varies by {}",
        (hi - lo) / hi
    );
}
