//! The node at real time, measured from a second ros2-client node (issue 7 point 8): `scripts/bench`
//! runs it inside scripts/isolated (it opens DDS participants) as
//! `cargo bench --bench node_latency -- --bench`; under `cargo test` it only prints a line.
//!
//! One run of `gearbox-twin run` (the real model, 4 planets, dt 1e-4 s, 100 Hz windows):
//! (a) latency from an OperatingPoint publish with a torque step (706 <-> 1412 N·m at 1620 rpm,
//!     every 0.5 s) to the receipt of the first `bearing_loads` window that reflects it (the sum
//!     of the planets' mean bearing loads moved by > 10 % from the window before the step);
//! (b) jitter of the `bearing_loads` period at the receiver (100 Hz: deviation from 10 ms);
//! (c) the node process's CPU share (user + sys from /proc/PID/stat over the measured span /
//!     wall time; 100 % = one core) and the real-time factor it reports on `status`.
//! Prints a Markdown table and the machine (cores, CPU model, load average).

use futures::StreamExt;
use gearbox_twin::msgs::{self, RosMessage};
use ros2_client::{Context, ContextOptions, Name, NodeName, NodeOptions};
use std::process::{Child, Command};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const DOMAIN: u16 = 31;
const SPEED: f64 = 169.65; // 1620 rpm [rad/s]
const TORQUE: [f64; 2] = [706.0, 1412.0]; // [N·m]
const STEPS: usize = 24;
const STEP_EVERY: Duration = Duration::from_millis(500);

struct Killed(Child);
impl Drop for Killed {
    fn drop(&mut self) {
        // SAFETY: kill(2) on our own child's pid.
        unsafe { libc::kill(self.0.id() as i32, libc::SIGTERM) };
        let _ = self.0.wait();
    }
}

fn percentile(v: &[f64], q: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// user + sys CPU time of process `pid` [s].
fn cpu_time(pid: u32) -> f64 {
    stat_cpu(&format!("/proc/{pid}/stat"))
}

/// user + sys CPU time [s] of each thread of process `pid`, by thread name (threads of one
/// name summed).
fn thread_times(pid: u32) -> std::collections::BTreeMap<String, f64> {
    let mut out = std::collections::BTreeMap::new();
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return out;
    };
    for t in tasks.flatten() {
        let dir = t.path();
        let name = std::fs::read_to_string(dir.join("comm")).unwrap_or_default();
        let cpu = stat_cpu(&dir.join("stat").display().to_string());
        *out.entry(name.trim().to_string()).or_insert(0.0) += cpu;
    }
    out
}

