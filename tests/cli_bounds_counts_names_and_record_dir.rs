//! TEST GOAL (issue 20, items 8 and 10): every count and duration flag has a stated maximum
//! and a clear error naming the flag and its range, given before any work starts:
//! `verify --revolutions 1e9` aborted on a 13.8 TB allocation; `--threads` had no maximum;
//! `study --time-step` had its own range, not the configuration's. `run --namespace 1digit`
//! reported `BadChar('?')`: now the flag and the ROS name rule are named. `run --record` into
//! an existing empty directory was accepted against docs/record.md ("must not exist"). The
//! reference is each flag's documented range (src/main.rs constants, config::TIME_STEP_RANGE).
//!
//! The `run` cases start no node: they are refused before DDS. They still run inside
//! scripts/isolated (the rule for a command that could open a participant), and with a params
//! file that does not exist, so that a regression fails on that error instead of starting a
//! node that never ends.

use std::ffi::OsStr;
use std::path::Path;
use std::process::Command;

fn twin(args: &[&OsStr]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(args)
        .output()
        .expect("runs gearbox-twin");
    (
        out.status.code().expect("exited"),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn isolated_run(args: &[&OsStr]) -> (i32, String) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/isolated");
    let out = Command::new(script)
        .arg(env!("CARGO_BIN_EXE_gearbox-twin"))
        .arg("run")
        .args(args)
        .args(["--params-file", "/nonexistent/params.yaml"])
        .output()
        .expect("runs scripts/isolated gearbox-twin run");
    (
        out.status.code().expect("exited"),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn counts_and_durations_have_a_stated_maximum() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    for (args, expected) in [
        (
            vec!["verify", "--revolutions", "1e9"],
            "error: --revolutions = 1000000000: valid range is 0 < value ≤ 50 carrier revolutions",
        ),
        (
            vec!["verify", "--revolutions", "0"],
            "error: --revolutions = 0: valid range is 0 < value ≤ 50 carrier revolutions",
        ),
        (
            vec!["verify", "--threads", "100000"],
            "error: --threads = 100000: valid range is an integer in [1, 256]",
        ),
        (
            vec!["study", "--threads", "0"],
            "error: --threads = 0: valid range is an integer in [1, 256]",
        ),
        (
            vec!["study", "--time-step", "1.5e-10"],
            "error: --time-step = 0.00000000015 s: valid range is a finite value in [1e-6, 1e-3] s",
        ),
        (
            vec!["simulate", "--duration", "1e9"],
            "error: --duration = 1000000000: valid range is 0 s < value ≤ 60 s",
        ),
    ] {
        let mut a: Vec<&OsStr> = args.iter().map(|s| s.as_ref()).collect();
        a.extend(["--out".as_ref(), out.as_os_str()]);
        let (code, err) = twin(&a);
        assert_ne!(code, 0, "{args:?}");
        assert_eq!(err.trim(), expected, "{args:?}");
        assert!(!out.exists(), "{args:?} wrote its output");
    }
}

#[test]
fn run_names_the_namespace_rule_and_refuses_an_existing_record_dir() {
    for (ns, why) in [
        ("1digit", "token `1digit` starts with a digit"),
        ("/plant-1", "token `plant-1` has the character `-`"),
        ("/a//b", "empty token"),
    ] {
        let (code, err) = isolated_run(&["--namespace".as_ref(), ns.as_ref()]);
        assert_ne!(code, 0);
        assert!(err.contains(&format!("--namespace `{ns}`")), "{err}");
        assert!(err.contains(why), "{err}");
        assert!(err.contains("do not start with a digit"), "{err}");
        assert!(!err.contains("BadChar"), "{err}");
    }
    let (code, err) = isolated_run(&["--name".as_ref(), "my/node".as_ref()]);
    assert_ne!(code, 0);
    assert!(
        err.contains("--name `my/node`: a node name has no `/`"),
        "{err}"
    );
    // docs/record.md: "the directory must not exist" — an empty one included.
    let tmp = tempfile::tempdir().unwrap();
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let (code, err) = isolated_run(&["--record".as_ref(), empty.as_os_str()]);
    assert_ne!(code, 0);
    assert!(
        err.contains(&format!("--record {}: exists", empty.display())),
        "{err}"
    );
    // Control: valid names and a new directory pass these checks (and then stop on the
    // params file that does not exist, before DDS).
    let new = tmp.path().join("new");
    let (code, err) = isolated_run(&[
        "--namespace".as_ref(),
        "/plant_1/gb2".as_ref(),
        "--record".as_ref(),
        new.as_os_str(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("/nonexistent/params.yaml"), "{err}");
}
