//! TEST GOAL: a bag written by an independent tool — rosbags' own rosbag2 writer (MCAP storage,
//! format 9, its own schema text and CDR encoder) with our OperatingPoint type registered from
//! msg/OperatingPoint.msg — is read by our reader, and typed decoding gives the values rosbags
//! was given.
//!
//! Reference: rosbags (PyPI, pinned in scripts/setup). Tolerance: exact.

mod bag_common;

use gearbox_twin::bag::{BagReader, SchemaCheck};
use gearbox_twin::msgs::{OperatingPoint, RosMessage};
use serde_json::json;

#[test]
fn a_rosbags_bag_with_our_operating_point_is_read_and_decoded() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let bag = tmp.path().join("foreign");
    let t0 = 1_650_000_000_000_000_000u64;
    let expected: Vec<(u64, OperatingPoint)> = (1..=5)
        .map(|seed| (t0 + seed * 10_000_000, OperatingPoint::sample(seed)))
        .collect();
    let cases: Vec<_> = expected
        .iter()
        .map(|(t, v)| json!({"log_time": t, "value": v}))
        .collect();
    let cases_file = tmp.path().join("cases.json");
    std::fs::write(&cases_file, serde_json::to_string(&cases).unwrap()).unwrap();
    let msg_file = bag_common::root().join(OperatingPoint::INFO.source);
    bag_common::check_bag(&[
        "write-foreign".as_ref(),
        bag.as_os_str(),
        msg_file.as_os_str(),
        cases_file.as_os_str(),
    ]);

    let reader = BagReader::open(&bag).expect("opens the rosbags bag");
    assert!(reader.warnings().is_empty(), "{:?}", reader.warnings());
    let meta = reader.metadata().expect("rosbags writes metadata.yaml");
    assert_eq!(meta.version, 9);
    assert_eq!(meta.ros_distro, "rosbags");
    assert!(
        reader.files()[0].library.starts_with("rosbags"),
        "{:?}",
        reader.files()[0]
    );
    let topic = &reader
        .topic("/gearbox/operating_point")
        .expect("topic")
        .info;
    assert_eq!(topic.type_name, OperatingPoint::INFO.ros_name);
    // rosbags prints the definition its own way: same layout, other text.
    assert!(
        matches!(topic.check, SchemaCheck::Compatible | SchemaCheck::Ours),
        "{:?}",
        topic.check
    );
    assert!(
        matches!(topic.offered_qos_profiles.as_str(), "" | "[]"),
        "{}",
        topic.offered_qos_profiles
    );
    // rosbags computed the REP 2011 hash of the type it registered; ours is the same.
    let yaml: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap())
            .unwrap();
    let hash = &yaml["rosbag2_bagfile_information"]["topics_with_message_count"][0]["topic_metadata"]
        ["type_description_hash"];
    assert_eq!(
        hash.as_str(),
        Some(gearbox_twin::bag::rihs::type_hash(OperatingPoint::INFO).as_str())
    );
    let decoded = reader
        .decode_topic::<OperatingPoint>("/gearbox/operating_point")
        .expect("decodes typed");
    assert_eq!(decoded, expected);
}
