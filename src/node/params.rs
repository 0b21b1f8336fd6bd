//! The six ROS 2 parameter services of the node (`get_parameters`, `get_parameter_types`,
//! `set_parameters`, `set_parameters_atomically`, `list_parameters`, `describe_parameters`),
//! served here rather than by ros2-client 0.12, whose built-in `describe_parameters` knows no
//! descriptors ("(description missing, not implemented)"), and whose servers speak one request
//! form each.
//!
//! Each service answers, on the one pair of DDS topics `rq/<node>/<service>Request` and
//! `rr/<node>/<service>Reply`, the two forms ROS 2's RMW layers write ([`DualServer`]):
//! - **rmw_cyclonedds**: the request header in the payload, before the request: the client's
//!   request-writer instance handle (`uint64 guid`) and a sequence number (`int64 seq`)
//!   (`cdds_request_header_t`, rmw_node.cpp `rmw_send_request`); the server copies both back
//!   in front of the response (`rmw_send_response`), and the client takes only the replies
//!   whose `guid` is its own (`rmw_take_response`'s source filter). No inline QoS.
//! - **rmw_fastrtps** (RPC over DDS "Enhanced"): the payload is the request alone; the request
//!   carries a related sample identity in inline QoS (PID 0x0083 / 0x800f) naming the client's
//!   reply reader, with an unknown sequence number; the reply carries, as related sample
//!   identity, that reader's GUID (or the request writer's, without one) and the request
//!   sample's sequence number, which the client matches.
//!
//! Which form a request is: the one whose decoding consumes the payload exactly (to CDR's
//! padding); when both would, the plain one. A short plain request can also read as a header
//! and a shorter request (`names: ["frame_id"]` is 16 bytes and an empty sequence, as
//! ros2-client's Enhanced client, which sends no related sample identity, showed), while a
//! Cyclone-form request reads as plain only if the low 32 bits of its writer's pseudo-random
//! 64-bit instance handle, read as the length of the request's first sequence (every
//! rcl_interfaces request starts with one), fitted in the payload.
//!
//! Values stay in ros2-client's parameter store: get and set go through [`Node::get_parameter`]
//! and [`Node::set_parameter`], so the validator, the set action and `/parameter_events` work as
//! before. Descriptions, read-only flags and ranges come from [`crate::twin::params`]. A
//! read-only parameter (`frame_id`) is refused, as rclcpp refuses it.

use super::NodeError;
use crate::twin::params::{Descriptor, NumericRange, ParamKind, ParamSet, spec_of};
use futures::{FutureExt, StreamExt};
use ros2_client::dds::rustdds::{
    self, GUID, QosPolicies, RepresentationIdentifier, SequenceNumber, Timestamp, TopicKind,
    WriteOptionsBuilder, bytes::Bytes, no_key, rpc::SampleIdentity,
};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, ListParametersResult, SetParametersAtomicallyResponse,
    SetParametersRequest, SetParametersResponse,
};
use ros2_client::{Context, Node, Parameter, ParameterValue, QosProfile, qos::History};
use serde::{Serialize, de::DeserializeOwned};
use std::marker::PhantomData;
use std::sync::Mutex;

/// A serialized sample as it is on the wire (after the 4-byte encapsulation header).
pub struct RawSample {
    pub bytes: Bytes,
    pub encoding: RepresentationIdentifier,
}

/// The (de)serializer adapter of [`RawSample`]: no decoding, CDR little-endian out.
pub struct RawAdapter;

#[derive(Clone)]
pub struct RawDecoder;

impl no_key::DeserializerAdapter<RawSample> for RawAdapter {
    type Error = std::io::Error;
    type Decoded = RawSample;
    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &[
            RepresentationIdentifier::CDR_LE,
            RepresentationIdentifier::CDR_BE,
        ]
    }
    fn transform_decoded(decoded: RawSample) -> RawSample {
        decoded
    }
}

impl no_key::DefaultDecoder<RawSample> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

impl<'de> no_key::Decode<'de, RawSample> for RawDecoder {
    type Error = std::io::Error;
    fn decode_bytes(
        self,
        input: &'de [u8],
        encoding: RepresentationIdentifier,
    ) -> Result<RawSample, std::io::Error> {
        Ok(RawSample {
            bytes: Bytes::copy_from_slice(input),
            encoding,
        })
    }
}

impl no_key::SerializerAdapter<RawSample> for RawAdapter {
    type Error = std::io::Error;
    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }
    fn to_bytes(value: &RawSample) -> Result<Bytes, std::io::Error> {
        Ok(value.bytes.clone())
    }
}

