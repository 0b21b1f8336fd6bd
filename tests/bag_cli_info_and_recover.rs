//! TEST GOAL: `gearbox-twin bag info` prints what `ros2 bag info` prints (files, duration,
//! start/end, message count, per-topic type, count and serialization format), also as JSON, and
//! `gearbox-twin bag recover` turns a cut bag into a finished one.

use gearbox_twin::bag::{BagWriter, QosProfile};
use gearbox_twin::msgs::builtin_interfaces::Time;
use gearbox_twin::msgs::{BearingLoads, OperatingPoint, RosMessage};
use serde_json::Value;
use std::process::Command;

const T0: u64 = 1_704_164_645_000_000_000; // Jan 2 2024 03:04:05 UTC

fn twin(args: &[&std::ffi::OsStr]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(args)
        .output()
        .expect("runs gearbox-twin");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bag_info_and_recover_from_the_command_line() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cli");
    let mut bag = BagWriter::create(&dir).unwrap();
    let op = bag
        .add_topic::<OperatingPoint>("/gearbox/operating_point", &QosProfile::default())
        .unwrap();
    let loads = bag
        .add_topic::<BearingLoads>("/gearbox/bearing_loads", &QosProfile::sensor_data())
        .unwrap();
    for i in 0..30u64 {
        let t = T0 + i * 10_000_000;
        let mut m = OperatingPoint::sample(i);
        m.header.stamp = Time::from_nanos(t as i64);
        bag.write(&op, t, &m).unwrap();
        if i.is_multiple_of(3) {
            let mut m = BearingLoads::sample(i);
            m.header.stamp = Time::from_nanos(t as i64);
            bag.write(&loads, t + 1, &m).unwrap();
        }
    }
    bag.finish().unwrap();

    let (ok, text, err) = twin(&["bag".as_ref(), "info".as_ref(), dir.as_os_str()]);
    assert!(ok, "{err}");
    assert!(text.contains("Files:             cli_0.mcap"), "{text}");
    assert!(text.contains("Storage id:        mcap"), "{text}");
    assert!(text.contains("Duration:          0.290000000s"), "{text}");
    assert!(
        text.contains("Start:             Jan  2 2024 03:04:05.000000000 (1704164645.000000000)"),
        "{text}"
    );
    assert!(text.contains("Messages:          40"), "{text}");
    assert!(
        text.contains(&format!(
            "Topic: /gearbox/operating_point | Type: {} | Count: 30 | Serialization Format: cdr",
            OperatingPoint::INFO.ros_name
        )),
        "{text}"
    );
    assert!(text.contains("Topic: /gearbox/bearing_loads | Type: gearbox_twin_msgs/msg/BearingLoads | Count: 10 | Serialization Format: cdr"), "{text}");
    assert!(!text.contains("Warning"), "{text}");

    let (ok, json, err) = twin(&[
        "bag".as_ref(),
        "info".as_ref(),
        dir.as_os_str(),
        "--json".as_ref(),
    ]);
    assert!(ok, "{err}");
    let v: Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(v["message_count"], 40);
    assert_eq!(v["start_ns"], T0);
    assert_eq!(v["duration_ns"], 290_000_000u64);
    assert_eq!(v["topics"][1]["type"], "gearbox_twin_msgs/msg/BearingLoads");
    assert_eq!(v["topics"][1]["count"], 10);
    assert_eq!(v["files"][0]["finished"], true);

    // Cut the file as a SIGKILL would; info warns, recover repairs.
    let file = dir.join("cli_0.mcap");
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() - 700]).unwrap();
    std::fs::remove_file(dir.join("metadata.yaml")).unwrap();
    let (ok, text, err) = twin(&["bag".as_ref(), "info".as_ref(), dir.as_os_str()]);
    assert!(ok, "{err}");
    assert!(
        text.contains("Warning:") && text.contains("no summary"),
        "{text}"
    );
    let (ok, text, err) = twin(&["bag".as_ref(), "recover".as_ref(), dir.as_os_str()]);
    assert!(ok, "{err}");
    assert!(text.contains("recovered 40 messages into"), "{text}");
    let (ok, text, err) = twin(&["bag".as_ref(), "info".as_ref(), dir.as_os_str()]);
    assert!(ok, "{err}");
    assert!(
        text.contains("Messages:          40") && !text.contains("Warning"),
        "{text}"
    );

    let (ok, _, err) = twin(&[
        "bag".as_ref(),
        "info".as_ref(),
        tmp.path().join("missing").as_os_str(),
    ]);
    assert!(!ok);
    assert!(err.contains("missing: cannot open the bag"), "{err}");
}
