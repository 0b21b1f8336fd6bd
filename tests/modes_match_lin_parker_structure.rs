//! TEST GOAL: with equally spaced, identical planets, `modes` shows exactly the modal structure
//! that Lin & Parker 1999 (J. Vib. Acoust. 121:316, "Analytical characterization of the unique
//! properties of planetary gear free vibration") prove for their lumped model: rotational modes
//! of multiplicity 1, translational modes of multiplicity 2, planet modes of multiplicity N − 3
//! (none for N = 3), for N = 3, 4, 5; and the rigid-body (zero) modes exactly when nothing
//! holds the rotation.
//!
//! Counts (Lin & Parker §3): with every member on springs there are 3(N+3) coordinates,
//! 6 rotational frequencies, 6 translational pairs and 3 planet frequencies of multiplicity
//! N − 3. Each held central rotation removes one rotational frequency and each held central
//! translation one translational pair, so the dynamic model's support (ring held, carrier
//! rotation held: 3N + 5 coordinates) has 4 rotational frequencies, 5 translational pairs and
//! the same planet modes.
//!
//! Tolerances: repeated frequencies agree to 1e-6 relative (`MULTIPLICITY_TOLERANCE`); the
//! class definitions hold to 1e-6 of the mode's kinetic energy (`CLASS_TOLERANCE`); distinct
//! frequencies differ by more than 1e-6. Every parameter is given in the config, so no FE
//! tables are needed (and none are computed: the test passes `None`).

mod common;

use common::*;
use gearbox_twin::drivers::modes::{self, ModalAnalysis, ModeClass};

/// L&P-like parameters (their Table 1 magnitudes), everything in the `modes:` section.
fn section(planet_angles: &str, supports: &str) -> String {
    format!(
        "  mesh_stiffness: {{sun_planet: 5e8 N/m, ring_planet: 5e8 N/m}}\n\
         \x20 planet_angles: {planet_angles}\n\
         \x20 supports:\n{supports}\
         \x20 masses:\n\
         \x20   sun: {{mass: 0.4 kg, polar_moment_of_inertia: 4.9e-4 kg*m^2}}\n\
         \x20   ring: {{mass: 2.35 kg, polar_moment_of_inertia: 5.0e-2 kg*m^2}}\n\
         \x20   carrier: {{mass: 5.43 kg, polar_moment_of_inertia: 5.0e-2 kg*m^2}}\n\
         \x20   planet: {{mass: 0.66 kg, polar_moment_of_inertia: 1.1e-3 kg*m^2}}\n"
    )
}

/// Every member on springs, every rotation on a torsional spring.
const ALL_SPRINGS: &str = "    sun: {translational: 1e8 N/m, torsional: 1e5 N*m/rad}\n\
    \x20   ring: {translational: 1e8 N/m, torsional: 1.7e7 N*m/rad}\n\
    \x20   carrier: {translational: 1e8 N/m, torsional: 1e6 N*m/rad}\n\
    \x20   planet: {translational: 1e8 N/m, torsional: 0 N*m/rad}\n";

fn analyse(section: &str) -> ModalAnalysis {
    let cfg = with_modes(section);
    assert!(
        !modes::needs_tables(&cfg, &gear_set(&cfg)),
        "every value is given"
    );
    modes::run(&cfg, None).expect("modal analysis")
}

/// (multiplicity, count of frequencies) of one class.
fn structure(a: &ModalAnalysis, class: ModeClass) -> Vec<usize> {
    a.groups
        .iter()
        .filter(|g| g.class == class)
        .map(|g| g.multiplicity)
        .collect()
}

