//! TEST GOAL: a bag we write (every message type, several samples each) is read back by our
//! reader with equal values and times, and by two independent readers with equal values:
//! Foxglove's `mcap` + `mcap-ros2-support` on the MCAP file (decoding from the schema text we
//! store), and `rosbags`' AnyReader on the bag directory (which reads metadata.yaml first).
//!
//! References: the PyPI packages pinned in scripts/setup. Tolerance: exact (bit-identical
//! floats, equal integers and strings, equal nanosecond times).

mod bag_common;

use gearbox_twin::bag::{BagReader, BagWarning, BagWriter, QosProfile, ReadOptions, SchemaCheck};
use gearbox_twin::msgs::{MESSAGES, MessageVisitor, RosMessage, visit_all};
use serde_json::{Value, json};

const T0: u64 = 1_700_000_000_000_000_000;
const SEEDS: [u64; 3] = [1, 2, 3];

/// `/test/<package>/<snake_case type>`.
fn topic_of(package: &str, name: &str) -> String {
    let mut out = format!("/test/{package}/");
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_lowercase());
    }
    out
}

/// Writes every type's samples; remembers (topic, type, log time, value JSON) in write order.
struct Write<'a> {
    bag: &'a mut BagWriter,
    expected: Vec<(String, &'static str, u64, Value)>,
    n: u64,
}

impl MessageVisitor for Write<'_> {
    fn visit<T: RosMessage>(&mut self) {
        let topic_name = topic_of(T::INFO.package, T::INFO.name);
        let qos = if self.n.is_multiple_of(2) {
            QosProfile::default()
        } else {
            QosProfile::sensor_data()
        };
        let topic = self
            .bag
            .add_topic::<T>(&topic_name, &qos)
            .expect("adds topic");
        for seed in SEEDS {
            let msg = T::sample(seed);
            let log_time = T0 + self.n * 1_000_000;
            self.n += 1;
            self.bag.write(&topic, log_time, &msg).expect("writes");
            self.expected.push((
                topic_name.clone(),
                T::INFO.ros_name,
                log_time,
                serde_json::to_value(&msg).expect("JSON"),
            ));
        }
    }
}

/// Our reader decodes every message typed and compares.
struct Check<'a> {
    reader: &'a BagReader,
    checked: usize,
}

impl MessageVisitor for Check<'_> {
    fn visit<T: RosMessage>(&mut self) {
        let topic = topic_of(T::INFO.package, T::INFO.name);
        let decoded = self
            .reader
            .decode_topic::<T>(&topic)
            .expect("decodes typed");
        let values: Vec<T> = decoded.into_iter().map(|(_, v)| v).collect();
        let expected: Vec<T> = SEEDS.iter().map(|&s| T::sample(s)).collect();
        assert_eq!(values, expected, "{topic}");
        let info = &self.reader.topic(&topic).expect("topic").info;
        assert_eq!(info.check, SchemaCheck::Ours, "{topic}");
        assert!(info.is::<T>());
        self.checked += values.len();
    }
}

