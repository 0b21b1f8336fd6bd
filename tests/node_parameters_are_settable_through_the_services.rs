//! TEST GOAL: the node's parameters (DESIGN.md §4) are read and set at run time through the
//! ROS 2 parameter services from a second ros2-client node (the same DDS implementation and
//! client library as the node, so this checks what the six services answer, not wire
//! compatibility; that is the acceptance test
//! tests/node_parameters_answer_cyclone_and_fast_dds_clients.rs, with a Cyclone DDS client in
//! the rmw_cyclonedds form and rclpy on Fast DDS): a value from the params YAML file (`/**: ros__parameters:`) is what get_parameters returns; a valid
//! publish_rate is accepted and takes effect (windows of 1e-4 s steps shrink from 100 to 50
//! steps at 200 Hz); out-of-range values are refused with a reason naming the parameter and its
//! range, and the value in force stays. describe_parameters returns the descriptions,
//! read-only flags and ranges of crates/engine/src/params.rs (rcl_interfaces/ParameterDescriptor:
//! floating_point_range for doubles, integer_range for integers), list_parameters and
//! get_parameter_types agree with them, and the read-only frame_id is refused.
//! Inside scripts/isolated (scripts/test), domain 23.

mod common;

use gearbox_twin::msgs::{self, RosMessage};
use ros2_client::parameters::raw::ParameterType;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, SetParametersRequest, SetParametersResponse,
};
use ros2_client::{
    Context, ContextOptions, Message, Name, Node, NodeName, NodeOptions, Parameter, ParameterValue,
    ServiceMapping, ServiceTypeName, service::Client,
};
use std::time::{Duration, Instant};

const DOMAIN: u16 = 23;

fn call<Req: Message + Clone + 'static, Resp: Message + 'static>(
    client: &Client<Req, Resp>,
    req: Req,
) -> Resp {
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut id = None;
    while Instant::now() < deadline {
        if id.is_none() {
            id = client.send_request(req.clone()).ok();
        }
        if let Ok(Some((rid, resp))) = client.receive_response()
            && Some(rid) == id
        {
            return resp;
        }
        std::thread::sleep(Duration::from_millis(20));
        // Resend once a second until the service is discovered.
        if deadline.duration_since(Instant::now()).as_millis() % 1000 < 25 {
            id = None;
        }
    }
    panic!("no response from the parameter service");
}

fn client<Req: Message + Clone + 'static, Resp: Message + 'static>(
    node: &mut Node,
    service: &str,
    type_name: &str,
) -> Client<Req, Resp> {
    let qos = ros2_client::QosProfile::publisher_default();
    node.create_client(
        ServiceMapping::Enhanced,
        &Name::parse(&format!("/gearbox_twin/{service}")).unwrap(),
        &ServiceTypeName::new("rcl_interfaces", type_name),
        qos.clone(),
        qos,
    )
    .unwrap()
}

fn services(
    node: &mut Node,
) -> (
    Client<GetParametersRequest, GetParametersResponse>,
    Client<SetParametersRequest, SetParametersResponse>,
) {
    (
        client(node, "get_parameters", "GetParameters"),
        client(node, "set_parameters", "SetParameters"),
    )
}

fn get(client: &Client<GetParametersRequest, GetParametersResponse>, name: &str) -> ParameterValue {
    let r = call(
        client,
        GetParametersRequest {
            names: vec![name.into()],
        },
    );
    ParameterValue::from(r.values[0].clone())
}

fn set(
    client: &Client<SetParametersRequest, SetParametersResponse>,
    name: &str,
    value: ParameterValue,
) -> (bool, String) {
    let r = call(
        client,
        SetParametersRequest {
            parameter: vec![
                Parameter {
                    name: name.into(),
                    value,
                }
                .into(),
            ],
        },
    );
    (r.results[0].successful, r.results[0].reason.clone())
}

