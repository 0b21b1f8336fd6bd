//! ROS 2's discovery conventions for the DDS participant of `run` and `play`, read from the
//! environment as rcl reads them (Jazzy): `ROS_AUTOMATIC_DISCOVERY_RANGE` = `SUBNET` (the
//! default when unset or empty), `LOCALHOST`, `OFF` or `SYSTEM_DEFAULT`; the deprecated
//! `ROS_LOCALHOST_ONLY=1` is "still honored if it is enabled" and then the range is ignored
//! (rcl's init: localhost_only prevails over discovery_options). `ROS_DOMAIN_ID` is read in
//! [`super::domain_id`].
//!
//! On rustdds: `LOCALHOST` restricts multicast and the advertised locators to the loopback
//! interface; `OFF` to no interface and no same-host loopback announcements, so no other
//! participant discovers the node. `ROS_STATIC_PEERS` has no counterpart in rustdds: it is
//! reported and ignored.

use super::NodeError;
use ros2_client::Context;
use std::net::{IpAddr, Ipv4Addr};

/// `ROS_AUTOMATIC_DISCOVERY_RANGE`'s values (rmw_automatic_discovery_range_t).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscoveryRange {
    /// Discover peers on every interface's subnet (multicast): the default.
    Subnet,
    /// Only participants on this host.
    Localhost,
    /// No automatic discovery at all.
    Off,
    /// The DDS implementation's own default (rustdds: every interface, as `Subnet`).
    SystemDefault,
}

/// The range from the two environment values (`None`: unset), as rcl decides it.
pub fn range_from(
    automatic_range: Option<&str>,
    localhost_only: Option<&str>,
) -> Result<DiscoveryRange, NodeError> {
    match localhost_only.map(str::trim) {
        None | Some("") | Some("0") => {}
        Some("1") => return Ok(DiscoveryRange::Localhost),
        Some(other) => {
            return Err(NodeError::Discovery(format!(
                "ROS_LOCALHOST_ONLY = `{other}`: valid are 1 (localhost only), 0 or unset"
            )));
        }
    }
    Ok(match automatic_range.map(str::trim) {
        None | Some("") | Some("SUBNET") => DiscoveryRange::Subnet,
        Some("LOCALHOST") => DiscoveryRange::Localhost,
        Some("OFF") => DiscoveryRange::Off,
        Some("SYSTEM_DEFAULT") => DiscoveryRange::SystemDefault,
        Some(other) => {
            return Err(NodeError::Discovery(format!(
                "ROS_AUTOMATIC_DISCOVERY_RANGE = `{other}`: valid are SUBNET (the default), \
                 LOCALHOST, OFF and SYSTEM_DEFAULT"
            )));
        }
    })
}

/// The range this process's environment asks for.
pub fn range() -> Result<DiscoveryRange, NodeError> {
    let var = |name| std::env::var(name).ok();
    range_from(
        var("ROS_AUTOMATIC_DISCOVERY_RANGE").as_deref(),
        var("ROS_LOCALHOST_ONLY").as_deref(),
    )
}

/// A warning for the environment's discovery settings that this node cannot honour or that
/// are deprecated, if any.
pub fn warnings() -> Vec<String> {
    let mut out = Vec::new();
    if std::env::var("ROS_LOCALHOST_ONLY").is_ok_and(|v| v.trim() == "1") {
        out.push(
            "ROS_LOCALHOST_ONLY is deprecated but still honored if it is enabled (as rcl does); \
             ROS_AUTOMATIC_DISCOVERY_RANGE is ignored. Use ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST"
                .to_string(),
        );
    }
    if std::env::var("ROS_STATIC_PEERS").is_ok_and(|v| !v.trim().is_empty()) {
        out.push(
            "ROS_STATIC_PEERS is set but not supported by this node's DDS (rustdds has no static \
             peer list): ignored; peers are found by the discovery range only"
                .to_string(),
        );
    }
    out
}

/// The ROS 2 context (DDS participant) on `domain` with the environment's discovery range.
pub fn context(domain: u16) -> Result<Context, NodeError> {
    let builder = ros2_client::dds::rustdds::DomainParticipantBuilder::new(domain);
    let builder = match range()? {
        DiscoveryRange::Subnet | DiscoveryRange::SystemDefault => builder,
        DiscoveryRange::Localhost => builder.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]),
        DiscoveryRange::Off => builder
            .with_only_networks(Vec::<IpAddr>::new())
            .same_host_loopback(false),
    };
    let participant = builder
        .build()
        .map_err(|e| NodeError::Dds(format!("{e:?}")))?;
    Context::from_domain_participant(participant).map_err(|e| NodeError::Dds(format!("{e:?}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: rcl (Jazzy) discovery_options.c and init.c: an empty or unset range is
    /// SUBNET; ROS_LOCALHOST_ONLY=1 prevails over the range.
    #[test]
    fn the_range_is_decided_as_rcl_decides_it() {
        use DiscoveryRange::*;
        assert_eq!(range_from(None, None).unwrap(), Subnet);
        assert_eq!(range_from(Some(""), Some("")).unwrap(), Subnet);
        assert_eq!(range_from(Some("LOCALHOST"), None).unwrap(), Localhost);
        assert_eq!(range_from(Some("OFF"), Some("0")).unwrap(), Off);
        assert_eq!(
            range_from(Some("SYSTEM_DEFAULT"), None).unwrap(),
            SystemDefault
        );
        assert_eq!(range_from(Some("SUBNET"), Some("1")).unwrap(), Localhost);
        assert_eq!(range_from(Some("OFF"), Some("1")).unwrap(), Localhost);
    }

    #[test]
    fn a_bad_value_names_the_variable_and_the_valid_values() {
        let e = range_from(Some("lan"), None).unwrap_err().to_string();
        assert!(
            e.contains("ROS_AUTOMATIC_DISCOVERY_RANGE") && e.contains("`lan`"),
            "{e}"
        );
        assert!(e.contains("SUBNET") && e.contains("LOCALHOST") && e.contains("OFF"));
        let e = range_from(None, Some("yes")).unwrap_err().to_string();
        assert!(
            e.contains("ROS_LOCALHOST_ONLY") && e.contains("`yes`"),
            "{e}"
        );
    }
}
