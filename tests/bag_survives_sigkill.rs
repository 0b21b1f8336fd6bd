//! TEST GOAL: a recorder killed with SIGKILL while writing loses at most its open chunk: our
//! reader reads the file without summary up to the cut (reporting the bytes lost), and
//! `recover` rewrites it into a finished bag that our reader, Foxglove's mcap and rosbags read.
//!
//! The recorder is this test binary run again as a child (its ignored test
//! `sigkill_child_records_until_killed`, run with `--ignored --exact` and
//! `BAG_SIGKILL_CHILD=DIR`), writing OperatingPoint messages 1 ms of log time apart and
//! printing each message's index once written. It is ignored so that it never counts as a
//! passing test of its own. Bound: lost ≤ one chunk's messages (chunk_size / message record
//! size + 1).

mod bag_common;

use gearbox_twin::bag::{BagOptions, BagReader, BagWarning, BagWriter, QosProfile, recover};
use gearbox_twin::msgs::{OperatingPoint, RosMessage, std_msgs, to_cdr};
use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};

const CHUNK: u64 = 8 * 1024;
const T0: u64 = 1_700_000_000_000_000_000;

fn message(i: u64) -> OperatingPoint {
    OperatingPoint {
        header: std_msgs::Header {
            stamp: gearbox_twin::msgs::builtin_interfaces::Time::from_nanos(
                (T0 + i * 1_000_000) as i64,
            ),
            frame_id: "sun".into(),
        },
        input_speed: 100.0 + i as f64 * 1e-3,
        input_torque: 1412.0,
    }
}

/// The child: records until killed.
#[test]
#[ignore = "the recorder child of sigkill_loses_at_most_the_open_chunk_and_recover_finishes_the_bag"]
fn sigkill_child_records_until_killed() {
    let dir = std::env::var_os("BAG_SIGKILL_CHILD")
        .expect("BAG_SIGKILL_CHILD=DIR: this runs only as the child of the test below");
    let options = BagOptions {
        chunk_size: CHUNK,
        chunk_duration_ns: 3_600_000_000_000,
        ..Default::default()
    };
    let mut bag = BagWriter::create_with(&dir, options).expect("creates");
    let topic = bag
        .add_topic::<OperatingPoint>("/gearbox/operating_point", &QosProfile::default())
        .expect("topic");
    let mut out = std::io::stdout().lock();
    for i in 0.. {
        bag.write(&topic, T0 + i * 1_000_000, &message(i))
            .expect("writes");
        writeln!(out, "{i}").expect("stdout");
        out.flush().expect("stdout");
        if i.is_multiple_of(50) {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
    }
}

#[test]
fn sigkill_loses_at_most_the_open_chunk_and_recover_finishes_the_bag() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let dir = tmp.path().join("killed");
    let mut child = Command::new(std::env::current_exe().expect("test binary"))
        .args([
            "--ignored",
            "--exact",
            "sigkill_child_records_until_killed",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("BAG_SIGKILL_CHILD", &dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawns the recorder");
    let mut lines = BufReader::new(child.stdout.take().expect("stdout")).lines();
    let mut last_written = None;
    // Kill mid-run, after several chunks (about 20 chunks' worth of messages).
    for line in lines.by_ref() {
        let line = line.expect("reads");
        if let Ok(i) = line.trim().parse::<u64>() {
            last_written = Some(i);
            if i >= 2000 {
                break;
            }
        }
    }
    child.kill().expect("SIGKILL"); // std's kill is SIGKILL on Unix
    for line in lines {
        if let Ok(i) = line.unwrap_or_default().trim().parse::<u64>() {
            last_written = Some(i);
        }
    }
    let status = child.wait().expect("waits");
    assert!(!status.success(), "the recorder was killed");
    let written = last_written.expect("the recorder wrote") + 1;
    assert!(
        !dir.join("metadata.yaml").exists(),
        "a killed recorder writes no metadata.yaml"
    );

    let record = 31 + to_cdr(&message(0)).expect("encodes").len() as u64;
    let per_chunk = CHUNK / record + 1;

    // Our reader, on the unfinished bag: everything but the open chunk, with the cut reported.
    let reader = BagReader::open(&dir).expect("reads the unfinished bag");
    let read = reader.message_count();
    assert!(
        read <= written && written - read <= per_chunk,
        "written {written}, read {read}, chunk {per_chunk}"
    );
    assert!(read >= 1500, "read {read}");
    let file = &reader.files()[0];
    assert!(!file.finished);
    assert!(
        reader
            .warnings()
            .iter()
            .any(|w| matches!(w, BagWarning::NoMetadata { .. }))
    );
    let cut = reader.warnings().iter().find_map(|w| match w {
        BagWarning::Truncated {
            lost_bytes, offset, ..
        } => Some((*lost_bytes, *offset)),
        _ => None,
    });
    // The kill may land between chunks (nothing lost) or in one (its bytes lost).
    if let Some((lost, offset)) = cut {
        assert_eq!(lost, file.size - offset);
        assert_eq!(file.lost_bytes, lost);
    }
    let values = reader
        .decode_topic::<OperatingPoint>("/gearbox/operating_point")
        .expect("decodes");
    for (i, (log_time, v)) in values.iter().enumerate() {
        assert_eq!(*log_time, T0 + i as u64 * 1_000_000);
        assert_eq!(*v, message(i as u64));
    }
    eprintln!(
        "written {written}, read {read} (lost {}, chunk holds {per_chunk}), cut {cut:?}",
        written - read
    );

    // Recover: a finished bag with summary and metadata.yaml, the same messages.
    let report = recover(&dir).expect("recovers");
    assert_eq!(report.messages, read);
    assert!(!report.already_finished);
    assert!(dir.join("metadata.yaml").is_file());
    assert!(dir.join("killed_0.mcap.orig").is_file());
    let recovered = BagReader::open(&dir).expect("reads the recovered bag");
    assert!(
        recovered.warnings().is_empty(),
        "{:?}",
        recovered.warnings()
    );
    assert!(recovered.files()[0].finished);
    assert_eq!(
        recovered
            .decode_topic::<OperatingPoint>("/gearbox/operating_point")
            .expect("decodes"),
        values
    );
    assert!(recover(&dir).expect("second recover").already_finished);

    let theirs = bag_common::independent_read(&dir);
    assert_eq!(theirs["mcap"][0]["has_summary"], true);
    assert_eq!(theirs["mcap"][0]["statistics"]["message_count"], read);
    assert_eq!(theirs["rosbags"]["message_count"], read);
    assert_eq!(
        theirs["rosbags"]["messages"].as_array().unwrap().len() as u64,
        read
    );
    let last = &theirs["rosbags"]["messages"][read as usize - 1]["value"];
    assert_eq!(last["input_speed"], message(read - 1).input_speed);
    let _ = OperatingPoint::INFO;
}