/// How a reply must be addressed for the client that sent the request.
#[derive(Debug, Clone, PartialEq)]
pub enum ReplyTo {
    /// rmw_cyclonedds: the request's 16 header bytes (`uint64 guid`, `int64 seq`) copied in
    /// front of the response.
    Cyclone { header: [u8; 16] },
    /// rmw_fastrtps / RPC over DDS Enhanced: this related sample identity in inline QoS.
    Enhanced(SampleIdentity),
}

/// `T` decoded from `bytes` if that consumes them all but CDR's final padding (< 4 bytes).
fn decode_exact<T: DeserializeOwned>(
    bytes: &[u8],
    encoding: RepresentationIdentifier,
) -> Option<T> {
    match rustdds::serialization::deserialize_from_cdr_with_rep_id::<T>(bytes, encoding) {
        Ok((v, used)) if bytes.len().saturating_sub(used) < 4 => Some(v),
        _ => None,
    }
}

/// A request in either form (module docs): the request and where its reply goes.
/// `writer` and `sequence_number` are the request sample's own identity, `related` its inline
/// related sample identity, if any.
pub fn decode_request<T: DeserializeOwned>(
    bytes: &[u8],
    encoding: RepresentationIdentifier,
    writer: GUID,
    sequence_number: SequenceNumber,
    related: Option<SampleIdentity>,
) -> Option<(ReplyTo, T)> {
    let plain = decode_exact::<T>(bytes, encoding);
    let in_payload = bytes
        .get(16..)
        .and_then(|body| decode_exact::<T>(body, encoding));
    let enhanced = || {
        // rmw_fastrtps names its reply reader with an unknown sequence number: the reply
        // answers the request sample's own.
        let mut id = related.unwrap_or(SampleIdentity {
            writer_guid: writer,
            sequence_number,
        });
        if id.sequence_number == SequenceNumber::UNKNOWN {
            id.sequence_number = sequence_number;
        }
        ReplyTo::Enhanced(id)
    };
    let cyclone = || {
        let mut header = [0u8; 16];
        header.copy_from_slice(&bytes[..16]);
        ReplyTo::Cyclone { header }
    };
    match (plain, in_payload) {
        (Some(r), _) => Some((enhanced(), r)),
        (None, Some(r)) => Some((cyclone(), r)),
        (None, None) => None,
    }
}

/// The reply payload and its write options for `to` (module docs).
pub fn encode_reply<T: Serialize>(
    to: &ReplyTo,
    response: &T,
) -> Result<(Vec<u8>, Option<SampleIdentity>), String> {
    let mut out = Vec::new();
    let related = match to {
        ReplyTo::Cyclone { header } => {
            out.extend_from_slice(header);
            None
        }
        ReplyTo::Enhanced(id) => Some(*id),
    };
    rustdds::serialization::to_writer_with_rep_id(
        &mut out,
        response,
        RepresentationIdentifier::CDR_LE,
    )
    .map_err(|e| e.to_string())?;
    Ok((out, related))
}

/// One service on `rq/<node>/<service>Request` / `rr/<node>/<service>Reply` that answers
/// both request forms (module docs), over rustdds directly (ros2-client's `Server` decodes one
/// form and hides the inline QoS). Its endpoints are not in the node's graph entry
/// (`ros_discovery_info`), which ros2-client 0.12 offers no way to add to: `ros2 param` and
/// `ros2 service list` find the services by their topics, `ros2 node info` does not list them.
pub struct DualServer<Req, Resp> {
    reader: no_key::SimpleDataReader<RawSample, RawAdapter>,
    writer: no_key::DataWriter<RawSample, RawAdapter>,
    phantom: PhantomData<fn(Req) -> Resp>,
}

