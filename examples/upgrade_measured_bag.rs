//! Upgrades a measured bag made before issue 18 item 10 (one frame per message, one time
//! convention) to today's messages, without running the model again: what
//! `scripts/upgrade-measured-bags` does to the committed bags under bags/identify/, whose
//! reference-tier runs take about 30 minutes to make again (scripts/make-identify-data).
//!
//! A measured bag (`gearbox-twin measure`) holds `operating_point` (OperatingPoint, unchanged)
//! and `measured/bearing_loads` (BearingLoads). Before, a BearingLoad carried a `frame` tag
//! (0: the fixed frame for the sun and the carrier, 1: the pin frame for a planet, x radial and
//! y tangential) and PublishWindow.step_size was float64 seconds; now a planet is a
//! PlanetBearingLoad with `mean_radial_force` (the pin frame's x) and `mean_tangential_force`
//! (its y), and step_size is a Duration. Every value is carried over unchanged; the step
//! size is rounded to the nanosecond as the twin rounds it (`Duration::from_secs_f64`).
//! Optionally every stamp and log time is moved by `--start-time`: the bag then starts where
//! `simulate --start-time` would have started it (model time 0 at that ROS time), as the
//! measured bags of scripts/make-bags do. The result is checked to be exactly what
//! `measure` writes for today's messages on the cheap bags (scripts/upgrade-measured-bags
//! --check).
//!
//! Usage: upgrade_measured_bag OLD_BAG NEW_BAG START_NS [KEY=VALUE...]
//!   START_NS: the ROS time [ns] of the old bag's time 0 (0 keeps the stamps);
//!   KEY=VALUE: custom_data entries replacing or adding to the old bag's.

use gearbox_twin::bag::{BagReader, BagWriter, QosProfile};
use gearbox_twin::msgs::{
    self, BearingLoad, BearingLoads, OperatingPoint, PlanetBearingLoad, PublishWindow,
    builtin_interfaces::{Duration, Time},
    geometry_msgs::Vector3,
    std_msgs::Header,
};
use ros2_client::dds::rustdds::serialization::{
    RepresentationIdentifier, deserialize_from_cdr_with_rep_id,
};
use serde::Deserialize;
use std::process::ExitCode;

/// msg/BearingLoad.msg before issue 18 item 10.
#[derive(Deserialize)]
struct OldLoad {
    frame: u8,
    mean_force: Vector3,
    mean_magnitude: f64,
    min_magnitude: f64,
    peak_magnitude: f64,
    rms_magnitude: f64,
}

/// msg/PublishWindow.msg before issue 18 item 10.
#[derive(Deserialize)]
struct OldWindow {
    duration: Duration,
    first_step: u64,
    step_count: u32,
    step_size: f64,
    flags: u32,
}

/// msg/BearingLoads.msg before issue 18 item 10.
#[derive(Deserialize)]
struct OldLoads {
    header: Header,
    window: OldWindow,
    sun: OldLoad,
    carrier: OldLoad,
    planets: Vec<OldLoad>,
    load_sharing: Vec<f64>,
    load_sharing_peak: Vec<f64>,
    overload_sharing: f64,
}

const FRAME_GLOBAL: u8 = 0;
const FRAME_PLANET_PIN: u8 = 1;

fn old_loads(cdr: &[u8]) -> Result<OldLoads, String> {
    let body = cdr.get(4..).ok_or("shorter than the CDR header")?;
    if cdr[..2] != [0x00, 0x01] {
        return Err(format!("encapsulation {:02x?} is not CDR_LE", &cdr[..4]));
    }
    let (m, used) =
        deserialize_from_cdr_with_rep_id::<OldLoads>(body, RepresentationIdentifier::CDR_LE)
            .map_err(|e| format!("not a BearingLoads of the old layout: {e}"))?;
    if body.len() - used > 3 {
        return Err(format!(
            "{} bytes left after an old BearingLoads: not that layout",
            body.len() - used
        ));
    }
    Ok(m)
}

fn vector_load(l: &OldLoad, what: &str) -> Result<BearingLoad, String> {
    if l.frame != FRAME_GLOBAL {
        return Err(format!("{what}: frame {} is not FRAME_GLOBAL", l.frame));
    }
    Ok(BearingLoad {
        mean_force: l.mean_force.clone(),
        mean_magnitude: l.mean_magnitude,
        min_magnitude: l.min_magnitude,
        peak_magnitude: l.peak_magnitude,
        rms_magnitude: l.rms_magnitude,
    })
}

fn planet_load(l: &OldLoad, i: usize) -> Result<PlanetBearingLoad, String> {
    if l.frame != FRAME_PLANET_PIN {
        return Err(format!(
            "planets[{i}]: frame {} is not FRAME_PLANET_PIN",
            l.frame
        ));
    }
    Ok(PlanetBearingLoad {
        mean_radial_force: l.mean_force.x,
        mean_tangential_force: l.mean_force.y,
        mean_magnitude: l.mean_magnitude,
        min_magnitude: l.min_magnitude,
        peak_magnitude: l.peak_magnitude,
        rms_magnitude: l.rms_magnitude,
    })
}

