//! TEST GOAL (issue 20, fuzzing on stable Rust): every reader of untrusted input refuses bad
//! input with an error and never panics, aborts or loops: the config YAML
//! (`GearboxConfig::from_file`), the errors YAML (`ErrorsFile::from_file` + `to_errors` +
//! validation), the profile CSV (`OperatingProfile::from_csv`), CDR decoding of every input
//! message (`OperatingPoint`, `ManufacturingErrors`, `BearingLoads`, `rosgraph_msgs/Clock`,
//! `sensor_msgs/JointState`, `geometry_msgs/WrenchStamped`, `MeasuredBearingLoads`, then the
//! node's own validation of what decoded), the MCAP / rosbag2 reader (`BagReader::open`
//! + decoding every message as its type + `bag info`) and `metadata.yaml`.
//!
//! No fuzzing crate is available offline (cargo-fuzz needs nightly; `arbitrary`, `proptest`,
//! `afl` are not in the registry), so this is a small deterministic mutation fuzzer: seeds
//! (tests/data/fuzz/<target>/ plus valid inputs generated here), stacked byte- and token-level
//! mutations from a seeded PRNG (splitmix64), and a pool of mutants that reached a new outcome
//! (a crude stand-in for coverage). Oracles, independent of the code under test: no panic
//! (`catch_unwind`); for CDR, a message that decodes re-encodes to bytes that decode and
//! re-encode to the same bytes (NaN-safe round trip); every target must both accept and
//! refuse some of its inputs (a harness that only ever reaches the first check tests nothing).
//! - `every_seed_and_kept_crash_is_handled`: each file of tests/data/fuzz/<target>/ (seeds and
//!   any crash kept as a regression) runs without a panic; each target has at least one.
//! - `a_fixed_mutation_run_finds_no_crash`: 1500 mutants per target, the same every run.
//! - `fuzz` (ignored; `scripts/fuzz [SECONDS]` runs it): each target for `FUZZ_SECONDS`
//!   (default 10), printing executions, rate, outcomes and the slowest execution; a crash is
//!   written to tests/data/fuzz/<target>/crash-<hash> and fails the run.

use gearbox_twin::bag::{BagInfo, BagReader};
use gearbox_twin::config::GearboxConfig;
use gearbox_twin::drivers::simulate::OperatingProfile;
use gearbox_twin::manufacturing::ErrorsFile;
use gearbox_twin::msgs::{self, RosMessage};
use gearbox_twin::twin::input;
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// splitmix64: a tiny deterministic PRNG (no crate needed).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Tokens that matter to the text formats (YAML structure, units, numbers at the edges).
const TOKENS: &[&str] = &[
    ":",
    ": ",
    "[",
    "]",
    "{",
    "}",
    ",",
    "-",
    "- ",
    "\n",
    "\n  ",
    "  ",
    "#",
    "'",
    "\"",
    "~",
    "&a ",
    "*a",
    "!!binary ",
    "!!str ",
    "? ",
    "|",
    ">",
    "%YAML 1.2\n",
    "---\n",
    "...\n",
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    ".nan",
    ".inf",
    "-.inf",
    "NaN",
    "inf",
    "1e999",
    "18446744073709551616",
    "-9223372036854775809",
    "4294967296",
    " mm",
    " um",
    " µm",
    " in",
    " GPa",
    " rpm",
    " deg",
    " N*m",
    " m",
    " s",
    " kg",
    "null",
    "true",
    "yes",
    "0x10",
    "1_000",
    "time_s,sun_speed_rad_s,sun_torque_N_m\n",
    ",,",
    "\r\n",
    "\t",
    "\u{feff}",
    "\u{0}",
    "é",
];

/// Byte values at the edges of integer and float encodings.
const EDGES: &[u32] = &[
    0,
    1,
    2,
    3,
    4,
    7,
    8,
    0x7f,
    0x80,
    0xff,
    0x100,
    0xffff,
    0x1_0000,
    0x7fff_ffff,
    0x8000_0000,
    0xffff_fffe,
    0xffff_ffff,
    0x4000_0000,
    0x1000_0000,
    0x7ff0_0000,
    0x7ff8_0000,
];

