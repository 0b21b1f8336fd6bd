//! TEST GOAL (issue 3, cache): the tables' disk cache is keyed by the inputs — a second call
//! with the same configuration loads the stored tables (identical values), and a changed input
//! (material, geometry or mesh setting) gets a different key and recomputes. How fast a load
//! is (issue 3: under 0.2 s) is measured by `benches/model_step.rs`, not asserted here.

mod common;

use gearbox_twin::fe;
use gearbox_twin::fe::cache::{self, Source};
use gearbox_twin::geometry::GearSet;
use gearbox_twin::units::Pressure;

#[test]
fn cache_hits_for_equal_input_and_misses_for_changed_input() {
    let dir = tempfile::tempdir().unwrap();
    // A coarse mesh keeps the test quick; the cache logic does not depend on density.
    let cfg = common::coarse_fe();
    let set = GearSet::new(&cfg).unwrap();
    let (first, source) = cache::load_or_compute(&cfg, &set, dir.path()).unwrap();
    assert_eq!(source, Source::Computed);
    let (second, source) = cache::load_or_compute(&cfg, &set, dir.path()).unwrap();
    assert_eq!(source, Source::Cache);
    assert_eq!(first, second);

    let mut changed = cfg.clone();
    changed.material.youngs_modulus = Pressure(200e9);
    assert_ne!(fe::key::key(&changed, &set), fe::key::key(&cfg, &set));
    let (third, source) = cache::load_or_compute(&changed, &set, dir.path()).unwrap();
    assert_eq!(source, Source::Computed);
    assert_ne!(third.sun, first.sun);

    let mut remeshed = cfg.clone();
    remeshed.fe.elements_along_flank = 7;
    assert_ne!(fe::key::key(&remeshed, &set), fe::key::key(&cfg, &set));
    let mut regeared = cfg.clone();
    regeared.cutters.rack.tip_radius_coefficient = 0.28;
    assert_ne!(fe::key::key(&regeared, &set), fe::key::key(&cfg, &set));
}

/// TEST GOAL: several threads storing the same tables at once (parallel tests sharing a cache
/// directory) all succeed: each writes its own temporary file and renames it into place.
#[test]
fn concurrent_stores_of_the_same_tables_all_succeed() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = common::coarse_fe();
    let set = GearSet::new(&cfg).unwrap();
    let tables = gearbox_twin::fe::tables::Tables::compute(&cfg, &set).unwrap();
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|_| s.spawn(|| cache::store(&tables, dir.path())))
            .collect();
        for h in handles {
            h.join().unwrap().unwrap();
        }
    });
    let (loaded, source) = cache::load_or_compute(&cfg, &set, dir.path()).unwrap();
    assert_eq!(source, Source::Cache);
    assert_eq!(loaded, tables);
}