fn stat_cpu(path: &str) -> f64 {
    let stat = std::fs::read_to_string(path).unwrap_or_default();
    // Fields after the command name (which is in parentheses and may contain spaces).
    let rest = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    // SAFETY: sysconf has no preconditions.
    let tick = unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64;
    let ticks = |i: usize| f.get(i).and_then(|s| s.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime are fields 14 and 15 of stat(5): indices 11 and 12 after the name.
    (ticks(11) + ticks(12)) / tick
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let load: Vec<&str> = load.split_whitespace().take(3).collect();
    format!(
        "{} cores (nproc), {cpu}; load average {} at the start",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(0),
        load.join(" ")
    )
}

fn load_sum(m: &msgs::BearingLoads) -> f64 {
    m.planets.iter().map(|p| p.mean_magnitude).sum()
}

fn main() {
    if !std::env::args().any(|a| a == "--bench") {
        println!("node_latency: smoke run only (scripts/bench passes --bench for the measurement)");
        return;
    }
    assert_eq!(
        std::env::var("GEARBOX_TWIN_ISOLATED").as_deref(),
        Ok("1"),
        "opens DDS participants: run inside scripts/isolated (scripts/bench does)"
    );
    println!("machine: {}", machine());
    let target = env!("CARGO_TARGET_TMPDIR");
    let node = Killed(
        Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
            .args(["run", "--cache-dir", target])
            .env("ROS_DOMAIN_ID", DOMAIN.to_string())
            .spawn()
            .expect("start gearbox-twin run"),
    );
    let pid = node.0.id();
    let context =
        Context::with_options(ContextOptions::new().domain_id(DOMAIN)).expect("DDS context");
    let mut ros = context
        .new_node(
            NodeName::new("/", "latency_probe").expect("name"),
            NodeOptions::new().enable_rosout(false),
        )
        .expect("node");
    let qos = gearbox_twin::node::qos();
    let topic = |name: &str, t| {
        ros.create_topic(&Name::new("/", name).expect("name"), t, &qos)
            .expect("topic")
    };
    let op_topic = topic("operating_point", msgs::OperatingPoint::INFO.type_name());
    let loads_topic = topic("bearing_loads", msgs::BearingLoads::INFO.type_name());
    let status_topic = topic("status", msgs::TwinStatus::INFO.type_name());
    let op_pub = ros
        .create_publisher::<msgs::OperatingPoint>(&op_topic, None)
        .expect("publisher");
    let loads = ros
        .create_subscription::<msgs::BearingLoads>(&loads_topic, None)
        .expect("subscription");
    let status = ros
        .create_subscription::<msgs::TwinStatus>(&status_topic, None)
        .expect("subscription");
    let spinner = ros.spinner().expect("spinner");
    std::thread::spawn(move || futures::executor::block_on(spinner.spin()));

    let publish = |torque: f64| {
        let now = ros.time_now().to_nanos();
        let _ = op_pub.publish(msgs::OperatingPoint {
            header: msgs::std_msgs::Header {
                stamp: msgs::builtin_interfaces::Time::from_nanos(now),
                frame_id: String::new(),
            },
            input_speed: SPEED,
            input_torque: torque,
        });
    };
    // Windows as (receipt, load sum), stamped on arrival by a thread that waits on the
    // subscription; the statuses.
    let received: Arc<Mutex<Vec<(Instant, f64)>>> = Arc::default();
    let sink = Arc::clone(&received);
    std::thread::spawn(move || {
        futures::executor::block_on(async {
            let stream = loads.async_stream();
            futures::pin_mut!(stream);
            while let Some(r) = stream.next().await {
                if let Ok((m, _)) = r
                    && let Ok(mut v) = sink.lock()
                {
                    v.push((Instant::now(), load_sum(&m)));
                }
            }
        })
    });
    let mut windows: Vec<(Instant, f64)> = Vec::new();
    let mut rtf: Vec<f64> = Vec::new();
    let mut compute_rtf: Vec<f64> = Vec::new();
    let poll = |windows: &mut Vec<(Instant, f64)>, rtf: &mut Vec<f64>, crtf: &mut Vec<f64>| {
        if let Ok(mut v) = received.lock() {
            windows.append(&mut v);
        }
        while let Ok(Some((s, _))) = status.take() {
            rtf.push(s.real_time_factor);
            let step_time_mean = s.step_time_mean.as_secs_f64();
            if step_time_mean > 0.0 {
                crtf.push(1e-4 / step_time_mean);
            }
        }
    };

    // Warm up: windows flowing, then 3 s at the low torque (start-up transient, discovery).
    let deadline = Instant::now() + Duration::from_secs(120);
    while windows.is_empty() && Instant::now() < deadline {
        publish(TORQUE[0]);
        poll(&mut windows, &mut rtf, &mut compute_rtf);
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(!windows.is_empty(), "no bearing_loads within 120 s");
    let warm = Instant::now();
    while warm.elapsed() < Duration::from_secs(3) {
        publish(TORQUE[0]);
        poll(&mut windows, &mut rtf, &mut compute_rtf);
        std::thread::sleep(Duration::from_millis(20));
    }

    // Measure: torque steps every 0.5 s, the operating point republished at 50 Hz.
    windows.clear();
    rtf.clear();
    compute_rtf.clear();
    let t_start = Instant::now();
    let cpu_start = cpu_time(pid);
    let threads_start = thread_times(pid);
    let mut step_times: Vec<(Instant, usize)> = Vec::new(); // (publish, windows before it)
    let mut level = 0;
    let mut last_step = Instant::now() - STEP_EVERY;
    while step_times.len() < STEPS || last_step.elapsed() < STEP_EVERY {
        poll(&mut windows, &mut rtf, &mut compute_rtf);
        if step_times.len() < STEPS && last_step.elapsed() >= STEP_EVERY {
            level = 1 - level;
            poll(&mut windows, &mut rtf, &mut compute_rtf);
            step_times.push((Instant::now(), windows.len()));
            last_step = Instant::now();
        }
        publish(TORQUE[level]);
        std::thread::sleep(Duration::from_millis(20));
    }
    let wall = t_start.elapsed().as_secs_f64();
    let cpu = cpu_time(pid) - cpu_start;
    let threads_end = thread_times(pid);
    poll(&mut windows, &mut rtf, &mut compute_rtf);

    // (a) Latency of each step.
    let mut latency = Vec::new();
    for (k, &(t_pub, before)) in step_times.iter().enumerate() {
        let Some(&(_, reference)) = before.checked_sub(1).and_then(|i| windows.get(i)) else {
            continue;
        };
        let until = step_times
            .get(k + 1)
            .map(|&(_, n)| n)
            .unwrap_or(windows.len());
        if let Some(&(t, _)) = windows[before..until]
            .iter()
            .find(|(_, v)| (v - reference).abs() > 0.1 * reference.abs().max(1.0))
        {
            latency.push(t.duration_since(t_pub).as_secs_f64() * 1e3);
        }
    }
    // (b) Period jitter.
    let periods: Vec<f64> = windows
        .windows(2)
        .map(|w| w[1].0.duration_since(w[0].0).as_secs_f64() * 1e3)
        .collect();
    let dev: Vec<f64> = periods.iter().map(|p| (p - 10.0).abs()).collect();

    println!();
    println!("| measurement | value |");
    println!("|---|---|");
    println!(
        "| (a) OperatingPoint step → first bearing_loads reflecting it: median / p95 [ms] ({} of {STEPS} steps detected) | {:.1} / {:.1} |",
        latency.len(),
        percentile(&latency, 0.5),
        percentile(&latency, 0.95)
    );
    println!(
        "| (b) bearing_loads period at the receiver ({} periods): median / p95 [ms] | {:.2} / {:.2} |",
        periods.len(),
        percentile(&periods, 0.5),
        percentile(&periods, 0.95)
    );
    println!(
        "| (b) deviation from 10 ms: median / p95 / max [ms] | {:.2} / {:.2} / {:.2} |",
        percentile(&dev, 0.5),
        percentile(&dev, 0.95),
        dev.iter().copied().fold(0.0, f64::max)
    );
    println!(
        "| (c) node CPU share (user+sys / wall over {wall:.1} s; 100 % = one core) | {:.0} % |",
        100.0 * cpu / wall
    );
    println!(
        "| (c) real-time factor reported on `status`: median (min) | {:.3} ({:.3}) |",
        percentile(&rtf, 0.5),
        rtf.iter().copied().fold(f64::INFINITY, f64::min)
    );
    println!(
        "| (c) compute real-time factor dt / step_time_mean: median | {:.2} |",
        percentile(&compute_rtf, 0.5)
    );
    println!(
        "| windows received / expected at 100 Hz | {} / {:.0} |",
        windows.len(),
        wall * 100.0
    );
    // step_time_mean × 10 000 steps per second of model time = 1 / compute RTF.
    let step_share = 100.0 / percentile(&compute_rtf, 0.5);
    println!(
        "| (c) of which `Model::step` at RTF 1 (step_time_mean × 10 000 steps/s) | {step_share:.0} % |"
    );
    println!();
    println!("CPU share by thread of the node over the measured span (100 % = one core):");
    println!();
    println!("| thread | CPU |");
    println!("|---|---|");
    let mut by_thread: Vec<(String, f64)> = threads_end
        .iter()
        .map(|(n, &t)| (n.clone(), t - threads_start.get(n).copied().unwrap_or(0.0)))
        .filter(|(_, t)| *t > 0.0)
        .collect();
    by_thread.sort_by(|a, b| b.1.total_cmp(&a.1));
    for (name, t) in by_thread {
        println!("| {name} | {:.1} % |", 100.0 * t / wall);
    }
}