fn mutate(rng: &mut Rng, data: &mut Vec<u8>, pool: &[Vec<u8>]) {
    let rounds = 1 + rng.below(6);
    for _ in 0..rounds {
        let len = data.len();
        match rng.below(11) {
            0 if len > 0 => {
                let i = rng.below(len);
                data[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                data[i] = EDGES[rng.below(EDGES.len())] as u8;
            }
            2 if len >= 4 => {
                // A 4-byte field (CDR lengths, MCAP record lengths) set to an edge value.
                let i = rng.below(len - 3) & !3;
                let v = EDGES[rng.below(EDGES.len())];
                let b = if rng.below(2) == 0 {
                    v.to_le_bytes()
                } else {
                    v.to_be_bytes()
                };
                data[i..i + 4].copy_from_slice(&b);
            }
            3 if len > 0 => {
                let a = rng.below(len);
                let b = (a + 1 + rng.below(16)).min(len);
                data.drain(a..b);
            }
            4 => {
                let i = rng.below(len + 1);
                let t = TOKENS[rng.below(TOKENS.len())].as_bytes();
                data.splice(i..i, t.iter().copied());
            }
            5 if len > 0 => {
                // Duplicate a block (repetition, deeper nesting).
                let a = rng.below(len);
                let b = (a + 1 + rng.below(64)).min(len);
                let block = data[a..b].to_vec();
                let i = rng.below(len + 1);
                data.splice(i..i, block);
            }
            6 if len > 0 => data.truncate(rng.below(len)),
            7 if !pool.is_empty() => {
                // Splice with another input.
                let other = &pool[rng.below(pool.len())];
                if !other.is_empty() {
                    let a = rng.below(other.len());
                    let b = (a + 1 + rng.below(256)).min(other.len());
                    let i = rng.below(len + 1);
                    let j = (i + rng.below(64)).min(len);
                    data.splice(i..j, other[a..b].iter().copied());
                }
            }
            8 if len > 0 => {
                // A digit run replaced by an edge number (text formats).
                let i = rng.below(len);
                let t = [
                    "0",
                    "-0",
                    "1e308",
                    "nan",
                    "99999999999999999999",
                    "-5",
                    "0.0000001",
                ][rng.below(7)];
                let end = (i..len).find(|&k| !data[k].is_ascii_digit()).unwrap_or(len);
                data.splice(i..end, t.bytes());
            }
            9 if len > 0 => {
                let i = rng.below(len);
                data.insert(i, rng.next() as u8);
            }
            _ => {
                let i = rng.below(len + 1);
                for _ in 0..1 + rng.below(8) {
                    data.insert(i.min(data.len()), rng.next() as u8);
                }
            }
        }
    }
    // Keep inputs small: large inputs only slow the run down.
    data.truncate(256 * 1024);
}

/// What one execution ended in: `Ok` or the kind of error (digits removed), for the pool.
type Outcome = Result<(), String>;

fn kind(e: impl std::fmt::Display) -> String {
    let s = e.to_string();
    let s: String = s.chars().filter(|c| !c.is_ascii_digit()).take(60).collect();
    s
}

/// One fuzz target: a name, a way to run it on bytes (its scratch directory given), seeds.
struct Target {
    name: &'static str,
    run: fn(&[u8], &Path) -> Outcome,
}

fn write(dir: &Path, name: &str, data: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, data).expect("write the fuzz input");
    p
}

fn config(data: &[u8], dir: &Path) -> Outcome {
    let p = write(dir, "config.yaml", data);
    GearboxConfig::from_file(&p)
        .map(|_| ())
        .map_err(|e| kind(format!("{e:?}")))
}

fn errors(data: &[u8], dir: &Path) -> Outcome {
    let p = write(dir, "errors.yaml", data);
    let f = ErrorsFile::from_file(&p).map_err(kind)?;
    let e = f.to_errors(27, 99);
    e.validate(4, 27, 99).map_err(|e| kind(format!("{e:?}")))
}

