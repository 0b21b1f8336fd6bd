//! TEST GOAL: the twin engine, on the real `Model` of the OH-58 four-planet preset and driven by
//! a simulated pacing clock (no wall-clock dependence), publishes windows that tile model time
//! (100 internal steps of 1e-4 s at 100 Hz, stamps = epoch + model time, strictly ascending),
//! flags STALE after the input timeout and resumes by itself, catches up within `max_lag` and
//! skips ahead beyond it (saying so in flags, status and counters), applies a planet tangential
//! error (paper §3.2: planet 1 carries more load), and computes residuals by stamp.
//! References: msg/PublishWindow.msg, msg/TwinStatus.msg, msg/LoadResiduals.msg; tolerances:
//! exact for counts and stamps, LS shift > 0.2 % for 50 µm (the model's own test shows ~2 %).

mod common;

use gearbox_twin::fe::cache;
use gearbox_twin::msgs::{self, PublishWindow as W, TwinStatus as S};
use gearbox_twin::twin::params::TwinSettings;
use gearbox_twin::twin::{Engine, Progress, WindowOutputs};
use std::path::Path;

const EPOCH: i64 = 1_000_000_000_000; // 1000 s on the pacing clock
const MS: i64 = 1_000_000;

fn engine(settings: TwinSettings) -> Engine {
    // The counts below are for a 1e-4 s step (the presets' too); the step is a
    // configuration value like any other, and this test is about pacing, not accuracy.
    let mut cfg = common::four_planet();
    cfg.solver.time_step = gearbox_twin::units::Time(1e-4);
    let set = common::gear_set(&cfg);
    let (tables, _) =
        cache::load_or_compute(&cfg, &set, Path::new(env!("CARGO_TARGET_TMPDIR"))).unwrap();
    Engine::new(&cfg, &tables, settings, "gearbox", EPOCH).unwrap()
}

fn op(speed: f64, torque: f64, stamp: i64) -> msgs::OperatingPoint {
    msgs::OperatingPoint {
        header: msgs::std_msgs::Header {
            stamp: msgs::builtin_interfaces::Time::from_nanos(stamp),
            frame_id: String::new(),
        },
        input_speed: speed,
        input_torque: torque,
    }
}

/// Advances the clock window by window (a model that keeps up), feeding the rated operating
/// point every `feed` windows (never when 0), until `n` windows are out.
fn run(e: &mut Engine, now: &mut i64, n: usize, feed: usize) -> Vec<WindowOutputs> {
    let mut out = Vec::new();
    let mut k = 0;
    while out.len() < n {
        if feed > 0 && k % feed == 0 {
            e.push_operating_point(&op(169.65, 1412.0, *now), *now)
                .unwrap();
        }
        k += 1;
        match e.advance(*now) {
            Progress::Window(w) => out.push(*w),
            Progress::Waiting { window_end } => {
                assert!(
                    window_end > *now,
                    "window end {window_end} not after now {now}"
                );
                *now = window_end;
            }
            Progress::Idle => panic!("idle after an operating point"),
        }
    }
    out
}