impl<Req: DeserializeOwned + 'static, Resp: Serialize> DualServer<Req, Resp> {
    fn new(
        context: &Context,
        fqn: &str,
        service: &str,
        type_name: &str,
    ) -> Result<Self, NodeError> {
        let dds =
            |e: rustdds::dds::result::CreateError| NodeError::Dds(format!("{service}: {e:?}"));
        // As rclcpp's services: reliable, volatile, keep-last 10.
        let qos = QosPolicies::from(
            &QosProfile::publisher_default().history(History::KeepLast { depth: 10 }),
        );
        let dp = context.domain_participant();
        let request = dp
            .create_topic(
                format!("rq{fqn}/{service}Request"),
                format!("rcl_interfaces::srv::dds_::{type_name}_Request_"),
                &qos,
                TopicKind::NoKey,
            )
            .map_err(dds)?;
        let reply = dp
            .create_topic(
                format!("rr{fqn}/{service}Reply"),
                format!("rcl_interfaces::srv::dds_::{type_name}_Response_"),
                &qos,
                TopicKind::NoKey,
            )
            .map_err(dds)?;
        let reader = dp
            .create_subscriber(&qos)
            .map_err(dds)?
            .create_simple_datareader_no_key::<RawSample, RawAdapter>(&request, Some(qos.clone()))
            .map_err(dds)?;
        let writer = dp
            .create_publisher(&qos)
            .map_err(dds)?
            .create_datawriter_no_key::<RawSample, RawAdapter>(&reply, Some(qos))
            .map_err(dds)?;
        Ok(DualServer {
            reader,
            writer,
            phantom: PhantomData,
        })
    }

    /// Decoded requests; a sample that is neither form is skipped.
    fn requests(&self) -> impl futures::stream::FusedStream<Item = (ReplyTo, Req)> + '_ {
        self.reader.as_async_stream().filter_map(|r| async move {
            let dcc = r.ok()?;
            let related = dcc.related_sample_identity();
            let (writer, sn) = (dcc.writer_guid, dcc.sequence_number);
            let raw = dcc.into_value();
            decode_request::<Req>(&raw.bytes, raw.encoding, writer, sn, related)
        })
    }

    /// Sends `response` addressed as `to` (a failure, the client gone, is not the node's
    /// problem: ignored).
    fn reply(&self, to: &ReplyTo, response: Resp) {
        let Ok((bytes, related)) = encode_reply(to, &response) else {
            return;
        };
        let options = WriteOptionsBuilder::new()
            .source_timestamp(Timestamp::now())
            .related_sample_identity_opt(related)
            .build();
        let sample = RawSample {
            bytes: Bytes::from(bytes),
            encoding: RepresentationIdentifier::CDR_LE,
        };
        let _ = self.writer.write_with_options(sample, options);
    }
}

/// The six servers.
pub struct ParameterServices {
    get: DualServer<GetParametersRequest, GetParametersResponse>,
    get_types: DualServer<GetParameterTypesRequest, GetParameterTypesResponse>,
    set: DualServer<SetParametersRequest, SetParametersResponse>,
    set_atomically: DualServer<SetParametersRequest, SetParametersAtomicallyResponse>,
    list: DualServer<ListParametersRequest, ListParametersResponse>,
    describe: DualServer<DescribeParametersRequest, DescribeParametersResponse>,
}

impl ParameterServices {
    /// Creates the servers under the node's fully qualified name (the node must have been made
    /// with `start_parameter_services(false)`).
    pub fn new(context: &Context, node: &Node) -> Result<Self, NodeError> {
        let fqn = node.fully_qualified_name();
        let fqn = fqn.as_str();
        Ok(ParameterServices {
            get: DualServer::new(context, fqn, "get_parameters", "GetParameters")?,
            get_types: DualServer::new(context, fqn, "get_parameter_types", "GetParameterTypes")?,
            set: DualServer::new(context, fqn, "set_parameters", "SetParameters")?,
            set_atomically: DualServer::new(
                context,
                fqn,
                "set_parameters_atomically",
                "SetParametersAtomically",
            )?,
            list: DualServer::new(context, fqn, "list_parameters", "ListParameters")?,
            describe: DualServer::new(context, fqn, "describe_parameters", "DescribeParameters")?,
        })
    }

