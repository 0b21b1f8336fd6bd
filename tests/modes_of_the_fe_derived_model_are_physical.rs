//! TEST GOAL: by default `modes` linearises the dynamic model itself (DESIGN.md §3): the FE
//! mean mesh stiffness of each mesh (`fe::report::mesh_stiffness`, itself within 5% of the
//! model's mean stiffness, tests/model_mesh_stiffness_emerges_from_fe.rs), the FE masses and
//! inertias (`model::body_masses`, what `Model::new` uses), the bearings of the config, ring
//! held, carrier rotation held, the sun's rotation free: 3N + 5 coordinates, as the model has.
//! For both presets every frequency is positive and finite, with no rigid-body mode; the
//! 3-planet preset (equally spaced) has Lin & Parker's structure for these supports (4
//! rotational frequencies, 5 translational pairs, no planet modes, to the 1e-6 tolerances of
//! the module); the 4-planet preset (0°, 91.43°, 180°, 271.43°) is reported as not equally
//! spaced, and, its planets being diametrically opposed pairs, keeps the classes with every
//! translational pair split (4 + 10 + 3 frequencies of multiplicity 1). The CLI prints the same analysis as a table and as JSON. References: the model's
//! own parameter sources (equality, the same code path), Lin & Parker 1999 for the structure,
//! and, for the frequencies themselves (not only finite and positive): in a planet mode the
//! sun, ring and carrier stand still (Lin & Parker), so its frequencies are those of one planet
//! between a held sun and a held ring: the 3×3 eigenproblem written out here from Lin &
//! Parker's mesh deflections (δ_s = −ζ sin α_s − η cos α_s + u, δ_r = ζ sin α_r − η cos α_r − u,
//! bearing k_p on ζ and η, u = r_b θ), with the analysis' own stiffnesses, masses and angles as
//! inputs; tolerance 1e-6 relative on each of the 4-planet preset's 3 planet-mode frequencies.

mod common;

use common::*;
use gearbox_twin::drivers::modes::{self, Hold, ModeClass};
use gearbox_twin::fe::{cache, report};
use gearbox_twin::model::body_masses;
use std::path::Path;
use std::process::Command;

#[test]
fn the_presets_modes_use_the_models_parameters_and_are_positive_and_finite() {
    for (cfg, n) in [(three_planet(), 3), (four_planet(), 4)] {
        let set = gear_set(&cfg);
        assert!(modes::needs_tables(&cfg, &set));
        let (tables, _) =
            cache::load_or_compute(&cfg, &set, Path::new(env!("CARGO_TARGET_TMPDIR"))).unwrap();
        let a = modes::run(&cfg, Some(&tables)).unwrap();
        let p = &a.parameters;
        let per_width = |id| report::mesh_stiffness(&cfg, &set, &tables, id).fe_mean;
        let k = |v: f64| v / set.face_width / gearbox_twin::fe::iso6336::STIFFNESS_UNIT;
        assert!(
            (k(p.sun_planet_stiffness) / per_width(report::MeshId::SunPlanet) - 1.0).abs() < 1e-12
        );
        assert!(
            (k(p.ring_planet_stiffness) / per_width(report::MeshId::RingPlanet) - 1.0).abs()
                < 1e-12
        );
        let bodies = body_masses(&cfg, &tables);
        assert_eq!(p.sun.mass, Some(bodies.sun.mass));
        assert_eq!(
            p.planet.polar_moment_of_inertia,
            Some(bodies.planet.polar_moment_of_inertia)
        );
        // The presets hold the carrier: no mass, translation held.
        assert_eq!(p.carrier.mass, None);
        assert_eq!(p.carrier.translational, Hold::Fixed);
        assert_eq!(p.ring.translational, Hold::Fixed);
        assert_eq!(p.carrier.torsional, Hold::Fixed);
        assert_eq!(p.sun.torsional, Hold::Spring(0.0));
        assert_eq!(p.planet.translational, Hold::Spring(87.6e6));
        assert_eq!(p.sources["mesh_stiffness"], "fe (mean over a mesh cycle)");
        assert_eq!(a.degrees_of_freedom, 3 * n + 3);
        assert_eq!(a.modes.len(), 3 * n + 3);
        for m in &a.modes {
            assert!(
                m.frequency_hz.is_finite() && m.frequency_hz > 0.0 && !m.rigid_body,
                "mode {}: {} Hz",
                m.index,
                m.frequency_hz
            );
        }
        eprint!("{}", modes::report::table(&a));
        let count = |c: ModeClass, mult: usize| {
            a.groups
                .iter()
                .filter(|g| g.class == c && g.multiplicity == mult)
                .count()
        };
        if n == 3 {
            assert!(a.equally_spaced);
            assert_eq!(count(ModeClass::Rotational, 1), 4);
            // The carrier held (presets): 4 translational pairs, sun and planets'.
            assert_eq!(count(ModeClass::Translational, 2), 4);
            assert_eq!(a.groups.len(), 8);
        } else {
            // Diametrically opposed pairs: the classes survive, the translational pairs
            // split (tests/modes_match_lin_parker_structure.rs).
            assert!(!a.equally_spaced);
            assert_eq!(count(ModeClass::Rotational, 1), 4);
            assert_eq!(count(ModeClass::Translational, 1), 8);
            assert_eq!(count(ModeClass::Planet, 1), 3);
        }
    }
}

