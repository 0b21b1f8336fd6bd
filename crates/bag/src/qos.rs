//! The QoS profile a topic was offered with, as rosbag2 records it: in the MCAP channel metadata
//! `offered_qos_profiles` (a YAML text) and in `metadata.yaml` (a YAML list, format version 9).
//! `ros2 bag play` re-offers the recorded profile, so it must be the publisher's.

use serde::{Deserialize, Serialize};

/// A duration as rmw writes it: whole seconds and nanoseconds. rosbag2 writes "infinite" (the
/// default deadline, lifespan and lease) as [`RmwTime::INFINITE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RmwTime {
    pub sec: i64,
    pub nsec: i64,
}

impl RmwTime {
    /// `RMW_DURATION_INFINITE`: {9223372036, 854775807}, i.e. i64::MAX nanoseconds.
    pub const INFINITE: RmwTime = RmwTime {
        sec: 9_223_372_036,
        nsec: 854_775_807,
    };
    /// `RMW_DURATION_UNSPECIFIED`: {0, 0} (the rmw default).
    pub const UNSPECIFIED: RmwTime = RmwTime { sec: 0, nsec: 0 };

    /// A duration of `seconds` (finite, ≥ 0), rounded to the nanosecond.
    pub fn from_secs_f64(seconds: f64) -> Self {
        let nanos = (seconds.max(0.0) * 1e9).round() as i64;
        RmwTime {
            sec: nanos / 1_000_000_000,
            nsec: nanos % 1_000_000_000,
        }
    }
}

/// `history` policy; rosbag2 (format 9) writes the lower-case names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum History {
    SystemDefault,
    KeepLast,
    KeepAll,
    Unknown,
}

/// `reliability` policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reliability {
    SystemDefault,
    Reliable,
    BestEffort,
    Unknown,
    BestAvailable,
}

/// `durability` policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Durability {
    SystemDefault,
    TransientLocal,
    Volatile,
    Unknown,
    BestAvailable,
}

/// `liveliness` policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Liveliness {
    SystemDefault,
    Automatic,
    ManualByNode,
    ManualByTopic,
    Unknown,
    BestAvailable,
}

/// One offered QoS profile, with the fields and field order rosbag2 writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct QosProfile {
    pub history: History,
    /// Queue depth for `keep_last` (messages).
    pub depth: u32,
    pub reliability: Reliability,
    pub durability: Durability,
    pub deadline: RmwTime,
    pub lifespan: RmwTime,
    pub liveliness: Liveliness,
    pub liveliness_lease_duration: RmwTime,
    pub avoid_ros_namespace_conventions: bool,
}

impl Default for QosProfile {
    /// rclcpp's default publisher profile: keep_last 10, reliable, volatile.
    fn default() -> Self {
        Self::reliable(10)
    }
}

impl QosProfile {
    /// keep_last `depth`, reliable, volatile, infinite deadline/lifespan/lease, automatic.
    pub fn reliable(depth: u32) -> Self {
        QosProfile {
            history: History::KeepLast,
            depth,
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            deadline: RmwTime::INFINITE,
            lifespan: RmwTime::INFINITE,
            liveliness: Liveliness::Automatic,
            liveliness_lease_duration: RmwTime::INFINITE,
            avoid_ros_namespace_conventions: false,
        }
    }

    /// rclcpp's `SensorDataQoS`: keep_last 5, best effort, volatile.
    pub fn sensor_data() -> Self {
        QosProfile {
            depth: 5,
            reliability: Reliability::BestEffort,
            ..Self::reliable(5)
        }
    }

    /// A latched topic (`/robot_description` style): keep_last 1, reliable, transient_local.
    pub fn latched() -> Self {
        QosProfile {
            durability: Durability::TransientLocal,
            ..Self::reliable(1)
        }
    }
}

/// The YAML text rosbag2 (format 9) stores in the MCAP channel metadata `offered_qos_profiles`:
/// a block list of mappings, in rosbag2's field order. Empty list → empty text.
pub fn qos_yaml(profiles: &[QosProfile]) -> String {
    fn name<T: Serialize>(v: &T) -> String {
        match serde_yaml_ng::to_value(v) {
            Ok(serde_yaml_ng::Value::String(s)) => s,
            _ => "unknown".to_string(),
        }
    }
    let time = |out: &mut String, key: &str, t: RmwTime| {
        out.push_str(&format!(
            "  {key}:\n    sec: {}\n    nsec: {}\n",
            t.sec, t.nsec
        ));
    };
    let mut out = String::new();
    for p in profiles {
        out.push_str(&format!("- history: {}\n", name(&p.history)));
        out.push_str(&format!("  depth: {}\n", p.depth));
        out.push_str(&format!("  reliability: {}\n", name(&p.reliability)));
        out.push_str(&format!("  durability: {}\n", name(&p.durability)));
        time(&mut out, "deadline", p.deadline);
        time(&mut out, "lifespan", p.lifespan);
        out.push_str(&format!("  liveliness: {}\n", name(&p.liveliness)));
        time(
            &mut out,
            "liveliness_lease_duration",
            p.liveliness_lease_duration,
        );
        out.push_str(&format!(
            "  avoid_ros_namespace_conventions: {}\n",
            p.avoid_ros_namespace_conventions
        ));
    }
    out.trim_end().to_string()
}

