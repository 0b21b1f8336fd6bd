//! TEST GOAL (issue 18 item 11): the exported interface package's launch file starts the twin
//! the ROS way. `msgs export` writes launch/gearbox_twin.launch.xml, config/ (a params file and
//! the preset) and installs both (CMakeLists.txt). ros2launch is not installable here, so
//! tests/py/check_launch.py checks the file against ROS 2's launch XML format as documented
//! (elements, required and allowed attributes, `$(var)` of declared args only,
//! `$(find-pkg-share)` of this package, conditions true/false) and evaluates it as launch would
//! with `namespace:=/plant5 record:=true record_dir:=… executable:=<this build>`: exactly one
//! `<executable>` runs, and its command, run inside scripts/isolated, is a twin that records a
//! bag of /plant5's topics, runs until SIGTERM and exits 0 (our CLI accepts what the launch
//! file passes, `--ros-args` included). The other branch (record:=false) runs without
//! `--record`. Domain 49.

mod common;

use gearbox_twin::bag::BagReader;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn launch_argv(pkg: &Path, args: &[String]) -> Vec<String> {
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python3");
    let out = Command::new(&python)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py/check_launch.py"))
        .arg(pkg)
        .args(args)
        .output()
        .expect("runs check_launch.py (scripts/setup makes .venv)");
    assert!(
        out.status.success(),
        "the launch file breaks the format: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("argv as JSON")
}

#[test]
fn the_launch_file_follows_the_launch_xml_format_and_its_command_runs_a_twin() {
    common::require_isolated();
    let tmp = tempfile::tempdir().unwrap();
    let pkg = tmp.path().join("share/gearbox_twin_msgs");
    let st = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(["msgs", "export"])
        .arg(&pkg)
        .status()
        .unwrap();
    assert!(st.success());
    let cmake = std::fs::read_to_string(pkg.join("CMakeLists.txt")).unwrap();
    assert!(
        cmake.contains("install(DIRECTORY launch config DESTINATION share/${PROJECT_NAME})"),
        "{cmake}"
    );

    let quiet = launch_argv(&pkg, &[]);
    assert_eq!(quiet[0], "gearbox-twin");
    assert!(!quiet.contains(&"--record".to_string()), "{quiet:?}");

    let bag = tmp.path().join("plant5_bag");
    let bin = env!("CARGO_BIN_EXE_gearbox-twin");
    let argv = launch_argv(
        &pkg,
        &[
            "namespace=/plant5".into(),
            "record=true".into(),
            format!("record_dir={}", bag.display()),
            format!("executable={bin}"),
        ],
    );
    assert_eq!(argv[0], bin);
    let mut node = Command::new(&argv[0])
        .args(&argv[1..])
        .env("ROS_DOMAIN_ID", "49")
        .env("GEARBOX_TWIN_CACHE", env!("CARGO_TARGET_TMPDIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts the launched command");
    // Until the bag holds data (a deadline only bounds a hung node).
    let file = bag.join("plant5_bag_0.mcap");
    let t = Instant::now();
    while std::fs::metadata(&file).map(|m| m.len()).unwrap_or(0) < 4096 {
        assert!(
            t.elapsed() < Duration::from_secs(180),
            "the launched twin never recorded"
        );
        assert!(
            node.try_wait().unwrap().is_none(),
            "the launched twin exited"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    // SAFETY: kill(2) on our own child's pid.
    unsafe { libc::kill(node.id() as i32, libc::SIGTERM) };
    let out = node.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = BagReader::open(&bag).expect("the launched twin's bag");
    let names: Vec<&str> = r.topics().iter().map(|t| t.info.name.as_str()).collect();
    assert!(
        names.contains(&"/plant5/bearing_loads") && names.contains(&"/plant5/operating_point"),
        "{names:?}"
    );
}
