//! TEST GOAL: the node (`gearbox-twin run` with `identify.enabled`) estimates a manufacturing
//! error live from measured bearing loads that an independent DDS peer (Eclipse Cyclone DDS,
//! tests/interop/live_identify.py, types from msg/*.msg by ROS 2's own parser) publishes in
//! real time, and says so on `estimated_errors` at >= 1 Hz and as a `/diagnostics` WARN when
//! the error breaches its tolerance.
//!
//! Reference: the data's own truth. HONEST NOTE: the measurement is made here by the twin's
//! real-time tier (the node's own model) with planet 2 tangential 31 µm at the configured
//! operating point (0.1 s of settling, then 7.1 s), plus seeded white noise of 0.2% of the mean
//! planet load per force component and window (2% per sample averaged over a window's ~100
//! samples); the estimate is therefore not a test of model mismatch (the reference-tier
//! acceptance is tests/identify_live_matches_offline.rs), but of the node: its inputs, its
//! estimator thread, its topic and its diagnostics.
//! Tolerances (checked by the peer): at least 5 estimates, 1 s of measured time apart (±20 ms),
//! at most 1.2 s of wall time apart on average, each over 2 s (±20 ms) of windows; one error
//! estimated in each, naming planet_tangential[1] within ±3 µm of 31 µm as the offline
//! acceptance names it (estimated itself, outside its 20 µm tolerance, or listed with that
//! value as indistinguishable from the estimated planet 2 thickness error, outside its 40 µm
//! tolerance), the tangential error itself at least once; the WARN reads "planet 2 tangential
//! position error … exceeds 20.0 µm"; no measured window dropped; SIGTERM exits 0; the node's
//! `--record` bag, read by rosbags, holds every estimate the peer received, by window end,
//! with the same errors and values (exact: the same f64 through CDR twice). Then a
//! tolerance file with a negative band: `<node>: identify` ERROR naming the field and its valid
//! range while the node keeps publishing.
//! Runs inside the loopback-only network namespace (scripts/isolated).

mod interop_common;

use gearbox_twin::config::{GearboxConfig, OH58_4PLANET_YAML};
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::msgs;
use gearbox_twin::record::sensor::Noise;
use serde_json::json;

#[test]
fn live_estimates_arrive_at_1_hz_a_tolerance_breach_warns_and_a_bad_tolerance_file_is_reported() {
    let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).unwrap();
    // The node's cache directory (interop_common passes CARGO_TARGET_TMPDIR), so the FE tables
    // are computed once.
    let tables =
        gearbox_twin::node::tables(&cfg, std::path::Path::new(env!("CARGO_TARGET_TMPDIR")))
            .unwrap();
    let (speed, torque) = (
        cfg.operating_point.input_speed.si(),
        cfg.operating_point.input_torque.si(),
    );
    let t0: i64 = 1_000_000_000;
    let n = (7.2 / 0.01) as i64 + 1;
    let ops: Vec<(u64, msgs::OperatingPoint)> = (0..n)
        .map(|k| {
            let t = t0 + k * 10_000_000;
            (
                t as u64,
                msgs::OperatingPoint {
                    header: msgs::std_msgs::Header {
                        stamp: msgs::builtin_interfaces::Time::from_nanos(t),
                        frame_id: String::new(),
                    },
                    input_speed: speed,
                    input_torque: torque,
                },
            )
        })
        .collect();
    let errors = ManufacturingErrors {
        planet_tangential: vec![0.0, 31e-6, 0.0, 0.0],
        ..Default::default()
    };
    let windows =
        gearbox_twin::monitor::identify::predict(&cfg, &tables, &ops, &errors, 1.0).unwrap();
    assert!(windows.len() > 700, "{} windows", windows.len());
    let mean_planet = windows[0]
        .planets
        .iter()
        .map(|p| p.mean_magnitude)
        .sum::<f64>()
        / 4.0;
    let sigma = 0.002 * mean_planet;
    let mut noise = Noise::new(31);
    // [x, y, |F|] of the sun and the carrier (fixed frame), [radial, tangential, |F|] of a
    // planet, each component with noise.
    let mut noisy = |x: f64, y: f64| {
        let (x, y) = (x + sigma * noise.normal(), y + sigma * noise.normal());
        json!([x, y, x.hypot(y)])
    };
    let ws: Vec<serde_json::Value> = windows
        .iter()
        .map(|w| {
            json!({
                "stamp": w.header.stamp.to_nanos() - t0,
                "duration": w.window.duration.to_nanos(),
                "sun": noisy(w.sun.mean_force.x, w.sun.mean_force.y),
                "carrier": noisy(w.carrier.mean_force.x, w.carrier.mean_force.y),
                "planets": w
                    .planets
                    .iter()
                    .map(|p| noisy(p.mean_radial_force, p.mean_tangential_force))
                    .collect::<Vec<_>>(),
            })
        })
        .collect();
    let data = json!({
        "ops": ops.iter().map(|(t, o)| json!([*t as i64 - t0, o.input_speed, o.input_torque])).collect::<Vec<_>>(),
        "windows": ws,
    });
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("live_identify.json");
    std::fs::write(&file, data.to_string()).unwrap();
    let text = interop_common::run_script_with_env(
        "live_identify.py",
        "live",
        "71",
        &[("LIVE_IDENTIFY_DATA", file.to_str().unwrap())],
    );
    assert!(text.contains("worded: "), "{text}");
    // After it (not beside it: two nodes computing sensitivities at once would slow the real-time
    // one), a bad tolerance file.
    let text = interop_common::run_script("live_identify.py", "bad-tolerances", "72");
    assert!(text.contains("names the bad tolerance field"), "{text}");
}