fn profile(data: &[u8], dir: &Path) -> Outcome {
    let p = write(dir, "profile.csv", data);
    let prof = OperatingProfile::from_csv(&p).map_err(kind)?;
    // Sampling the profile is part of reading it (interpolation between any two points).
    let end = prof.end();
    for k in 0..=4 {
        let s = prof.at(end * k as f64 / 4.0);
        assert!(s.sun_speed.is_finite() && s.sun_torque.is_finite());
    }
    Ok(())
}

/// Decodes as `T`; on success re-encodes twice and checks the bytes are stable.
fn cdr_as<T: RosMessage>(data: &[u8]) -> Result<T, String> {
    let m: T = msgs::from_cdr(data).map_err(kind)?;
    let once = msgs::to_cdr(&m).expect("a decoded message re-encodes");
    let again: T = msgs::from_cdr(&once).expect("re-encoded bytes decode");
    assert_eq!(
        msgs::to_cdr(&again).expect("encodes"),
        once,
        "CDR round trip of {}",
        T::INFO.ros_name
    );
    Ok(m)
}

/// The first byte picks the type; the rest is the CDR payload with its header.
fn cdr(data: &[u8], _: &Path) -> Outcome {
    let Some((&which, bytes)) = data.split_first() else {
        return Err("empty".into());
    };
    let limits = input::InputLimits::default();
    match which % 7 {
        0 => {
            let m = cdr_as::<msgs::OperatingPoint>(bytes)?;
            input::validate_operating_point(&m, &limits).map_err(kind)
        }
        1 => {
            let m = cdr_as::<msgs::ManufacturingErrors>(bytes)?;
            input::errors_from_msg(&m, 4, 27, 99)
                .map(|_| ())
                .map_err(kind)
        }
        2 => {
            let m = cdr_as::<msgs::BearingLoads>(bytes)?;
            input::validate_measured(&m, 4, "gearbox").map_err(kind)
        }
        4 => {
            let m = cdr_as::<msgs::sensor_msgs::JointState>(bytes)?;
            input::operating_point_from_joint_state(&m, "input_shaft", &limits)
                .map(|_| ())
                .map_err(kind)
        }
        5 => {
            use gearbox_twin::twin::measured::{Bearing, sample_from_wrench};
            let m = cdr_as::<msgs::geometry_msgs::WrenchStamped>(bytes)?;
            sample_from_wrench(
                &m,
                Bearing::Planet(1),
                "measured/wrench/planet_2",
                1,
                "gearbox",
            )
            .map(|_| ())
            .map_err(kind)
        }
        6 => {
            let m = cdr_as::<msgs::MeasuredBearingLoads>(bytes)?;
            gearbox_twin::twin::measured::samples_from_loads(&m, 4, 1, "gearbox")
                .map(|_| ())
                .map_err(kind)
        }
        _ => cdr_as::<msgs::rosgraph_msgs::Clock>(bytes).map(|_| ()),
    }
}

/// Opens the bag directory, decodes every message as its type, prints its info.
fn read_bag(dir: &Path) -> Outcome {
    // The outcome without the scratch path (which would make every error look alike).
    let bag = BagReader::open(dir)
        .map_err(|e| kind(e.to_string().replace(&*dir.to_string_lossy(), "")))?;
    for m in bag.messages() {
        let t = &m.topic.type_name;
        let _ = if t.ends_with("OperatingPoint") {
            m.decode::<msgs::OperatingPoint>().map(|_| ())
        } else if t.ends_with("ManufacturingErrors") {
            m.decode::<msgs::ManufacturingErrors>().map(|_| ())
        } else if t.ends_with("BearingLoads") {
            m.decode::<msgs::BearingLoads>().map(|_| ())
        } else {
            Ok(())
        };
    }
    let info = BagInfo::of(&bag).to_text();
    assert!(!info.is_empty());
    Ok(())
}

const GOOD_METADATA: &str = "metadata.yaml";

fn mcap(data: &[u8], dir: &Path) -> Outcome {
    let bag = dir.join("bag");
    std::fs::create_dir_all(&bag).expect("bag dir");
    // The metadata of the seed bag lists `fuzz.mcap`.
    write(&bag, "metadata.yaml", &seed_metadata());
    write(&bag, "fuzz.mcap", data);
    read_bag(&bag)
}

