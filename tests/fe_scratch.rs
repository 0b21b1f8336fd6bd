use gearbox_twin::config::GearboxConfig;
use gearbox_twin::fe::halfplane;
use gearbox_twin::fe::tables::{Flank, FlankPoint, GearModel, plane_material};
use gearbox_twin::geometry::GearSet;
#[test]
fn scratch() {
    let cfg = GearboxConfig::default_preset();
    let set = GearSet::new(&cfg).unwrap();
    let m = plane_material(&cfg);
    let b = set.face_width;
    let mut tabs = Vec::new();
    for g in [&set.sun, &set.planet] {
        let t = std::time::Instant::now();
        let mut model = GearModel::new(g, &cfg.fe, m).unwrap();
        let t1 = t.elapsed();
        let tab = model.tables(b).unwrap();
        println!(
            "{}: {} eq, L nnz {}, factor {:?} total {:?}",
            g.name,
            tab.equations,
            tab.factor_nonzeros,
            t1,
            t.elapsed()
        );
        tabs.push(tab);
    }
    let alpha = set.sun_planet.pressure_angle;
    let rs = set.sun.base_radius * alpha.tan();
    let rp = set.planet.base_radius * alpha.tan();
    let f = 1412.0 / 4.0 / set.sun.base_radius;
    let w = f / b;
    let rel = 1.0 / (1.0 / rs + 1.0 / rp);
    let a = halfplane::hertz_half_width(w, rel, halfplane::contact_modulus(&m, &m));
    let cs = tabs[0].flank_compliance(
        FlankPoint {
            flank: Flank::Positive,
            roll: rs,
        },
        FlankPoint {
            flank: Flank::Positive,
            roll: rs,
        },
        0,
        a,
    );
    let cp = tabs[1].flank_compliance(
        FlankPoint {
            flank: Flank::Positive,
            roll: rp,
        },
        FlankPoint {
            flank: Flank::Positive,
            roll: rp,
        },
        0,
        a,
    );
    let ss = tabs[0].structural_compliance(
        FlankPoint {
            flank: Flank::Positive,
            roll: rs,
        },
        FlankPoint {
            flank: Flank::Positive,
            roll: rs,
        },
        0,
    );
    let q = (cs + cp) * b; // m per N/m
    println!(
        "a = {a:e}, sun c {cs:e} (struct {ss:e}), planet {cp:e}; stiffness {} N/mm/um",
        1.0 / q / 1e9
    );
    for k in -2..=2 {
        println!(
            "sun k {k}: {:e}",
            tabs[0].structural_compliance(
                FlankPoint {
                    flank: Flank::Positive,
                    roll: rs
                },
                FlankPoint {
                    flank: Flank::Positive,
                    roll: rs
                },
                k
            )
        );
    }
    for i in 0..tabs[0].fillet_t.len() {
        print!(
            "{:.1} ",
            tabs[0].fillet_stress(
                FlankPoint {
                    flank: Flank::Positive,
                    roll: rs
                },
                0,
                Flank::Positive,
                i
            ) * f
                / 1e6
        );
    }
    println!();
    for i in 0..tabs[0].fillet_t.len() {
        print!(
            "{:.1} ",
            tabs[0].fillet_stress(
                FlankPoint {
                    flank: Flank::Positive,
                    roll: rs
                },
                0,
                Flank::Negative,
                i
            ) * f
                / 1e6
        );
    }
    println!();
}
