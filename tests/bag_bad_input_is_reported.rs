//! TEST GOAL: bad bags give a clear error or warning naming the file, the topic and the record
//! (issue 8, point 6): truncated and corrupt MCAP, not an MCAP, an empty bag, a missing or
//! inconsistent metadata.yaml, a topic with a foreign schema, stamps out of order.

use gearbox_twin::bag::{
    BagError, BagOptions, BagReader, BagWarning, BagWriter, QosProfile, SchemaCheck, qos_yaml,
    recover,
};
use gearbox_twin::msgs::{BearingLoads, OperatingPoint, RosMessage, builtin_interfaces, to_cdr};
use std::path::{Path, PathBuf};

const T0: u64 = 1_700_000_000_000_000_000;

/// A finished bag with `n` OperatingPoint messages, 1 ms apart, in small chunks.
fn small_bag(dir: &Path, n: u64) -> PathBuf {
    let options = BagOptions {
        chunk_size: 1024,
        ..Default::default()
    };
    let mut bag = BagWriter::create_with(dir, options).unwrap();
    let op = bag
        .add_topic::<OperatingPoint>("/gearbox/operating_point", &QosProfile::default())
        .unwrap();
    for i in 0..n {
        let mut m = OperatingPoint::sample(i);
        m.header.stamp = builtin_interfaces::Time::from_nanos((T0 + i * 1_000_000) as i64);
        bag.write(&op, T0 + i * 1_000_000, &m).unwrap();
    }
    bag.finish().unwrap();
    let name = dir.file_name().unwrap().to_string_lossy().into_owned();
    dir.join(format!("{name}_0.mcap"))
}

#[test]
fn a_truncated_file_reads_up_to_the_cut_and_names_file_and_record() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cut");
    let file = small_bag(&dir, 200);
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let reader = BagReader::open(&file).expect("a cut file is read, not refused");
    let n = reader.message_count();
    assert!(n > 50 && n < 200, "{n}");
    let text: Vec<String> = reader.warnings().iter().map(|w| w.to_string()).collect();
    let cut = text
        .iter()
        .find(|w| w.contains("truncated at record #"))
        .expect("cut reported");
    assert!(cut.contains("cut_0.mcap"), "{cut}");
    assert!(cut.contains("bytes are lost"), "{cut}");
    // Values before the cut are intact.
    let ops = reader
        .decode_topic::<OperatingPoint>("/gearbox/operating_point")
        .unwrap();
    assert_eq!(ops.len() as u64, n);
    assert_eq!(ops[5].1.input_speed, OperatingPoint::sample(5).input_speed);
}

#[test]
fn a_corrupt_chunk_is_an_error_naming_the_record_and_recover_skips_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("corrupt");
    let file = small_bag(&dir, 200);
    let mut bytes = std::fs::read(&file).unwrap();
    // Damage the compressed data of a chunk in the middle of the file: walk the records
    // (opcode u8, length u64 LE) from the magic.
    let mut chunks = Vec::new();
    let mut offset = 8;
    while offset + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[offset + 1..offset + 9].try_into().unwrap()) as usize;
        if bytes[offset] == 0x06 {
            chunks.push((offset, len));
        }
        offset += 9 + len;
    }
    assert!(chunks.len() > 4, "{} chunks", chunks.len());
    let (chunk, len) = chunks[chunks.len() / 2];
    let at = chunk + 9 + len - 16;
    for b in &mut bytes[at..at + 8] {
        *b ^= 0x5a;
    }
    std::fs::write(&file, &bytes).unwrap();
    let err = BagReader::open(&dir).expect_err("damaged content is an error");
    let text = err.to_string();
    assert!(matches!(err, BagError::Corrupt { .. }), "{text}");
    assert!(text.contains("corrupt_0.mcap: record #"), "{text}");
    assert!(text.contains("at byte"), "{text}");
    // recover keeps every other chunk and says what it skipped.
    let report = recover(&dir).expect("recovers around the damage");
    assert!(report.skipped_records >= 1, "{report:?}");
    assert!(report.messages > 100 && report.messages < 200, "{report:?}");
    let reader = BagReader::open(&dir).unwrap();
    assert!(reader.warnings().is_empty(), "{:?}", reader.warnings());
    assert_eq!(reader.message_count(), report.messages);
}

