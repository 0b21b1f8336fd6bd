//! TEST GOAL: the mesh stiffness is not an input: it emerges from the FE influence tables and
//! the contact LCP inside the dynamic model, and its variation over a mesh cycle follows the
//! geometry. The run is quasi-static: sun at 10 rad/s (mesh frequency 34 Hz, far below the
//! model's first natural frequency, > 1 kHz), nominal torque 1412 N·m, 4 planets, no errors;
//! the mesh of planet 1 is observed over two mesh cycles. References and tolerances:
//! - the geometry's contact ratio ε (computed by `geometry` from the tooth dimensions): the
//!   fraction of time with two loaded pairs is ε − 1. Under load pairs touch slightly before
//!   the theoretical start of contact (tooth deflection), so it may exceed ε − 1 by up to
//!   0.03 and fall below it by at most 0.01 (one step is 0.003 of a cycle);
//! - two pairs in parallel are stiffer than one: the double-zone stiffness is 1.3–2.0 × the
//!   single-zone one (2 for equal pairs; less because the double-zone pairs sit near tip and
//!   root, where a tooth is softest);
//! - the FE report's mesh stiffness (`fe::report::mesh_stiffness`: the same tables, solved as
//!   a static compliance problem along the line of action, without the dynamic model): the
//!   model's mean stiffness within 5%;
//! - ISO 6336-1 (method B): mean mesh stiffness c_γα = c'(0.75 ε + 0.25) within 15% (ISO's c'
//!   is an empirical fit for solid spur gears; the FE tables are within 20% of it at the
//!   pitch point, tests/fe_tables_match_iso_6336.rs, and the mean adds the ε weighting);
//! - the static transmission error of the mesh (its approach along the line of action,
//!   load / stiffness at constant load) is larger in the single zone than in the double
//!   zone by the stiffness ratio, within 5%.

mod common;

use common::*;
use gearbox_twin::fe::{iso6336, report};
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::model::{Model, StepInput};

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn mesh_stiffness_varies_with_the_contact_ratio() {
    let cfg = four_planet();
    let set = gear_set(&cfg);
    let tables = tables(&cfg);
    let mut model = Model::new(&cfg, &tables).unwrap();
    model.set_errors(&ManufacturingErrors::default()).unwrap();
    let speed = 10.0;
    let input = StepInput {
        sun_speed: speed,
        sun_torque: cfg.operating_point.input_torque.si(),
    };
    let dt = model.time_step();
    let mesh_period = 1.0 / set.kinematics_at(speed).mesh_frequency;
    for _ in 0..(0.05 / dt) as usize {
        model.step(&input).unwrap();
    }
    let steps = (2.0 * mesh_period / dt).round() as usize;
    for (ring, id) in [
        (false, report::MeshId::SunPlanet),
        (true, report::MeshId::RingPlanet),
    ] {
        let mesh = if ring {
            &set.ring_planet
        } else {
            &set.sun_planet
        };
        let (mut single, mut double) = (vec![], vec![]);
        let (mut approach_single, mut approach_double) = (vec![], vec![]);
        for _ in 0..steps {
            model.step(&input).unwrap();
            let pairs: Vec<_> = model
                .contacts()
                .filter(|c| c.planet == 0 && c.ring == ring && c.load > 0.0)
                .collect();
            let load: f64 = pairs.iter().map(|c| c.load).sum();
            // Perfect involutes: every loaded pair of a mesh has the same rigid overlap.
            let approach = -pairs
                .iter()
                .map(|c| c.rigid_gap)
                .fold(f64::INFINITY, f64::min);
            if pairs.len() >= 2 {
                double.push(load / approach);
                approach_double.push(approach);
            } else {
                single.push(load / approach);
                approach_single.push(approach);
            }
        }
        let fraction = double.len() as f64 / steps as f64;
        let (k1, k2) = (mean(&single), mean(&double));
        let k_mean = (single.iter().sum::<f64>() + double.iter().sum::<f64>()) / steps as f64;
        let per_width = |k: f64| k / set.face_width / iso6336::STIFFNESS_UNIT;
        let reference = report::mesh_stiffness(&cfg, &set, &tables, id);
        let excess = fraction - (mesh.contact_ratio - 1.0);
        let name = if ring {
            "ring–planet"
        } else {
            "sun–planet"
        };
        eprintln!(
            "{name}: ε − 1 = {:.3}, two-pair fraction {fraction:.3}; single {:.2}, double {:.2} \
             (×{:.3}), mean {:.2} N/(mm·µm); FE report {:.2}, ISO c_γα {:.2}",
            mesh.contact_ratio - 1.0,
            per_width(k1),
            per_width(k2),
            k2 / k1,
            per_width(k_mean),
            reference.fe_mean,
            reference.iso_mean
        );
        assert!(
            (-0.01..=0.03).contains(&excess),
            "{name}: two-pair fraction {fraction:.3} against ε − 1 = {:.3}",
            mesh.contact_ratio - 1.0
        );
        assert!(
            (1.3..=2.0).contains(&(k2 / k1)),
            "{name}: double/single stiffness {:.3}",
            k2 / k1
        );
        let fe_ratio = per_width(k_mean) / reference.fe_mean;
        assert!(
            (fe_ratio - 1.0).abs() <= 0.05,
            "{name}: mean stiffness {:.2} against the FE report's {:.2} N/(mm·µm)",
            per_width(k_mean),
            reference.fe_mean
        );
        let iso_ratio = per_width(k_mean) / reference.iso_mean;
        assert!(
            (iso_ratio - 1.0).abs() <= 0.15,
            "{name}: mean stiffness {:.2} against ISO's {:.2} N/(mm·µm)",
            per_width(k_mean),
            reference.iso_mean
        );
        let te_ratio = mean(&approach_single) / mean(&approach_double);
        assert!(
            (te_ratio / (k2 / k1) - 1.0).abs() <= 0.05,
            "{name}: approach single/double {te_ratio:.3} against the stiffness ratio {:.3}",
            k2 / k1
        );
    }
}
