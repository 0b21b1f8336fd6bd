//! The cost of `identify` (issue 17's benchmarks; measurements, not tests): `scripts/bench`
//! runs it as `cargo bench --bench identify -- --bench`; under `cargo test` it only prints a
//! line.
//!
//! (a) Offline: `identify` on the committed 2.1 s bags of bags/identify/ (the 4-planet
//!     OH-58, 2 s analysed), with and without the calibration unknowns, on 1 and 2 threads:
//!     wall time, the process's CPU time (user + sys), model runs. The bound: 60 s.
//! (b) Live, beside the twin: a twin thread runs the real-time engine (4 planets, planet 1
//!     tangential 25 µm, 1620 rpm) paced to the wall clock, its windows (with 0.2% noise per
//!     window) fed to the live estimator as the node feeds it. Three phases: the initial
//!     sensitivities (before any measured load: full speed, nice +10); the steady state (an
//!     estimate per second of measured time); a torque step of 10% (more than
//!     `retune_fraction`), whose sensitivities are recomputed paced to `cpu_fraction` beside
//!     the twin. Per phase: the estimator's CPU share (the process's CPU minus the twin's and
//!     this thread's, over the wall time; 100% = one core), the twin's own share and its
//!     skipped steps, and the estimates. The bound: 30% of a core.
//! Prints the machine (cores, CPU model, load average). Instruction counts: the VM has no
//! hardware counters (perf: `<not supported>`), and callgrind of a sensitivity (25 model runs)
//! would take hours; the wall and CPU times are given with the load average.

