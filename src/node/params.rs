//! The six ROS 2 parameter services of the node (`get_parameters`, `get_parameter_types`,
//! `set_parameters`, `set_parameters_atomically`, `list_parameters`, `describe_parameters`),
//! served here rather than by ros2-client 0.12, whose built-in `describe_parameters` knows no
//! descriptors ("(description missing, not implemented)").
//!
//! Values stay in ros2-client's parameter store: get and set go through [`Node::get_parameter`]
//! and [`Node::set_parameter`], so the validator, the set action and `/parameter_events` work as
//! before. Descriptions, read-only flags and ranges come from [`crate::twin::params`]. A
//! read-only parameter (`frame_id`) is refused, as rclcpp refuses it.

use super::NodeError;
use crate::twin::params::{Descriptor, NumericRange, ParamKind, ParamSet, USE_SIM_TIME, spec_of};
use futures::{FutureExt, StreamExt};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, ListParametersResult, SetParametersAtomicallyResponse,
    SetParametersRequest, SetParametersResponse,
};
use ros2_client::{
    Message, Name, Node, Parameter, ParameterValue, QosProfile, Server, ServiceMapping,
    ServiceTypeName, qos::History,
};
use std::sync::Mutex;

/// The six servers.
pub struct ParameterServices {
    get: Server<GetParametersRequest, GetParametersResponse>,
    get_types: Server<GetParameterTypesRequest, GetParameterTypesResponse>,
    set: Server<SetParametersRequest, SetParametersResponse>,
    set_atomically: Server<SetParametersRequest, SetParametersAtomicallyResponse>,
    list: Server<ListParametersRequest, ListParametersResponse>,
    describe: Server<DescribeParametersRequest, DescribeParametersResponse>,
}

fn server<Req: Message + Clone + 'static, Resp: Message + 'static>(
    node: &mut Node,
    service: &str,
    type_name: &str,
) -> Result<Server<Req, Resp>, NodeError> {
    // As rclcpp's services: reliable, volatile, keep-last 10.
    let qos = QosProfile::publisher_default().history(History::KeepLast { depth: 10 });
    let fqn = node.fully_qualified_name();
    let name = Name::new(&fqn, service)
        .map_err(|e| NodeError::Name(format!("{fqn}/{service}"), format!("{e:?}")))?;
    node.create_server(
        ServiceMapping::Enhanced,
        &name,
        &ServiceTypeName::new("rcl_interfaces", type_name),
        qos.clone(),
        qos,
    )
    .map_err(|e| NodeError::Dds(format!("{e:?}")))
}

impl ParameterServices {
    /// Creates the servers under the node's fully qualified name (the node must have been made
    /// with `start_parameter_services(false)`).
    pub fn new(node: &mut Node) -> Result<Self, NodeError> {
        Ok(ParameterServices {
            get: server(node, "get_parameters", "GetParameters")?,
            get_types: server(node, "get_parameter_types", "GetParameterTypes")?,
            set: server(node, "set_parameters", "SetParameters")?,
            set_atomically: server(node, "set_parameters_atomically", "SetParametersAtomically")?,
            list: server(node, "list_parameters", "ListParameters")?,
            describe: server(node, "describe_parameters", "DescribeParameters")?,
        })
    }