    /// Answers requests until `stop` resolves.
    pub async fn serve(
        &self,
        node: &Node,
        params: &Mutex<ParamSet>,
        stop: impl std::future::Future<Output = ()>,
    ) {
        let get = self.get.requests();
        let get_types = self.get_types.requests();
        let set = self.set.requests();
        let set_atomically = self.set_atomically.requests();
        let list = self.list.requests();
        let describe = self.describe.requests();
        let stop = stop.fuse();
        futures::pin_mut!(stop, get, get_types, set, set_atomically, list, describe);
        loop {
            futures::select! {
                _ = stop => break,
                (to, req) = get.select_next_some() => {
                    let values = req.names.iter().map(|n| {
                        node.get_parameter(n).unwrap_or(ParameterValue::NotSet).into()
                    }).collect();
                    self.get.reply(&to, GetParametersResponse { values });
                },
                (to, req) = get_types.select_next_some() => {
                    let values = req.names.iter().map(|n| {
                        node.get_parameter(n)
                            .map(|v| v.to_parameter_type() as u8)
                            .unwrap_or(raw::ParameterType::NOT_SET)
                    }).collect();
                    self.get_types.reply(&to, GetParameterTypesResponse { values });
                },
                (to, req) = set.select_next_some() => {
                    let results = req.parameter.into_iter().map(|p| {
                        let p = Parameter::from(p);
                        result(set_one(node, &p.name, p.value))
                    }).collect();
                    self.set.reply(&to, SetParametersResponse { results });
                },
                (to, req) = set_atomically.select_next_some() => {
                    let all = req.parameter.into_iter().map(Parameter::from).collect();
                    let result = result(set_atomically_all(node, params, all));
                    self.set_atomically.reply(&to, SetParametersAtomicallyResponse { result });
                },
                (to, req) = list.select_next_some() => {
                    let result = list_names(&node.list_parameters(), &req.prefixes, req.depth);
                    self.list.reply(&to, ListParametersResponse { result });
                },
                (to, req) = describe.select_next_some() => {
                    let values = match params.lock() {
                        Ok(p) => req.names.iter().map(|n| {
                            describe_one(&p, n, node.has_parameter(n))
                        }).collect(),
                        Err(_) => Vec::new(),
                    };
                    self.describe.reply(&to, DescribeParametersResponse { values });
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
        Some(s) if s.read_only() => Err(format!(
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
        if let Some(v) = super::ours(&p.name, &p.value)? {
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

    fn guid(last: u8) -> GUID {
        let mut b = [7u8; 16];
        b[15] = last;
        GUID::from_bytes(b)
    }

    fn cdr<T: Serialize>(v: &T) -> Vec<u8> {
        let mut out = Vec::new();
        rustdds::serialization::to_writer_with_rep_id(
            &mut out,
            v,
            RepresentationIdentifier::CDR_LE,
        )
        .unwrap();
        out
    }

    #[test]
    fn both_request_forms_decode_and_address_their_replies() {
        let req = GetParametersRequest {
            names: vec!["publish_rate".into(), "max_lag".into()],
        };
        let plain = cdr(&req);
        let sn = SequenceNumber::from(5i64);
        // rmw_cyclonedds: uint64 guid (the writer's instance handle), int64 seq, then the
        // request; no related sample identity.
        let mut header = [0u8; 16];
        header[..8].copy_from_slice(&0x1234_5678_9abc_def0u64.to_le_bytes());
        header[8..].copy_from_slice(&3i64.to_le_bytes());
        let cyclone = [&header[..], &plain[..]].concat();
        let (to, r) = decode_request::<GetParametersRequest>(
            &cyclone,
            RepresentationIdentifier::CDR_LE,
            guid(1),
            sn,
            None,
        )
        .unwrap();
        assert_eq!(r.names, req.names);
        assert_eq!(to, ReplyTo::Cyclone { header });
        let resp = GetParametersResponse { values: vec![] };
        let (bytes, related) = encode_reply(&to, &resp).unwrap();
        assert_eq!(&bytes[..16], &header, "the header is copied back verbatim");
        assert_eq!(&bytes[16..], &cdr(&resp)[..]);
        assert!(related.is_none());

        // rmw_fastrtps: the payload alone; the related sample identity names the client's
        // reply reader with an unknown sequence number, which the reply fills in.
        let reader = guid(9);
        let related = SampleIdentity {
            writer_guid: reader,
            sequence_number: SequenceNumber::UNKNOWN,
        };
        let (to, r) = decode_request::<GetParametersRequest>(
            &plain,
            RepresentationIdentifier::CDR_LE,
            guid(1),
            sn,
            Some(related),
        )
        .unwrap();
        assert_eq!(r.names, req.names);
        let expected = SampleIdentity {
            writer_guid: reader,
            sequence_number: sn,
        };
        assert_eq!(to, ReplyTo::Enhanced(expected));
        let (bytes, rsi) = encode_reply(&to, &resp).unwrap();
        assert_eq!(bytes, cdr(&resp));
        assert_eq!(rsi, Some(expected));

        // A plain request without inline QoS (ros2-client's Enhanced client): answered with
        // the request's own sample identity.
        let (to, _) = decode_request::<GetParametersRequest>(
            &plain,
            RepresentationIdentifier::CDR_LE,
            guid(1),
            sn,
            None,
        )
        .unwrap();
        assert_eq!(
            to,
            ReplyTo::Enhanced(SampleIdentity {
                writer_guid: guid(1),
                sequence_number: sn
            })
        );
        // A short plain request that also reads as a 16-byte header and an empty request
        // (ros2-client's Enhanced client, no inline QoS): the plain form.
        let mut short = cdr(&GetParametersRequest {
            names: vec!["frame_id".into()],
        });
        // On the wire the payload is padded to a multiple of 4 (20 bytes here).
        short.resize(short.len().next_multiple_of(4), 0);
        assert!(
            decode_exact::<GetParametersRequest>(&short[16..], RepresentationIdentifier::CDR_LE)
                .is_some()
        );
        let (to, r) = decode_request::<GetParametersRequest>(
            &short,
            RepresentationIdentifier::CDR_LE,
            guid(1),
            sn,
            None,
        )
        .unwrap();
        assert_eq!(r.names, vec!["frame_id".to_string()]);
        assert!(matches!(to, ReplyTo::Enhanced(_)), "{to:?}");
        // Neither form: skipped.
        assert!(
            decode_request::<GetParametersRequest>(
                &[0xff; 7],
                RepresentationIdentifier::CDR_LE,
                guid(1),
                sn,
                None
            )
            .is_none()
        );
    }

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