use gearbox_twin::bag::BagReader;
use gearbox_twin::config::{GearboxConfig, OH58_4PLANET_YAML};
use gearbox_twin::manufacturing::ManufacturingErrors;
use gearbox_twin::monitor::identify::live::{LiveEstimator, LiveInput, LiveReport, LiveSettings};
use gearbox_twin::monitor::identify::{IdentifyOptions, data, identify};
use gearbox_twin::msgs;
use gearbox_twin::record::sensor::Noise;
use gearbox_twin::twin::params::TwinSettings;
use gearbox_twin::twin::{Engine, Progress};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The process's CPU time (user + sys) [s].
fn process_cpu() -> f64 {
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage(2) fills the struct we own.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

/// The calling thread's CPU time [s].
fn thread_cpu() -> f64 {
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage(2) fills the struct we own.
    unsafe { libc::getrusage(libc::RUSAGE_THREAD, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_default();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    format!(
        "machine: {} cores, {cpu}; load average {}",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    )
}

fn offline(cfg: &GearboxConfig, tables: &gearbox_twin::fe::tables::Tables) {
    println!("\n## Offline: identify on 2.1 s of measured loads (2 s analysed)\n");
    println!(
        "| bag | calibration unknowns | threads | wall [s] | CPU [s] | model runs | estimated |"
    );
    println!("|---|---|---|---|---|---|---|");
    for bag in ["planet1_tangential_25um", "nominal"] {
        let path = format!("bags/identify/{bag}");
        let measured = data::read(&BagReader::open(&path).unwrap(), None, 4).unwrap();
        for (calibrate, threads) in [(true, 2), (true, 1), (false, 2)] {
            let options = IdentifyOptions {
                threads,
                calibrate,
                ..IdentifyOptions::default()
            };
            let (w0, c0) = (Instant::now(), process_cpu());
            let (id, _) = identify(cfg, tables, &measured, &options, None).unwrap();
            let (wall, cpu) = (w0.elapsed().as_secs_f64(), process_cpu() - c0);
            println!(
                "| {bag} | {} | {threads} | {wall:.1} | {cpu:.1} | {} | {} |",
                if calibrate { "yes" } else { "no" },
                id.runs,
                if id.solution.selected.is_empty() {
                    "nothing".to_string()
                } else {
                    id.solution.selected.join(", ")
                }
            );
        }
    }
}

/// What the twin thread shares with the bench.
#[derive(Default)]
struct TwinShared {
    torque: Mutex<f64>,
    stop: AtomicBool,
    /// The twin thread's CPU time [µs], updated every window.
    cpu_us: AtomicU64,
    windows: AtomicU64,
    skipped: AtomicU64,
}

fn live(cfg: &GearboxConfig, tables: gearbox_twin::fe::tables::Tables) {
    println!("\n## Live: the estimator beside a twin at real time\n");
    let speed = cfg.operating_point.input_speed.si();
    let torque = cfg.operating_point.input_torque.si();
    let tables = Arc::new(tables);
    let settings = LiveSettings {
        initial: Some((speed, torque)),
        ..LiveSettings::default()
    };
    let estimator = Arc::new(Mutex::new(
        LiveEstimator::spawn(
            cfg.clone(),
            Arc::clone(&tables),
            settings.clone(),
            "gearbox",
        )
        .unwrap(),
    ));
    // Phase 1: the initial sensitivities (no input yet).
    let (w0, c0) = (Instant::now(), process_cpu());
    loop {
        match estimator
            .lock()
            .unwrap()
            .report_within(Duration::from_secs(5))
        {
            Some(LiveReport::Sensitivity { runs, seconds, .. }) => {
                let (wall, cpu) = (w0.elapsed().as_secs_f64(), process_cpu() - c0);
                println!(
                    "initial sensitivities (before any measured load, full speed at nice +10): {runs} model runs in {seconds:.1} s wall, {cpu:.1} s CPU ({:.0}% of a core over {wall:.1} s)",
                    100.0 * cpu / wall
                );
                break;
            }
            Some(LiveReport::State { message, error }) => assert!(!error, "{message}"),
            _ => {}
        }
    }
    // The twin thread.
    let shared = Arc::new(TwinShared {
        torque: Mutex::new(torque),
        ..Default::default()
    });
    let twin = {
        let (cfg, tables, shared, estimator) = (
            cfg.clone(),
            Arc::clone(&tables),
            Arc::clone(&shared),
            Arc::clone(&estimator),
        );
        std::thread::Builder::new()
            .name("twin".into())
            .spawn(move || {
                let t0: i64 = 1_000_000_000;
                let mut engine =
                    Engine::new(&cfg, &tables, TwinSettings::default(), "gearbox", t0).unwrap();
                engine
                    .set_errors(&ManufacturingErrors {
                        planet_tangential: vec![25e-6],
                        ..Default::default()
                    })
                    .unwrap();
                let start = Instant::now();
                let mut next_op = t0;
                let mut noise = Noise::new(17);
                while !shared.stop.load(Ordering::Relaxed) {
                    let now = t0 + start.elapsed().as_nanos() as i64;
                    while next_op <= now {
                        let op = msgs::OperatingPoint {
                            header: msgs::std_msgs::Header {
                                stamp: msgs::builtin_interfaces::Time::from_nanos(next_op),
                                frame_id: String::new(),
                            },
                            input_speed: speed,
                            input_torque: *shared.torque.lock().unwrap(),
                        };
                        let _ = engine.push_operating_point(&op, next_op);
                        estimator
                            .lock()
                            .unwrap()
                            .feed(LiveInput::operating_point(&op, next_op));
                        next_op += 5_000_000;
                    }
                    while let Progress::Window(w) = engine.advance(now) {
                        let mut m = w.messages.bearing_loads.clone();
                        let sigma = 0.002 * m.planets.iter().map(|p| p.mean_magnitude).sum::<f64>()
                            / m.planets.len().max(1) as f64;
                        for p in &mut m.planets {
                            p.mean_radial_force += sigma * noise.normal();
                            p.mean_tangential_force += sigma * noise.normal();
                        }
                        for b in [&mut m.sun, &mut m.carrier] {
                            b.mean_force.x += sigma * noise.normal();
                            b.mean_force.y += sigma * noise.normal();
                        }
                        estimator
                            .lock()
                            .unwrap()
                            .feed(LiveInput::Measured(Box::new(m)));
                        shared.windows.fetch_add(1, Ordering::Relaxed);
                    }
                    let c = engine.counters();
                    shared.skipped.store(c.skipped_steps, Ordering::Relaxed);
                    shared
                        .cpu_us
                        .store((thread_cpu() * 1e6) as u64, Ordering::Relaxed);
                    std::thread::sleep(Duration::from_millis(1));
                }
            })
            .unwrap()
    };
    println!(
        "\n| phase | wall [s] | estimator CPU (share of a core) | twin thread CPU (share) | twin windows / skipped steps | estimates |"
    );
    println!("|---|---|---|---|---|---|");
    let phase = |name: &str, until: &dyn Fn(&LiveReport, usize) -> bool, max: Duration| {
        let (w0, c0) = (Instant::now(), process_cpu());
        let main0 = thread_cpu();
        let twin0 = shared.cpu_us.load(Ordering::Relaxed) as f64 * 1e-6;
        let (win0, skip0) = (
            shared.windows.load(Ordering::Relaxed),
            shared.skipped.load(Ordering::Relaxed),
        );
        let mut estimates = 0;
        let mut summary = String::new();
        while w0.elapsed() < max {
            let r = estimator.lock().unwrap().try_report();
            match r {
                Some(r) => {
                    if let LiveReport::Estimate(e) = &r {
                        estimates += 1;
                        summary = e.summary();
                    }
                    if let LiveReport::State {
                        message,
                        error: true,
                    } = &r
                    {
                        panic!("{message}");
                    }
                    if until(&r, estimates) {
                        break;
                    }
                }
                None => std::thread::sleep(Duration::from_millis(20)),
            }
        }
        let wall = w0.elapsed().as_secs_f64();
        let twin = shared.cpu_us.load(Ordering::Relaxed) as f64 * 1e-6 - twin0;
        let main = thread_cpu() - main0;
        let est = process_cpu() - c0 - twin - main;
        println!(
            "| {name} | {wall:.1} | {est:.2} s ({:.1}%) | {twin:.1} s ({:.0}%) | {} / {} | {estimates}: {summary} |",
            100.0 * est / wall,
            100.0 * twin / wall,
            shared.windows.load(Ordering::Relaxed) - win0,
            shared.skipped.load(Ordering::Relaxed) - skip0,
        );
    };
    // Phase 2: steady state, 30 s.
    phase(
        "steady state (sensitivities ready)",
        &|_, _| false,
        Duration::from_secs(30),
    );
    // Phase 3: a torque step of 10%: recomputed sensitivities, paced, then two estimates.
    *shared.torque.lock().unwrap() = torque * 0.9;
    let ready = AtomicBool::new(false);
    let seen = AtomicU64::new(0);
    phase(
        &format!(
            "torque step −10%: sensitivities recomputed at {:.0}% of a core, then 2 estimates",
            100.0 * settings.cpu_fraction
        ),
        &|r, n| {
            if matches!(r, LiveReport::Sensitivity { .. }) {
                ready.store(true, Ordering::Relaxed);
                seen.store(n as u64, Ordering::Relaxed);
            }
            ready.load(Ordering::Relaxed) && n as u64 >= seen.load(Ordering::Relaxed) + 2
        },
        Duration::from_secs(900),
    );
    shared.stop.store(true, Ordering::Relaxed);
    let _ = twin.join();
    let e = estimator.lock().unwrap();
    println!(
        "\ndropped: {} windows, {} other inputs, {} reports",
        e.dropped_windows(),
        e.dropped_inputs(),
        e.dropped_reports()
    );
}

fn main() {
    if !std::env::args().any(|a| a == "--bench") {
        println!("identify benchmark: run with `cargo bench --bench identify -- --bench`");
        return;
    }
    println!("{}", machine());
    let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).unwrap();
    let tables = gearbox_twin::node::tables(&cfg, &gearbox_twin::fe::cache::default_dir()).unwrap();
    offline(&cfg, &tables);
    live(&cfg, tables);
    println!("\n{}", machine());
}
