//! TEST GOAL (issue 3, bad input): a mesh density that gives degenerate elements, a gear whose
//! profile self-intersects and a singular system (no support) each fail with an error that
//! names the gear and the cause.

use gearbox_twin::config::{FeSettings, GearboxConfig};
use gearbox_twin::fe::mesher::mesh_gear;
use gearbox_twin::fe::tables::plane_material;
use gearbox_twin::fe::{FeError, System};
use gearbox_twin::geometry::GearSet;

fn setup() -> (GearboxConfig, GearSet) {
    let cfg = GearboxConfig::default_preset();
    let set = GearSet::new(&cfg).unwrap();
    (cfg, set)
}

#[test]
fn unbalanced_mesh_density_is_reported_as_degenerate_elements_of_the_gear() {
    let (cfg, set) = setup();
    // Two elements across and along the flank but 32 along the half root land: the mapped
    // sector folds where the rows of the root land crowd into the space.
    let s = FeSettings {
        elements_across_tooth: 2,
        elements_along_flank: 2,
        elements_along_fillet: 1,
        elements_on_root_land: 32,
        elements_in_rim: 1,
        refined_teeth: 2,
        ..cfg.fe.clone()
    };
    let err = mesh_gear(&set.sun, &s).unwrap_err();
    assert!(
        matches!(&err, FeError::DegenerateElement { gear, ratio, .. } if gear == "sun" && *ratio < 0.05),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(text.starts_with("sun: degenerate element"), "{text}");
}

#[test]
fn self_intersecting_profile_is_reported_with_the_gear() {
    let (cfg, set) = setup();
    // Extending the sun's tip 8% beyond its outer diameter makes the two flanks cross.
    let mut g = set.sun.clone();
    g.tip_radius *= 1.08;
    let err = mesh_gear(&g, &cfg.fe).unwrap_err();
    assert!(
        matches!(&err, FeError::SelfIntersectingProfile { gear, .. } if gear == "sun"),
        "{err:?}"
    );
    assert!(
        err.to_string().starts_with(
            "sun: the tooth profile self-intersects: the flank crosses the tooth axis"
        ),
        "{err}"
    );
}

#[test]
fn unsupported_gear_is_reported_as_a_singular_system() {
    let (cfg, set) = setup();
    let mut gm = mesh_gear(&set.planet, &cfg.fe).unwrap();
    // Release the bore's rigid body: the planet can move freely, K is singular.
    gm.map.bodies[0].held = false;
    let mut sys = System::new("planet", &gm.mesh, &gm.map).unwrap();
    sys.assemble_into(&gm.mesh, &plane_material(&cfg)).unwrap();
    let err = sys.factorize().unwrap_err();
    assert!(
        matches!(&err, FeError::Singular { gear, .. } if gear == "planet"),
        "{err:?}"
    );
    assert!(
        err.to_string().starts_with("planet: singular system:"),
        "{err}"
    );
    assert!(
        err.to_string()
            .contains("rigid-body motion is not restrained"),
        "{err}"
    );
}