#[test]
fn parameters_get_and_set_through_the_services_from_a_second_node() {
    common::require_isolated();
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("params.yaml");
    std::fs::write(
        &params,
        "/**:\n  ros__parameters:\n    residuals:\n      threshold: 0.25\n",
    )
    .unwrap();
    let _node = common::Terminated(
        common::twin_run(&DOMAIN.to_string())
            .args(["--demo", "--params-file"])
            .arg(&params)
            .spawn()
            .unwrap(),
    );
    let context = Context::with_options(ContextOptions::new().domain_id(DOMAIN)).unwrap();
    let mut node = context
        .new_node(
            NodeName::new("/", "param_client").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    let topic = node
        .create_topic(
            &Name::new("/", "bearing_loads").unwrap(),
            msgs::BearingLoads::INFO.type_name(),
            &gearbox_twin::node::qos(),
        )
        .unwrap();
    let loads = node
        .create_subscription::<msgs::BearingLoads>(&topic, None)
        .unwrap();
    let (getc, setc) = services(&mut node);
    let describec: Client<DescribeParametersRequest, DescribeParametersResponse> =
        client(&mut node, "describe_parameters", "DescribeParameters");
    let listc: Client<ListParametersRequest, ListParametersResponse> =
        client(&mut node, "list_parameters", "ListParameters");
    let typesc: Client<GetParameterTypesRequest, GetParameterTypesResponse> =
        client(&mut node, "get_parameter_types", "GetParameterTypes");
    let spinner = node.spinner().unwrap();
    std::thread::spawn(move || futures::executor::block_on(spinner.spin()));

    assert_eq!(
        get(&getc, "residuals.threshold"),
        ParameterValue::Double(0.25),
        "from the params file"
    );
    assert_eq!(get(&getc, "publish_rate"), ParameterValue::Double(100.0));
    // Descriptors: description, range and read-only flag from crates/engine/src/params.rs.
    let names: Vec<String> = [
        "publish_rate",
        "errors.sun_thickness.first_tooth",
        "frame_id",
        "use_sim_time",
    ]
    .map(String::from)
    .to_vec();
    let d = call(
        &describec,
        DescribeParametersRequest {
            names: names.clone(),
        },
    )
    .values;
    assert_eq!(d.len(), 4);
    assert_eq!(d[0].name, "publish_rate");
    assert_eq!(d[0].r#type, ParameterType::DOUBLE);
    assert!(
        d[0].description
            .starts_with("Publish windows per second [Hz]"),
        "{}",
        d[0].description
    );
    assert_eq!(d[0].additional_constraints, "1 <= value <= 1000 Hz");
    assert!(!d[0].read_only);
    assert_eq!(d[0].floating_point_range.len(), 1);
    assert_eq!(
        (
            d[0].floating_point_range[0].from_value,
            d[0].floating_point_range[0].to_value
        ),
        (1.0, 1000.0)
    );
    assert!(d[0].integer_range.is_empty());
    // An integer range, sized to the 27-tooth sun of the preset.
    assert_eq!(d[1].r#type, ParameterType::INTEGER);
    assert!(d[1].floating_point_range.is_empty());
    assert_eq!(
        (
            d[1].integer_range[0].from_value,
            d[1].integer_range[0].to_value
        ),
        (0, 26)
    );
    assert!(d[2].read_only && d[2].r#type == ParameterType::STRING);
    assert!(d[3].description.contains("/clock"), "{}", d[3].description);
    let types = call(&typesc, GetParameterTypesRequest { names }).values;
    assert_eq!(
        types,
        vec![
            ParameterType::DOUBLE,
            ParameterType::INTEGER,
            ParameterType::STRING,
            ParameterType::BOOL
        ]
    );
    let listed = call(
        &listc,
        ListParametersRequest {
            prefixes: vec!["solver".into()],
            depth: 0,
        },
    )
    .result;
    assert_eq!(listed.names, vec!["solver.hht_alpha", "solver.time_step"]);
    assert_eq!(listed.prefixes, vec!["solver"]);
    let all = call(
        &listc,
        ListParametersRequest {
            prefixes: vec![],
            depth: 0,
        },
    )
    .result;
    assert_eq!(
        all.names.len(),
        39,
        "38 of ours (hardware_id, identify.*, input_source, joint_state.* and measured.* too) and use_sim_time: {:?}",
        all.names
    );
    // Read-only: refused, and the value stays.
    let (ok, reason) = set(&setc, "frame_id", ParameterValue::String("other".into()));
    assert!(!ok && reason.contains("read-only"), "{reason}");
    assert_eq!(
        get(&getc, "frame_id"),
        ParameterValue::String("gearbox".into())
    );
    // Out of range: refused, naming the parameter and its range; the value stays.
    let (ok, reason) = set(&setc, "publish_rate", ParameterValue::Double(0.0));
    assert!(!ok);
    assert!(
        reason.contains("publish_rate") && reason.contains("1 <= value <= 1000 Hz"),
        "{reason}"
    );
    let (ok, reason) = set(
        &setc,
        "errors.planet_tangential",
        ParameterValue::DoubleArray(vec![0.0; 5]),
    );
    assert!(
        !ok && reason.contains("at most one entry per planet (4)"),
        "{reason}"
    );
    assert_eq!(get(&getc, "publish_rate"), ParameterValue::Double(100.0));
    // Valid: accepted, and the windows follow.
    let (ok, reason) = set(&setc, "publish_rate", ParameterValue::Double(200.0));
    assert!(ok, "{reason}");
    assert_eq!(get(&getc, "publish_rate"), ParameterValue::Double(200.0));
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut counts = Vec::new();
    while Instant::now() < deadline {
        while let Ok(Some((m, _))) = loads.take() {
            counts.push(m.window.step_count);
        }
        if counts.iter().rev().take(5).filter(|&&c| c == 50).count() == 5 {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        counts.contains(&100),
        "windows of 100 steps (1e-4 s at 100 Hz) before: {counts:?}"
    );
    assert_eq!(
        counts.iter().rev().take(5).collect::<Vec<_>>(),
        vec![&50; 5],
        "{counts:?}"
    );
}
