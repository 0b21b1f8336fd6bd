//! TEST GOAL (issue 18 items 6 and 7): the node reads ROS command lines and params files as
//! rcl itself reads them. The independent reference is rcl, through rclpy (PyPI
//! `ros-jazzy-rclpy[fastrtps]`, .venv-rclpy, installed by scripts/setup;
//! tests/interop/rcl_oracle.py): for each command line below, rclpy is initialised with it and
//! a node created, and its fully qualified name, its topic names resolved by rcl
//! (`Node.resolve_topic_name`: expansion and remapping) and its parameter overrides (from `-p`
//! and `--params-file`, selected by rclpy's node-name rule, the same as rclcpp's) are compared
//! with what gearbox_twin::node::args and ::apply_params make of the same command line: the
//! same name, the same topics, the same value for every parameter rcl overrides, the default
//! for every other one, and the same type for each `-p` value as rcl's YAML typing gives. The
//! params file has sections `/**`, `/**/gearbox_twin`, `/plant7/*`, a nested `/plant7:
//! gearbox_twin:`, a bare `gearbox_twin:` and `/plant8/gearbox_twin`, read by nodes in `/`,
//! `/plant7` and `/plant8`. rclpy opens a DDS participant per case: inside scripts/isolated,
//! domain 46.

use gearbox_twin::config::GearboxConfig;
use gearbox_twin::node::args::{self, ParamSource};
use gearbox_twin::node::{RunOptions, apply_params};
use gearbox_twin::twin::params::{ParamSet, ParamValue, SPECS};
use serde_json::Value as J;
use std::path::Path;
use std::process::Command;

const PARAMS: &str = "\
/**:
  ros__parameters:
    publish_rate: 20
/**/gearbox_twin:
  ros__parameters:
    input_timeout: 2.0