fn metadata(data: &[u8], dir: &Path) -> Outcome {
    let bag = dir.join("bag");
    std::fs::create_dir_all(&bag).expect("bag dir");
    write(&bag, "fuzz.mcap", &seed_bag().1);
    write(&bag, GOOD_METADATA, data);
    read_bag(&bag)
}

const TARGETS: &[Target] = &[
    Target {
        name: "config",
        run: config,
    },
    Target {
        name: "errors",
        run: errors,
    },
    Target {
        name: "profile",
        run: profile,
    },
    Target {
        name: "cdr",
        run: cdr,
    },
    Target {
        name: "mcap",
        run: mcap,
    },
    Target {
        name: "metadata",
        run: metadata,
    },
];

fn header(ns: i64) -> msgs::std_msgs::Header {
    msgs::std_msgs::Header {
        stamp: msgs::builtin_interfaces::Time::from_nanos(ns),
        frame_id: "gearbox".into(),
    }
}

/// A small bag of our own writer (every input topic), written once: (metadata, mcap).
fn seed_bag() -> (Vec<u8>, Vec<u8>) {
    static BAG: std::sync::OnceLock<(Vec<u8>, Vec<u8>)> = std::sync::OnceLock::new();
    BAG.get_or_init(|| {
        use gearbox_twin::bag::BagWriter;
        use gearbox_twin::bag::QosProfile;
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-seed-bag");
        let _ = std::fs::remove_dir_all(&dir);
        let mut w = BagWriter::create(&dir).expect("create the seed bag");
        let q = QosProfile::reliable(10);
        let op = w
            .add_topic::<msgs::OperatingPoint>("/operating_point", &q)
            .unwrap();
        let er = w
            .add_topic::<msgs::ManufacturingErrors>("/manufacturing_errors", &q)
            .unwrap();
        let me = w
            .add_topic::<msgs::BearingLoads>("/measured/bearing_loads", &q)
            .unwrap();
        for k in 0..4i64 {
            let t = 1_000_000_000 + k * 10_000_000;
            let m = msgs::OperatingPoint {
                header: header(t),
                input_speed: 169.65,
                input_torque: 1412.0 - k as f64,
            };
            w.write(&op, t as u64, &m).unwrap();
        }
        let e = msgs::ManufacturingErrors {
            header: header(1_000_000_000),
            planet_tangential: vec![25e-6, 0.0],
            ..Default::default()
        };
        w.write(&er, 1_000_000_001, &e).unwrap();
        let b = msgs::BearingLoads {
            header: header(1_010_000_000),
            planets: vec![Default::default(); 4],
            load_sharing: vec![0.25; 4],
            ..Default::default()
        };
        w.write(&me, 1_010_000_001, &b).unwrap();
        w.finish().expect("finish the seed bag");
        let file = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .find(|p| p.extension().is_some_and(|x| x == "mcap"))
            .expect("an mcap file");
        let meta = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
        let name = file.file_name().unwrap().to_string_lossy().to_string();
        (
            meta.replace(&name, "fuzz.mcap").into_bytes(),
            std::fs::read(&file).unwrap(),
        )
    })
    .clone()
}

fn seed_metadata() -> Vec<u8> {
    seed_bag().0
}

fn corpus_dir(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/fuzz")
        .join(target)
}