#[test]
fn windows_tile_model_time_with_stamps_in_model_time() {
    let mut e = engine(TwinSettings::default());
    assert_eq!(e.steps_per_window(), 100);
    let mut now = EPOCH + 3 * MS;
    assert!(matches!(e.advance(now), Progress::Idle));
    assert_eq!(e.status(now).state, S::STATE_STARTING);
    let out = run(&mut e, &mut now, 6, 1);
    let mut prev_end = None;
    for w in &out {
        let b = &w.messages.bearing_loads;
        assert_eq!(b.window.step_count, 100);
        assert_eq!(b.window.step_size.to_nanos(), 100_000);
        assert_eq!(b.window.duration.to_nanos(), 10 * MS);
        assert_eq!(b.planets.len(), 4);
        assert_eq!(b.load_sharing.len(), 4);
        assert!((b.load_sharing.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        let start = b.header.stamp.to_nanos();
        if let Some(end) = prev_end {
            assert_eq!(start, end, "windows must tile model time");
        }
        prev_end = Some(start + b.window.duration.to_nanos());
        // The same window on all three outputs.
        assert_eq!(w.messages.critical_stress.header, b.header);
        assert_eq!(w.messages.waveform.window, b.window);
        assert_eq!(w.messages.waveform.time_offset.len(), 100);
        assert_eq!(w.messages.waveform.planets[0].radial.len(), 100);
        assert_eq!(w.messages.waveform.time_offset[99].to_nanos(), 99 * 100_000);
        assert_eq!(b.header.frame_id, "gearbox");
        // Model time reached = window end; the model keeps up, so no lag.
        assert_eq!(w.status.model_time.to_nanos(), start + 10 * MS);
        assert_eq!(w.status.lag.to_nanos(), 0);
    }
    // The first window starts on the step grid at the first input's clock time (3 ms).
    let first = &out[0].messages.bearing_loads;
    assert_eq!(first.header.stamp.to_nanos(), EPOCH + 3 * MS);
    assert_eq!(first.window.first_step, 0);
    assert_eq!(out[1].messages.bearing_loads.window.first_step, 100);
    // Settling for the first 30 ms, then running.
    assert_ne!(first.window.flags & W::FLAG_SETTLING, 0);
    let last = &out[5];
    assert_eq!(last.messages.bearing_loads.window.flags, 0);
    assert_eq!(last.status.state, S::STATE_RUNNING);
    // At the rated point the planets carry load (paper: ~1412 N·m / (4 · r_b,sun) ≈ 10 kN each).
    let p1 = last.messages.bearing_loads.planets[0].mean_magnitude;
    assert!(p1 > 2e3 && p1 < 5e4, "planet 1 mean load {p1} N");
    assert!(last.messages.critical_stress.sun.max_tensile_stress > 1e6);
}

#[test]
fn stale_after_the_input_timeout_and_resumes() {
    let settings = TwinSettings {
        input_timeout: 0.03,
        publish_rate: 200.0,
        settle_time: 0.0,
        ..Default::default()
    };
    let mut e = engine(settings);
    let mut now = EPOCH;
    let fresh = run(&mut e, &mut now, 2, 1);
    assert!(fresh.iter().all(|w| w.status.state == S::STATE_RUNNING));
    // Input stops: within 0.03 s + one window the windows are flagged and the state is STALE.
    let quiet = run(&mut e, &mut now, 10, 0);
    let first_stale = quiet
        .iter()
        .position(|w| w.messages.bearing_loads.window.flags & W::FLAG_STALE_INPUT != 0)
        .expect("a stale window");
    assert!(
        (4..=7).contains(&first_stale),
        "stale first at window {first_stale}"
    );
    let w = quiet.last().unwrap();
    assert_eq!(w.status.state, S::STATE_STALE);
    let age = w.status.input_age.as_secs_f64();
    assert!(age > 0.03, "{age}");
    assert!(w.status.message.contains("input_timeout"));
    let diag = e.diagnostics(&w.status, "/gearbox_twin", "test");
    assert_eq!(
        diag.status[0].level,
        msgs::diagnostic_msgs::DiagnosticStatus::STALE
    );
    // Steps per period of the third mesh harmonic at the last speed. Reference: the closed
    // form 1/(3·f_mesh·dt), f_mesh = z_s·(ω_s − ω_c)/2π with ω_c = ω_s·z_s/(z_s + z_r)
    // (ring fixed), to the two decimals it is printed with.
    let steps: f64 = diag.status[0]
        .values
        .iter()
        .find(|v| v.key == "steps_per_third_mesh_harmonic")
        .expect("the key")
        .value
        .parse()
        .unwrap();
    let set = common::gear_set(&common::four_planet());
    let (zs, zr) = (set.sun.teeth as f64, set.ring.teeth as f64);
    let speed = 169.65;
    let f_mesh = zs * (speed - speed * zs / (zs + zr)) / (2.0 * std::f64::consts::PI);
    let expected = 1.0 / (3.0 * f_mesh * e.time_step());
    assert!(
        (steps - expected).abs() <= 0.006,
        "{steps} against {expected}"
    );
    // The model kept running on the last input: the planets still carry load.
    assert!(w.messages.bearing_loads.planets[0].mean_magnitude > 1e3);
    // Input resumes: the next full window is clean again.
    let back = run(&mut e, &mut now, 2, 1);
    assert_eq!(
        back[1].messages.bearing_loads.window.flags & W::FLAG_STALE_INPUT,
        0
    );
    assert_eq!(back[1].status.state, S::STATE_RUNNING);
}

#[test]
fn catches_up_within_the_bound_and_skips_ahead_beyond_it() {
    let settings = TwinSettings {
        publish_rate: 1000.0, // 10 steps per window keeps this test short
        max_lag: 0.05,
        input_timeout: 60.0,
        settle_time: 0.0,
        ..Default::default()
    };
    let mut e = engine(settings);
    let mut now = EPOCH;
    e.push_operating_point(&op(169.65, 1412.0, now), now)
        .unwrap();
    run(&mut e, &mut now, 2, 0);
    // The clock jumps 30 ms (within the 50 ms bound): windows come back to back, CATCHING_UP,
    // without skipping, until model time reaches the clock.
    now += 30 * MS;
    let mut catching = Vec::new();
    while let Progress::Window(w) = e.advance(now) {
        catching.push(*w);
    }
    assert_eq!(catching.len(), 30);
    assert_eq!(catching[0].status.state, S::STATE_CATCHING_UP);
    assert!(
        catching
            .iter()
            .all(|w| w.messages.bearing_loads.window.flags & W::FLAG_SKIPPED_AHEAD == 0)
    );
    assert_eq!(catching.last().unwrap().status.state, S::STATE_RUNNING);
    assert_eq!(e.counters().skipped_steps, 0);
    // The clock jumps 0.2 s (beyond the bound): the next window starts at the clock, flagged.
    let before = catching.last().unwrap().messages.bearing_loads.clone();
    let before_end = before.header.stamp.to_nanos() + before.window.duration.to_nanos();
    now += 200 * MS;
    assert!(matches!(e.advance(now), Progress::Waiting { .. }));
    let Progress::Window(w) = e.advance(now + MS) else {
        panic!("no window after the jump")
    };
    let b = &w.messages.bearing_loads;
    assert_ne!(b.window.flags & W::FLAG_SKIPPED_AHEAD, 0);
    assert_eq!(w.status.state, S::STATE_SKIPPED_AHEAD);
    assert!(
        w.status.message.contains("skipped 2000 steps"),
        "{}",
        w.status.message
    );
    assert_eq!(b.header.stamp.to_nanos(), before_end + 200 * MS);
    assert_eq!(b.window.first_step, before.window.first_step + 10 + 2000);
    assert_eq!(e.counters().skipped_steps, 2000);
    assert_eq!(w.status.skipped_steps, 2000);
    // Afterwards it is running on the clock again, unflagged.
    let Progress::Window(next) = e.advance(now + 2 * MS) else {
        panic!("no window")
    };
    assert_eq!(next.messages.bearing_loads.window.flags, 0);
}

#[test]
fn planet_tangential_error_raises_planet_1_load_sharing_within_a_few_windows() {
    let settings = TwinSettings {
        input_timeout: 60.0,
        ..Default::default()
    };
    let mut e = engine(settings);
    let mut now = EPOCH;
    let base = run(&mut e, &mut now, 5, 1);
    let ls0 = base[4].messages.bearing_loads.load_sharing[0];
    e.push_errors(&msgs::ManufacturingErrors {
        planet_tangential: vec![50e-6],
        ..Default::default()
    })
    .unwrap();
    let after = run(&mut e, &mut now, 4, 1);
    assert_ne!(
        after[0].messages.bearing_loads.window.flags & W::FLAG_ERRORS_CHANGED,
        0
    );
    assert_eq!(after[0].status.errors.planet_tangential, vec![50e-6]);
    let ls1 = after[3].messages.bearing_loads.load_sharing[0];
    assert!(
        ls1 > ls0 + 0.002,
        "LS of planet 1: {ls0} before, {ls1} after 50 µm"
    );
    let ls = &after[3].messages.bearing_loads.load_sharing;
    assert!(ls[0] > ls[1] && ls[0] > ls[2] && ls[0] > ls[3], "{ls:?}");
}

#[test]
fn residuals_align_measured_loads_by_stamp_and_alarm_on_thresholds() {
    let mut e = engine(TwinSettings {
        input_timeout: 60.0,
        ..Default::default()
    });
    let mut now = EPOCH;
    let out = run(&mut e, &mut now, 3, 1);
    let predicted = &out[1].messages.bearing_loads;
    // A measurement equal to the prediction, stamped inside window 1: zero residual, no alarm.
    let mut measured = predicted.clone();
    measured.header.stamp =
        msgs::builtin_interfaces::Time::from_nanos(predicted.header.stamp.to_nanos() + 4 * MS);
    let r = e
        .push_measured(measured.clone())
        .unwrap()
        .expect("aligned at once");
    assert_eq!(r.header.stamp, predicted.header.stamp);
    assert_eq!(r.measured_stamp, measured.header.stamp);
    assert!(
        r.planets
            .iter()
            .all(|p| p.mean_magnitude == 0.0 && !p.alarm)
    );
    assert!(!r.alarm);
    // Planet 1 measured 20 % above the prediction: alarm at the default threshold 0.1.
    measured.planets[0].mean_magnitude *= 1.2;
    let r = e.push_measured(measured.clone()).unwrap().unwrap();
    let expected = 0.2 * predicted.planets[0].mean_magnitude / r.reference_load;
    assert!((r.planets[0].normalized_mean_magnitude - expected).abs() < 1e-9);
    assert!(r.planets[0].alarm && r.alarm);
    // A measurement stamped ahead of the model waits for its window.
    let ahead = now + 25 * MS;
    measured.header.stamp = msgs::builtin_interfaces::Time::from_nanos(ahead);
    assert!(e.push_measured(measured).unwrap().is_none());
    let later = run(&mut e, &mut now, 4, 1);
    let hits: Vec<_> = later.iter().filter(|w| !w.residuals.is_empty()).collect();
    assert_eq!(hits.len(), 1);
    let b = &hits[0].messages.bearing_loads;
    let (s, d) = (b.header.stamp.to_nanos(), b.window.duration.to_nanos());
    assert!(s <= ahead && ahead < s + d);
}