fn describe(a: &ModalAnalysis) -> String {
    a.groups
        .iter()
        .map(|g| {
            format!(
                "{:.3} Hz ×{} {:?} (nearest {:?}, {:.1e})",
                g.frequency_hz, g.multiplicity, g.class, g.nearest_class, g.violation
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn check_structure(a: &ModalAnalysis, n: usize, rotational: usize, translational: usize) {
    let d = describe(a);
    assert!(a.equally_spaced);
    assert_eq!(a.modes.len(), a.degrees_of_freedom, "{d}");
    assert!(a.modes.iter().all(|m| !m.rigid_body), "{d}");
    assert_eq!(
        structure(a, ModeClass::Rotational),
        vec![1; rotational],
        "N = {n}: rotational\n{d}"
    );
    assert_eq!(
        structure(a, ModeClass::Translational),
        vec![2; translational],
        "N = {n}: translational\n{d}"
    );
    let planet = if n > 3 { vec![n - 3; 3] } else { vec![] };
    assert_eq!(
        structure(a, ModeClass::Planet),
        planet,
        "N = {n}: planet\n{d}"
    );
    assert_eq!(structure(a, ModeClass::Mixed), Vec::<usize>::new(), "{d}");
    // Distinct frequencies are distinct beyond the tolerance (no accidental grouping).
    for w in a.groups.windows(2) {
        assert!(
            w[1].frequency_hz > w[0].frequency_hz * (1.0 + 1e-4),
            "{} and {} Hz are too close to tell apart\n{d}",
            w[0].frequency_hz,
            w[1].frequency_hz
        );
    }
}

#[test]
fn every_member_on_springs_gives_lin_parkers_multiplicities_for_3_4_5_planets() {
    for n in [3, 4, 5] {
        let a = analyse(&section(&equally_spaced_yaml(n), ALL_SPRINGS));
        assert_eq!(a.degrees_of_freedom, 3 * (n + 3), "N = {n}");
        check_structure(&a, n, 6, 6);
        // Lin & Parker's counts add up: 6 + 2·6 + 3(N − 3) = 3(N + 3).
        assert_eq!(6 + 2 * 6 + 3 * (n - 3), a.degrees_of_freedom);
    }
}

#[test]
fn the_dynamic_models_supports_give_the_reduced_structure_for_3_4_5_planets() {
    // Ring held, carrier held (the presets' `bearings.carrier: fixed` and its rotation), sun
    // rotation free (the model's zero rotational bearing), bearings from `bearings:`. Lin &
    // Parker's counts for the reduced set: 4 rotational modes, 4 translational pairs and
    // 3(N − 3) planet modes, 4 + 2·4 + 3(N − 3) = 3N + 3.
    let supports = "    ring: fixed\n";
    for n in [3, 4, 5] {
        let a = analyse(&section(&equally_spaced_yaml(n), supports));
        assert_eq!(a.degrees_of_freedom, 3 * n + 3, "N = {n}");
        check_structure(&a, n, 4, 4);
    }
    // A carrier on a bearing of its own (translation free) adds its translational pair.
    let supports = "    ring: fixed\n\
                    \x20   carrier: {translational: 87.6e6 N/m, torsional: fixed}\n";
    for n in [3, 4, 5] {
        let a = analyse(&section(&equally_spaced_yaml(n), supports));
        assert_eq!(a.degrees_of_freedom, 3 * n + 5, "N = {n}");
        check_structure(&a, n, 4, 5);
    }
}

#[test]
fn diametrically_opposed_planet_pairs_keep_the_classes_but_split_the_pairs() {
    // The 4-planet preset's layout (0°, 91.43°, 180°, 271.43°): two diametrically opposed
    // pairs. As Lin & Parker showed for unequally spaced planets (J. Sound Vib. 233, 2000),
    // opposed pairs keep every mode in one of the three classes (the opposed planets' loads on
    // the central members cancel as for equal spacing), but the translational pairs split.
    let a = analyse(&section(
        "[0 deg, 91.428571 deg, 180 deg, 271.428571 deg]",
        ALL_SPRINGS,
    ));
    let d = describe(&a);
    assert!(!a.equally_spaced);
    assert_eq!(a.modes.len(), 21);
    assert_eq!(structure(&a, ModeClass::Rotational), vec![1; 6], "{d}");
    assert_eq!(structure(&a, ModeClass::Translational), vec![1; 12], "{d}");
    assert_eq!(structure(&a, ModeClass::Planet), vec![1; 3], "{d}");
    assert_eq!(structure(&a, ModeClass::Mixed), Vec::<usize>::new(), "{d}");
    // The pairs split by more than the multiplicity tolerance (here by 0.1% to 1.5%).
    let trans: Vec<f64> = a
        .groups
        .iter()
        .filter(|g| g.class == ModeClass::Translational)
        .map(|g| g.frequency_hz)
        .collect();
    for pair in trans.chunks(2) {
        assert!(pair[1] / pair[0] - 1.0 > 1e-4, "{pair:?}\n{d}");
    }
}

#[test]
fn general_unequal_spacing_mixes_the_classes_and_says_so() {
    // No symmetry left (0°, 85°, 190°, 265°): the shapes fit no class; `modes` reports them
    // as mixed, with the class each comes closest to and by how much it misses it.
    let a = analyse(&section("[0 deg, 85 deg, 190 deg, 265 deg]", ALL_SPRINGS));
    let d = describe(&a);
    assert!(!a.equally_spaced);
    assert!(a.groups.iter().all(|g| g.multiplicity == 1), "{d}");
    let mixed: Vec<_> = a
        .groups
        .iter()
        .filter(|g| g.class == ModeClass::Mixed)
        .collect();
    assert!(mixed.len() >= a.groups.len() / 2, "{d}");
    for g in mixed {
        assert!(
            g.nearest_class != ModeClass::Mixed && g.violation > 1e-6,
            "{d}"
        );
    }
}

fn rigid_modes(supports: &str) -> (usize, f64) {
    let a = analyse(&section(&equally_spaced_yaml(3), supports));
    let rigid: Vec<_> = a.modes.iter().filter(|m| m.rigid_body).collect();
    for m in &rigid {
        assert_eq!(m.frequency_hz, 0.0);
        assert_eq!(a.groups[m.group].class, ModeClass::Rotational);
    }
    let first_elastic = a
        .modes
        .iter()
        .find(|m| !m.rigid_body)
        .map_or(f64::NAN, |m| m.frequency_hz);
    (rigid.len(), first_elastic)
}

#[test]
fn rigid_body_modes_appear_exactly_when_nothing_holds_the_rotation() {
    let springs = |sun: &str, ring: &str, carrier: &str| {
        format!(
            "    sun: {{translational: 1e8 N/m, torsional: {sun}}}\n\
             \x20   ring: {{translational: 1e8 N/m, torsional: {ring}}}\n\
             \x20   carrier: {{translational: 1e8 N/m, torsional: {carrier}}}\n\
             \x20   planet: {{translational: 1e8 N/m, torsional: 0 N*m/rad}}\n"
        )
    };
    let free = "0 N*m/rad";
    // Nothing holds any rotation: the whole set turns rigidly, and (a planetary being a
    // two-degree-of-freedom differential) the sun and ring also turn against each other about
    // a still carrier: two zero modes, one repeated zero frequency.
    let (count, first) = rigid_modes(&springs(free, free, free));
    assert_eq!(count, 2);
    assert!(first > 100.0, "first elastic mode {first} Hz");
    // One rotation held (the ring, on a spring or rigidly): the set turns as a reducer.
    for ring in ["1.7e7 N*m/rad", "fixed"] {
        let (count, first) = rigid_modes(&springs(free, ring, free));
        assert_eq!(count, 1, "ring torsion {ring}");
        assert!(first > 100.0, "first elastic mode {first} Hz");
    }
    // Two rotations held: nothing turns freely.
    let (count, _) = rigid_modes(&springs(free, "fixed", "fixed"));
    assert_eq!(count, 0);
    let (count, _) = rigid_modes(&springs("1e5 N*m/rad", "1.7e7 N*m/rad", free));
    assert_eq!(count, 0);
    // A torsional spring on the planets (relative to the carrier) holds the differential but
    // not the rigid rotation.
    let planet_held = springs(free, free, free).replace(
        "planet: {translational: 1e8 N/m, torsional: 0 N*m/rad}",
        "planet: {translational: 1e8 N/m, torsional: 1e4 N*m/rad}",
    );
    let (count, _) = rigid_modes(&planet_held);
    assert_eq!(count, 1);
}
