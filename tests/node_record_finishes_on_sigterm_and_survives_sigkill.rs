//! TEST GOAL (issues 7 and 8, point 1): `run --record DIR` records the inputs and every
//! output; SIGTERM finishes the bag (summary, index, metadata.yaml) and the node exits 0;
//! after SIGKILL at most the last chunk is lost: our reader reads the file without summary up
//! to the cut, and `bag recover` rewrites it into a finished bag. A --record directory that
//! exists is refused at start, naming the flag. The recording replays to the node's windows.
//!
//! References: the node's own publish rates (100 Hz windows: the three window topics and the
//! status have the same count, ±1 for the window in flight at the signal); the recorder's
//! flush period (0.5 s, src/node/recording.rs) and chunk duration (1 s of log time) bound the
//! loss after SIGKILL to the last ≤ 1 s: the node is signalled once its unfinished bag reads
//! back 150 windows (polled, not after a fixed sleep, so a node slowed by a loaded machine is
//! given the time it needs), and at least 100 windows survive.
//! Inside scripts/isolated (scripts/test), domains 27 and 28.

mod bag_common;
mod common;

use gearbox_twin::bag::{BagReader, BagWarning};
use gearbox_twin::msgs::{BearingLoads, OperatingPoint};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The demo node recording into `dir`. Its `max_lag` is 10 s: on a loaded machine (CI) the
/// default 0.1 s lets the node skip steps ahead to its clock, which a replay, computing every
/// step, does not do; the replay test below is about recording, not about keeping up.
fn start(dir: &Path, domain: &str) -> Child {
    let params = dir.with_extension("params.yaml");
    std::fs::write(&params, "/**:\n  ros__parameters:\n    max_lag: 10.0\n").unwrap();
    common::twin_run(domain)
        .arg("--demo")
        .arg("--params-file")
        .arg(&params)
        .arg("--record")
        .arg(dir)
        // A new file every second of recording: the bags below are split bags.
        .args(["--max-bag-duration", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Generous deadlines: they only bound a hung node (two CPU hogs may slow it severalfold).
const DEADLINE: Duration = Duration::from_secs(180);

/// Waits until the (unfinished) bag in `dir` reads back at least `n` bearing_loads windows.
fn wait_for_windows(dir: &Path, n: usize) {
    let t = Instant::now();
    loop {
        let read = BagReader::open(dir)
            .ok()
            .and_then(|r| r.decode_topic::<BearingLoads>("/bearing_loads").ok())
            .map_or(0, |w| w.len());
        if read >= n {
            return;
        }
        assert!(t.elapsed() < DEADLINE, "only {read} windows recorded");
        std::thread::sleep(Duration::from_millis(500));
    }
}

fn count<T: gearbox_twin::msgs::RosMessage>(r: &BagReader, topic: &str) -> usize {
    r.decode_topic::<T>(topic).unwrap().len()
}

#[test]
fn sigterm_finishes_the_bag_and_sigkill_loses_at_most_the_last_chunk() {
    common::require_isolated();
    let tmp = tempfile::tempdir().unwrap();

    // SIGTERM: a finished bag.
    let finished = tmp.path().join("finished");
    let node = start(&finished, "27");
    wait_for_windows(&finished, 150);
    // SAFETY: kill(2) on our own child's pid.
    unsafe { libc::kill(node.id() as i32, libc::SIGTERM) };
    let out = node.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = BagReader::open(&finished).unwrap();
    assert!(r.warnings().is_empty(), "{:?}", r.warnings());
    assert!(finished.join("metadata.yaml").exists());
    // ≥ 1.5 s of recording split every second: every file finished, metadata.yaml lists all.
    assert!(r.files().len() >= 2, "{} files", r.files().len());
    assert!(r.files().iter().all(|f| f.finished));
    assert_eq!(
        r.metadata().unwrap().relative_file_paths.len(),
        r.files().len()
    );
    let windows = count::<BearingLoads>(&r, "/bearing_loads");
    assert!(windows >= 100, "{windows} windows");
    for (topic, n) in [
        (
            "/critical_stress",
            count::<gearbox_twin::msgs::CriticalStress>(&r, "/critical_stress"),
        ),
        (
            "/bearing_load_waveform",
            count::<gearbox_twin::msgs::BearingLoadWaveform>(&r, "/bearing_load_waveform"),
        ),
        (
            "/status",
            count::<gearbox_twin::msgs::TwinStatus>(&r, "/status"),
        ),
    ] {
        assert!(
            n.abs_diff(windows) <= 1,
            "{topic}: {n} vs {windows} windows"
        );
    }
    // The demo's operating points (200 Hz) are recorded as inputs.
    assert!(count::<OperatingPoint>(&r, "/operating_point") >= 100);
    // /diagnostics carries the recording's own status.
    let diags = r
        .decode_topic::<gearbox_twin::msgs::diagnostic_msgs::DiagnosticArray>("/diagnostics")
        .unwrap();
    assert!(
        diags.iter().any(|(_, d)| d
            .status
            .iter()
            .any(|s| s.name == "/gearbox_twin: recording" && s.level == 0)),
        "no recording status on /diagnostics"
    );
    bag_common::assert_independent_readers_agree(&finished);

    // The recording replays to the node's windows (docs/record.md: in hold mode, the default
    // and the demo's, a live run and its replay compute the same steps). Tolerance: exact,
    // flags included, on every window both have. The live bag may end one window later than
    // the replay, or earlier: a node behind its clock at SIGTERM has recorded inputs it has not
    // computed yet, which the replay does compute.
    let cfg = common::four_planet();
    let set = common::gear_set(&cfg);
    let tables = common::tables(&cfg);
    let params = gearbox_twin::twin::params::ParamSet::new(
        &cfg,
        set.planets.len(),
        set.sun.teeth,
        set.ring.teeth,
    );
    let replayed = tmp.path().join("replayed");
    gearbox_twin::drivers::replay::replay(
        &r,
        None,
        &cfg,
        &tables,
        &params,
        &replayed,
        |_| {},
        |_| {},
    )
    .unwrap();
    let live = r.decode_topic::<BearingLoads>("/bearing_loads").unwrap();
    let offline = BagReader::open(&replayed)
        .unwrap()
        .decode_topic::<BearingLoads>("/bearing_loads")
        .unwrap();
    let flags: Vec<u32> = live.iter().map(|(_, w)| w.window.flags).collect();
    assert!(
        live.len() >= 100 && live.len() <= offline.len() + 1,
        "{} live windows, {} replayed; live flags {flags:?}",
        live.len(),
        offline.len()
    );
    for ((_, a), (_, b)) in live.iter().zip(&offline) {
        assert_eq!(a, b, "live and replayed window differ");
    }

    // SIGKILL: the file has no summary; what was flushed is read and recovered.
    let killed = tmp.path().join("killed");
    let mut node = start(&killed, "28");
    wait_for_windows(&killed, 150);
    node.kill().unwrap();
    let _ = node.wait();
    let r = BagReader::open(&killed).unwrap();
    assert!(
        r.warnings().iter().any(|w| matches!(
            w,
            BagWarning::NoSummary { .. } | BagWarning::Truncated { .. }
        )),
        "{:?}",
        r.warnings()
    );
    let read = count::<BearingLoads>(&r, "/bearing_loads");
    assert!(read >= 100, "{read} windows survived SIGKILL");
    let o = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(["bag", "recover", "--json"])
        .arg(&killed)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rec = BagReader::open(&killed).unwrap();
    assert!(rec.warnings().is_empty(), "{:?}", rec.warnings());
    assert_eq!(count::<BearingLoads>(&rec, "/bearing_loads"), read);
    // Only the file open at the kill was rewritten; the finished ones were left as they were.
    let backups: Vec<String> = std::fs::read_dir(&killed)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".mcap.orig"))
        .collect();
    // (None when the kill fell between closing one file and writing into the next.)
    assert!(rec.files().len() >= 2, "{} files", rec.files().len());
    assert!(backups.len() <= 1, "{backups:?}");

    // An existing --record directory is refused at once.
    let o = common::twin_run("27")
        .arg("--record")
        .arg(&finished)
        .output()
        .unwrap();
    let t = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(t.contains("--record"), "{t}");
}

/// A recording that cannot be written any more (here: the file-size limit RLIMIT_FSIZE of the
/// node's process, 2 MB, a few of the recorder's 768 KiB chunks, so that a write fails with
/// EFBIG as on a full disk) stops the recording, not the twin: the node keeps running, exits 0
/// on SIGTERM, says so on stderr (and rosout, /diagnostics), and what was written before the
/// failure is still read (reference: the "loses nothing already recorded" rule: every window
/// the open bag held once it read back a first window, counted then, is read back after the
/// failure). Domain 29.
#[test]
fn a_failing_write_stops_the_recording_not_the_twin() {
    use std::os::unix::process::CommandExt;
    common::require_isolated();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("limited");
    let mut cmd = common::twin_run("29");
    cmd.args(["--demo", "--record"])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    // SAFETY: only async-signal-safe calls (signal, setrlimit) between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let limit = libc::rlimit {
                rlim_cur: 2_000_000,
                rlim_max: 2_000_000,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut node = cmd.spawn().unwrap();
    wait_for_windows(&dir, 1);
    // What is on disk now, before the limit: the bag must still hold it after the failure.
    let before = count::<BearingLoads>(
        &BagReader::open(&dir).expect("the open bag reads"),
        "/bearing_loads",
    );
    // Until the node says the recording stopped (polled, no fixed sleep), then a while longer.
    let stderr_pipe = node.stderr.take().unwrap();
    let text = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    let reader = {
        let text = std::sync::Arc::clone(&text);
        std::thread::spawn(move || {
            use std::io::BufRead;
            for line in std::io::BufReader::new(stderr_pipe).lines() {
                let Ok(line) = line else { break };
                let mut t = text.lock().unwrap();
                t.push_str(&line);
                t.push('\n');
            }
        })
    };
    let t = Instant::now();
    while !text.lock().unwrap().contains("stopped") {
        assert!(
            t.elapsed() < DEADLINE,
            "no failure reported: {}",
            text.lock().unwrap()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_secs(1));
    assert!(
        node.try_wait().unwrap().is_none(),
        "the node must keep running after the recording failed"
    );
    // SAFETY: kill(2) on our own child's pid.
    unsafe { libc::kill(node.id() as i32, libc::SIGTERM) };
    let status = node.wait().unwrap();
    reader.join().unwrap();
    let stderr = text.lock().unwrap().clone();
    assert!(status.success(), "{stderr}");
    assert!(
        stderr.contains("recording to") && stderr.contains("stopped"),
        "the failure is reported: {stderr}"
    );
    // Nothing already recorded is lost: at least the windows that were on disk before the
    // failure (a count that depends on how fast the node ran and how large its first chunks
    // were, so the test compares with it instead of a fixed number).
    let r = BagReader::open(&dir).expect("what was written is read");
    let windows = count::<BearingLoads>(&r, "/bearing_loads");
    assert!(
        before >= 1 && windows >= before,
        "{windows} windows survived of {before} on disk before the failure"
    );
}
