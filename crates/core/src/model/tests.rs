//! Tests of the whole model that reach inside it: the LCP's pruning against the full LCP, the
//! flag of a step that leaves a candidate out, and a step's allocations (none).

use super::search::MAX_PAIRS_PER_PLANET;
use super::{Model, StepInput};
use crate::config::{GearboxConfig, OH58_3PLANET_YAML, OH58_4PLANET_YAML, Scheme, Tier};
use crate::geometry::GearSet;
use crate::manufacturing::{ManufacturingErrors, ToothRunError};

fn every_error() -> ManufacturingErrors {
    let e = 25e-6;
    ManufacturingErrors {
        sun_position_x: e,
        ring_position_x: -e,
        planet_radial: vec![e],
        planet_tangential: vec![e, 0.0, -e],
        sun_runout: e,
        ring_runout: e,
        planet_runout: vec![0.0, e],
        planet_thickness: vec![-e],
        sun_thickness: ToothRunError {
            thickness: e,
            first_tooth: 3,
            tooth_count: 7,
        },
        ring_thickness: ToothRunError {
            thickness: -e,
            first_tooth: 10,
            tooth_count: 25,
        },
    }
}

/// TEST GOAL: leaving far pairs out of the LCP (and checking them after the solve) gives
/// the solution of the LCP over every candidate. Reference: the same model with every
/// candidate in the LCP; tolerance 1e-9 of the largest bearing force (round-off of a
/// differently ordered solve), over 0.02 s with every error type active.
#[test]
fn pruning_the_lcp_does_not_change_the_solution() {
    let cfg = GearboxConfig::from_yaml_str(crate::config::OH58_4PLANET_YAML).unwrap();
    let set = GearSet::new(&cfg).unwrap();
    let (tables, _) =
        crate::fe::cache::load_or_compute(&cfg, &set, &crate::fe::cache::default_dir()).unwrap();
    let mut pruned = Model::new(&cfg, &tables).unwrap();
    let mut full = Model::new(&cfg, &tables).unwrap();
    full.lcp.screen_gap = f64::INFINITY;
    pruned.set_errors(&every_error()).unwrap();
    full.set_errors(&every_error()).unwrap();
    let input = StepInput {
        sun_speed: cfg.operating_point.input_speed.si(),
        sun_torque: cfg.operating_point.input_torque.si(),
    };
    let (mut unknowns, mut candidates, mut worst) = (0, 0, 0.0_f64);
    for _ in 0..200 {
        let a = pruned.step(&input).unwrap().clone();
        let b = full.step(&input).unwrap();
        unknowns += a.lcp_unknowns;
        candidates += b.lcp_unknowns;
        let scale = b.planets.iter().map(|p| p.magnitude).fold(1.0, f64::max);
        for (x, y) in a
            .planets
            .iter()
            .chain([&a.sun, &a.carrier])
            .zip(b.planets.iter().chain([&b.sun, &b.carrier]))
        {
            for d in 0..2 {
                worst = worst.max((x.vector[d] - y.vector[d]).abs() / scale);
            }
        }
        assert_eq!(a.pairs_in_contact, b.pairs_in_contact);
    }
    assert!(
        worst < 1e-9,
        "largest difference {worst:e} of the peak planet force"
    );
    // And the pruning does prune: fewer than two thirds of the candidates are solved for.
    assert!(3 * unknowns < 2 * candidates, "{unknowns} of {candidates}");
}

