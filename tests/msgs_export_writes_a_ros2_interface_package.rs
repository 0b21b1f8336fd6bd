//! TEST GOAL: `gearbox-twin msgs export DIR` writes an ordinary ROS 2 interface package.
//!
//! Reference: ROS 2 "Creating custom msg and srv files" (ament_cmake interface package:
//! package.xml format 3 with rosidl_default_generators / rosidl_default_runtime /
//! member_of_group rosidl_interface_packages; CMakeLists.txt with rosidl_generate_interfaces and
//! DEPENDENCIES). The .msg files must be byte-identical to msg/. Exact tolerance.
//! (`msgs_accepted_by_rosidl` runs rosidl and catkin_pkg on the output, and
//! `msgs_package_builds_with_colcon` builds it with colcon.)

use gearbox_twin::node::export::{dependencies, own_messages};
use std::path::Path;
use std::process::Command;

#[test]
fn export_writes_package_xml_cmakelists_and_every_msg_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let pkg = dir.path().join("gearbox_twin_msgs");
    let out = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(["msgs", "export"])
        .arg(&pkg)
        .output()
        .expect("runs gearbox-twin");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("wrote ROS 2 interface package gearbox_twin_msgs"),
        "{stdout}"
    );

    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("msg");
    let mut exported: Vec<String> = std::fs::read_dir(pkg.join("msg"))
        .expect("msg/")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    exported.sort();
    let mut expected: Vec<String> = std::fs::read_dir(&source)
        .expect("source msg/")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".msg"))
        .collect();
    expected.sort();
    assert_eq!(exported, expected, "exactly the package's own .msg files");
    for name in &exported {
        assert_eq!(
            std::fs::read(pkg.join("msg").join(name)).expect("exported"),
            std::fs::read(source.join(name)).expect("source"),
            "{name} differs from msg/{name}"
        );
    }

    let xml = std::fs::read_to_string(pkg.join("package.xml")).expect("package.xml");
    for needle in [
        "<package format=\"3\">",
        "<name>gearbox_twin_msgs</name>",
        "<buildtool_depend>ament_cmake</buildtool_depend>",
        "<buildtool_depend>rosidl_default_generators</buildtool_depend>",
        "<exec_depend>rosidl_default_runtime</exec_depend>",
        "<member_of_group>rosidl_interface_packages</member_of_group>",
        "<build_type>ament_cmake</build_type>",
    ] {
        assert!(xml.contains(needle), "package.xml lacks {needle}");
    }
    assert_eq!(
        dependencies(),
        ["builtin_interfaces", "geometry_msgs", "std_msgs"]
    );
    let cmake = std::fs::read_to_string(pkg.join("CMakeLists.txt")).expect("CMakeLists.txt");
    assert!(cmake.contains("project(gearbox_twin_msgs)"));
    assert!(cmake.contains("find_package(rosidl_default_generators REQUIRED)"));
    assert!(cmake.contains("DEPENDENCIES builtin_interfaces geometry_msgs std_msgs\n"));
    for dep in dependencies() {
        assert!(
            xml.contains(&format!("<depend>{dep}</depend>")),
            "package.xml: {dep}"
        );
        assert!(
            cmake.contains(&format!("find_package({dep} REQUIRED)")),
            "CMakeLists: {dep}"
        );
    }
    for m in own_messages() {
        assert!(
            cmake.contains(&format!("  \"msg/{}.msg\"\n", m.name)),
            "CMakeLists: {}",
            m.name
        );
    }
}

#[test]
fn export_into_an_unwritable_place_names_the_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("not_a_dir");
    std::fs::write(&file, "x").expect("file");
    let err = gearbox_twin::node::export::export_package(&file.join("pkg")).expect_err("fails");
    assert!(
        err.to_string()
            .starts_with(&format!("cannot write {}", file.join("pkg").display())),
        "{err}"
    );
}