#[test]
fn planet_mode_frequencies_are_those_of_one_planet_between_held_sun_and_ring() {
    use nalgebra::{Matrix3, SymmetricEigen, Vector3};
    let cfg = four_planet();
    let set = gear_set(&cfg);
    let (tables, _) =
        cache::load_or_compute(&cfg, &set, Path::new(env!("CARGO_TARGET_TMPDIR"))).unwrap();
    let a = modes::run(&cfg, Some(&tables)).unwrap();
    let p = &a.parameters;
    let Hold::Spring(kp) = p.planet.translational else {
        panic!("planet bearing: {:?}", p.planet.translational)
    };
    let m = p.planet.mass.expect("planet mass");
    let j = p.planet.polar_moment_of_inertia.expect("planet inertia");
    let rb = p.planet.radius;
    let (sa, ca) = (p.sun_pressure_angle.sin(), p.sun_pressure_angle.cos());
    let (sr, cr) = (p.ring_pressure_angle.sin(), p.ring_pressure_angle.cos());
    let gs = Vector3::new(-sa, -ca, 1.0);
    let gr = Vector3::new(sr, -cr, -1.0);
    let k = Matrix3::from_diagonal(&Vector3::new(kp, kp, 0.0))
        + p.sun_planet_stiffness * gs * gs.transpose()
        + p.ring_planet_stiffness * gr * gr.transpose();
    // M^(-1/2) K M^(-1/2), M = diag(m, m, J / rb²).
    let s = Vector3::new(1.0 / m.sqrt(), 1.0 / m.sqrt(), rb / j.sqrt());
    let d = Matrix3::from_diagonal(&s);
    let mut expected: Vec<f64> = SymmetricEigen::new(d * k * d)
        .eigenvalues
        .iter()
        .map(|l| l.sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    expected.sort_by(f64::total_cmp);
    let mut planet: Vec<f64> = a
        .groups
        .iter()
        .filter(|g| g.class == ModeClass::Planet)
        .map(|g| g.frequency_hz)
        .collect();
    planet.sort_by(f64::total_cmp);
    assert_eq!(planet.len(), 3, "{planet:?}");
    for (got, want) in planet.iter().zip(&expected) {
        assert!(
            (got / want - 1.0).abs() < 1e-6,
            "planet modes {planet:?} Hz vs one planet between held sun and ring {expected:?} Hz"
        );
    }
}

fn bin(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .env("GEARBOX_TWIN_CACHE", env!("CARGO_TARGET_TMPDIR"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn the_cli_prints_a_table_and_json_and_names_bad_fields() {
    let three = format!("{}/config/oh58-3planet.yaml", env!("CARGO_MANIFEST_DIR"));
    let (ok, table, err) = bin(&["modes", "--config", &three]);
    assert!(ok, "{err}");
    assert!(table.contains("12 free coordinates of 18"), "{table}");
    assert!(
        table.contains("4 rotational, 4 translational, 0 planet, 0 mixed; 0 rigid-body modes"),
        "{table}"
    );
    let (ok, json, err) = bin(&["modes", "--config", &three, "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["degrees_of_freedom"], 12);
    assert_eq!(v["modes"].as_array().unwrap().len(), 12);
    assert_eq!(v["groups"].as_array().unwrap().len(), 8);
    assert_eq!(v["parameters"]["ring"]["translational"], "fixed");
    let first = &v["groups"][0];
    assert!(first["frequency_hz"].as_f64().unwrap() > 0.0);
    // The default config is the 4-planet preset.
    let (ok, json, err) = bin(&["modes", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["degrees_of_freedom"], 15);
    assert_eq!(v["equally_spaced"], false);

    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.yaml");
    std::fs::write(
        &bad,
        format!(
            "{}\nmodes:\n  supports: {{ring: {{torsional: -1 N*m/rad}}}}\n",
            gearbox_twin::config::OH58_4PLANET_YAML
        ),
    )
    .unwrap();
    let (ok, _, err) = bin(&["modes", "--config", bad.to_str().unwrap()]);
    assert!(!ok);
    assert_eq!(
        err.trim(),
        "error: config field `modes.supports.ring.torsional` = -1 N*m/rad is out of range: valid range is ≥ 0 N*m/rad"
    );
}
