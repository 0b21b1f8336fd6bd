//! `gearbox-twin msgs export DIR`: the messages as an ordinary ROS 2 interface package.
//!
//! The package (package.xml format 3, CMakeLists.txt with `rosidl_generate_interfaces`, and
//! `msg/`) is what a ROS user puts into a colcon workspace to use the node's topics from C++ or
//! Python; its `.msg` files are byte for byte the ones our types are generated from.

use crate::msgs::{MESSAGES, MessageInfo, PACKAGE};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// A file of the package that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct ExportError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

/// The node's own messages, sorted by name.
pub fn own_messages() -> Vec<&'static MessageInfo> {
    let mut v: Vec<_> = MESSAGES
        .iter()
        .copied()
        .filter(|m| m.package == PACKAGE)
        .collect();
    v.sort_by_key(|m| m.name);
    v
}

/// The other ROS packages that the node's messages use directly, sorted.
pub fn dependencies() -> Vec<&'static str> {
    own_messages()
        .iter()
        .flat_map(|m| m.dependencies.iter())
        .filter_map(|d| d.split_once('/').map(|(p, _)| p))
        .filter(|p| *p != PACKAGE)
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect()
}

/// package.xml (format 3) of the interface package.
pub fn package_xml() -> String {
    let depends: String = dependencies()
        .iter()
        .map(|d| format!("  <depend>{d}</depend>\n"))
        .collect();
    format!(
        r#"<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Written by `gearbox-twin msgs export` {version}; the .msg files are the ones the node's types are generated from. -->
<package format="3">
  <name>{PACKAGE}</name>
  <version>{version}</version>
  <description>Messages of the gearbox-twin node: operating point, manufacturing errors and measured bearing loads (windows or sensor samples) in; bearing loads, load sharing, critical root stresses, full-rate waveforms, residuals and status out. SI units.</description>
  <maintainer email="gearbox-twin@example.com">gearbox-twin developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

{depends}
  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
"#,
        version = env!("CARGO_PKG_VERSION"),
    )
}

/// CMakeLists.txt of the interface package.
pub fn cmake_lists() -> String {
    let deps = dependencies();
    let find: String = deps
        .iter()
        .map(|d| format!("find_package({d} REQUIRED)\n"))
        .collect();
    let files: String = own_messages()
        .iter()
        .map(|m| format!("  \"msg/{}.msg\"\n", m.name))
        .collect();
    format!(
        r#"# Written by `gearbox-twin msgs export` {version}.
cmake_minimum_required(VERSION 3.8)
project({PACKAGE})

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
{find}
rosidl_generate_interfaces(${{PROJECT_NAME}}
{files}  DEPENDENCIES {deps}
)

# The launch file that starts the twin (`ros2 launch {PACKAGE} gearbox_twin.launch.xml`) and
# its example parameters.
install(DIRECTORY launch config DESTINATION share/${{PROJECT_NAME}})

ament_export_dependencies(rosidl_default_runtime)
ament_package()
"#,
        version = env!("CARGO_PKG_VERSION"),
        deps = deps.join(" "),
    )
}

/// The launch file's name, in the package's `launch/` (installed to `share/<package>/launch`).
pub const LAUNCH_FILE: &str = "gearbox_twin.launch.xml";
/// The example params file, in the package's `config/`.
pub const PARAMS_FILE: &str = "gearbox_twin.params.yaml";

/// The example params file the launch file uses by default.
pub const PARAMS_EXAMPLE: &str =
    "# Parameters of the gearbox twin (docs/ros.md). `/**` applies in every namespace; a
# section `/plant7/gearbox_twin:` to one twin only.
/**:
  ros__parameters:
    publish_rate: 100.0
    max_lag: 0.5
    input_timeout: 0.5
";

/// The gearbox configuration the launch file uses by default (the embedded preset), in the
/// package's `config/`.
pub const CONFIG_FILE: &str = "oh58-4planet.yaml";

/// The launch file (ROS 2 launch XML, design.ros2.org "XML frontend"): the twin is not a ROS
/// package executable but a program on PATH, so it is started by `<executable>` with the ROS
/// arguments rcl would give a node (`--ros-args -r __ns:= -r __node:= --params-file`), which
/// `run` parses as rcl does. Arguments: namespace, node_name, params_file, config (default:
/// the OH-58 four-planet preset installed beside it), record (true/false) with record_dir, and
/// executable. Recording or not is a condition (`if` / `unless` on two `<executable>`
/// actions), the XML frontend's own mechanism.
pub fn launch_xml() -> String {
    let run = "$(var executable) run --config $(var config)";
    let ros = "--ros-args -r __ns:=$(var namespace) -r __node:=$(var node_name) \
               --params-file $(var params_file)"
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    format!(
        r#"<?xml version="1.0"?>
<!-- Written by `gearbox-twin msgs export` {version}. Starts the gearbox twin:
     ros2 launch {PACKAGE} {LAUNCH_FILE} namespace:=/plant1 params_file:=/path/params.yaml -->
<launch>
  <arg name="namespace" default="/" description="Namespace of the twin: one per gearbox, e.g. /plant1"/>
  <arg name="node_name" default="gearbox_twin" description="Node name"/>
  <arg name="params_file" default="$(find-pkg-share {PACKAGE})/config/{PARAMS_FILE}" description="ROS 2 params file (docs/ros.md)"/>
  <arg name="config" default="$(find-pkg-share {PACKAGE})/config/{CONFIG_FILE}" description="Gearbox configuration (YAML)"/>
  <arg name="record" default="false" description="Record inputs and outputs into record_dir (true or false)"/>
  <arg name="record_dir" default="gearbox_twin_bag" description="A bag directory that does not exist yet"/>
  <arg name="executable" default="gearbox-twin" description="The twin's program, on PATH or a full path"/>
  <executable cmd="{run} {ros}" name="$(var node_name)" output="screen" unless="$(var record)"/>
  <executable cmd="{run} --record $(var record_dir) {ros}" name="$(var node_name)" output="screen" if="$(var record)"/>
</launch>
"#,
        version = env!("CARGO_PKG_VERSION"),
    )
}

/// Writes the package into `dir` (created if needed; existing files of the same names are
/// replaced) and returns the files written.
pub fn export_package(dir: &Path) -> Result<Vec<PathBuf>, ExportError> {
    let write = |path: PathBuf, text: &str| -> Result<PathBuf, ExportError> {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|source| ExportError {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        std::fs::write(&path, text).map_err(|source| ExportError {
            path: path.clone(),
            source,
        })?;
        Ok(path)
    };
    let mut written = vec![
        write(dir.join("package.xml"), &package_xml())?,
        write(dir.join("CMakeLists.txt"), &cmake_lists())?,
        write(dir.join("launch").join(LAUNCH_FILE), &launch_xml())?,
        write(dir.join("config").join(PARAMS_FILE), PARAMS_EXAMPLE)?,
        write(
            dir.join("config").join(CONFIG_FILE),
            crate::config::OH58_4PLANET_YAML,
        )?,
    ];
    for m in own_messages() {
        written.push(write(
            dir.join("msg").join(format!("{}.msg", m.name)),
            m.definition,
        )?);
    }
    Ok(written)
}
