//! TEST GOAL (issue 18 item 6): `gearbox-twin run ... --ros-args -r __ns:=/plant1 -r
//! __node:=twin_b -r operating_point:=feed/op -p publish_rate:=50 --params-file F -- ...` is
//! taken as rcl takes it, checked from an independent DDS implementation (Eclipse Cyclone DDS
//! from Python, tests/interop/ros_args.py, see its docstring): operating points on the old topic
//! name drive nothing, on the remapped one they drive the node, which publishes under the
//! remapped namespace and names itself `/plant1/twin_b` on /diagnostics, with the `-p` value
//! in force and the params file's section selected by the final name. A bad rule, a bad `-p`
//! and an unsupported ROS flag are refused before DDS starts, naming the argument and its
//! valid form. rcl's own reading of such command lines (rclpy on rcl) is compared in
//! tests/ros_args_and_params_files_resolve_as_rcl_does.rs. Inside scripts/isolated, domain 45.

mod interop_common;

use std::process::Command;

#[test]
fn a_remapped_node_is_driven_and_read_by_cyclone_dds_on_the_remapped_names() {
    interop_common::run_script("ros_args.py", "remap", "45");
}

#[test]
fn bad_ros_arguments_are_refused_naming_the_argument_and_the_valid_form() {
    for (args, expected) in [
        (
            &["-r", "foo"][..],
            "-r foo: no `:=`; valid forms: [NODE:]FROM:=TO",
        ),
        (&["-r", "__ns:=plant1"][..], "is not an absolute namespace"),
        (&["-r", "__node:=9lives"][..], "`9lives` is not a node name"),
        (&["-p", "publish_rate=5"][..], "-p publish_rate=5: no `:=`"),
        (
            &["-p", "publish_rate:=fast"][..],
            "parameter `publish_rate` has type Double",
        ),
        (
            &["--log-level", "debug"][..],
            "--log-level: not supported by gearbox-twin",
        ),
        (
            &["--bogus"][..],
            "`--bogus`: not a ROS argument this node knows",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
            .args([
                "run",
                "--cache-dir",
                env!("CARGO_TARGET_TMPDIR"),
                "--ros-args",
            ])
            .args(args)
            .env("ROS_DOMAIN_ID", "45")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} accepted:\n{err}");
        assert!(
            err.contains(expected),
            "{args:?}: expected `{expected}` in:\n{err}"
        );
        assert!(
            err.contains("--ros-args") || err.contains("-p "),
            "{args:?}:\n{err}"
        );
    }
    // ROS arguments are for `run` only.
    let out = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(["geometry", "--ros-args", "-r", "a:=b"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("only `gearbox-twin run`"));
}
