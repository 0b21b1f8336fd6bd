//! The measured side of `identify`: a bag's operating points and measured bearing loads,
//! checked (every field that is measured at all is finite in every window; no gaps), and the
//! per-window series of each measured force component ("channel").

use super::IdentifyError;
use crate::bag::BagReader;
use crate::msgs::{self, BearingLoads, OperatingPoint, RosMessage};
use crate::record::inputs::input_namespace;
use crate::record::recorder::{qualified, topics};

/// One measured force component: which bearing, which component, in which frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Channel {
    /// Planet `i` (0-based), component 0 = radial, 1 = tangential (along its pin).
    Planet(usize, usize),
    /// The sun bearing, fixed-frame x (0) or y (1).
    Sun(usize),
    /// The carrier bearing, fixed-frame x (0) or y (1).
    Carrier(usize),
}

impl Channel {
    /// The message field this channel is read from, e.g. `planets[1].mean_tangential_force`.
    pub fn field(&self) -> String {
        let c = |k: usize| if k == 0 { "x" } else { "y" };
        let p = |k: usize| if k == 0 { "radial" } else { "tangential" };
        match *self {
            Channel::Planet(i, k) => format!("planets[{i}].mean_{}_force", p(k)),
            Channel::Sun(k) => format!("sun.mean_force.{}", c(k)),
            Channel::Carrier(k) => format!("carrier.mean_force.{}", c(k)),
        }
    }

    /// The channel's value in one window.
    pub fn of(&self, w: &BearingLoads) -> f64 {
        let v = |b: &msgs::BearingLoad, k: usize| {
            if k == 0 {
                b.mean_force.x
            } else {
                b.mean_force.y
            }
        };
        match *self {
            Channel::Planet(i, k) => w.planets.get(i).map_or(f64::NAN, |b| {
                if k == 0 {
                    b.mean_radial_force
                } else {
                    b.mean_tangential_force
                }
            }),
            Channel::Sun(k) => v(&w.sun, k),
            Channel::Carrier(k) => v(&w.carrier, k),
        }
    }

    /// Every channel a gear set of `planets` planets can have.
    pub fn all(planets: usize) -> Vec<Channel> {
        let mut v: Vec<Channel> = (0..planets)
            .flat_map(|i| [Channel::Planet(i, 0), Channel::Planet(i, 1)])
            .collect();
        v.extend([
            Channel::Sun(0),
            Channel::Sun(1),
            Channel::Carrier(0),
            Channel::Carrier(1),
        ]);
        v
    }
}

/// A bag's inputs and measurements, checked.
#[derive(Debug, Clone)]
pub struct Measured {
    pub namespace: String,
    /// Operating points with their log times [ns].
    pub operating_points: Vec<(u64, OperatingPoint)>,
    /// Measured windows in stamp order.
    pub windows: Vec<BearingLoads>,
    /// The channels measured in every window (the others are NaN in every window).
    pub channels: Vec<Channel>,
    /// `custom_data` of the bag's metadata (what made it), if any.
    pub provenance: Vec<(String, String)>,
}

/// Reads and checks the bag's operating points and measured loads.
pub fn read(
    bag: &BagReader,
    namespace: Option<&str>,
    planets: usize,
) -> Result<Measured, IdentifyError> {
    let ns = input_namespace(bag, namespace)?;
    let op_topic = qualified(&ns, topics::OPERATING_POINT);
    let m_topic = qualified(&ns, topics::MEASURED);
    let operating_points = bag.decode_topic::<OperatingPoint>(&op_topic)?;
    if let Some(t) = bag.topics().iter().find(|t| t.info.name == m_topic)
        && !t.info.is::<BearingLoads>()
    {
        return Err(IdentifyError::Input(format!(
            "{}: topic `{m_topic}` is {}, not {}",
            bag.path().display(),
            t.info.type_name,
            BearingLoads::INFO.ros_name
        )));
    }
    let mut windows: Vec<BearingLoads> = bag
        .decode_topic::<BearingLoads>(&m_topic)?
        .into_iter()
        .map(|(_, w)| w)
        .collect();
    if windows.is_empty() {
        return Err(IdentifyError::Input(format!(
            "{}: no measured bearing loads: topic `{m_topic}` ({}) is missing or empty; identify needs the measured loads of at least one bearing (e.g. from `gearbox-twin measure`)",
            bag.path().display(),
            BearingLoads::INFO.ros_name
        )));
    }
    windows.sort_by_key(|w| w.header.stamp.to_nanos());
    for (k, w) in windows.iter().enumerate() {
        if w.planets.len() != planets {
            return Err(IdentifyError::Input(format!(
                "{}: measured window {k} (stamp {} ns): `planets` has {} entries; valid is one per planet of the configuration ({planets})",
                bag.path().display(),
                w.header.stamp.to_nanos(),
                w.planets.len()
            )));
        }
    }
    // A channel is measured when it is finite in every window; NaN in every window is a
    // bearing without a sensor; anything between is a gap in the measurement.
    let mut channels = Vec::new();
    for ch in Channel::all(planets) {
        let finite = windows.iter().filter(|w| ch.of(w).is_finite()).count();
        if finite == windows.len() {
            channels.push(ch);
        } else if finite > 0 {
            let (k, w) = windows
                .iter()
                .enumerate()
                .find(|(_, w)| !ch.of(w).is_finite())
                .expect("a non-finite window exists");
            return Err(IdentifyError::Input(format!(
                "{}: measured window {k} (stamp {} ns): `{}` = {}: valid range is a finite force [N] in every window (or NaN in all of them for a bearing without a sensor)",
                bag.path().display(),
                w.header.stamp.to_nanos(),
                ch.field(),
                ch.of(w)
            )));
        }
    }
    if channels.is_empty() {
        return Err(IdentifyError::Input(format!(
            "{}: topic `{m_topic}`: no bearing has a finite mean_force in its windows; identify needs the force vector of at least one bearing",
            bag.path().display()
        )));
    }
    // Gaps: windows must follow one another.
    for (k, pair) in windows.windows(2).enumerate() {
        let d = pair[0].window.duration.to_nanos().max(1);
        let step = pair[1].header.stamp.to_nanos() - pair[0].header.stamp.to_nanos();
        if step <= 0 || step > d + d / 2 {
            return Err(IdentifyError::Input(format!(
                "{}: measured windows {k} and {} are {step} ns apart: a gap (or a repeat) in the measured loads; valid is one window every window duration ({d} ns)",
                bag.path().display(),
                k + 1
            )));
        }
    }
    let provenance = provenance(bag.path());
    Ok(Measured {
        namespace: ns,
        operating_points,
        windows,
        channels,
        provenance,
    })
}

/// `custom_data` of a bag directory's metadata.yaml (what made it), empty when there is none.
fn provenance(path: &std::path::Path) -> Vec<(String, String)> {
    let file = path.join("metadata.yaml");
    let Ok(text) = crate::files::read_text(&file, crate::files::MAX_YAML_FILE_BYTES) else {
        return Vec::new();
    };
    let Ok(doc) = serde_yaml_ng::from_str::<serde_yaml_ng::Value>(&text) else {
        return Vec::new();
    };
    doc.get("rosbag2_bagfile_information")
        .and_then(|i| i.get("custom_data"))
        .and_then(|d| d.as_mapping())
        .map(|m| {
            m.iter()
                .filter_map(|(k, v)| Some((k.as_str()?.to_string(), v.as_str()?.to_string())))
                .collect()
        })
        .unwrap_or_default()
}
