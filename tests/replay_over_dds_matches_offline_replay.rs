//! TEST GOAL (issue 8 point 5): a bag played over DDS (`gearbox-twin play`, with `/clock`)
//! into a live node (`run` under `use_sim_time`, recording with `--record`) gives the same
//! predictions as the offline `replay` of the same bag.
//!
//! The bag: operating points at 100 Hz for 0.6 s (a speed and torque ramp) under namespace
//! /plant1 and, at 0.25 s, a planet 1 tangential error of 25 µm. Reference: the offline
//! replay (the same engine and model). Tolerance: every window the node computed is equal to
//! the offline one with the same stamp within 1e-9 relative on every load and stress (the
//! code path is the same, so they should agree to the bit; the tolerance only absorbs what
//! floating point may legitimately reorder), and the node computed at least all but the last
//! two of the offline windows, with the same flags. The node's bag is decoded by the independent readers to our
//! values (bag_common: Python mcap + mcap-ros2-support and rosbags, exact).
//! Under load (two CPU hogs beside the suite) the node may fall behind `/clock`: it runs with
//! `max_lag` 10 s (the parameter's maximum), so it computes every window late instead of
//! skipping ahead, and it is stopped only once it has gone idle (its CPU time stops growing)
//! after `play` ended, not after a fixed sleep.
//! Inside scripts/isolated (scripts/test), domain 26.

mod bag_common;
mod common;

use gearbox_twin::bag::{BagReader, BagWriter, QosProfile};
use gearbox_twin::drivers::replay;
use gearbox_twin::fe::cache;
use gearbox_twin::msgs::{self, BearingLoads, CriticalStress};
use gearbox_twin::twin::input::errors_to_msg;
use gearbox_twin::twin::params::ParamSet;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const DOMAIN: &str = "26";
const T0: u64 = 1_000_000_000_000; // 1000 s
const MS: u64 = 1_000_000;

fn write_input_bag(dir: &Path) {
    let mut bag = BagWriter::create(dir).unwrap();
    let qos = QosProfile::default();
    let op = bag
        .add_topic::<msgs::OperatingPoint>("/plant1/operating_point", &qos)
        .unwrap();
    let errors = bag
        .add_topic::<msgs::ManufacturingErrors>("/plant1/manufacturing_errors", &qos)
        .unwrap();
    for k in 0..=60u64 {
        let t = T0 + k * 10 * MS;
        let f = k as f64 / 60.0;
        let m = msgs::OperatingPoint {
            header: msgs::std_msgs::Header {
                stamp: msgs::builtin_interfaces::Time::from_nanos(t as i64),
                frame_id: String::new(),
            },
            input_speed: 150.0 + 19.65 * f,
            input_torque: 1000.0 + 412.0 * f,
        };
        bag.write(&op, t, &m).unwrap();
        if k == 25 {
            let mut e = errors_to_msg(&gearbox_twin::manufacturing::ManufacturingErrors {
                planet_tangential: vec![25e-6],
                ..Default::default()
            });
            e.header.stamp = msgs::builtin_interfaces::Time::from_nanos(t as i64 + 3 * MS as i64);
            bag.write(&errors, t + 3 * MS, &e).unwrap();
        }
    }
    bag.finish().unwrap();
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

fn loads_close(a: &BearingLoads, b: &BearingLoads) -> bool {
    let l = |x: &msgs::BearingLoad, y: &msgs::BearingLoad| {
        close(x.mean_magnitude, y.mean_magnitude)
            && close(x.peak_magnitude, y.peak_magnitude)
            && close(x.min_magnitude, y.min_magnitude)
            && close(x.rms_magnitude, y.rms_magnitude)
            && close(x.mean_force.x, y.mean_force.x)
            && close(x.mean_force.y, y.mean_force.y)
    };
    let p = |x: &msgs::PlanetBearingLoad, y: &msgs::PlanetBearingLoad| {
        close(x.mean_magnitude, y.mean_magnitude)
            && close(x.peak_magnitude, y.peak_magnitude)
            && close(x.min_magnitude, y.min_magnitude)
            && close(x.rms_magnitude, y.rms_magnitude)
            && close(x.mean_radial_force, y.mean_radial_force)
            && close(x.mean_tangential_force, y.mean_tangential_force)
    };
    a.header == b.header
        && a.window == b.window
        && a.window.step_count == b.window.step_count
        && l(&a.sun, &b.sun)
        && l(&a.carrier, &b.carrier)
        && a.planets.len() == b.planets.len()
        && a.planets.iter().zip(&b.planets).all(|(x, y)| p(x, y))
        && a.load_sharing
            .iter()
            .zip(&b.load_sharing)
            .all(|(x, y)| close(*x, *y))
        && close(a.overload_sharing, b.overload_sharing)
}

fn stress_close(a: &CriticalStress, b: &CriticalStress) -> bool {
    let g = |x: &msgs::GearStress, y: &msgs::GearStress| {
        close(x.max_tensile_stress, y.max_tensile_stress)
            && close(x.max_compressive_stress, y.max_compressive_stress)
            && x.max_tensile_tooth == y.max_tensile_tooth
            && x.max_compressive_tooth == y.max_compressive_tooth
    };
    a.header == b.header
        && g(&a.sun, &b.sun)
        && g(&a.ring, &b.ring)
        && a.planets.iter().zip(&b.planets).all(|(x, y)| g(x, y))
}

/// User + system CPU time of process `pid` [clock ticks] (/proc/PID/stat fields 14 and 15).
fn cpu_ticks(pid: u32) -> u64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, s)| s).unwrap_or("");
    let f: Vec<u64> = after
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0))
        .collect();
    f.get(11).copied().unwrap_or(0) + f.get(12).copied().unwrap_or(0)
}