fn shifted(t: &Time, by: i64) -> Time {
    Time::from_nanos(t.to_nanos() + by)
}

fn upgrade(m: OldLoads, by: i64) -> Result<BearingLoads, String> {
    Ok(BearingLoads {
        header: Header {
            stamp: shifted(&m.header.stamp, by),
            frame_id: m.header.frame_id,
        },
        window: PublishWindow {
            duration: m.window.duration,
            first_step: m.window.first_step,
            step_count: m.window.step_count,
            step_size: Duration::from_secs_f64(m.window.step_size),
            flags: m.window.flags,
        },
        sun: vector_load(&m.sun, "sun")?,
        carrier: vector_load(&m.carrier, "carrier")?,
        planets: m
            .planets
            .iter()
            .enumerate()
            .map(|(i, p)| planet_load(p, i))
            .collect::<Result<_, _>>()?,
        load_sharing: m.load_sharing,
        load_sharing_peak: m.load_sharing_peak,
        overload_sharing: m.overload_sharing,
    })
}

/// The old bag's custom_data, in its order.
fn custom_data(bag: &std::path::Path) -> Result<Vec<(String, String)>, String> {
    let path = bag.join("metadata.yaml");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let doc: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let Some(map) = doc["rosbag2_bagfile_information"]["custom_data"].as_mapping() else {
        return Ok(Vec::new());
    };
    Ok(map
        .iter()
        .filter_map(|(k, v)| Some((k.as_str()?.to_string(), v.as_str()?.to_string())))
        .collect())
}

fn run(args: &[String]) -> Result<String, String> {
    let [old, new, start, extra @ ..] = args else {
        return Err("usage: upgrade_measured_bag OLD_BAG NEW_BAG START_NS [KEY=VALUE...]".into());
    };
    let by: i64 = start
        .parse()
        .map_err(|e| format!("START_NS `{start}`: {e}; valid is an integer of ns"))?;
    let reader = BagReader::open(old).map_err(|e| e.to_string())?;
    let (first, _) = reader.time_range().ok_or("the old bag has no messages")?;
    let topic = |suffix: &str| {
        reader
            .topics()
            .iter()
            .map(|t| t.info.name.clone())
            .find(|n| n.ends_with(suffix))
            .ok_or(format!("{old}: no topic ending in {suffix}"))
    };
    let (op_name, m_name) = (
        topic("/operating_point")?,
        topic("/measured/bearing_loads")?,
    );
    if reader.topics().len() != 2 {
        return Err(format!(
            "{old}: {} topics; a measured bag has operating_point and measured/bearing_loads",
            reader.topics().len()
        ));
    }
    let mut data = custom_data(std::path::Path::new(old))?;
    for kv in extra {
        let (k, v) = kv
            .split_once('=')
            .ok_or(format!("`{kv}`: valid is KEY=VALUE"))?;
        match data.iter_mut().find(|(key, _)| key == k) {
            Some(e) => e.1 = v.to_string(),
            None => data.push((k.to_string(), v.to_string())),
        }
    }
    let mut writer = BagWriter::create(new).map_err(|e| e.to_string())?;
    for (k, v) in &data {
        writer.set_custom_data(k, v);
    }
    let qos = QosProfile::reliable(10);
    let op_topic = writer
        .add_topic::<OperatingPoint>(&op_name, &qos)
        .map_err(|e| e.to_string())?;
    let m_topic = writer
        .add_topic::<BearingLoads>(&m_name, &qos)
        .map_err(|e| e.to_string())?;
    let (mut ops, mut windows) = (0, 0);
    let log = |t: u64| (t as i64 + by) as u64;
    for msg in reader.messages() {
        let at = format!("{old}: {} message {}", msg.topic.name, msg.index);
        if msg.topic.name == op_name {
            let mut op: OperatingPoint =
                msgs::from_cdr(&msg.data).map_err(|e| format!("{at}: {e}"))?;
            op.header.stamp = shifted(&op.header.stamp, by);
            writer
                .write(&op_topic, log(msg.log_time), &op)
                .map_err(|e| e.to_string())?;
            ops += 1;
        } else {
            let m = upgrade(old_loads(&msg.data).map_err(|e| format!("{at}: {e}"))?, by)
                .map_err(|e| format!("{at}: {e}"))?;
            writer
                .write(&m_topic, log(msg.log_time), &m)
                .map_err(|e| e.to_string())?;
            windows += 1;
        }
    }
    writer.finish().map_err(|e| e.to_string())?;
    Ok(format!(
        "{new}: {ops} operating points, {windows} measured windows, from {old} (first log time {first} ns, moved by {by} ns)"
    ))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(s) => {
            println!("{s}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
