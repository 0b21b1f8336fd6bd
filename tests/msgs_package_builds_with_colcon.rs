//! TEST GOAL: the exported interface package builds with colcon: ROS 2's own
//! rosidl_generate_interfaces (Debian's ament_cmake, rosidl_cmake, rosidl_generator_c) accepts
//! our package.xml, CMakeLists.txt and every .msg file, and the generated C compiles and links.
//!
//! Reference: ROS 2 "Creating custom msg and srv files" (colcon build of an ament_cmake
//! interface package). Debian has no ROS 2 std_msgs & co and no rosidl_default_generators, so
//! `scripts/check_msgs_colcon` builds stand-ins from msg/std/ and a C-only generator set
//! (documented there); our two files are used unchanged. Fails (never skips) without colcon.

use gearbox_twin::node::export::{export_package, own_messages};
use std::path::Path;
use std::process::Command;

/// rosidl's file naming: `BearingLoadWaveform` -> `bearing_load_waveform`.
fn snake(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_lowercase());
    }
    out
}

#[test]
fn colcon_builds_the_exported_package_with_rosidl_generate_interfaces() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let ws = tempfile::tempdir().expect("temp dir");
    export_package(&ws.path().join("src/gearbox_twin_msgs")).expect("export");
    let out = Command::new(root.join("scripts/check_msgs_colcon"))
        .arg(ws.path())
        .output()
        .expect("runs scripts/check_msgs_colcon");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "colcon build failed (exit {:?}); run scripts/setup if colcon is missing:\n{stdout}\n{stderr}",
        out.status.code()
    );
    let install = ws.path().join("install/gearbox_twin_msgs");
    let lib = install.join("lib/libgearbox_twin_msgs__rosidl_generator_c.so");
    assert!(lib.exists(), "{} not built:\n{stdout}", lib.display());
    for m in own_messages() {
        let header = install.join(format!(
            "include/gearbox_twin_msgs/gearbox_twin_msgs/msg/{}.h",
            snake(m.name)
        ));
        assert!(
            header.exists(),
            "{}: no C header {}",
            m.name,
            header.display()
        );
    }
}