/// The seeds of a target: its corpus files and the valid inputs generated here.
fn seeds(target: &str) -> Vec<Vec<u8>> {
    let mut out: Vec<Vec<u8>> = Vec::new();
    if let Ok(dir) = std::fs::read_dir(corpus_dir(target)) {
        let mut files: Vec<PathBuf> = dir.filter_map(|e| e.ok().map(|e| e.path())).collect();
        files.sort();
        out.extend(files.iter().filter_map(|p| std::fs::read(p).ok()));
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    match target {
        "config" => {
            out.push(std::fs::read(root.join("config/oh58-4planet.yaml")).unwrap());
        }
        "cdr" => {
            let op = msgs::OperatingPoint {
                header: header(5_000_000_123),
                input_speed: 169.65,
                input_torque: -1412.0,
            };
            let er = msgs::ManufacturingErrors {
                header: header(7),
                planet_radial: vec![1e-6, 2e-6],
                planet_tangential: vec![25e-6],
                planet_runout: vec![1e-6; 4],
                planet_thickness: vec![3e-6],
                sun_thickness: msgs::ToothRunError {
                    thickness: 1e-5,
                    first_tooth: 2,
                    tooth_count: 6,
                },
                ..Default::default()
            };
            let bl = msgs::BearingLoads {
                header: header(9),
                planets: vec![Default::default(); 4],
                load_sharing: vec![0.25; 4],
                load_sharing_peak: vec![0.3; 4],
                ..Default::default()
            };
            let clock = msgs::rosgraph_msgs::Clock {
                clock: msgs::builtin_interfaces::Time::from_nanos(1_000_000_000_000),
            };
            let tagged = |t: u8, b: Vec<u8>| [vec![t], b].concat();
            out.push(tagged(0, msgs::to_cdr(&op).unwrap()));
            out.push(tagged(1, msgs::to_cdr(&er).unwrap()));
            out.push(tagged(2, msgs::to_cdr(&bl).unwrap()));
            out.push(tagged(3, msgs::to_cdr(&clock).unwrap()));
            let js = msgs::sensor_msgs::JointState {
                header: header(11),
                name: vec!["wheel".into(), "input_shaft".into()],
                position: vec![],
                velocity: vec![1.0, 169.65],
                effort: vec![0.0, 1412.0],
            };
            out.push(tagged(4, msgs::to_cdr(&js).unwrap()));
            let wrench = msgs::geometry_msgs::WrenchStamped {
                header: header(13),
                wrench: msgs::geometry_msgs::Wrench {
                    force: msgs::geometry_msgs::Vector3 {
                        x: 6000.0,
                        y: -300.0,
                        z: 0.0,
                    },
                    ..Default::default()
                },
            };
            out.push(tagged(5, msgs::to_cdr(&wrench).unwrap()));
            let samples = msgs::MeasuredBearingLoads {
                header: header(15),
                loads: vec![
                    msgs::MeasuredBearingLoad {
                        bearing: msgs::MeasuredBearingLoad::BEARING_PLANET,
                        planet: 2,
                        quantity: msgs::MeasuredBearingLoad::QUANTITY_MAGNITUDE,
                        magnitude: 6000.0,
                        ..Default::default()
                    },
                    msgs::MeasuredBearingLoad {
                        bearing: msgs::MeasuredBearingLoad::BEARING_SUN,
                        ..Default::default()
                    },
                ],
            };
            out.push(tagged(6, msgs::to_cdr(&samples).unwrap()));
        }
        "mcap" => {
            out.push(seed_bag().1);
            let foreign = root.join("bags/rosbags_inputs_only/rosbags_inputs_only.mcap");
            out.push(std::fs::read(foreign).unwrap());
        }
        "metadata" => {
            out.push(seed_bag().0);
            let foreign = root.join("bags/rosbags_inputs_only/metadata.yaml");
            let text = std::fs::read_to_string(foreign).unwrap();
            out.push(
                text.replace("rosbags_inputs_only.mcap", "fuzz.mcap")
                    .into_bytes(),
            );
        }
        _ => {}
    }
    out
}

/// The input being executed and where to write it if the process aborts (an allocation
/// failure or a stack overflow aborts; it cannot be caught as a panic): set by the timed run.
static CURRENT: std::sync::atomic::AtomicPtr<u8> =
    std::sync::atomic::AtomicPtr::new(std::ptr::null_mut());
static CURRENT_LEN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
/// Per target: tests/data/fuzz/<target>/aborted-input; [`CURRENT_TARGET`] picks one.
static CRASH_PATHS: std::sync::OnceLock<Vec<std::ffi::CString>> = std::sync::OnceLock::new();
static CURRENT_TARGET: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// SIGABRT handler of the timed run: writes the current input to its target's path with
/// async-signal-safe calls only, then dies of the signal as it would have.
extern "C" fn on_abort(_: libc::c_int) {
    use std::sync::atomic::Ordering::SeqCst;
    let (ptr, len) = (CURRENT.load(SeqCst), CURRENT_LEN.load(SeqCst));
    if let Some(path) = CRASH_PATHS
        .get()
        .and_then(|p| p.get(CURRENT_TARGET.load(SeqCst)))
        && !ptr.is_null()
    {
        // SAFETY: open/write/close/signal/raise are async-signal-safe; `ptr` points at the
        // input being executed, alive for the whole execution.
        unsafe {
            let fd = libc::open(
                path.as_ptr(),
                libc::O_CREAT | libc::O_WRONLY | libc::O_TRUNC,
                0o644,
            );
            if fd >= 0 {
                libc::write(fd, ptr as *const libc::c_void, len);
                libc::close(fd);
            }
        }
    }
    // SAFETY: as above.
    unsafe {
        libc::signal(libc::SIGABRT, libc::SIG_DFL);
        libc::raise(libc::SIGABRT);
    }
}

/// Runs `t` on `data`; `Err(panic message)` on a panic.
fn execute(t: &Target, data: &[u8], dir: &Path) -> Result<Outcome, String> {
    use std::sync::atomic::Ordering::SeqCst;
    CURRENT_LEN.store(data.len(), SeqCst);
    CURRENT.store(data.as_ptr() as *mut u8, SeqCst);
    let r = catch_unwind(AssertUnwindSafe(|| (t.run)(data, dir)));
    CURRENT.store(std::ptr::null_mut(), SeqCst);
    r.map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "panic".into())
    })
}

