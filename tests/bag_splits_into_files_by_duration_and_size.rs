//! TEST GOAL: a bag split by duration or by size (`BagOptions::max_file_duration_ns` /
//! `max_file_bytes`, as `ros2 bag record -d / -b` splits) is one rosbag2 bag of several
//! finished MCAP files that the independent readers read whole: rosbags' AnyReader (through
//! metadata.yaml) yields every message once, in order, with the values written, and
//! Foxglove's mcap finds a summary in each file whose message counts add up. The splits land
//! where asked: a file closes at the first chunk cut at or after its limit, so every file but
//! the last spans at least the duration (or holds at least the bytes) and at most one chunk
//! more. `recover` of a split bag whose last file was cut (as a SIGKILL cuts it) rewrites that
//! file only, leaves the finished ones byte for byte, and writes a metadata.yaml listing them
//! all.

mod bag_common;

use gearbox_twin::bag::{BagOptions, BagReader, BagWriter, QosProfile, recover};
use gearbox_twin::msgs::{OperatingPoint, builtin_interfaces::Time, std_msgs};
use std::path::{Path, PathBuf};

const T0: u64 = 1_700_000_000_000_000_000;
const TOPIC: &str = "/gearbox/operating_point";

/// Message `i`, stamped at its log time; `noise` makes the values incompressible (a size
/// split needs bytes on disk).
fn message(i: u64, log_time: u64, noise: bool) -> OperatingPoint {
    let jitter = if noise {
        // A 64-bit LCG (Knuth's MMIX constants): bits zstd cannot squeeze.
        let x = i
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    } else {
        0.0
    };
    OperatingPoint {
        header: std_msgs::Header {
            stamp: Time::from_nanos(log_time as i64),
            frame_id: "sun".into(),
        },
        input_speed: 100.0 + i as f64 * 1e-3 + jitter,
        input_torque: 1412.0 - jitter,
    }
}

/// Writes `count` messages `step_ns` apart with `options`; the number of files.
fn write_bag(dir: &Path, options: BagOptions, count: u64, step_ns: u64, noise: bool) -> usize {
    let mut bag = BagWriter::create_with(dir, options).expect("creates");
    let topic = bag
        .add_topic::<OperatingPoint>(TOPIC, &QosProfile::default())
        .expect("topic");
    for i in 0..count {
        let t = T0 + i * step_ns;
        bag.write(&topic, t, &message(i, t, noise)).expect("writes");
    }
    let files = bag.file_count();
    let metadata = bag.finish().expect("finishes");
    assert_eq!(metadata.message_count, count);
    assert_eq!(metadata.relative_file_paths.len(), files);
    files
}

/// The bag's MCAP files in split order (`_0`, `_1`, …).
fn mcap_files(dir: &Path) -> Vec<PathBuf> {
    let stem = dir.file_name().unwrap().to_string_lossy().into_owned();
    (0..)
        .map(|i| dir.join(format!("{stem}_{i}.mcap")))
        .take_while(|p| p.exists())
        .collect()
}

/// rosbags and mcap read all `count` messages of the bag, and each file has a summary.
fn assert_independently_whole(dir: &Path, count: u64, step_ns: u64, noise: bool) {
    let theirs = bag_common::independent_read(dir);
    assert_eq!(theirs["rosbags"]["message_count"], count);
    let messages = theirs["rosbags"]["messages"].as_array().expect("messages");
    assert_eq!(messages.len() as u64, count);
    for (i, m) in messages.iter().enumerate() {
        let t = T0 + i as u64 * step_ns;
        assert_eq!(m["log_time"], t, "message {i}");
        let ours = message(i as u64, t, noise);
        assert_eq!(m["value"]["input_speed"], ours.input_speed, "message {i}");
        assert_eq!(m["value"]["input_torque"], ours.input_torque, "message {i}");
    }
    let files = theirs["mcap"].as_array().expect("per-file mcap reads");
    assert_eq!(files.len(), mcap_files(dir).len());
    let mut total = 0;
    for f in files {
        assert_eq!(f["has_summary"], true, "{f}");
        assert!(
            f["channels"].get(TOPIC).is_some(),
            "each file declares the channel"
        );
        total += f["statistics"]["message_count"].as_u64().unwrap();
    }
    assert_eq!(total, count);
}

