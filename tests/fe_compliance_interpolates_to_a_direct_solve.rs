//! TEST GOAL: the tables' roll interpolation of the structural (FE, depth h) compliance agrees
//! with a direct FE solve at positions between the 21 roll samples (issue 15, item 8). The
//! reference is the same FE model solved with the load and the probe exactly there (no table):
//! the difference is interpolation error alone. Sun, default mesh.
//!
//! Tolerances (all 0.3%, the bound for the pitch point):
//! - the pitch-point tooth compliance (structural part + the Weber–Banaschek near field,
//!   a = 0.2 mm) against the direct solve plus the same near field (measured +0.005%; the
//!   bilinear interpolation this replaced was 0.95% low, its structural part 1.23%, the pitch
//!   point falling at sample 10.49, midway between samples 10 and 11);
//! - the structural part at every midpoint between samples on the diagonal, load = probe
//!   (measured ≤ 0.17%, at the ends of the flank; bilinear: 0.6–1.26% low);
//! - off the diagonal and on the neighbouring teeth, as a fraction of the diagonal value
//!   (measured ≤ 0.15%; bilinear ≤ 0.69%).

use gearbox_twin::config::GearboxConfig;
use gearbox_twin::fe::tables::{Flank, FlankPoint, GearModel, LoadSpread, plane_material};
use gearbox_twin::geometry::GearSet;

fn pt(roll: f64) -> FlankPoint {
    FlankPoint {
        flank: Flank::Positive,
        roll,
    }
}

#[test]
fn sun_compliance_between_roll_samples_matches_a_direct_solve() {
    let cfg = GearboxConfig::default_preset();
    let set = GearSet::new(&cfg).unwrap();
    let b = set.face_width;
    let rb = set.sun.base_radius;
    let mut model = GearModel::new(&set.sun, &cfg.fe, plane_material(&cfg)).unwrap();
    let t = model.tables(b).unwrap();
    let radius = |rho: f64| (rb * rb + rho * rho).sqrt();
    let direct = |m: &mut GearModel, load: f64, tooth: i64, at: f64| {
        m.structural_compliance_direct(
            Flank::Positive,
            radius(load),
            tooth,
            Flank::Positive,
            radius(at),
        )
        .unwrap()
            / b
    };
    // Pitch point: structural + near field.
    let pitch = rb * set.sun_planet.pressure_angle.tan();
    let n = t.roll.len();
    let s = (pitch - t.roll[0]) / (t.roll[n - 1] - t.roll[0]) * (n - 1) as f64;
    let near = t.near_field(0.0, LoadSpread::Hertz { half_width: 2.0e-4 });
    let table = t.structural_compliance(pt(pitch), pt(pitch), 0) + near;
    let reference = direct(&mut model, pitch, 0, pitch) + near;
    let e_pitch = table / reference - 1.0;
    println!(
        "pitch point at sample {s:.3}: table {table:.5e} m/N, direct {reference:.5e} m/N, error {:+.3}%",
        e_pitch * 100.0
    );
    // Diagonal midpoints.
    let mut worst_diag: f64 = 0.0;
    for i in 0..n - 1 {
        let rho = 0.5 * (t.roll[i] + t.roll[i + 1]);
        let (tv, dv) = (
            t.structural_compliance(pt(rho), pt(rho), 0),
            direct(&mut model, rho, 0, rho),
        );
        let e = tv / dv - 1.0;
        worst_diag = worst_diag.max(e.abs());
        println!(
            "diagonal midpoint {i}.5: table {tv:.5e}, direct {dv:.5e}, error {:+.3}%",
            e * 100.0
        );
    }
    // Off the diagonal and neighbouring teeth, at the pitch point's load.
    let dr = t.roll[1] - t.roll[0];
    let diag = direct(&mut model, pitch, 0, pitch);
    let mut worst_off: f64 = 0.0;
    for (tooth, off) in [
        (0, 0.5),
        (0, -0.5),
        (0, 1.3),
        (0, -2.7),
        (0, 6.2),
        (1, 0.0),
        (-1, 0.4),
        (2, -1.5),
    ] {
        let at = pitch + off * dr;
        let (tv, dv) = (
            t.structural_compliance(pt(pitch), pt(at), tooth),
            direct(&mut model, pitch, tooth, at),
        );
        let e = (tv - dv) / diag;
        worst_off = worst_off.max(e.abs());
        println!(
            "tooth {tooth:+}, probe {off:+.1} spacings: table {tv:.5e}, direct {dv:.5e}, error {:+.3}% of the diagonal",
            e * 100.0
        );
    }
    println!(
        "pitch {:+.3}%, worst diagonal midpoint {:.3}%, worst off-diagonal {:.3}%",
        e_pitch * 100.0,
        worst_diag * 100.0,
        worst_off * 100.0
    );
    assert!(e_pitch.abs() <= 0.003, "pitch-point error {e_pitch}");
    assert!(worst_diag <= 0.003, "diagonal midpoint error {worst_diag}");
    assert!(worst_off <= 0.003, "off-diagonal error {worst_off}");
}
