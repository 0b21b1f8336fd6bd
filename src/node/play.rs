//! `gearbox-twin play BAG`: publishes a bag's messages over DDS at the recorded rate (or ×k),
//! with `/clock` (rosgraph_msgs/Clock) following the bag's time line, for testing a live node
//! (`run` with `use_sim_time: true`).
//!
//! Any topic of any type is played: a message's CDR bytes go out as recorded (the payload
//! after the encapsulation header is serialised as a fixed-length run of bytes, which CDR
//! writes without a length prefix or padding, so the wire bytes are the bag's). A recorded
//! `/clock` is not replayed: ours replaces it.
//!
//! Each message is published `lead` (bag time) before `/clock` reaches its log time. A node
//! under `use_sim_time` then has every input before its clock passes the input's stamp, and
//! computes exactly what an offline `replay` of the same bag computes.

use super::{NodeError, dds, domain_id, qos};
use crate::bag::{BagMessage, BagReader};
use crate::msgs::{self, RosMessage, rosgraph_msgs};
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, Publisher};
use serde::ser::{Serialize, SerializeTuple, Serializer};
use std::collections::BTreeMap;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// How to play.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayOptions {
    /// Bag seconds per wall second, in (0, 100].
    pub rate: f64,
    /// Bag seconds a message goes out before `/clock` reaches its log time, in [0, 1].
    pub lead: f64,
    /// `/clock` messages per bag second, in [1, 10000].
    pub clock_rate: f64,
    /// Wall seconds to wait for subscribers before the first message, in [0, 60].
    pub wait: f64,
    /// Only these topics (empty: all but `/clock`).
    pub topics: Vec<String>,
}

impl Default for PlayOptions {
    fn default() -> Self {
        PlayOptions {
            rate: 1.0,
            lead: 0.02,
            clock_rate: 1000.0,
            wait: 1.0,
            topics: Vec::new(),
        }
    }
}

impl PlayOptions {
    /// Checks every option against its range; the message names the option.
    pub fn validate(&self) -> Result<(), String> {
        let check = crate::record::check_option;
        check(
            "rate",
            self.rate,
            self.rate > 0.0 && self.rate <= 100.0,
            "0 < value <= 100",
        )?;
        check(
            "lead",
            self.lead,
            (0.0..=1.0).contains(&self.lead),
            "0 <= value <= 1 s",
        )?;
        check(
            "clock-rate",
            self.clock_rate,
            (1.0..=10_000.0).contains(&self.clock_rate),
            "1 <= value <= 10000 Hz",
        )?;
        check(
            "wait",
            self.wait,
            (0.0..=60.0).contains(&self.wait),
            "0 <= value <= 60 s",
        )
    }
}

/// A recorded CDR payload (without its 4-byte encapsulation header), published as is.
struct RawCdr(Vec<u8>);

impl Serialize for RawCdr {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(self.0.len())?;
        for b in &self.0 {
            t.serialize_element(b)?;
        }
        t.end()
    }
}

/// The little-endian CDR encapsulation header (what ros2-client writes).
const CDR_LE: [u8; 4] = [0, 1, 0, 0];

struct Played {
    publisher: Publisher<RawCdr>,
    published: u64,
    skipped: u64,
}

/// `pkg/msg/Type` → ros2-client's type name.
fn type_name(ros_name: &str) -> Option<MessageTypeName> {
    let mut parts = ros_name.split('/');
    match (parts.next(), parts.next(), parts.next(), parts.next()) {
        (Some(pkg), Some("msg"), Some(name), None) | (Some(pkg), Some(name), None, None)
            if !pkg.is_empty() && !name.is_empty() =>
        {
            Some(MessageTypeName::new(pkg, name))
        }
        _ => None,
    }
}

