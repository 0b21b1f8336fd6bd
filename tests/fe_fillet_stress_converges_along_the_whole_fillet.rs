//! TEST GOAL: the sun's fillet stress converges with the mesh along the WHOLE fillet (issue 15,
//! item 8), not only at its peak. Reference: the finest level of a sweep that scales every
//! element count of the preset's `fe` section by ×1, ×1.5, ×2 and ×3 (392 376 equations); a ×4
//! level (695 200 equations, ~1 GB, left out to spare the shared machine) differed from ×3 by
//! at most 1.1% at any of the 21 points (t = 1.0) when measured, so ×3 is a reference to ~1%.
//! Load: a unit normal line load on the positive flank at roll sample 10 (near the pitch point)
//! and at sample 15 (the case); both fillets of the loaded tooth (tension and compression side), 21 points
//! t = 0…1 (flank junction → root).
//!
//! Tolerances (pointwise, relative to the reference at that point):
//! - ×2 within 2.5% of ×3 (measured ≤ 1.71%, at t = 1.0);
//! - ×1, the default mesh, within 4% (measured ≤ 3.1%, at t = 0.9), and its largest
//!   tensile stress within 1.5% of the reference's (measured +0.79% and +1.05%).
//!
//! Not covered: a load low on the flank (sample 5, ~1 mm above the fillet start) puts the
//! point load's own local field on the top of the fillet: there ×1 is 33% above ×3 at t = 0
//! and 5% at t = 0.15 (9% / 1% at ×1.5), converging like a point load does; from t = 0.2 on
//! it is within 3.3%.
//!
//! Before the fix (one logical rectangle per sector, the cut/root-land junction a side point)
//! the same sweep gave, at t = 0.85 with the load at sample 15, 489 / 524 / 550 / 568 / 581
//! (×1…×5, Pa per N/m) against 619 now at ×3: ×2 was 4.6% off ×3 and ×1 11% off, so this test fails
//! on that mesher.

mod common;

use gearbox_twin::config::GearboxConfig;
use gearbox_twin::fe::tables::{Flank, GearModel, plane_material};
use gearbox_twin::geometry::GearSet;

/// Stresses [Pa per N/m] at `ts` for each (load sample, fillet side), in that order.
fn sweep_level(cfg: &GearboxConfig, set: &GearSet, f: f64, ts: &[f64]) -> Vec<Vec<f64>> {
    let mut m = GearModel::new(
        &set.sun,
        &common::scaled_fe(&cfg.fe, f),
        plane_material(cfg),
    )
    .unwrap();
    let (_, radius) = m.roll_samples();
    let mut out = Vec::new();
    for sample in [10, 15] {
        for side in Flank::BOTH {
            out.push(
                m.fillet_stress_direct(Flank::Positive, radius[sample], side, ts)
                    .unwrap(),
            );
        }
    }
    println!(
        "×{f}: {} equations, worst Jacobian ratio {:.3}",
        m.system.equations(),
        m.mesh.quality.worst_jacobian_ratio
    );
    out
}

#[test]
fn sun_fillet_stress_converges_along_the_whole_fillet() {
    let cfg = GearboxConfig::default_preset();
    let set = GearSet::new(&cfg).unwrap();
    let ts: Vec<f64> = (0..=20).map(|m| m as f64 / 20.0).collect();
    let levels = [1.0, 1.5, 2.0, 3.0];
    let results: Vec<Vec<Vec<f64>>> = levels
        .iter()
        .map(|&f| sweep_level(&cfg, &set, f, &ts))
        .collect();
    let reference = &results[levels.len() - 1];
    let cases = [
        "sample 10, +side",
        "sample 10, −side",
        "sample 15, +side",
        "sample 15, −side",
    ];
    let mut worst = vec![0.0f64; levels.len()];
    for (c, name) in cases.iter().enumerate() {
        println!("{name}: t, then σ/σ_ref − 1 [%] at ×1, ×1.5, ×2 (σ_ref at ×3 [Pa per N/m])");
        for (m, t) in ts.iter().enumerate() {
            let r = reference[c][m];
            let rel: Vec<f64> = (0..levels.len())
                .map(|l| results[l][c][m] / r - 1.0)
                .collect();
            for l in 0..levels.len() {
                worst[l] = worst[l].max(rel[l].abs());
            }
            println!(
                "  t {t:.2}: {:+6.2} {:+6.2} {:+6.2}   ({r:.2})",
                rel[0] * 100.0,
                rel[1] * 100.0,
                rel[2] * 100.0
            );
        }
    }
    println!(
        "largest pointwise deviation from ×3: ×1 {:.2}%, ×1.5 {:.2}%, ×2 {:.2}%",
        worst[0] * 100.0,
        worst[1] * 100.0,
        worst[2] * 100.0
    );
    assert!(worst[2] <= 0.025, "×2 deviates from ×3 by {}", worst[2]);
    assert!(worst[0] <= 0.04, "×1 deviates from ×3 by {}", worst[0]);
    for c in [0, 2] {
        let peak = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let dp = peak(&results[0][c]) / peak(&reference[c]) - 1.0;
        println!("{}: peak tension ×1 vs ×3 {:+.2}%", cases[c], dp * 100.0);
        assert!(dp.abs() <= 0.015, "{}: peak off by {dp}", cases[c]);
    }
}