#[test]
fn a_duration_split_closes_each_file_at_the_first_chunk_cut_past_its_span() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("by_duration");
    // 10 s of messages 1 ms apart, chunks cut every 0.5 s of log time, files every 3 s.
    let chunk_ns = 500_000_000;
    let span_ns = 3_000_000_000;
    let options = BagOptions {
        chunk_duration_ns: chunk_ns,
        max_file_duration_ns: span_ns,
        ..Default::default()
    };
    let files = write_bag(&dir, options, 10_000, 1_000_000, false);
    let paths = mcap_files(&dir);
    assert_eq!(paths.len(), files);
    // 10 s in files of 3 s to 3.5 s: three full files and the rest.
    assert!((3..=4).contains(&files), "{files} files");

    let reader = BagReader::open(&dir).expect("reads");
    assert!(reader.warnings().is_empty(), "{:?}", reader.warnings());
    assert_eq!(reader.message_count(), 10_000);
    let reports = reader.files();
    for (k, f) in reports.iter().enumerate() {
        assert!(f.finished);
        let (a, b) = f.log_time_range.expect("messages in every file");
        if k + 1 < reports.len() {
            assert!(
                b - a >= span_ns && b - a <= span_ns + chunk_ns,
                "file {k} spans {} ns",
                b - a
            );
            let (next, _) = reports[k + 1].log_time_range.unwrap();
            assert_eq!(
                next,
                b + 1_000_000,
                "no message lost or repeated at a split"
            );
        }
    }
    assert_independently_whole(&dir, 10_000, 1_000_000, false);
}

#[test]
fn a_size_split_closes_each_file_at_the_first_chunk_cut_past_its_size() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("by_size");
    let chunk = 64 * 1024;
    let limit = 1 << 20;
    let options = BagOptions {
        chunk_size: chunk,
        max_file_bytes: limit,
        ..Default::default()
    };
    let count = 100_000;
    let files = write_bag(&dir, options, count, 100_000, true);
    assert!(files >= 2, "{files} files");
    let paths = mcap_files(&dir);
    for (k, p) in paths.iter().enumerate() {
        let size = std::fs::metadata(p).unwrap().len();
        if k + 1 < paths.len() {
            // At least the limit when the last chunk was cut; at most one more (compressed,
            // so under its uncompressed size) chunk, plus the summary and index.
            assert!(
                size >= limit && size <= limit + chunk + 16 * 1024,
                "file {k}: {size} bytes"
            );
        } else {
            assert!(size > 0);
        }
    }
    assert_independently_whole(&dir, count, 100_000, true);
}

#[test]
fn recover_rewrites_only_the_cut_file_of_a_split_bag() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cut");
    let options = BagOptions {
        chunk_duration_ns: 500_000_000,
        max_file_duration_ns: 2_000_000_000,
        ..Default::default()
    };
    let files = write_bag(&dir, options, 7_000, 1_000_000, false);
    assert!(files >= 3, "{files} files");
    let paths = mcap_files(&dir);
    let before: Vec<Vec<u8>> = paths.iter().map(|p| std::fs::read(p).unwrap()).collect();
    // As a SIGKILL leaves it: no metadata.yaml, the open file cut inside its data (its first
    // third: the index and summary after the chunks are a large part of a short file).
    std::fs::remove_file(dir.join("metadata.yaml")).unwrap();
    let last = paths.last().unwrap();
    let bytes = &before[before.len() - 1];
    std::fs::write(last, &bytes[..bytes.len() / 3]).unwrap();
    let cut = BagReader::open(&dir).expect("reads the cut bag");
    let readable = cut.message_count();
    assert!(readable < 7_000 && readable > 7_000 - 2_000, "{readable}");

    let report = recover(&dir).expect("recovers");
    assert!(!report.already_finished);
    assert_eq!(report.messages, readable);
    let last_backup = PathBuf::from(format!("{}.orig", last.display()));
    assert_eq!(report.backups, vec![last_backup.clone()]);
    assert!(last_backup.is_file());
    for (k, p) in paths[..paths.len() - 1].iter().enumerate() {
        assert_eq!(std::fs::read(p).unwrap(), before[k], "file {k} untouched");
    }
    let whole = BagReader::open(&dir).expect("reads the recovered bag");
    assert!(whole.warnings().is_empty(), "{:?}", whole.warnings());
    assert_eq!(whole.message_count(), readable);
    let meta = whole.metadata().expect("metadata.yaml");
    assert_eq!(meta.relative_file_paths.len(), paths.len());
    assert_eq!(meta.message_count, Some(readable));
    assert!(recover(&dir).expect("again").already_finished);
    assert_independently_whole(&dir, readable, 1_000_000, false);
}