#[derive(Debug, Default)]
struct Stats {
    execs: u64,
    ok: u64,
    refused: u64,
    crashes: Vec<(String, Vec<u8>)>,
    slowest: Duration,
    outcomes: usize,
}

/// Fuzzes `t` from `seed` for `budget` executions or until `deadline`.
fn fuzz_target(t: &Target, seed: u64, budget: u64, deadline: Option<Instant>) -> Stats {
    let dir = scratch(t.name);
    let mut pool = seeds(t.name);
    assert!(!pool.is_empty(), "{}: no seeds", t.name);
    let mut seen: BTreeMap<String, ()> = BTreeMap::new();
    let mut rng = Rng(seed);
    let mut s = Stats::default();
    let mut k = 0usize;
    loop {
        if s.execs >= budget || deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        // Seeds first, unchanged; then mutants of pool entries.
        let data = if k < pool.len() {
            pool[k].clone()
        } else {
            let mut d = pool[rng.below(pool.len())].clone();
            mutate(&mut rng, &mut d, &pool);
            d
        };
        k += 1;
        let t0 = Instant::now();
        let r = execute(t, &data, &dir);
        s.slowest = s.slowest.max(t0.elapsed());
        s.execs += 1;
        match r {
            Ok(outcome) => {
                let key = match &outcome {
                    Ok(()) => {
                        s.ok += 1;
                        "ok".to_string()
                    }
                    Err(e) => {
                        s.refused += 1;
                        e.clone()
                    }
                };
                if seen.insert(key, ()).is_none() && pool.len() < 512 {
                    pool.push(data);
                }
            }
            Err(panic) => s.crashes.push((panic, data)),
        }
    }
    s.outcomes = seen.len();
    let _ = std::fs::remove_dir_all(&dir);
    s
}

/// A scratch directory for a target's input files: in memory (/dev/shm) where there is one,
/// since writing the file is most of an execution's time on a disk.
fn scratch(target: &str) -> PathBuf {
    let shm = Path::new("/dev/shm");
    let base = if shm.is_dir() {
        shm.join(format!("gearbox-twin-fuzz-{}", std::process::id()))
    } else {
        Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz")
    };
    let dir = base.join(target);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn quiet_panics<R>(f: impl FnOnce() -> R) -> R {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let r = f();
    std::panic::set_hook(hook);
    r
}

fn report(t: &Target, s: &Stats, seconds: f64) -> String {
    format!(
        "fuzz {:9}: {:>9} execs in {:6.1} s ({:>8.0}/s), {:>8} accepted, {:>9} refused, {:>4} \
         distinct outcomes, slowest {:.1} ms, {} crashes",
        t.name,
        s.execs,
        seconds,
        s.execs as f64 / seconds.max(1e-9),
        s.ok,
        s.refused,
        s.outcomes,
        s.slowest.as_secs_f64() * 1e3,
        s.crashes.len()
    )
}

fn crash_file(target: &str, data: &[u8]) -> PathBuf {
    let h = data.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    });
    corpus_dir(target).join(format!("crash-{h:016x}"))
}

