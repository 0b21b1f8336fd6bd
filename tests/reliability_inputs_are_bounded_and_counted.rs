//! TEST GOAL (issue 20 items 2 and 4): the twin engine, on the real model of the OH-58
//! four-planet preset (dt 1e-4 s for speed; this is about inputs, not accuracy) and driven by a
//! simulated clock, bounds every input queue and counts every rejection.
//! References, all independent of the engine's own bookkeeping: the stamps and counts this test
//! sends; `MAX_STAMP_LEAD` (2 s) and `MAX_PENDING_ERRORS` (64) as documented in crates/engine/src/lib.rs
//! and docs/reliability.md; the error set reported back in `status.errors` (msg/TwinStatus.msg).
//! Tolerances: exact (counts, stamps, error values).
//! - an error set stamped 1e6 s ahead is rejected naming `header.stamp` and its range, and a
//!   valid set sent after it applies at the next window (it used to wait behind it for ever);
//! - a set stamped 1.5 s ahead (accepted) holds back no set stamped before it, and applies
//!   itself once model time reaches its stamp;
//! - 10 000 sets stamped 1.9 s ahead leave exactly 64 waiting and 9 936 rejected, naming the
//!   queue; measured loads stamped 1e6 s ahead are rejected too;
//! - `rejected_inputs` on the `<name>: inputs` status is the number of rejections sent, per
//!   topic and in total, also after a valid input has cleared the WARN (it read 0).

mod common;

use gearbox_twin::fe::cache;
use gearbox_twin::msgs::{self, PublishWindow as W, diagnostic_msgs::DiagnosticStatus as D};
use gearbox_twin::twin::params::TwinSettings;
use gearbox_twin::twin::{Engine, MAX_PENDING_ERRORS, MAX_STAMP_LEAD, Progress, WindowOutputs};
use std::path::Path;

const EPOCH: i64 = 1_000_000_000_000;
const MS: i64 = 1_000_000;
const S: i64 = 1_000_000_000;

fn engine() -> Engine {
    let mut cfg = common::four_planet();
    cfg.solver.time_step = gearbox_twin::units::Time(1e-4);
    let set = common::gear_set(&cfg);
    let (tables, _) =
        cache::load_or_compute(&cfg, &set, Path::new(env!("CARGO_TARGET_TMPDIR"))).unwrap();
    let settings = TwinSettings {
        input_timeout: 60.0,
        ..Default::default()
    };
    Engine::new(&cfg, &tables, settings, "gearbox", EPOCH).unwrap()
}

fn stamp(ns: i64) -> msgs::std_msgs::Header {
    msgs::std_msgs::Header {
        stamp: msgs::builtin_interfaces::Time::from_nanos(ns),
        frame_id: String::new(),
    }
}

fn op(at: i64) -> msgs::OperatingPoint {
    msgs::OperatingPoint {
        header: stamp(at),
        input_speed: 169.65,
        input_torque: 1412.0,
    }
}

fn errors(at: i64, tangential: f64) -> msgs::ManufacturingErrors {
    msgs::ManufacturingErrors {
        header: stamp(at),
        planet_tangential: vec![tangential],
        ..Default::default()
    }
}

/// Runs `n` windows of a model that keeps up, feeding the rated point each window.
fn run(e: &mut Engine, now: &mut i64, n: usize) -> Vec<WindowOutputs> {
    let mut out = Vec::new();
    let mut guard = 0;
    while out.len() < n {
        guard += 1;
        assert!(guard < 100 * n + 100, "no progress after {guard} calls");
        e.push_operating_point(&op(*now), *now).unwrap();
        match e.advance(*now) {
            Progress::Window(w) => out.push(*w),
            Progress::Waiting { window_end } => *now = window_end,
            Progress::Idle => panic!("idle after an operating point"),
        }
    }
    out
}

fn inputs_status(e: &Engine, now: i64) -> D {
    let d = e.diagnostics(&e.status(now), "/t", "hw");
    let s = d.status.iter().find(|s| s.name == "/t: inputs");
    s.expect("an inputs status").clone()
}

fn value(s: &D, key: &str) -> String {
    let kv = s.values.iter().find(|kv| kv.key == key);
    kv.unwrap_or_else(|| panic!("{key} in {:?}", s.values))
        .value
        .clone()
}

#[test]
fn a_far_future_error_set_is_rejected_and_the_next_valid_one_applies() {
    let mut e = engine();
    let mut now = EPOCH;
    run(&mut e, &mut now, 2);
    let err = e
        .push_errors(&errors(now + 1_000_000 * S, 100e-6))
        .unwrap_err();
    assert_eq!(
        (err.topic, err.field.as_str()),
        ("manufacturing_errors", "header.stamp")
    );
    assert!(err.range.contains("at most 2 s ahead"), "{err}");
    assert_eq!(e.pending_error_sets(), 0);
    e.push_errors(&errors(now, 50e-6)).unwrap();
    let w = run(&mut e, &mut now, 1);
    assert_eq!(w[0].status.errors.planet_tangential, vec![50e-6]);
    assert_ne!(
        w[0].messages.bearing_loads.window.flags & W::FLAG_ERRORS_CHANGED,
        0
    );
}

