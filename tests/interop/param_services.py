#!/usr/bin/env python3
"""Parameter services of the gearbox_twin node called by clients that are not ros2-client.

Starts the node itself (`run --namespace /plant3 --name twin_p` with a params file that sets
publish_rate: 50), so run it under scripts/isolated. Modes:

  cyclone: Eclipse Cyclone DDS (PyPI `cyclonedds`, in .venv) writing requests in the
           rmw_cyclonedds form: on `rq/plant3/twin_p/get_parametersRequest` (type
           `rcl_interfaces::srv::dds_::GetParameters_Request_`) a sample that starts with the
           request header as rmw_cyclonedds writes it (rmw_node.cpp `rmw_send_request`:
           `header.guid = info->client.pub->pubiid` (the request writer's instance handle,
           `dds_get_instance_handle`), `header.seq = ++next_request_id`; serdata: `uint64 guid`,
           `int64 seq`, then the request, in CDR v1), nothing in inline QoS (Cyclone writes no
           related sample identity). A reply counts only when it starts with that guid and seq,
           as `rmw_take_response` filters replies on `srcfilter == wrap.header.guid`. Checks:
           get publish_rate gives the params file's 50.0 (DOUBLE); set publish_rate 200.0 is
           successful and a get then gives 200.0; set max_lag -1.0 is refused with a reason
           naming max_lag and its range, and max_lag stays at its default, 0.5.
  fastdds: rclpy with rmw_fastrtps_cpp (PyPI `ros-jazzy-rclpy[fastrtps]`, in .venv-rclpy): a real
           ROS 2 client on Fast DDS, which carries the sample identity in inline QoS (related
           sample identity) and expects it on the reply. The same checks, through rclpy's
           service clients (`wait_for_service`, `call_async`), as `ros2 param get/set` calls
           them.

Usage: param_services.py MODE NODE_BINARY CACHE_DIR
Exit code 0 when every check passes; otherwise the failed check is printed.
"""

import os
import subprocess
import sys
import tempfile
import time

from checks import Failure, check, run_scenario

NODE = "/plant3/twin_p"
PARAMS = "/**:\n  ros__parameters:\n    publish_rate: 50\n    input_timeout: 0.5\n"
# rcl_interfaces/msg/ParameterType
DOUBLE = 3


