//! Real-time factor of the dynamic model (simulated seconds per wall second, one thread) for 3
//! and 4 planets, nominal and with every error type active, for each integration scheme at the
//! steps of [`ROWS`], with µs per step and per stage (search and LCP summed over an SDIRK
//! step's stages). Run with `scripts/bench` (or `cargo bench --bench model_step`);
//! under `cargo test` it only smoke-runs a few steps. Each repeat first settles the model for
//! 0.03 s of model time (the start-up transient is not what a running twin sees), then times
//! 0.2 s of model time (the reference tier, about 180× slower: 0.02 s). Reports medians of 5
//! repeats, and the mean LCP size and solves.

use gearbox_twin::config::{GearboxConfig, OH58_3PLANET_YAML, OH58_4PLANET_YAML, Scheme, Tier};
use gearbox_twin::fe::cache;
use gearbox_twin::geometry::GearSet;
use gearbox_twin::manufacturing::{ManufacturingErrors, ToothRunError};
use gearbox_twin::model::{Model, StepInput};
use gearbox_twin::units::Time;
use std::time::Instant;

/// The rows: (scheme, time step [s], tier).
const ROWS: [(Scheme, f64, Tier); 7] = [
    (Scheme::Hht, 1e-4, Tier::Realtime),
    (Scheme::Hht, 5e-5, Tier::Realtime),
    (Scheme::Hht, 1e-5, Tier::Realtime),
    (Scheme::Sdirk2, 2.5e-5, Tier::Realtime),
    (Scheme::Sdirk3, 1e-4, Tier::Realtime),
    (Scheme::Sdirk3, 5e-5, Tier::Realtime),
    (Scheme::Hht, 5e-5, Tier::Reference),
];

fn all_errors(planets: usize) -> ManufacturingErrors {
    let e = 25e-6;
    ManufacturingErrors {
        sun_position_x: e,
        ring_position_x: e,
        planet_radial: vec![e; 1],
        planet_tangential: vec![e; 1],
        sun_runout: e,
        ring_runout: e,
        planet_runout: vec![e; 1],
        planet_thickness: vec![e; 1.min(planets)],
        sun_thickness: ToothRunError {
            thickness: e,
            first_tooth: 0,
            tooth_count: 7,
        },
        ring_thickness: ToothRunError {
            thickness: e,
            first_tooth: 0,
            tooth_count: 25,
        },
    }
}