    /// Answers requests until `stop` resolves.
    pub async fn serve(
        &self,
        node: &Node,
        params: &Mutex<ParamSet>,
        stop: impl std::future::Future<Output = ()>,
    ) {
        let mut get = self.get.receive_request_stream();
        let mut get_types = self.get_types.receive_request_stream();
        let mut set = self.set.receive_request_stream();
        let mut set_atomically = self.set_atomically.receive_request_stream();
        let mut list = self.list.receive_request_stream();
        let mut describe = self.describe.receive_request_stream();
        let stop = stop.fuse();
        futures::pin_mut!(stop);
        loop {
            // A failed response (the client went away) is not the node's problem: ignored.
            futures::select! {
                _ = stop => break,
                r = get.select_next_some() => if let Ok((id, req)) = r {
                    let values = req.names.iter().map(|n| {
                        node.get_parameter(n).unwrap_or(ParameterValue::NotSet).into()
                    }).collect();
                    let _ = self.get.async_send_response(id, GetParametersResponse { values }).await;
                },
                r = get_types.select_next_some() => if let Ok((id, req)) = r {
                    let values = req.names.iter().map(|n| {
                        node.get_parameter(n)
                            .map(|v| v.to_parameter_type() as u8)
                            .unwrap_or(raw::ParameterType::NOT_SET)
                    }).collect();
                    let _ = self.get_types
                        .async_send_response(id, GetParameterTypesResponse { values }).await;
                },
                r = set.select_next_some() => if let Ok((id, req)) = r {
                    let results = req.parameter.into_iter().map(|p| {
                        let p = Parameter::from(p);
                        result(set_one(node, &p.name, p.value))
                    }).collect();
                    let _ = self.set.async_send_response(id, SetParametersResponse { results }).await;
                },
                r = set_atomically.select_next_some() => if let Ok((id, req)) = r {
                    let all = req.parameter.into_iter().map(Parameter::from).collect();
                    let result = result(set_atomically_all(node, params, all));
                    let _ = self.set_atomically
                        .async_send_response(id, SetParametersAtomicallyResponse { result }).await;
                },
                r = list.select_next_some() => if let Ok((id, req)) = r {
                    let result = list_names(&node.list_parameters(), &req.prefixes, req.depth);
                    let _ = self.list.async_send_response(id, ListParametersResponse { result }).await;
                },
                r = describe.select_next_some() => if let Ok((id, req)) = r {
                    let values = match params.lock() {
                        Ok(p) => req.names.iter().map(|n| {
                            describe_one(&p, n, node.has_parameter(n))
                        }).collect(),
                        Err(_) => Vec::new(),
                    };
                    let _ = self.describe
                        .async_send_response(id, DescribeParametersResponse { values }).await;
                },
            }
        }
    }
}

fn result(r: Result<(), String>) -> raw::SetParametersResult {
    match r {
        Ok(()) => raw::SetParametersResult {
            successful: true,
            reason: String::new(),
        },
        Err(reason) => raw::SetParametersResult {
            successful: false,
            reason,
        },
    }
}

fn read_only_refusal(name: &str) -> Result<(), String> {
    match spec_of(name) {
        Some(s) if s.read_only => Err(format!(
            "parameter `{name}` is read-only: it is read at start (set it in the params file)"
        )),
        _ => Ok(()),
    }
}

/// One set, through ros2-client's store (type rule, our validator and set action,
/// `/parameter_events`).
fn set_one(node: &Node, name: &str, value: ParameterValue) -> Result<(), String> {
    read_only_refusal(name)?;
    node.set_parameter(name, value)
}

/// All or nothing: every value is checked in order on a copy of the parameter set (so that
/// e.g. a tooth run's first_tooth and tooth_count are checked together) before any is set.
fn set_atomically_all(
    node: &Node,
    params: &Mutex<ParamSet>,
    all: Vec<Parameter>,
) -> Result<(), String> {
    let mut trial = params
        .lock()
        .map_err(|_| "parameter store poisoned".to_string())?
        .clone();
    for p in &all {
        read_only_refusal(&p.name)?;
        let existing = node
            .get_parameter(&p.name)
            .ok_or_else(|| format!("Setting undeclared parameter '{}' is not allowed.", p.name))?;
        if std::mem::discriminant(&existing) != std::mem::discriminant(&p.value) {
            return Err(format!(
                "Cannot change type of parameter '{}' from {:?} to {:?}.",
                p.name,
                existing.to_parameter_type(),
                p.value.to_parameter_type()
            ));
        }
        if p.name != USE_SIM_TIME.name {
            let v = super::from_ros(&p.value)
                .ok_or_else(|| format!("parameter `{}`: unsupported type", p.name))?;
            trial.apply(&p.name, &v).map_err(|e| e.to_string())?;
        }
    }
    for p in all {
        node.set_parameter(&p.name, p.value)?;
    }
    Ok(())
}

