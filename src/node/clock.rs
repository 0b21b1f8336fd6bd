//! The node's clock: wall time, or `/clock` under `use_sim_time`.
//!
//! ROS 2 publishes `/clock` as `rosgraph_msgs/msg/Clock` (DDS type
//! `rosgraph_msgs::msg::dds_::Clock_`, one `builtin_interfaces/Time` field `clock`). ros2-client
//! 0.12's own sim-time reader subscribes `rt/clock` as `builtin_interfaces::msg::dds_::Time_`,
//! which rustdds matches regardless of the type name, but which DDS implementations that match on
//! type names (Cyclone DDS, Fast DDS: a real `ros2 bag play --clock` or a simulator) never match,
//! so the node would wait at ROS time 0 forever. The twin therefore reads `/clock` itself, with
//! the right type, and takes its time from here, not from `Node::time_now`.
//!
//! QoS: best-effort, volatile, keep-last 1, like rclcpp's `ClockQoS` (sensor data, depth 1).
//! A best-effort reader matches reliable and best-effort `/clock` writers alike, and only the
//! latest sample matters.

use super::{NodeError, dds};
use crate::msgs::{RosMessage, rosgraph_msgs};
use ros2_client::{Node, ParameterValue, QosProfile, Subscription, qos::History};

/// QoS of the `/clock` reader (rclcpp `ClockQoS`): best-effort, volatile, keep-last 1.
pub fn clock_qos() -> QosProfile {
    QosProfile::subscription_default().history(History::KeepLast { depth: 1 })
}

/// The twin's clock.
pub struct TwinClock {
    clock: Subscription<rosgraph_msgs::Clock>,
    /// The latest `/clock` [ns]; 0 before the first one (ROS time 0, as rcl starts it).
    latest: i64,
}

impl TwinClock {
    /// Reads `/clock`, or the name it is remapped to (`topic`).
    pub fn new(node: &mut Node, topic: &ros2_client::Name) -> Result<Self, NodeError> {
        let topic = node
            .create_topic(topic, rosgraph_msgs::Clock::INFO.type_name(), &clock_qos())
            .map_err(dds)?;
        let clock = node
            .create_subscription::<rosgraph_msgs::Clock>(&topic, Some(clock_qos()))
            .map_err(dds)?;
        Ok(Self { clock, latest: 0 })
    }

    /// Whether the node's `use_sim_time` parameter is true.
    pub fn use_sim_time(node: &Node) -> bool {
        matches!(
            node.get_parameter("use_sim_time"),
            Some(ParameterValue::Boolean(true))
        )
    }

    /// ROS time now [ns]: the latest `/clock` under `use_sim_time`, else the wall clock.
    pub fn now(&mut self, node: &Node) -> i64 {
        // Drained every call, so that switching use_sim_time on finds the latest /clock.
        while let Ok(Some((m, _))) = self.clock.take() {
            self.latest = m.clock.to_nanos();
        }
        if Self::use_sim_time(node) {
            self.latest
        } else {
            node.time_now_not_simulated().to_nanos()
        }
    }
}