/// TEST GOAL: a step that must leave a candidate out says so (issue 15, decision 5).
/// Reference: the step's own counts. At the model's own maximum no OH-58 step is
/// incomplete over 0.01 s with every error; with the maximum forced below the pairs that
/// carry load, every step is flagged, and no step holds more unknowns than the maximum.
#[test]
fn a_step_that_leaves_a_candidate_out_is_flagged() {
    let cfg = GearboxConfig::from_yaml_str(crate::config::OH58_4PLANET_YAML).unwrap();
    let set = GearSet::new(&cfg).unwrap();
    let (tables, _) =
        crate::fe::cache::load_or_compute(&cfg, &set, &crate::fe::cache::default_dir()).unwrap();
    let input = StepInput {
        sun_speed: cfg.operating_point.input_speed.si(),
        sun_torque: cfg.operating_point.input_torque.si(),
    };
    let steps = (0.01 / cfg.solver.time_step.si()).round() as usize;
    let mut model = Model::new(&cfg, &tables).unwrap();
    model.set_errors(&every_error()).unwrap();
    assert_eq!(model.max_contact_unknowns(), MAX_PAIRS_PER_PLANET * 4);
    let mut most = 0;
    for _ in 0..steps {
        let o = model.step(&input).unwrap();
        assert!(!o.contact_incomplete, "t = {} s", o.time);
        most = most.max(o.contact_candidates);
    }
    // Each of the 8 meshes has at least one loaded pair: 4 unknowns cannot hold them.
    let mut starved = Model::new(&cfg, &tables).unwrap();
    starved.set_errors(&every_error()).unwrap();
    starved.params.max_unknowns = 4;
    for _ in 0..steps {
        let o = starved.step(&input).unwrap();
        assert!(o.contact_incomplete, "t = {} s", o.time);
        assert!(o.contact_candidates <= 4 && o.lcp_unknowns <= 4);
    }
    println!(
        "most candidates in a step: {most} of {}",
        MAX_PAIRS_PER_PLANET * 4
    );
}

/// Counts the calling thread's allocations (and reallocations): the lib's test binary
/// allocates through it, and a test reads its own thread's count.
struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

fn count_one() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: every call is passed on to the system allocator unchanged; the count is a
// thread-local `Cell` with a const initialiser (no allocation, no destructor).
unsafe impl std::alloc::GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        count_one();
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        count_one();
        // SAFETY: as above.
        unsafe { std::alloc::System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, size: usize) -> *mut u8 {
        count_one();
        // SAFETY: as above.
        unsafe { std::alloc::System.realloc(ptr, layout, size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: as above.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: CountingAllocator = CountingAllocator;

/// TEST GOAL: `Model::step` allocates nothing, from the first step on (its scratch is sized
/// in `Model::new`). Reference: the count of the thread's allocations and reallocations by a
/// counting global allocator, which must stay exactly 0 over the steps; cases: both presets,
/// every error type, SDIRK3 and HHT-α, the real-time tier and (a few steps) the reference
/// tier, and a torque reversal that loads the coast flanks.
#[test]
fn a_step_allocates_nothing() {
    for (yaml, scheme, tier, steps) in [
        (OH58_4PLANET_YAML, Scheme::Sdirk3, Tier::Realtime, 400),
        (OH58_3PLANET_YAML, Scheme::Hht, Tier::Realtime, 400),
        (OH58_4PLANET_YAML, Scheme::Sdirk2, Tier::Reference, 6),
    ] {
        let mut cfg = GearboxConfig::from_yaml_str(yaml).unwrap();
        cfg.solver.scheme = scheme;
        cfg.solver.tier = tier;
        let set = GearSet::new(&cfg).unwrap();
        let (tables, _) =
            crate::fe::cache::load_or_compute(&cfg, &set, &crate::fe::cache::default_dir())
                .unwrap();
        let mut model = Model::new(&cfg, &tables).unwrap();
        model.set_errors(&every_error()).unwrap();
        let (speed, torque) = (
            cfg.operating_point.input_speed.si(),
            cfg.operating_point.input_torque.si(),
        );
        let before = ALLOCATIONS.with(|n| n.get());
        let mut coast = 0;
        for k in 0..steps {
            // Full torque, then reversed for the second half.
            let sign = if 2 * k < steps { 1.0 } else { -1.0 };
            let input = StepInput {
                sun_speed: speed,
                sun_torque: sign * torque,
            };
            coast += model.step(&input).unwrap().coast_pairs_in_contact;
        }
        let allocations = ALLOCATIONS.with(|n| n.get()) - before;
        assert_eq!(allocations, 0, "{scheme:?}, {tier:?}");
        if tier == Tier::Realtime {
            assert!(coast > 0, "{scheme:?}: the reversal loaded no coast flank");
        }
    }
}