#[test]
fn every_type_round_trips_through_our_reader_mcap_ros2_and_rosbags() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let dir = tmp.path().join("roundtrip");
    let mut bag = BagWriter::create(&dir).expect("creates bag");
    let mut w = Write {
        bag: &mut bag,
        expected: Vec::new(),
        n: 0,
    };
    visit_all(&mut w);
    let expected = w.expected;
    let written = bag.finish().expect("finishes");
    let total = (MESSAGES.len() * SEEDS.len()) as u64;
    assert_eq!(written.message_count, total);
    assert!(dir.join("roundtrip_0.mcap").is_file());
    assert!(dir.join("metadata.yaml").is_file());
    // rosbag2's `ros_distro` names the distribution whose format and type hashes the bag
    // follows (Jazzy: format 9, RIHS01), as `ros2 bag record` writes it.
    let meta: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&std::fs::read_to_string(dir.join("metadata.yaml")).unwrap())
            .unwrap();
    assert_eq!(
        meta["rosbag2_bagfile_information"]["ros_distro"].as_str(),
        Some("jazzy")
    );

    // Ours.
    let reader = BagReader::open(&dir).expect("opens");
    // The samples' stamps are arbitrary, so only "stamps out of order" may be reported.
    assert!(
        reader
            .warnings()
            .iter()
            .all(|w| matches!(w, BagWarning::StampBackwards { .. })),
        "{:?}",
        reader.warnings()
    );
    assert_eq!(reader.message_count(), total);
    assert!(reader.files()[0].finished);
    let mut check = Check {
        reader: &reader,
        checked: 0,
    };
    visit_all(&mut check);
    assert_eq!(check.checked as u64, total);
    for (m, (topic, ty, log_time, _)) in reader.messages().iter().zip(&expected) {
        assert_eq!(
            (&m.topic.name, m.topic.type_name.as_str(), m.log_time),
            (topic, *ty, *log_time)
        );
    }
    // The stamp is the publish time (a std_msgs/Header or builtin_interfaces/Time first), else
    // the log time.
    for m in reader.messages() {
        let first = m
            .topic
            .known
            .expect("ours")
            .fields
            .first()
            .map(|f| f.idl_type);
        if matches!(
            first,
            Some("std_msgs/msg/Header" | "builtin_interfaces/msg/Time")
        ) {
            let sec = i32::from_le_bytes(m.data[4..8].try_into().unwrap());
            let nsec = u32::from_le_bytes(m.data[8..12].try_into().unwrap());
            assert_eq!(m.publish_time, sec as u64 * 1_000_000_000 + nsec as u64);
        } else {
            assert_eq!(m.publish_time, m.log_time);
        }
    }

    // Keeping one topic: the others are counted, not held.
    let one = topic_of("gearbox_twin_msgs", "OperatingPoint");
    let filtered = BagReader::open_with(
        &dir,
        &ReadOptions {
            topics: Some(vec![one.clone()]),
            skip_corrupt: false,
        },
    )
    .expect("opens");
    assert_eq!(filtered.message_count(), total);
    assert_eq!(filtered.messages().len(), SEEDS.len());
    assert!(filtered.messages().iter().all(|m| m.topic.name == one));

    // Independent readers.
    let theirs = bag_common::independent_read(&dir);
    let mcap = &theirs["mcap"][0];
    assert_eq!(mcap["profile"], "ros2");
    assert!(
        mcap["library"]
            .as_str()
            .unwrap()
            .starts_with("gearbox-twin/")
    );
    assert_eq!(mcap["has_summary"], true);
    assert_eq!(mcap["statistics"]["message_count"], total);
    assert_eq!(mcap["chunk_compression"], json!(["zstd"]));
    assert_eq!(
        mcap["metadata_records"],
        json!([{"name": "rosbag2", "keys": ["serialized_metadata"]}])
    );
    for (topic, ch) in mcap["channels"].as_object().unwrap() {
        assert_eq!(ch["message_encoding"], "cdr", "{topic}");
        assert_eq!(ch["schema_encoding"], "ros2msg", "{topic}");
        let qos = ch["metadata"]["offered_qos_profiles"].as_str().unwrap();
        assert!(qos.starts_with("- history: keep_last\n  depth: "), "{qos}");
        assert!(
            qos.contains("avoid_ros_namespace_conventions: false"),
            "{qos}"
        );
    }
    let rosbags = &theirs["rosbags"];
    assert_eq!(rosbags["message_count"], total);
    assert_eq!(rosbags["start_time"], T0);
    let last = T0 + (total - 1) * 1_000_000;
    // rosbags reports end as the last log time + 1 ns and duration as end - start.
    assert_eq!(rosbags["end_time"], last + 1);
    assert_eq!(rosbags["duration"], last + 1 - T0);
    for (topic, ty, ..) in &expected {
        let t = &rosbags["topics"][topic];
        assert_eq!(t["type"], *ty, "{topic}");
        assert_eq!(t["count"], SEEDS.len(), "{topic}");
        assert_eq!(t["serialization_format"], "cdr", "{topic}");
        // REP 2011 type hash: ours (metadata.yaml) equals rosbags' own computation.
        assert_eq!(t["digest"], t["rihs01"], "{topic}");
        assert!(
            t["digest"].as_str().unwrap().starts_with("RIHS01_"),
            "{topic}"
        );
        let depth = t["qos"][0]["depth"].as_u64().unwrap();
        let reliability = t["qos"][0]["reliability"].as_str().unwrap();
        assert!(
            (depth, reliability) == (10, "reliable") || (depth, reliability) == (5, "best_effort"),
            "{topic}: {t}"
        );
    }
    for reader_name in ["mcap", "rosbags"] {
        let messages = if reader_name == "mcap" {
            &mcap["messages"]
        } else {
            &rosbags["messages"]
        };
        let messages = messages.as_array().unwrap();
        assert_eq!(messages.len() as u64, total, "{reader_name}");
        let mut failures = Vec::new();
        for (m, (topic, ty, log_time, value)) in messages.iter().zip(&expected) {
            assert_eq!(m["topic"], *topic, "{reader_name}");
            assert_eq!(m["type"], *ty, "{reader_name}");
            assert_eq!(m["log_time"], *log_time, "{reader_name}");
            failures.extend(bag_common::differences(
                value,
                &m["value"],
                &format!("{reader_name} {topic}"),
            ));
        }
        assert!(failures.is_empty(), "{}", failures.join("\n"));
    }
}
