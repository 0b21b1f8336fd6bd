//! TEST GOAL: the study's sensitivity variants (`study::sensitivity`) are what they say, and
//! the report shows what they change.
//! - The presets hold the carrier by a constraint (its x, y removed). That constraint is the
//!   rigid limit of a carrier on a bearing: against a 3 kg carrier on a support 10⁵× as stiff as
//!   the planets' bearings (a penalty model through the other code path), the sun and carrier
//!   mean bearing forces agree within 1% and their peaks within 2%, in normal conditions and
//!   with a 25 µm sun position error (4 planets, dt = 5e-5 s). Reference: the stiff model.
//! - Each variant changes what its label names, and nothing else.
//! - The variants run every case, and the report's sensitivity table lists exactly the
//!   findings that some variant decides otherwise, cell by cell, with each column's count.

mod common;

use gearbox_twin::config::{Bearing, Carrier, CarrierSupport, GearboxConfig};
use gearbox_twin::drivers::study::{self, sensitivity};
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::units::{LinearStiffness, Mass, Time};

/// Mean and peak of the sun and carrier bearing forces over 0.04 s after 0.03 s of settling.
fn sun_and_carrier(cfg: &GearboxConfig, errors: &ManufacturingErrors) -> [(f64, f64); 2] {
    let (mut model, input) = common::model_at_operating_point(cfg, errors);
    let dt = model.time_step();
    let steps = |s: f64| (s / dt).round() as usize;
    for _ in 0..steps(0.03) {
        model.step(&input).unwrap();
    }
    let mut acc = [(0.0, 0.0f64); 2];
    let n = steps(0.04);
    for _ in 0..n {
        let o = model.step(&input).unwrap();
        for (a, f) in acc.iter_mut().zip([o.sun.magnitude, o.carrier.magnitude]) {
            a.0 += f / n as f64;
            a.1 = a.1.max(f);
        }
    }
    acc
}

fn variant(label: &str) -> &'static sensitivity::Variant {
    sensitivity::VARIANTS
        .iter()
        .find(|v| v.label == label)
        .expect(label)
}

#[test]
fn the_held_carrier_is_the_limit_of_a_stiff_support() {
    let mut held = common::four_planet();
    held.solver.time_step = Time(5e-5);
    assert_eq!(held.bearings.carrier, CarrierSupport::Fixed);
    let mut stiff = held.clone();
    (variant("carrier on a bearing").apply)(&mut stiff);
    if let CarrierSupport::Bearing(b) = &mut stiff.bearings.carrier {
        b.translational_stiffness = LinearStiffness(b.translational_stiffness.si() * 1e5);
    }
    let sun_position = ManufacturingErrors {
        sun_position_x: 25e-6,
        ..Default::default()
    };
    for (case, errors) in [
        ("normal", ManufacturingErrors::default()),
        ("sun position 25 µm", sun_position),
    ] {
        let a = sun_and_carrier(&held, &errors);
        let b = sun_and_carrier(&stiff, &errors);
        for (body, (x, y)) in ["sun", "carrier"].iter().zip(a.iter().zip(&b)) {
            println!(
                "{case}, {body}: held mean {:.1} vs stiff {:.1} N, peak {:.1} vs {:.1} N",
                x.0, y.0, x.1, y.1
            );
            assert!((x.0 - y.0).abs() <= 0.01 * y.0, "{case}, {body} mean");
            assert!((x.1 - y.1).abs() <= 0.02 * y.1, "{case}, {body} peak");
        }
    }
}

