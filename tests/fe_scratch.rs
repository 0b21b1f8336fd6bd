use gearbox_twin::config::GearboxConfig;
use gearbox_twin::fe::mesher::mesh_gear;
use gearbox_twin::geometry::GearSet;
#[test]
fn scratch() {
    let cfg = GearboxConfig::default_preset();
    let set = GearSet::new(&cfg).unwrap();
    for g in [&set.sun, &set.planet, &set.ring] {
        let t = std::time::Instant::now();
        match mesh_gear(g, &cfg.fe) {
            Ok(m) => {
                println!(
                    "{}: {} nodes {} el q {:?} {:?}",
                    g.name,
                    m.mesh.nodes.len(),
                    m.mesh.elements.len(),
                    m.quality,
                    t.elapsed()
                );
                std::fs::write(
                    format!("/tmp/fe/{}.svg", g.name),
                    gearbox_twin::fe::svg::draw(&m, 4, None, g.name),
                )
                .unwrap();
            }
            Err(e) => println!("{}: {e}", g.name),
        }
    }
}