/// `ros2 param list` semantics of rclcpp: with no prefixes, the names with fewer than `depth`
/// dots (0: all); otherwise the names equal to a prefix or under `prefix.` within `depth`
/// further levels; `prefixes` are the distinct namespaces of the listed names.
pub fn list_names(names: &[String], prefixes: &[String], depth: u64) -> ListParametersResult {
    let within = |s: &str| depth == 0 || (s.matches('.').count() as u64) < depth;
    let mut out = ListParametersResult {
        names: vec![],
        prefixes: vec![],
    };
    for name in names {
        let all = prefixes.is_empty() && within(name);
        let under = prefixes.iter().any(|prefix| {
            name == prefix
                || name
                    .strip_prefix(prefix.as_str())
                    .and_then(|rest| rest.strip_prefix('.'))
                    .is_some_and(|rest| within(&format!(".{rest}")))
        });
        if all || under {
            out.names.push(name.clone());
            if let Some((ns, _)) = name.rsplit_once('.')
                && !out.prefixes.iter().any(|p| p == ns)
            {
                out.prefixes.push(ns.to_string());
            }
        }
    }
    out
}

fn type_code(kind: ParamKind) -> u8 {
    match kind {
        ParamKind::Integer => raw::ParameterType::INTEGER,
        ParamKind::Double => raw::ParameterType::DOUBLE,
        ParamKind::String => raw::ParameterType::STRING,
        ParamKind::DoubleArray => raw::ParameterType::DOUBLE_ARRAY,
        ParamKind::Bool => raw::ParameterType::BOOL,
    }
}

/// The rcl_interfaces/ParameterDescriptor of `d`.
pub fn to_raw(d: &Descriptor) -> raw::ParameterDescriptor {
    let (floating_point_range, integer_range) = match d.range {
        NumericRange::None => (vec![], vec![]),
        NumericRange::Integer { from, to } => (
            vec![],
            vec![raw::IntegerRange {
                from_value: from,
                to_value: to,
                step: 0,
            }],
        ),
        NumericRange::FloatingPoint { from, to } => (
            vec![raw::FloatingPointRange {
                from_value: from,
                to_value: to,
                step: 0.0,
            }],
            vec![],
        ),
    };
    raw::ParameterDescriptor {
        name: d.name.to_string(),
        r#type: type_code(d.kind),
        description: d.description.to_string(),
        additional_constraints: d.constraints.clone(),
        read_only: d.read_only,
        dynamic_typing: false,
        floating_point_range,
        integer_range,
    }
}

fn describe_one(p: &ParamSet, name: &str, declared: bool) -> raw::ParameterDescriptor {
    match p.descriptor(name).filter(|_| declared) {
        Some(d) => to_raw(&d),
        None => raw::ParameterDescriptor {
            name: name.to_string(),
            r#type: raw::ParameterType::NOT_SET,
            description: "unknown parameter".into(),
            additional_constraints: String::new(),
            read_only: true,
            dynamic_typing: false,
            floating_point_range: vec![],
            integer_range: vec![],
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn list_follows_rclcpp() {
        let names: Vec<String> = ["a", "b.c", "b.d.e", "f"].map(String::from).to_vec();
        let all = list_names(&names, &[], 0);
        assert_eq!(all.names, names);
        assert_eq!(all.prefixes, vec!["b", "b.d"]);
        assert_eq!(list_names(&names, &[], 1).names, vec!["a", "f"]);
        // As rclcpp counts it: the dots after the prefix, its own included.
        assert!(list_names(&names, &["b".into()], 1).names.is_empty());
        let under = list_names(&names, &["b".into()], 2);
        assert_eq!(under.names, vec!["b.c"]);
        assert_eq!(
            list_names(&names, &["b".into()], 0).names,
            vec!["b.c", "b.d.e"]
        );
    }

    #[test]
    fn descriptors_map_onto_rcl_interfaces() {
        let cfg = crate::config::GearboxConfig::default_preset();
        let p = ParamSet::new(&cfg, 4, 27, 99);
        let d = to_raw(&p.descriptor("solver.time_step").unwrap());
        assert_eq!(d.r#type, raw::ParameterType::DOUBLE);
        assert_eq!(d.floating_point_range.len(), 1);
        assert_eq!(d.floating_point_range[0].from_value, 1e-6);
        assert_eq!(d.floating_point_range[0].to_value, 1e-3);
        assert!(d.integer_range.is_empty());
        let d = to_raw(&p.descriptor("errors.sun_thickness.tooth_count").unwrap());
        assert_eq!(d.r#type, raw::ParameterType::INTEGER);
        assert_eq!(
            (d.integer_range[0].from_value, d.integer_range[0].to_value),
            (0, 27)
        );
        assert!(describe_one(&p, "nope", false).description == "unknown parameter");
        assert!(describe_one(&p, "frame_id", true).read_only);
    }
}
