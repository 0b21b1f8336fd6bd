//! TEST GOAL: the FE influence tables of the OH-58 set (default `fe` settings of the preset)
//! validate against the references of issue 3:
//! - single tooth-pair stiffness at the pitch point of both meshes within ±20% of ISO 6336-1's
//!   c'_th·C_B (no C_M: a 2D FE is compared with the theoretical value, formulas.md);
//! - mean mesh stiffness over a mesh cycle within ±25% of ISO's c_γα = c'(0.75 ε_α + 0.25);
//! - the sun's largest fillet stress at its worst single-pair load position within ±20% of
//!   ISO 6336-3 method B σ_F0 with Y_B = 1 (issue 15, decision 2: see that test);
//! - the contact half-width at the pitch point (discretised contact of the two flanks with the
//!   tables' near field) equal to Hertz's within 2%.
//!
//! Load: the preset's 1412 N·m on the sun shared by its four planets (w ≈ 395 N/mm).

use gearbox_twin::config::GearboxConfig;
use gearbox_twin::fe::report::{self, MeshId};
use gearbox_twin::fe::tables::Tables;
use gearbox_twin::geometry::GearSet;
use std::sync::OnceLock;

fn setup() -> &'static (GearboxConfig, GearSet, Tables) {
    static S: OnceLock<(GearboxConfig, GearSet, Tables)> = OnceLock::new();
    S.get_or_init(|| {
        let cfg = GearboxConfig::default_preset();
        let set = GearSet::new(&cfg).unwrap();
        let tables = Tables::compute(&cfg, &set).unwrap();
        (cfg, set, tables)
    })
}

#[test]
fn single_pair_stiffness_at_the_pitch_point_is_within_20_percent_of_iso() {
    let (cfg, set, tables) = setup();
    for id in [MeshId::SunPlanet, MeshId::RingPlanet] {
        let m = report::mesh_stiffness(cfg, set, tables, id);
        let ratio = m.fe_single / m.iso_single;
        println!(
            "{id:?}: FE {:.3}, ISO c'th·CB {:.3} N/(mm·µm), ratio {ratio:.3}",
            m.fe_single, m.iso_single
        );
        assert!((ratio - 1.0).abs() <= 0.20, "{id:?}: ratio {ratio}");
    }
}

#[test]
fn mean_mesh_stiffness_is_within_25_percent_of_iso() {
    let (cfg, set, tables) = setup();
    for id in [MeshId::SunPlanet, MeshId::RingPlanet] {
        let m = report::mesh_stiffness(cfg, set, tables, id);
        let ratio = m.fe_mean / m.iso_mean;
        println!(
            "{id:?}: FE mean {:.3}, ISO c_γα {:.3} N/(mm·µm), ratio {ratio:.3}",
            m.fe_mean, m.iso_mean
        );
        assert!((ratio - 1.0).abs() <= 0.25, "{id:?}: ratio {ratio}");
    }
}

#[test]
fn pitch_point_contact_half_width_equals_hertz_within_2_percent() {
    let (cfg, set, tables) = setup();
    for id in [MeshId::SunPlanet, MeshId::RingPlanet] {
        let h = report::pitch_half_width(cfg, set, tables, id);
        let ratio = h.computed / h.hertz;
        println!(
            "{id:?}: a = {:.5} mm, Hertz {:.5} mm, ratio {ratio:.4}",
            h.computed * 1e3,
            h.hertz * 1e3
        );
        assert!((ratio - 1.0).abs() <= 0.02, "{id:?}: ratio {ratio}");
    }
}

/// Reference: ISO 6336-3 method B σ_F0 with the rim thickness factor Y_B = 1 (issue 15,
/// decision 2); tolerance ±20% (method B's own spread against FE and test rigs).
/// Why Y_B = 1: the paper's sun bore is a rigid circle that clamps the rim, and the FE's root
/// stress barely moves with rim thickness (359.8 MPa at s_R 15.3 mm, 358.6 MPa at 6.7 mm,
/// docs/fe.md), whereas ISO's Y_B (1.306 at this s_R/h_t) describes a thin rim free to bend
/// on a compliant hub. That figure stays in the report as `iso_stress_thin_rim`.
#[test]
fn sun_root_stress_is_within_20_percent_of_iso_6336_3_with_rigid_bore() {
    let (cfg, set, tables) = setup();
    let r = report::sun_root_stress(cfg, set, tables);
    let ratio = r.fe_stress / r.iso_stress;
    println!(
        "sun: FE {:.1} MPa at r = {:.3} mm, ISO σF0 (YB = 1) {:.1} MPa (YF {:.3} YS {:.3}), ratio {ratio:.3}; thin rim YB {:.3}: {:.1} MPa, ratio {:.3}",
        r.fe_stress * 1e-6,
        r.worst_radius * 1e3,
        r.iso_stress * 1e-6,
        r.iso.y_f,
        r.iso.y_s,
        r.iso.y_b,
        r.iso_stress_thin_rim * 1e-6,
        r.fe_stress / r.iso_stress_thin_rim
    );
    assert!((ratio - 1.0).abs() <= 0.20, "ratio {ratio}");
}