/// Parses `offered_qos_profiles` as rosbag2 writes it: format 9 names (`keep_last`) or format
/// ≤ 8 integers (`1`), as a YAML text or an already parsed list. Unknown values map to
/// `Unknown`; an empty text is an empty list.
pub fn parse_qos(value: &serde_yaml_ng::Value) -> Result<Vec<QosProfile>, String> {
    use serde_yaml_ng::Value;
    let list = match value {
        Value::Null => return Ok(Vec::new()),
        Value::String(s) if s.trim().is_empty() => return Ok(Vec::new()),
        Value::String(s) => serde_yaml_ng::from_str::<Value>(s)
            .map_err(|e| format!("offered_qos_profiles is not YAML: {e}"))?,
        other => other.clone(),
    };
    let Value::Sequence(items) = list else {
        return Err("offered_qos_profiles is not a list".to_string());
    };
    items.iter().map(parse_profile).collect()
}

fn parse_profile(item: &serde_yaml_ng::Value) -> Result<QosProfile, String> {
    use serde_yaml_ng::Value;
    let get = |key: &str| {
        item.get(key)
            .ok_or_else(|| format!("offered_qos_profiles: `{key}` is missing"))
    };
    // rosbag2 ≤ 8 writes the rmw enum's integer; ≥ 9 its lower-case name.
    fn policy<T: for<'de> Deserialize<'de> + Copy>(v: &Value, by_number: &[T], unknown: T) -> T {
        match v {
            Value::Number(n) => n
                .as_u64()
                .and_then(|i| by_number.get(i as usize).copied())
                .unwrap_or(unknown),
            Value::String(s) => {
                serde_yaml_ng::from_value(Value::String(s.to_lowercase())).unwrap_or(unknown)
            }
            _ => unknown,
        }
    }
    let time = |key: &str| -> Result<RmwTime, String> {
        let t = get(key)?;
        let part = |k: &str| {
            t.get(k)
                .and_then(Value::as_i64)
                .ok_or_else(|| format!("offered_qos_profiles: `{key}.{k}` is not an integer"))
        };
        Ok(RmwTime {
            sec: part("sec")?,
            nsec: part("nsec")?,
        })
    };
    use {Durability as D, History as H, Liveliness as L, Reliability as R};
    Ok(QosProfile {
        history: policy(
            get("history")?,
            &[H::SystemDefault, H::KeepLast, H::KeepAll],
            H::Unknown,
        ),
        depth: get("depth")?
            .as_u64()
            .ok_or("offered_qos_profiles: `depth` is not an integer")? as u32,
        reliability: policy(
            get("reliability")?,
            &[
                R::SystemDefault,
                R::Reliable,
                R::BestEffort,
                R::Unknown,
                R::BestAvailable,
            ],
            R::Unknown,
        ),
        durability: policy(
            get("durability")?,
            &[
                D::SystemDefault,
                D::TransientLocal,
                D::Volatile,
                D::Unknown,
                D::BestAvailable,
            ],
            D::Unknown,
        ),
        deadline: time("deadline")?,
        lifespan: time("lifespan")?,
        liveliness: policy(
            get("liveliness")?,
            &[
                L::SystemDefault,
                L::Automatic,
                L::ManualByNode,
                L::ManualByTopic,
                L::Unknown,
                L::BestAvailable,
            ],
            L::Unknown,
        ),
        liveliness_lease_duration: time("liveliness_lease_duration")?,
        avoid_ros_namespace_conventions: get("avoid_ros_namespace_conventions")?
            .as_bool()
            .unwrap_or(false),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_text_round_trips_and_reads_format_8_integers() {
        let profiles = [QosProfile::sensor_data(), QosProfile::latched()];
        let text = qos_yaml(&profiles);
        assert!(text.starts_with("- history: keep_last\n  depth: 5\n  reliability: best_effort"));
        assert!(text.contains("deadline:\n    sec: 9223372036\n    nsec: 854775807"));
        let parsed = parse_qos(&serde_yaml_ng::Value::String(text)).expect("parses");
        assert_eq!(parsed, profiles);
        let v8 = "- history: 1\n  depth: 7\n  reliability: 2\n  durability: 1\n  deadline: {sec: 0, nsec: 0}\n  lifespan: {sec: 0, nsec: 0}\n  liveliness: 1\n  liveliness_lease_duration: {sec: 0, nsec: 0}\n  avoid_ros_namespace_conventions: false";
        let parsed = parse_qos(&serde_yaml_ng::Value::String(v8.into())).expect("v8 parses");
        assert_eq!(parsed[0].history, History::KeepLast);
        assert_eq!(parsed[0].reliability, Reliability::BestEffort);
        assert_eq!(parsed[0].durability, Durability::TransientLocal);
        assert_eq!(parsed[0].depth, 7);
        assert_eq!(qos_yaml(&[]), "");
    }
}