/// Waits (up to 120 s) until the node has caught up with the last `/clock`: its CPU time grew
/// by less than a tenth of the wall time over two successive half seconds (a node computing
/// windows uses most of a core; an idle one polls its inputs).
fn wait_until_idle(pid: u32) {
    let hz = 100.0; // USER_HZ on Linux
    let started = Instant::now();
    let mut quiet = 0;
    let mut last = cpu_ticks(pid);
    while quiet < 2 {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the node did not go idle after play"
        );
        std::thread::sleep(Duration::from_millis(500));
        let now = cpu_ticks(pid);
        quiet = if ((now - last) as f64 / hz) < 0.05 {
            quiet + 1
        } else {
            0
        };
        last = now;
    }
}

#[test]
fn a_bag_played_into_a_live_node_gives_the_offline_replay_predictions() {
    common::require_isolated();
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("input");
    write_input_bag(&input);
    let cfg = common::four_planet();
    let set = common::gear_set(&cfg);
    let cache_dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let (tables, _) = cache::load_or_compute(&cfg, &set, cache_dir).unwrap();

    // Offline.
    let bag = BagReader::open(&input).unwrap();
    let params = ParamSet::new(&cfg, set.planets.len(), set.sun.teeth, set.ring.teeth);
    let offline_dir = tmp.path().join("offline");
    let report = replay::replay(
        &bag,
        None,
        &cfg,
        &tables,
        &params,
        &offline_dir,
        |_| {},
        |_| {},
    )
    .unwrap();
    assert_eq!(report.namespace, "/plant1");
    assert_eq!((report.operating_points, report.error_sets), (61, 1));
    let offline = BagReader::open(&offline_dir).unwrap();
    let off_loads = offline
        .decode_topic::<BearingLoads>("/plant1/bearing_loads")
        .unwrap();
    let off_stress = offline
        .decode_topic::<CriticalStress>("/plant1/critical_stress")
        .unwrap();
    assert_eq!(off_loads.len(), 60);

    // Live: the node under sim time, recording; play at half speed.
    let params_file = tmp.path().join("params.yaml");
    std::fs::write(
        &params_file,
        "/**:\n  ros__parameters:\n    use_sim_time: true\n    max_lag: 10.0\n",
    )
    .unwrap();
    let recorded = tmp.path().join("live");
    let exe = env!("CARGO_BIN_EXE_gearbox-twin");
    let mut node = common::Terminated(
        common::twin_run(DOMAIN)
            .args(["--namespace", "/plant1", "--params-file"])
            .arg(&params_file)
            .arg("--record")
            .arg(&recorded)
            .spawn()
            .unwrap(),
    );
    let play = Command::new(exe)
        .arg("play")
        .arg(&input)
        .args(["--rate", "0.5", "--wait", "30"])
        .env("ROS_DOMAIN_ID", DOMAIN)
        .output()
        .unwrap();
    let play_out = String::from_utf8_lossy(&play.stdout);
    assert!(
        play.status.success(),
        "play failed:\n{play_out}\n{}",
        String::from_utf8_lossy(&play.stderr)
    );
    assert!(
        play_out.contains("/plant1/operating_point: 61 published"),
        "{play_out}"
    );
    assert!(!play_out.contains("no subscriber"), "{play_out}");
    wait_until_idle(node.0.id());
    // SIGINT: the node finishes its bag and exits 0.
    // SAFETY: kill(2) on our own child's pid.
    unsafe { libc::kill(node.0.id() as i32, libc::SIGINT) };
    let started = Instant::now();
    let status = loop {
        if let Some(s) = node.0.try_wait().unwrap() {
            break s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "node did not stop"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "node exit status {status}");

    let live = BagReader::open(&recorded).expect("the node's finished bag");
    assert!(live.warnings().is_empty(), "{:?}", live.warnings());
    let live_loads = live
        .decode_topic::<BearingLoads>("/plant1/bearing_loads")
        .unwrap();
    let live_stress = live
        .decode_topic::<CriticalStress>("/plant1/critical_stress")
        .unwrap();
    let inputs = live
        .decode_topic::<msgs::OperatingPoint>("/plant1/operating_point")
        .unwrap();
    assert_eq!(inputs.len(), 61, "the node records every input it received");
    assert!(
        live_loads.len() + 2 >= off_loads.len(),
        "the node computed {} of {} windows",
        live_loads.len(),
        off_loads.len()
    );
    let mut mismatches = Vec::new();
    for (_, l) in &live_loads {
        match off_loads
            .iter()
            .find(|(_, o)| o.header.stamp == l.header.stamp)
        {
            Some((_, o)) if loads_close(l, o) => {}
            Some((_, o)) => mismatches.push(format!("live {l:?}\noffline {o:?}")),
            None => mismatches.push(format!("live window {:?} not offline", l.header.stamp)),
        }
    }
    for (_, l) in &live_stress {
        if let Some((_, o)) = off_stress
            .iter()
            .find(|(_, o)| o.header.stamp == l.header.stamp)
            && !stress_close(l, o)
        {
            mismatches.push(format!("stress live {l:?}\noffline {o:?}"));
        }
    }
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n\n"));
    // The error set reached the live model too: planet 1 carries the most at the end.
    let last = &live_loads.last().unwrap().1;
    assert!(last.load_sharing[0] > 0.25, "{:?}", last.load_sharing);
    bag_common::assert_independent_readers_agree(&recorded);
}