#[test]
fn a_set_stamped_ahead_holds_back_no_earlier_set_and_applies_at_its_stamp() {
    let mut e = engine();
    let mut now = EPOCH;
    run(&mut e, &mut now, 2);
    let ahead = now + 1_500 * MS;
    e.push_errors(&errors(ahead, 100e-6)).unwrap();
    // Sent later, stamped earlier: applies at the next window, not after the one ahead.
    e.push_errors(&errors(now, 50e-6)).unwrap();
    let w = run(&mut e, &mut now, 1);
    assert_eq!(w[0].status.errors.planet_tangential, vec![50e-6]);
    assert_eq!(e.pending_error_sets(), 1);
    // Model time reaches `ahead` after 150 windows of 10 ms: the set ahead is in force from
    // the window that contains its stamp (and not before).
    let w = run(&mut e, &mut now, 160);
    let k = w
        .iter()
        .position(|w| w.status.errors.planet_tangential == vec![100e-6])
        .expect("the set stamped ahead applies");
    let b = &w[k].messages.bearing_loads;
    let (start, end) = (
        b.header.stamp.to_nanos(),
        b.header.stamp.to_nanos() + b.window.duration.to_nanos(),
    );
    assert!(start <= ahead && ahead < end, "{start} <= {ahead} < {end}");
    assert!(
        w[..k]
            .iter()
            .all(|w| w.status.errors.planet_tangential == vec![50e-6])
    );
    assert_eq!(e.pending_error_sets(), 0);
}

#[test]
fn a_flood_of_sets_ahead_fills_a_bounded_queue_and_every_rejection_is_counted() {
    let mut e = engine();
    let mut now = EPOCH;
    run(&mut e, &mut now, 1);
    let n = 10_000;
    let mut rejected = 0u64;
    for k in 0..n {
        // All within the 2 s lead: only the queue's bound stops them.
        let at = now + MAX_STAMP_LEAD - 100 * MS + k as i64;
        if let Err(err) = e.push_errors(&errors(at, 10e-6)) {
            assert!(err.range.contains("at most 64 error sets waiting"), "{err}");
            rejected += 1;
        }
    }
    assert_eq!(MAX_PENDING_ERRORS, 64);
    assert_eq!(e.pending_error_sets(), 64);
    assert_eq!(rejected, n - 64);
    // Measured loads stamped far ahead are rejected too (they would wait in the aligner).
    let w = run(&mut e, &mut now, 1);
    let mut m = w[0].messages.bearing_loads.clone();
    // Only the stamp: the frame stays the fixed frame its vectors are in.
    m.header.stamp = stamp(now + 1_000_000 * S).stamp;
    let err = e.push_measured(m).unwrap_err();
    assert_eq!(
        (err.topic, err.field.as_str()),
        ("measured/bearing_loads", "header.stamp")
    );
    let s = inputs_status(&e, now);
    assert_eq!(
        value(&s, "rejected_inputs.manufacturing_errors"),
        (n - 64).to_string()
    );
    assert_eq!(value(&s, "rejected_inputs.measured/bearing_loads"), "1");
    assert_eq!(value(&s, "rejected_inputs"), (n - 64 + 1).to_string());
    assert_eq!(value(&s, "pending_error_sets"), "64");
}

#[test]
fn rejected_inputs_counts_after_a_valid_input_clears_the_warning() {
    let mut e = engine();
    let mut now = EPOCH;
    run(&mut e, &mut now, 1);
    let bad = msgs::OperatingPoint {
        input_speed: f64::NAN,
        ..op(now)
    };
    for _ in 0..7 {
        assert!(e.push_operating_point(&bad, now).is_err());
    }
    let s = inputs_status(&e, now);
    assert_eq!(s.level, D::WARN);
    assert!(s.message.contains("`input_speed`"), "{}", s.message);
    assert_eq!(value(&s, "rejected_inputs"), "7");
    // A valid operating point clears the WARN, not the count.
    e.push_operating_point(&op(now), now).unwrap();
    let s = inputs_status(&e, now);
    assert_eq!(s.level, D::OK);
    assert_eq!(value(&s, "rejected_inputs"), "7");
    assert_eq!(value(&s, "rejected_inputs.operating_point"), "7");
    assert!(
        s.message.contains("7 rejected since start"),
        "{}",
        s.message
    );
}
