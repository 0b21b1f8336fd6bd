//! TEST GOAL: under `use_sim_time` (DESIGN.md §4, issue 7 point 3) the node paces the model
//! against `/clock` (rosgraph_msgs/Clock), not the wall clock. A second ros2-client node
//! publishes `/clock` from 1000 s at half the wall rate and an operating point; the node's
//! bearing_loads windows are stamped on that time line (about 1000 s, while the wall clock says
//! ~1.7e9 s), never ahead of the latest published clock, and model time advances with it
//! (within 0.6 s over 1.5 s of clock; following the wall clock instead, at twice the rate,
//! would be 1.5 s off; max_lag 0.1 s bounds how far the model may fall behind before it skips
//! ahead). When `/clock` stops, the model stops: once the windows in flight have drained (no
//! window for 1 s of ticks, however long a loaded machine takes to get there), no window for
//! 2 s more while the operating point keeps coming; when it resumes, windows resume on the
//! clock. Deadlines are generous (they only bound a hung node; the suite must pass beside two
//! CPU hogs).
//! Inside scripts/isolated (scripts/test), domain 25.

mod common;

use gearbox_twin::msgs::{self, RosMessage};
use ros2_client::{Context, ContextOptions, Name, NodeName, NodeOptions};
use std::time::{Duration, Instant};

const DOMAIN: u16 = 25;
const T0: i64 = 1_000_000_000_000; // /clock starts at 1000 s
const TICK: Duration = Duration::from_millis(10); // wall time between /clock messages
const CLOCK_STEP: i64 = 5_000_000; // /clock advance per message: half the wall rate

/// A received window: start stamp and end [ns on the node's clock].
#[derive(Debug, Clone, Copy)]
struct Seen {
    start: i64,
    end: i64,
    /// The latest /clock published when it was received.
    clock: i64,
}

fn stamp(ns: i64) -> msgs::builtin_interfaces::Time {
    msgs::builtin_interfaces::Time::from_nanos(ns)
}

#[test]
fn model_time_follows_clock_and_stops_when_clock_stops() {
    common::require_isolated();
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("params.yaml");
    std::fs::write(
        &params,
        "/**:\n  ros__parameters:\n    use_sim_time: true\n    input_timeout: 60.0\n    max_lag: 0.1\n",
    )
    .unwrap();
    let _node = common::Terminated(
        common::twin_run(&DOMAIN.to_string())
            .arg("--params-file")
            .arg(&params)
            .spawn()
            .unwrap(),
    );
    let context = Context::with_options(ContextOptions::new().domain_id(DOMAIN)).unwrap();
    let mut node = context
        .new_node(
            NodeName::new("/", "sim_clock").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    let qos = gearbox_twin::node::qos();
    let topic = |node: &mut ros2_client::Node, name: &str, t: ros2_client::MessageTypeName| {
        node.create_topic(&Name::new("/", name).unwrap(), t, &qos)
            .unwrap()
    };
    let t = topic(
        &mut node,
        "clock",
        msgs::rosgraph_msgs::Clock::INFO.type_name(),
    );
    let clock_pub = node
        .create_publisher::<msgs::rosgraph_msgs::Clock>(&t, None)
        .unwrap();
    let t = topic(
        &mut node,
        "operating_point",
        msgs::OperatingPoint::INFO.type_name(),
    );
    let op_pub = node
        .create_publisher::<msgs::OperatingPoint>(&t, None)
        .unwrap();
    let t = topic(
        &mut node,
        "bearing_loads",
        msgs::BearingLoads::INFO.type_name(),
    );
    let loads = node
        .create_subscription::<msgs::BearingLoads>(&t, None)
        .unwrap();
    let spinner = node.spinner().unwrap();
    std::thread::spawn(move || futures::executor::block_on(spinner.spin()));

    let mut clock = T0;
    let mut seen: Vec<Seen> = Vec::new();
    let mut next = Instant::now();
    // One tick: publish the operating point (stamped on /clock) and, if running, /clock.
    let mut tick = |clock: &mut i64, running: bool, seen: &mut Vec<Seen>| {
        if running {
            *clock += CLOCK_STEP;
            let _ = clock_pub.publish(msgs::rosgraph_msgs::Clock {
                clock: stamp(*clock),
            });
        }
        let _ = op_pub.publish(msgs::OperatingPoint {
            header: msgs::std_msgs::Header {
                stamp: stamp(*clock),
                frame_id: String::new(),
            },
            input_speed: 169.65,
            input_torque: 1412.0,
        });
        while let Ok(Some((m, _))) = loads.take() {
            let start = m.header.stamp.to_nanos();
            seen.push(Seen {
                start,
                end: start + m.window.duration.to_nanos(),
                clock: *clock,
            });
        }
        next += TICK;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    };

    // Running: wait for windows (discovery, FE tables), then watch ≥ 1 s of /clock.
    let deadline = Instant::now() + Duration::from_secs(180);
    while seen.is_empty() && Instant::now() < deadline {
        tick(&mut clock, true, &mut seen);
    }
    assert!(!seen.is_empty(), "no bearing_loads window within 180 s");
    let first = seen.len() - 1;
    let clock_at_first = clock;
    while clock < clock_at_first + 1_500_000_000 {
        tick(&mut clock, true, &mut seen);
    }
    let wall_now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos() as i64;
    for w in &seen {
        assert!(
            w.start >= T0 && w.end <= w.clock,
            "window [{}, {}] ns not on /clock (published up to {} ns; wall {wall_now} ns)",
            w.start,
            w.end,
            w.clock
        );
    }
    let last = *seen.last().unwrap();
    assert!(
        clock - last.end < 1_000_000_000,
        "model at {} ns, /clock at {clock} ns",
        last.end
    );
    let model_advance = last.end - seen[first].end;
    let clock_advance = last.clock - seen[first].clock;
    assert!(
        (model_advance - clock_advance).abs() < 600_000_000,
        "model time advanced {model_advance} ns while /clock advanced {clock_advance} ns"
    );

    // /clock stops (the operating point keeps coming): after draining, no more windows.
    let frozen = clock;
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut quiet = 0;
    while quiet < 100 {
        let before = seen.len();
        tick(&mut clock, false, &mut seen);
        quiet = if seen.len() == before { quiet + 1 } else { 0 };
        assert!(
            Instant::now() < deadline,
            "windows kept coming after /clock stopped"
        );
    }
    let drained = seen.len();
    for _ in 0..200 {
        tick(&mut clock, false, &mut seen);
    }
    assert_eq!(
        seen.len(),
        drained,
        "windows while /clock stood still at {frozen} ns: {:?}",
        &seen[drained..]
    );
    assert!(seen.iter().all(|w| w.end <= frozen));

    // /clock resumes: so does the model, on the clock.
    let deadline = Instant::now() + Duration::from_secs(60);
    while seen.len() < drained + 5 && Instant::now() < deadline {
        tick(&mut clock, true, &mut seen);
    }
    assert!(seen.len() >= drained + 5, "no windows after /clock resumed");
    for w in &seen[drained..] {
        assert!(
            w.start >= seen[drained - 1].end && w.end > frozen && w.end <= w.clock,
            "{w:?} after resuming at {frozen} ns"
        );
    }
}