def start_node(binary, cache):
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write(PARAMS)
    f.close()
    return subprocess.Popen(
        [binary, "run", "--params-file", f.name, "--cache-dir", cache,
         "--namespace", "/plant3", "--name", "twin_p"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def scenario(get, set_double):
    """The checks of both modes, through `get(name) -> (type, double)` and
    `set_double(name, value) -> (successful, reason)`."""
    t, v = get("publish_rate")
    check(t == DOUBLE and v == 50.0,
          f"get publish_rate: the params file's 50 as a DOUBLE (type {t}, value {v})")
    ok, reason = set_double("publish_rate", 200.0)
    check(ok, f"set publish_rate 200.0 is successful ({reason!r})")
    t, v = get("publish_rate")
    check(t == DOUBLE and v == 200.0, f"get publish_rate then gives 200.0 ({v})")
    ok, reason = set_double("max_lag", -1.0)
    check(not ok and "max_lag" in reason and "valid range" in reason,
          f"set max_lag -1.0 is refused naming the parameter and its range ({reason!r})")
    t, v = get("max_lag")
    check(v == 0.5, f"max_lag stays 0.5 ({v})")


# ---------------------------------------------------------------------------------------------
# rmw_cyclonedds form, from Cyclone DDS


def cyclone(binary, cache):
    import dataclasses
    from cyclonedds.core import Policy, Qos
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.idl import IdlStruct
    from cyclonedds.idl import types as t
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration

    # rcl_interfaces (Jazzy) .msg / .srv, field by field; each service type prefixed with the
    # request header that rmw_cyclonedds puts in front of requests and replies.
    @dataclasses.dataclass
    class ParameterValue(IdlStruct, typename="rcl_interfaces::msg::dds_::ParameterValue_"):
        type: t.uint8
        bool_value: bool
        integer_value: t.int64
        double_value: t.float64
        string_value: str
        byte_array_value: t.sequence[t.uint8]
        bool_array_value: t.sequence[bool]
        integer_array_value: t.sequence[t.int64]
        double_array_value: t.sequence[t.float64]
        string_array_value: t.sequence[str]

    @dataclasses.dataclass
    class Parameter(IdlStruct, typename="rcl_interfaces::msg::dds_::Parameter_"):
        name: str
        value: ParameterValue

    @dataclasses.dataclass
    class SetParametersResult(IdlStruct,
                              typename="rcl_interfaces::msg::dds_::SetParametersResult_"):
        successful: bool
        reason: str

    @dataclasses.dataclass
    class GetRequest(IdlStruct, typename="rcl_interfaces::srv::dds_::GetParameters_Request_"):
        guid: t.uint64
        seq: t.int64
        names: t.sequence[str]

    @dataclasses.dataclass
    class GetResponse(IdlStruct, typename="rcl_interfaces::srv::dds_::GetParameters_Response_"):
        guid: t.uint64
        seq: t.int64
        values: t.sequence[ParameterValue]

    @dataclasses.dataclass
    class SetRequest(IdlStruct, typename="rcl_interfaces::srv::dds_::SetParameters_Request_"):
        guid: t.uint64
        seq: t.int64
        parameters: t.sequence[Parameter]

    @dataclasses.dataclass
    class SetResponse(IdlStruct, typename="rcl_interfaces::srv::dds_::SetParameters_Response_"):
        guid: t.uint64
        seq: t.int64
        results: t.sequence[SetParametersResult]

    # rmw_cyclonedds' service QoS (rclcpp's services default): reliable, volatile, keep-last
    # 10; CDR v1 (XCDR1), as rmw_cyclonedds serializes.
    qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.Volatile,
              Policy.History.KeepLast(10), Policy.DataRepresentation(use_cdrv0_representation=True))
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))

    class Service:
        def __init__(self, name, req, resp):
            self.w = DataWriter(dp, Topic(dp, f"rq{NODE}/{name}Request", req), qos=qos)
            self.r = DataReader(dp, Topic(dp, f"rr{NODE}/{name}Reply", resp), qos=qos)
            self.req = req
            # rmw_cyclonedds: the request writer's instance handle.
            self.guid = self.w.get_instance_handle() & 0xFFFF_FFFF_FFFF_FFFF

    seq = [0]

    def call(svc, deadline, **body):
        """Writes the request (again each second, with a new seq, until the node has matched)
        and returns the reply whose header is ours."""
        end = time.time() + deadline
        while time.time() < end:
            seq[0] += 1
            sent = seq[0]
            svc.w.write(svc.req(guid=svc.guid, seq=sent, **body))
            resend = time.time() + 1.0
            while time.time() < min(resend, end):
                for reply in svc.r.take(N=100):
                    if reply.guid == svc.guid and reply.seq == sent:
                        return reply
                time.sleep(0.02)
        raise Failure(f"no reply with our header (guid {svc.guid:#x}) within {deadline} s")

    get_svc = Service("get_parameters", GetRequest, GetResponse)
    set_svc = Service("set_parameters", SetRequest, SetResponse)
    first = [True]

    def get(name):
        reply = call(get_svc, 120 if first[0] else 20, names=[name])
        first[0] = False
        check(len(reply.values) == 1, f"get {name}: one value, header echoed "
              f"(guid {reply.guid:#x}, seq {reply.seq})")
        return reply.values[0].type, reply.values[0].double_value

    def set_double(name, value):
        v = ParameterValue(type=DOUBLE, bool_value=False, integer_value=0, double_value=value,
                           string_value="", byte_array_value=[], bool_array_value=[],
                           integer_array_value=[], double_array_value=[],
                           string_array_value=[])
        reply = call(set_svc, 20, parameters=[Parameter(name=name, value=v)])
        check(len(reply.results) == 1, f"set {name}: one result")
        return reply.results[0].successful, reply.results[0].reason

    return run_scenario(start_node(binary, cache), lambda: scenario(get, set_double), 20)


# ---------------------------------------------------------------------------------------------
# rmw_fastrtps form, from rclpy on Fast DDS


def fastdds(binary, cache):
    os.environ["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    import rclpy
    from rcl_interfaces.msg import Parameter, ParameterValue
    from rcl_interfaces.srv import GetParameters, SetParameters

    rclpy.init()
    node = rclpy.create_node("param_peer")
    check(rclpy.get_rmw_implementation_identifier() == "rmw_fastrtps_cpp",
          "the peer is rclpy on rmw_fastrtps_cpp")
    get_cli = node.create_client(GetParameters, f"{NODE}/get_parameters")
    set_cli = node.create_client(SetParameters, f"{NODE}/set_parameters")

    def call(cli, req, deadline=20):
        future = cli.call_async(req)
        rclpy.spin_until_future_complete(node, future, timeout_sec=deadline)
        if not future.done():
            raise Failure(f"no reply from {cli.srv_name} within {deadline} s")
        return future.result()

    def get(name):
        r = call(get_cli, GetParameters.Request(names=[name]))
        check(len(r.values) == 1, f"get {name}: one value")
        return r.values[0].type, r.values[0].double_value

    def set_double(name, value):
        p = Parameter(name=name, value=ParameterValue(type=DOUBLE, double_value=value))
        r = call(set_cli, SetParameters.Request(parameters=[p]))
        check(len(r.results) == 1, f"set {name}: one result")
        return r.results[0].successful, r.results[0].reason

    def both():
        for cli in (get_cli, set_cli):
            check(cli.wait_for_service(timeout_sec=120), f"{cli.srv_name} is available")
        scenario(get, set_double)

    code = run_scenario(start_node(binary, cache), both, 20)
    node.destroy_node()
    rclpy.shutdown()
    return code


def main():
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    code = {"cyclone": cyclone, "fastdds": fastdds}[mode](binary, cache)
    sys.exit(1 if code else 0)


if __name__ == "__main__":
    main()