#[test]
fn a_file_that_is_not_mcap_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("x.mcap");
    std::fs::write(&file, b"not an mcap file at all").unwrap();
    let err = BagReader::open(&file).unwrap_err().to_string();
    assert!(
        err.contains("x.mcap: not an MCAP file: it starts with"),
        "{err}"
    );
    std::fs::write(&file, b"").unwrap();
    let err = BagReader::open(&file).unwrap_err().to_string();
    assert!(
        err.contains("x.mcap: not an MCAP file: it has 0 bytes"),
        "{err}"
    );
}

#[test]
fn empty_bags_are_reported() {
    let tmp = tempfile::tempdir().unwrap();
    // A directory without any file: an error.
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let err = BagReader::open(&empty).unwrap_err().to_string();
    assert!(
        err.contains("empty: no MCAP file to read: no metadata.yaml and no .mcap file"),
        "{err}"
    );
    // A finished bag without messages: read, with a warning.
    let none = tmp.path().join("none");
    let mut bag = BagWriter::create(&none).unwrap();
    bag.add_topic::<OperatingPoint>("/gearbox/operating_point", &QosProfile::default())
        .unwrap();
    let meta = bag.finish().unwrap();
    assert_eq!(meta.message_count, 0);
    let reader = BagReader::open(&none).unwrap();
    assert_eq!(reader.message_count(), 0);
    assert_eq!(reader.topics().len(), 1);
    assert!(
        reader
            .warnings()
            .iter()
            .any(|w| matches!(w, BagWarning::Empty { .. })),
        "{:?}",
        reader.warnings()
    );
    // A missing path.
    let err = BagReader::open(tmp.path().join("nope"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("nope: cannot open the bag"), "{err}");
}

#[test]
fn missing_or_inconsistent_metadata_is_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("meta");
    small_bag(&dir, 10);
    let yaml = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
    // Missing: the .mcap files are read, with a warning.
    std::fs::remove_file(dir.join("metadata.yaml")).unwrap();
    let reader = BagReader::open(&dir).unwrap();
    assert_eq!(reader.message_count(), 10);
    let w = reader
        .warnings()
        .iter()
        .map(|w| w.to_string())
        .collect::<Vec<_>>();
    assert!(
        w.iter().any(|w| w.contains("meta: no metadata.yaml")),
        "{w:?}"
    );
    // A count that disagrees: a warning naming metadata.yaml.
    std::fs::write(
        dir.join("metadata.yaml"),
        yaml.replacen("message_count: 10", "message_count: 11", 1),
    )
    .unwrap();
    let reader = BagReader::open(&dir).unwrap();
    let w = reader
        .warnings()
        .iter()
        .map(|w| w.to_string())
        .collect::<Vec<_>>();
    assert!(
        w.iter().any(|w| w.contains(
            "metadata.yaml disagrees with the files: it says 11 messages, the files hold 10"
        )),
        "{w:?}"
    );
    // A listed file that does not exist, and a file that is not YAML: errors.
    std::fs::write(
        dir.join("metadata.yaml"),
        yaml.replace("meta_0.mcap", "gone_0.mcap"),
    )
    .unwrap();
    let err = BagReader::open(&dir).unwrap_err().to_string();
    assert!(
        err.contains("metadata.yaml lists gone_0.mcap, which does not exist"),
        "{err}"
    );
    std::fs::write(dir.join("metadata.yaml"), "rosbag2_bagfile_information: [").unwrap();
    let err = BagReader::open(&dir).unwrap_err().to_string();
    assert!(err.contains("metadata.yaml: not YAML"), "{err}");
}