/plant7/*:
  ros__parameters:
    max_lag: 0.5
/plant7:
  gearbox_twin:
    ros__parameters:
      settle_time: 0.25
gearbox_twin:
  ros__parameters:
    publish_rate: 40
/plant8/gearbox_twin:
  ros__parameters:
    hardware_id: eight
";

const TOPICS: [&str; 7] = [
    "operating_point",
    "measured/bearing_loads",
    "status",
    "bearing_loads",
    "~/private",
    "/diagnostics",
    "/clock",
];

struct Case {
    args: Vec<String>,
    name: &'static str,
    namespace: &'static str,
}

fn cases(file: &str) -> Vec<Case> {
    let c = |args: &[&str], name, namespace| Case {
        args: args.iter().map(|s| s.replace("FILE", file)).collect(),
        name,
        namespace,
    };
    vec![
        // Item 7: which sections select which node.
        c(
            &["--ros-args", "--params-file", "FILE"],
            "gearbox_twin",
            "/plant7",
        ),
        c(
            &["--ros-args", "--params-file", "FILE"],
            "gearbox_twin",
            "/",
        ),
        c(
            &["--ros-args", "--params-file", "FILE"],
            "twin_b",
            "/plant7",
        ),
        c(
            &["--ros-args", "--params-file", "FILE"],
            "gearbox_twin",
            "/plant8",
        ),
        c(
            &["--ros-args", "--params-file", "FILE"],
            "twin_c",
            "/site/plant9",
        ),
        // Sections select the node by its final (remapped) name.
        c(
            &[
                "--ros-args",
                "-r",
                "__ns:=/plant7",
                "-r",
                "__node:=gearbox_twin",
                "--params-file",
                "FILE",
            ],
            "orig",
            "/",
        ),
        // Item 6: `-p` values typed as rcl types YAML.
        c(
            &[
                "--ros-args",
                "-p",
                "publish_rate:=50",
                "-p",
                "max_lag:=0.25",
                "-p",
                "hardware_id:=gearbox 7",
                "-p",
                "use_sim_time:=true",
                "-p",
                "errors.planet_tangential:=[1.0e-5, 0.0, 0.0, 0.0]",
            ],
            "gearbox_twin",
            "/",
        ),
        // Files and values in command-line order, a later one over an earlier one.
        c(
            &[
                "--ros-args",
                "-p",
                "publish_rate:=50",
                "--params-file",
                "FILE",
            ],
            "gearbox_twin",
            "/",
        ),
        c(
            &[
                "--ros-args",
                "--params-file",
                "FILE",
                "-p",
                "publish_rate:=50",
            ],
            "gearbox_twin",
            "/",
        ),
        // Node-targeted values.
        c(
            &[
                "--ros-args",
                "-p",
                "gearbox_twin:max_lag:=0.3",
                "-p",
                "other:settle_time:=0.2",
            ],
            "gearbox_twin",
            "/",
        ),
        c(
            &["--ros-args", "-p", "gearbox_twin:max_lag:=0.3"],
            "gearbox_twin",
            "/plant7",
        ),
        // Remapping: name, namespace, topics, node-targeted rules, `~`, absolute names.
        c(
            &[
                "--ros-args",
                "-r",
                "__ns:=/plant1",
                "-r",
                "__node:=twin_b",
                "-r",
                "operating_point:=feed/op",
                "-r",
                "twin_b:status:=/s",
                "-r",
                "other:bearing_loads:=/x",
                "-r",
                "~/private:=/abs",
                "-r",
                "/diagnostics:=diag",
                "-r",
                "/clock:=/sim/clock",
                "--",
                "--ros-args",
                "-r",
                "measured/bearing_loads:=~/measured",
            ],
            "gearbox_twin",
            "/",
        ),
        c(
            &[
                "--ros-args",
                "-r",
                "other:__node:=nope",
                "-r",
                "gearbox_twin:__ns:=/p9",
                "-r",
                "__node:=first",
                "-r",
                "__node:=second",
            ],
            "gearbox_twin",
            "/",
        ),
        c(
            &[
                "--ros-args",
                "-r",
                "__node:=twin_x",
                "-r",
                "gearbox_twin:__ns:=/wrong",
                "-r",
                "twin_x:__ns:=/p9",
            ],
            "gearbox_twin",
            "/",
        ),
    ]
}

fn rcl_type(v: &serde_yaml_ng::Value) -> &'static str {
    use serde_yaml_ng::Value as Y;
    match v {
        Y::Bool(_) => "BOOL",
        Y::Number(n) if n.is_i64() => "INTEGER",
        Y::Number(_) => "DOUBLE",
        Y::String(_) => "STRING",
        Y::Sequence(s) if s.iter().all(|x| x.is_f64()) => "DOUBLE_ARRAY",
        Y::Sequence(s) if s.iter().all(|x| x.is_i64()) => "INTEGER_ARRAY",
        _ => "OTHER",
    }
}

fn same(ours: &ParamValue, rcl: &J) -> bool {
    match (ours, rcl) {
        (ParamValue::Double(a), J::Number(b)) => Some(*a) == b.as_f64(),
        (ParamValue::Integer(a), J::Number(b)) => Some(*a) == b.as_i64(),
        (ParamValue::String(a), J::String(b)) => a == b,
        (ParamValue::DoubleArray(a), J::Array(b)) => {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| Some(*x) == y.as_f64())
        }
        _ => false,
    }
}

#[test]
fn command_lines_and_params_files_resolve_as_rcl_resolves_them() {
    let root = env!("CARGO_MANIFEST_DIR");
    let python = Path::new(root).join(".venv-rclpy/bin/python3");
    assert!(
        python.exists(),
        "{} missing: run scripts/setup",
        python.display()
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rcl_oracle");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("params.yaml");
    std::fs::write(&file, PARAMS).unwrap();
    let cases = cases(file.to_str().unwrap());
    let json = J::Array(
        cases
            .iter()
            .map(|c| {
                serde_json::json!({"args": c.args, "name": c.name, "namespace": c.namespace,
                                   "topics": TOPICS})
            })
            .collect(),
    );
    let cases_file = dir.join("cases.json");
    std::fs::write(&cases_file, json.to_string()).unwrap();
    let out = Command::new(Path::new(root).join("scripts/isolated"))
        .arg(&python)
        .arg(Path::new(root).join("tests/interop/rcl_oracle.py"))
        .arg(&cases_file)
        .env("ROS_DOMAIN_ID", "46")
        .output()
        .expect("run rclpy");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "rcl_oracle.py failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rcl: Vec<J> = text
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rcl.len(), cases.len(), "one answer per case:\n{text}");
    let cfg = GearboxConfig::default_preset();
    let defaults = ParamSet::new(&cfg, 4, 27, 99);
    let mut compared = 0;
    for (case, rcl) in cases.iter().zip(&rcl) {
        let what = format!("{:?} (node {} in {})", case.args, case.name, case.namespace);
        assert!(rcl.get("error").is_none(), "rcl refused {what}: {rcl}");
        let (_, ros) = args::split(&case.args);
        let ros = args::parse(&ros).unwrap_or_else(|e| panic!("{what}: {e}"));
        let node_name = ros.node_name(case.name);
        let namespace = ros.namespace(&node_name, case.namespace);
        let fqn = format!("{}/{node_name}", namespace.trim_end_matches('/'));
        assert_eq!(rcl["fqn"], J::from(fqn.clone()), "{what}");
        for t in TOPICS {
            assert_eq!(
                rcl["topics"][t],
                J::from(ros.topic(t, &node_name, &namespace)),
                "{what}: topic {t}"
            );
        }
        // `-p` values: rcl's type for each.
        for p in &ros.params {
            if let ParamSource::Value {
                node: None,
                name,
                value,
            } = p
            {
                assert_eq!(
                    rcl["params"][name][0],
                    J::from(rcl_type(value)),
                    "{what}: -p {name}"
                );
            }
        }
        let mut params = ParamSet::new(&cfg, 4, 27, 99);
        let opts = RunOptions {
            config: cfg.clone(),
            params: ros.params.clone(),
            namespace: namespace.clone(),
            node_name: node_name.clone(),
            ros_args: ros.clone(),
            demo: false,
            cache_dir: dir.clone(),
            record: None,
            record_options: Default::default(),
            foxglove: None,
        };
        let sim = apply_params(&mut params, &opts).unwrap_or_else(|e| panic!("{what}: {e}"));
        let overrides = rcl["params"].as_object().unwrap();
        match overrides.get("use_sim_time") {
            Some(v) => assert_eq!(Some(v[1] == J::Bool(true)), sim, "{what}: use_sim_time"),
            None => assert_eq!(sim, None, "{what}: use_sim_time"),
        }
        for spec in SPECS {
            let ours = params.get(spec.name).unwrap();
            match overrides.get(spec.name) {
                Some(v) => {
                    assert!(
                        same(&ours, &v[1]),
                        "{what}: {}: ours {ours:?}, rcl {v}",
                        spec.name
                    );
                    compared += 1;
                }
                None => assert_eq!(
                    Some(ours),
                    defaults.get(spec.name),
                    "{what}: {} is not overridden by rcl",
                    spec.name
                ),
            }
        }
        println!("ok: {what}: {fqn}, {} overrides", overrides.len());
    }
    assert!(compared >= 15, "only {compared} overridden values compared");
}