/// Plays `bag` until its end or until the runtime's stop flag is set (SIGINT / SIGTERM), with
/// the spinner on `runtime`; returns a report (text).
pub fn play(
    bag: &BagReader,
    opts: &PlayOptions,
    runtime: &super::runtime::Runtime,
) -> Result<String, NodeError> {
    let stop = runtime.stop();
    opts.validate().map_err(NodeError::Params)?;
    let domain = domain_id()?;
    for t in &opts.topics {
        if bag.topic(t).is_none() {
            return Err(NodeError::Params(format!(
                "--topic {t}: not in the bag; its topics are {}",
                bag.topics()
                    .iter()
                    .map(|t| t.info.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    let chosen = |name: &str| {
        if opts.topics.is_empty() {
            name != "/clock"
        } else {
            opts.topics.iter().any(|t| t == name)
        }
    };
    let context = super::discovery::context(domain)?;
    let mut node = context
        .new_node(
            NodeName::new("/", "gearbox_twin_player")
                .map_err(|e| NodeError::Name("/gearbox_twin_player".into(), format!("{e:?}")))?,
            NodeOptions::new().enable_rosout(false),
        )
        .map_err(dds)?;
    let mut played: BTreeMap<String, Played> = BTreeMap::new();
    let mut notes = Vec::new();
    for t in bag.topics() {
        let info = &t.info;
        if !chosen(&info.name) {
            continue;
        }
        let Some(ty) = type_name(&info.type_name) else {
            notes.push(format!(
                "{}: type `{}` is not pkg/msg/Type, not played",
                info.name, info.type_name
            ));
            continue;
        };
        let (ns, base) = info.name.rsplit_once('/').unwrap_or(("", &info.name));
        let name = Name::new(if ns.is_empty() { "/" } else { ns }, base)
            .map_err(|e| NodeError::Name(info.name.clone(), format!("{e:?}")))?;
        let topic = node.create_topic(&name, ty, &qos()).map_err(dds)?;
        let publisher = node.create_publisher::<RawCdr>(&topic, None).map_err(dds)?;
        played.insert(
            info.name.clone(),
            Played {
                publisher,
                published: 0,
                skipped: 0,
            },
        );
    }
    let clock_topic = node
        .create_topic(
            &Name::new("/", "clock")
                .map_err(|e| NodeError::Name("/clock".into(), format!("{e:?}")))?,
            rosgraph_msgs::Clock::INFO.type_name(),
            &qos(),
        )
        .map_err(dds)?;
    let clock = node
        .create_publisher::<rosgraph_msgs::Clock>(&clock_topic, None)
        .map_err(dds)?;
    let spinning = runtime.spawn(node.spinner().map_err(dds)?.spin());

    // Discovery: wait until every played topic has a subscriber, at most `wait`.
    let waited = Instant::now();
    while waited.elapsed().as_secs_f64() < opts.wait
        && !stop.load(Ordering::SeqCst)
        && played
            .values()
            .any(|p| p.publisher.get_subscription_count(&node) == 0)
    {
        std::thread::sleep(Duration::from_millis(20));
    }
    let unmatched: Vec<&str> = played
        .iter()
        .filter(|(_, p)| p.publisher.get_subscription_count(&node) == 0)
        .map(|(n, _)| n.as_str())
        .collect();
    if !unmatched.is_empty() {
        notes.push(format!(
            "no subscriber when playing started: {}",
            unmatched.join(", ")
        ));
    }

    let messages: Vec<&BagMessage> = bag
        .messages()
        .iter()
        .filter(|m| played.contains_key(&m.topic.name))
        .collect();
    let (Some(first), Some(last)) = (messages.first(), messages.last()) else {
        node.stop_spinner();
        let _ = futures::executor::block_on(spinning);
        return Ok(format!(
            "nothing to play in {}\n{}",
            bag.path().display(),
            notes.join("\n")
        ));
    };
    let (t0, t_end) = (first.log_time as i64, last.log_time as i64);
    let lead = (opts.lead * 1e9) as i64;
    let clock_step = (1e9 / opts.clock_rate).max(1.0) as i64;
    // Bag time → wall time since `start`.
    let start = Instant::now();
    let wall =
        |bag_ns: i64| Duration::from_secs_f64(((bag_ns - t0).max(0) as f64 * 1e-9) / opts.rate);
    let publish_clock = |t: i64| {
        clock.publish(rosgraph_msgs::Clock {
            clock: msgs::builtin_interfaces::Time::from_nanos(t),
        })
    };
    let mut clock_failures = 0u64;
    // The clock starts `lead` before the first message, so that it is sent first.
    let mut next_clock = t0 - lead;
    let mut k = 0;
    while !stop.load(Ordering::SeqCst) && (k < messages.len() || next_clock <= t_end) {
        let message_due = messages.get(k).map(|m| m.log_time as i64 - lead);
        // The next event in bag time: a message (at log time − lead) or a clock tick; a
        // message due at the same time as a tick goes first.
        let (at, is_message) = match message_due {
            Some(due) if due <= next_clock || next_clock > t_end => (due, true),
            _ => (next_clock, false),
        };
        let target = wall(at);
        let elapsed = start.elapsed();
        if target > elapsed {
            std::thread::sleep((target - elapsed).min(Duration::from_millis(50)));
            continue;
        }
        if is_message {
            let m = messages[k];
            k += 1;
            let Some(p) = played.get_mut(&m.topic.name) else {
                continue;
            };
            if m.data.len() < 4 || m.data[..2] != CDR_LE[..2] {
                // Big-endian or damaged: ros2-client writes little-endian only.
                p.skipped += 1;
                continue;
            }
            match p.publisher.publish(RawCdr(m.data[4..].to_vec())) {
                Ok(()) => p.published += 1,
                Err(_) => p.skipped += 1,
            }
        } else {
            if publish_clock(next_clock.max(0)).is_err() {
                clock_failures += 1;
            }
            next_clock += clock_step;
        }
    }
    // The clock ends on the last message's log time.
    if !stop.load(Ordering::SeqCst) && publish_clock(t_end.max(0)).is_err() {
        clock_failures += 1;
    }
    let took = start.elapsed().as_secs_f64();
    // Give reliable writers a moment to deliver before the participant goes away.
    std::thread::sleep(Duration::from_millis(300));
    node.stop_spinner();
    let _ = futures::executor::block_on(spinning);

    let mut s = format!(
        "played {} ({:.3} s of bag time in {took:.3} s, rate {}, lead {} s{})\n",
        bag.path().display(),
        (t_end - t0) as f64 * 1e-9,
        opts.rate,
        opts.lead,
        if stop.load(Ordering::SeqCst) {
            ", interrupted"
        } else {
            ""
        }
    );
    for (name, p) in &played {
        s.push_str(&format!("  {name}: {} published", p.published));
        if p.skipped > 0 {
            s.push_str(&format!(
                ", {} skipped (not little-endian CDR, or refused)",
                p.skipped
            ));
        }
        s.push('\n');
    }
    if clock_failures > 0 {
        s.push_str(&format!("  /clock: {clock_failures} messages refused\n"));
    }
    for n in notes {
        s.push_str(&format!("note: {n}\n"));
    }
    Ok(s)
}