#[test]
fn every_seed_and_kept_crash_is_handled() {
    let mut total = 0;
    for t in TARGETS {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join("fuzz-seeds")
            .join(t.name);
        std::fs::create_dir_all(&dir).unwrap();
        let seeds = seeds(t.name);
        assert!(!seeds.is_empty(), "{}: no seeds", t.name);
        let mut accepted = 0;
        for data in &seeds {
            match quiet_panics(|| execute(t, data, &dir)) {
                Ok(Ok(())) => accepted += 1,
                Ok(Err(_)) => {}
                Err(p) => panic!("{}: a seed panics: {p}", t.name),
            }
            total += 1;
        }
        // The valid seeds are valid: the targets reach past their first check.
        assert!(accepted > 0, "{}: no seed accepted", t.name);
    }
    assert!(total >= TARGETS.len());
}

#[test]
fn a_fixed_mutation_run_finds_no_crash() {
    for (i, t) in TARGETS.iter().enumerate() {
        let s = quiet_panics(|| fuzz_target(t, 0x5eed_0000 + i as u64, 1500, None));
        println!("{}", report(t, &s, 1.0));
        assert_eq!(s.execs, 1500, "{}", t.name);
        assert!(
            s.ok > 0 && s.refused > 0,
            "{}: {} accepted, {} refused: the mutants must reach both",
            t.name,
            s.ok,
            s.refused
        );
        if let Some((p, data)) = s.crashes.first() {
            panic!(
                "{}: {} crashes; the first: {p}; input ({} bytes): {:?}",
                t.name,
                s.crashes.len(),
                data.len(),
                String::from_utf8_lossy(&data[..data.len().min(400)])
            );
        }
    }
}

/// `scripts/fuzz [SECONDS]`: each target (or those in `FUZZ_TARGETS`, comma-separated) for
/// `FUZZ_SECONDS` (default 10) with seed `FUZZ_SEED` (default: from the clock).
#[test]
#[ignore = "a timed fuzzing run: scripts/fuzz [SECONDS]"]
fn fuzz() {
    let seconds: f64 = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    let only = std::env::var("FUZZ_TARGETS")
        .ok()
        .filter(|s| !s.trim().is_empty());
    let seed: u64 = std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_nanos() as u64)
                .unwrap_or(1)
        });
    println!("fuzz: seed {seed}, {seconds} s per target");
    let mut crashed = Vec::new();
    let mut ran = 0;
    for (i, t) in TARGETS.iter().enumerate() {
        if only
            .as_deref()
            .is_some_and(|o| !o.split(',').any(|n| n.trim() == t.name))
        {
            continue;
        }
        ran += 1;
        // An abort (not a panic) leaves its input in tests/data/fuzz/<target>/aborted-input;
        // scripts/fuzz renames it to a crash file.
        CRASH_PATHS.get_or_init(|| {
            TARGETS
                .iter()
                .map(|t| {
                    let p = corpus_dir(t.name).join("aborted-input");
                    std::ffi::CString::new(p.to_string_lossy().as_bytes()).unwrap()
                })
                .collect()
        });
        CURRENT_TARGET.store(i, std::sync::atomic::Ordering::SeqCst);
        // SAFETY: installing a handler that only makes async-signal-safe calls.
        unsafe { libc::signal(libc::SIGABRT, on_abort as *const () as libc::sighandler_t) };
        let start = Instant::now();
        let deadline = start + Duration::from_secs_f64(seconds);
        let s =
            quiet_panics(|| fuzz_target(t, seed.wrapping_add(i as u64), u64::MAX, Some(deadline)));
        println!("{}", report(t, &s, start.elapsed().as_secs_f64()));
        for (p, data) in &s.crashes {
            let f = crash_file(t.name, data);
            std::fs::write(&f, data).unwrap();
            println!("  crash: {p}\n  kept as {}", f.display());
            crashed.push(t.name);
        }
    }
    assert!(ran > 0, "no target matches FUZZ_TARGETS={only:?}");
    assert!(crashed.is_empty(), "crashes in {crashed:?}");
}