#[test]
fn each_variant_changes_what_it_names() {
    let preset = common::four_planet();
    let planet_bearing = preset.bearings.planet;
    let on_bearing = |mass: f64| {
        (
            CarrierSupport::Bearing(planet_bearing),
            Some(Carrier {
                mass: Mass(mass),
                polar_moment_of_inertia: gearbox_twin::units::Inertia(0.02),
            }),
        )
    };
    let expected: [(&str, (CarrierSupport, Option<Carrier>)); 4] = [
        ("carrier held", (CarrierSupport::Fixed, None)),
        ("carrier on a bearing", on_bearing(3.0)),
        ("carrier on a bearing, mass halved", on_bearing(1.5)),
        ("carrier on a bearing, mass doubled", on_bearing(6.0)),
    ];
    for (label, (support, carrier)) in expected {
        let mut cfg = preset.clone();
        (variant(label).apply)(&mut cfg);
        assert_eq!(cfg.bearings.carrier, support, "{label}");
        assert_eq!(cfg.carrier, carrier, "{label}");
        // Nothing else changes.
        cfg.bearings.carrier = preset.bearings.carrier;
        cfg.carrier = preset.carrier;
        assert_eq!(cfg, preset, "{label}");
    }
    // A gearbox with a carrier bearing of its own keeps its bearing and mass.
    let own = Bearing {
        translational_stiffness: LinearStiffness(2e8),
        ..planet_bearing
    };
    let mut cfg = preset.clone();
    cfg.bearings.carrier = CarrierSupport::Bearing(own);
    cfg.carrier = Some(Carrier {
        mass: Mass(8.0),
        polar_moment_of_inertia: gearbox_twin::units::Inertia(0.1),
    });
    (variant("carrier on a bearing, mass halved").apply)(&mut cfg);
    assert_eq!(cfg.bearings.carrier, CarrierSupport::Bearing(own));
    assert_eq!(cfg.carrier.map(|c| c.mass.si()), Some(4.0));
}

#[test]
fn the_report_lists_what_the_variants_change() {
    let configs = common::paper_configs();
    let cases = study::paper_cases(&[4, 3]);
    let options = study::StudyOptions::paper();
    let results = study::run_study(&cases, &configs, options, 2, |_, _| {}).unwrap();
    let findings = study::findings::check_all(&results);
    let sensitivity = sensitivity::run(&cases, &configs, options, 2, |_, _| {}).unwrap();
    let variants = &sensitivity.variants;
    // The held carrier is the presets' own: that variant is skipped.
    assert_eq!(variants.len(), sensitivity::VARIANTS.len() - 1);
    assert!(variants.iter().all(|v| v.label != "carrier held"));
    assert_eq!(sensitivity.baseline, "a carrier held in translation");
    let report = study::report::markdown(&results, &findings, Some(&sensitivity), &[]);
    let section = report
        .split("## Sensitivity to what the paper does not give")
        .nth(1)
        .expect("the sensitivity section");
    // Every row of the table, cell by cell: the counts, then each finding some variant
    // decides otherwise, in the study's order.
    let count = |f: &[study::findings::Finding]| {
        format!("**{}**", study::findings::Tally::of(f).headline())
    };
    let mut expected = vec![format!(
        "| **findings held / failed / undecided** | {} | {} |",
        count(&findings),
        variants
            .iter()
            .map(|v| count(&v.findings))
            .collect::<Vec<_>>()
            .join(" | ")
    )];
    for f in &findings {
        let cells: Vec<study::findings::Verdict> = variants
            .iter()
            .map(|v| v.findings.iter().find(|g| g.id == f.id).unwrap().verdict)
            .collect();
        if cells.iter().any(|&h| h != f.verdict) {
            expected.push(format!(
                "| {} | {} | {} |",
                f.id,
                f.verdict.mark(),
                cells
                    .iter()
                    .map(|h| h.mark())
                    .collect::<Vec<_>>()
                    .join(" | ")
            ));
        }
    }
    let rows: Vec<&str> = section
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| finding |"))
        .collect();
    assert_eq!(rows, expected);
    let differing = expected.len() - 1;
    println!("{differing} findings depend on the carrier variants");
    // A floating carrier adds the carrier's own mode: some finding must move (if none did,
    // the variants would not be doing anything the report could show).
    assert!(differing > 0);
    assert!(section.contains(&format!(
        "{} of the {} findings come out the same in every variant",
        findings.len() - differing,
        findings.len()
    )));
}