/// CPU time of the calling thread [s]: on a shared VM, wall time also counts the time the
/// hypervisor gave the core to someone else; this does not.
fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let full = args.iter().any(|a| a == "--bench");
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
    };
    let (timed, settle, mut repeats) = if full { (0.2, 0.03, 5) } else { (5e-4, 0.0, 1) };
    // `--repeats N` (default 5); `--planets 3|4`: one preset only. With both, a short run for
    // `valgrind --tool=callgrind`, whose instruction counts do not depend on the machine's load.
    if let Some(r) = value("--repeats") {
        repeats = r.parse().expect("--repeats: a count ≥ 1");
    }
    let only_planets = value("--planets").map(|p| p.as_str());
    // `--tier realtime|reference`: only that tier's rows (for profiling one tier).
    let only_tier =
        value("--tier").map(|t| t.parse::<Tier>().unwrap_or_else(|e| panic!("--tier: {e}")));
    // `--scheme hht|sdirk2|sdirk3`: only that scheme's rows.
    let only_scheme = value("--scheme").map(|t| {
        t.parse::<Scheme>()
            .unwrap_or_else(|e| panic!("--scheme: {e}"))
    });
    // The FE tables' disk cache (issue 3: a load under 0.2 s), 4-planet preset, warm page cache;
    // left out when `--planets` or `--tier` pick rows (profiling one workload).
    if only_planets.is_none() && only_tier.is_none() {
        let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).expect("preset");
        let set = GearSet::new(&cfg).expect("geometry");
        let dir = cache::default_dir();
        cache::load_or_compute(&cfg, &set, &dir).expect("FE tables");
        let loads: Vec<f64> = (0..repeats.max(3))
            .map(|_| {
                let start = Instant::now();
                let (_, source) = cache::load_or_compute(&cfg, &set, &dir).expect("FE tables");
                assert_eq!(source, cache::Source::Cache);
                start.elapsed().as_secs_f64()
            })
            .collect();
        println!(
            "FE tables from the disk cache (4 planets): median {:.1} ms over {} loads\n",
            median(loads.clone()) * 1e3,
            loads.len()
        );
    }
    println!(
        "| planets | tier | scheme | errors | dt [s] | real-time factor, median (range) | on thread CPU time | µs/step | contact | LCP+W | integrate | outputs | candidates | LCP unknowns | solves/step |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, yaml) in [("3", OH58_3PLANET_YAML), ("4", OH58_4PLANET_YAML)] {
        if only_planets.is_some_and(|p| p != name) {
            continue;
        }
        // (scheme, step, tier): the HHT-α rows the issue started from, the SDIRK schemes at
        // the steps the integrator study (scripts/scheme-sweep) found accurate, and the
        // reference tier at its own default.
        for (scheme, dt, tier) in ROWS {
            if only_tier.is_some_and(|t| t != tier) || only_scheme.is_some_and(|s| s != scheme) {
                continue;
            }
            let mut cfg = GearboxConfig::from_yaml_str(yaml).expect("preset");
            cfg.solver.tier = tier;
            cfg.solver.scheme = scheme;
            cfg.solver.time_step = Time(dt);
            let dt = format!("{dt:e} s");
            let timed = if tier == Tier::Reference {
                timed / 10.0
            } else {
                timed
            };
            let set = GearSet::new(&cfg).expect("geometry");
            let (tables, _) =
                cache::load_or_compute(&cfg, &set, &cache::default_dir()).expect("FE tables");
            for with_errors in [false, true] {
                let errors = if with_errors {
                    all_errors(set.planets.len())
                } else {
                    ManufacturingErrors::default()
                };
                let input = StepInput {
                    sun_speed: cfg.operating_point.input_speed.si(),
                    sun_torque: cfg.operating_point.input_torque.si(),
                };
                let mut rtf_cpu = Vec::new();
                let (mut rtf, mut per_step, mut stages) = (
                    Vec::new(),
                    Vec::new(),
                    [Vec::new(), Vec::new(), Vec::new(), Vec::new()],
                );
                let mut sizes = [0usize; 3];
                for _ in 0..repeats {
                    let mut model = Model::new(&cfg, &tables).expect("model");
                    model.set_errors(&errors).expect("errors");
                    let dt = model.time_step();
                    let steps = |seconds: f64| (seconds / dt).round() as usize;
                    for _ in 0..steps(settle) {
                        model.step(&input).expect("step");
                    }
                    let steps_per_run = steps(timed);
                    let mut acc = [0.0; 4];
                    let start = Instant::now();
                    let cpu_start = thread_cpu_seconds();
                    for _ in 0..steps_per_run {
                        let out = model.step(&input).expect("step");
                        sizes[0] += out.contact_candidates;
                        sizes[1] += out.lcp_unknowns;
                        sizes[2] += out.lcp_rounds;
                        let t = out.times;
                        for (a, d) in
                            acc.iter_mut()
                                .zip([t.contact_search, t.lcp, t.integration, t.outputs])
                        {
                            *a += d.as_secs_f64();
                        }
                    }
                    let wall = start.elapsed().as_secs_f64();
                    let cpu = thread_cpu_seconds() - cpu_start;
                    rtf.push(steps_per_run as f64 * model.time_step() / wall);
                    rtf_cpu.push(steps_per_run as f64 * model.time_step() / cpu);
                    per_step.push(wall / steps_per_run as f64 * 1e6);
                    for (s, a) in stages.iter_mut().zip(acc) {
                        s.push(a / steps_per_run as f64 * 1e6);
                    }
                }
                let [c, l, i, o] = stages.map(median);
                let (lo, hi) = rtf
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
                let total_steps =
                    (repeats * (timed / cfg.solver.time_step.si()).round() as usize).max(1) as f64;
                let [nc, nu, nr] = sizes.map(|x| x as f64 / total_steps);
                println!(
                    "| {name} | {} | {} | {} | {dt} | {:.3} ({lo:.3}–{hi:.3}) | {:.3} | {:.1} | {c:.1} | {l:.1} | {i:.1} | {o:.1} | {nc:.1} | {nu:.1} | {nr:.2} |",
                    tier.name(),
                    scheme.name(),
                    if with_errors {
                        "all types, 25 µm"
                    } else {
                        "none"
                    },
                    median(rtf),
                    median(rtf_cpu),
                    median(per_step)
                );
            }
        }
    }
    if !full {
        println!("(smoke run: pass --bench for the measurement)");
    }
}