#[test]
fn a_foreign_schema_is_reported_and_refused_only_when_decoding_typed() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("foreign");
    let mut bag = BagWriter::create(&dir).unwrap();
    // Our type name, another layout (float32 torque): as a foreign, older definition would be.
    let schema =
        OperatingPoint::INFO
            .schema
            .replacen("float64 input_torque", "float32 input_torque", 1);
    let qos = qos_yaml(&[QosProfile::default()]);
    let t = bag
        .add_raw_topic(
            "/gearbox/operating_point",
            OperatingPoint::INFO.ros_name,
            "ros2msg",
            schema.as_bytes(),
            &qos,
        )
        .unwrap();
    let good = bag
        .add_topic::<BearingLoads>("/gearbox/bearing_loads", &QosProfile::default())
        .unwrap();
    let data = to_cdr(&OperatingPoint::sample(1)).unwrap();
    bag.write_raw(&t, T0, T0, &data).unwrap();
    bag.write(&good, T0 + 1, &BearingLoads::sample(1)).unwrap();
    bag.finish().unwrap();

    let reader = BagReader::open(&dir).expect("a foreign schema is not fatal");
    let w = reader
        .warnings()
        .iter()
        .map(|w| w.to_string())
        .collect::<Vec<_>>();
    assert!(
        w.iter().any(|w| w.contains("topic /gearbox/operating_point (gearbox_twin_msgs/msg/OperatingPoint): the schema differs from ours")),
        "{w:?}"
    );
    let info = &reader.topic("/gearbox/operating_point").unwrap().info;
    assert!(matches!(info.check, SchemaCheck::Differs(_)));
    let err = reader
        .decode_topic::<OperatingPoint>("/gearbox/operating_point")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("foreign_0.mcap: topic /gearbox/operating_point: message #0"),
        "{err}"
    );
    assert!(err.contains("float32 input_torque"), "{err}");
    // The other topic decodes; a wrong type is named.
    assert_eq!(
        reader
            .decode_topic::<BearingLoads>("/gearbox/bearing_loads")
            .unwrap()[0]
            .1,
        BearingLoads::sample(1)
    );
    let err = reader
        .decode_topic::<OperatingPoint>("/gearbox/bearing_loads")
        .unwrap_err()
        .to_string();
    assert!(err.contains("message #1 has type gearbox_twin_msgs/msg/BearingLoads, not gearbox_twin_msgs/msg/OperatingPoint"), "{err}");
}

#[test]
fn stamps_and_log_times_out_of_order_are_warned_and_messages_sorted() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("order");
    let mut bag = BagWriter::create(&dir).unwrap();
    let op = bag
        .add_topic::<OperatingPoint>("/gearbox/operating_point", &QosProfile::default())
        .unwrap();
    // Log times 0, 2, 1 ms; stamps 0, 2, 1 ms too.
    for (k, ms) in [0u64, 2, 1].into_iter().enumerate() {
        let mut m = OperatingPoint::sample(k as u64);
        m.header.stamp = builtin_interfaces::Time::from_nanos((T0 + ms * 1_000_000) as i64);
        bag.write(&op, T0 + ms * 1_000_000, &m).unwrap();
    }
    bag.finish().unwrap();
    let reader = BagReader::open(&dir).unwrap();
    let w = reader
        .warnings()
        .iter()
        .map(|w| w.to_string())
        .collect::<Vec<_>>();
    assert!(
        w.iter().any(|w| w
            .contains("order_0.mcap: topic /gearbox/operating_point: message #2 was logged at")),
        "{w:?}"
    );
    assert!(
        w.iter()
            .any(|w| w.contains("message #2 is stamped") && w.contains("stamps out of order")),
        "{w:?}"
    );
    let times: Vec<u64> = reader
        .messages()
        .iter()
        .map(|m| (m.log_time - T0) / 1_000_000)
        .collect();
    assert_eq!(times, [0, 1, 2], "yielded in log-time order");
}

#[test]
fn writer_errors_name_the_bag_and_topic() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("w");
    let mut bag = BagWriter::create(&dir).unwrap();
    let err = bag
        .add_topic::<OperatingPoint>("gearbox/op", &QosProfile::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("w_0.mcap: topic name `gearbox/op` is not a valid ROS 2 topic name: it must start with `/`"), "{err}");
    bag.add_topic::<OperatingPoint>("/op", &QosProfile::default())
        .unwrap();
    let err = bag
        .add_topic::<BearingLoads>("/op", &QosProfile::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("topic /op was added already, with type gearbox_twin_msgs/msg/OperatingPoint"),
        "{err}"
    );
    drop(bag); // finishes without panicking
    assert!(dir.join("metadata.yaml").is_file(), "drop finishes the bag");
    let err = BagWriter::create(&dir).unwrap_err().to_string();
    assert!(
        err.contains("the bag directory exists and is not empty"),
        "{err}"
    );
}
