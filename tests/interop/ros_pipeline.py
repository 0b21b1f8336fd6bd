#!/usr/bin/env python3
"""Issue 18 checks against an independent DDS peer (Eclipse Cyclone DDS, PyPI `cyclonedds`).

Types come from msg/*.msg through ROS 2's own parser (see cyclone_peer.py, whose loader this
reuses), so every DDS type name is the one ROS 2 uses, and Cyclone matches endpoints on type
names (rustdds does not, which once hid a wrong /clock type). Starts the node(s) itself, so
run it under scripts/isolated. Modes:

  sim-clock: a node with use_sim_time: true; the peer publishes /clock as
             rosgraph_msgs::msg::dds_::Clock_ with rclcpp's ClockQoS (best-effort, keep-last 1)
             from 1000 s at half the wall rate, and operating points stamped on it. Windows
             arrive stamped on that time line (never past the latest /clock published, nowhere
             near the wall clock); when /clock stands still no further window comes (after the
             in-flight ones drain); when it resumes, windows resume after the frozen time.
  qos:       a best-effort (sensor-data) operating_point writer alone drives the node (windows
             not flagged STALE_INPUT, status RUNNING), then, after the node went STALE, a
             reliable one alone does; best-effort measured loads give residuals; a reliable
             transient-local manufacturing_errors writer is accepted (its error set is
             reported in status) with the QoS status OK; a best-effort manufacturing_errors
             writer, which the reliable error reader must refuse, is reported on /diagnostics
             (`<node>: qos` WARN naming the topic and RELIABILITY).

  names:     two nodes in two namespaces, /plant1/twin_a (hardware_id "gearbox A17" from its
             params file) and /plant2/twin_b (hardware_id default: the configuration's name),
             inside one network namespace. Only plant1 is fed: on /diagnostics its statuses
             are named `/plant1/twin_a: engine` etc. with its hardware_id and it is RUNNING,
             while `/plant2/twin_b: engine` is not; no status keeps the fixed `gearbox_twin:`
             prefix. Measured loads with planet 1 15 % over plant1's prediction raise
             `/plant1/twin_a: residuals` to WARN (the residual alarm threshold is 0.1), 60 %
             over to ERROR (beyond twice it), and plant2's residual status stays OK.

  rosout:    a node /plant1/twin_a. A transient-local /parameter_events reader (types
             rcl_interfaces::msg::dds_::ParameterEvent_ written here from rcl_interfaces' .msg)
             gets the node's `new_parameters` event, node `/plant1/twin_a`, with every parameter
             (ours, hardware_id among them, and use_sim_time). A NaN speed makes the node warn on
             /rosout (rcl_interfaces::msg::dds_::Log_): logger name `plant1.twin_a` (as rcl
             names it), function `gearbox_twin::node::twin_loop`, file src/node/mod.rs.

Usage: ros_pipeline.py MODE NODE_BINARY CACHE_DIR
"""

import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cyclone_peer as cp  # noqa: E402
from cyclone_peer import T, check, Failure, ns_of, default  # noqa: E402

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

# rclcpp's ClockQoS and SensorDataQoS: best-effort, volatile, keep-last 1 / 5.
CLOCK_QOS = Qos(Policy.Reliability.BestEffort, Policy.Durability.Volatile, Policy.History.KeepLast(1))
SENSOR_QOS = Qos(Policy.Reliability.BestEffort, Policy.Durability.Volatile, Policy.History.KeepLast(5))
RELIABLE = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.Volatile,
               Policy.History.KeepLast(10))
LATCHED = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.TransientLocal,
              Policy.History.KeepLast(1))
READER = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100))

T0 = 1_000_000_000_000  # /clock starts at 1000 s
TICK = 0.01  # wall seconds between ticks
CLOCK_STEP = 5_000_000  # /clock advance per tick [ns]: half the wall rate


def start_node(binary, cache, params, *args):
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write(params)
    f.close()
    return subprocess.Popen([binary, "run", "--params-file", f.name, "--cache-dir", cache, *args],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def stop_node(proc):
    proc.send_signal(signal.SIGTERM)
    try:
        out, _ = proc.communicate(timeout=20)
        return proc.returncode, out
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        return "killed", out


def finish(proc, code):
    """Stops the node after a scenario (code 0: its checks held), prints its output if anything
    failed, and returns the scenario's exit code (non-zero also when the node did not exit 0)."""
    rc, out = stop_node(proc)
    if code or rc != 0:
        print("---- node output ----\n" + out[-4000:])
    if code == 0 and rc == 0:
        print("  ok: SIGTERM shuts the node down with exit code 0")
    return code or (rc != 0)


def op_msg(stamp_ns):
    return T["OperatingPoint"](
        header=T["Header"](stamp=T["Time"](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9),
                           frame_id=""),
        input_speed=169.65, input_torque=1412.0)


class Readers:
    def __init__(self, dp, ns=""):
        self.r = {}
        for name, typ in [("bearing_loads", "BearingLoads"), ("status", "TwinStatus"),
                          ("residuals", "LoadResiduals")]:
            self.r[name] = DataReader(dp, Topic(dp, f"rt{ns}/{name}", T[typ]), qos=READER)
        self.r["diagnostics"] = DataReader(
            dp, Topic(dp, "rt/diagnostics", T["DiagnosticArray"]), qos=READER)
        self.got = {k: [] for k in self.r}

    def poll(self):
        for k, r in self.r.items():
            self.got[k].extend(r.take(N=1000))


def sim_clock(binary, cache):
    params = "/**:\n  ros__parameters:\n    use_sim_time: true\n    input_timeout: 60.0\n"
    proc = start_node(binary, cache, params)
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    clock_w = DataWriter(dp, Topic(dp, "rt/clock", T["Clock"], qos=CLOCK_QOS), qos=CLOCK_QOS)
    op_w = DataWriter(dp, Topic(dp, "rt/operating_point", T["OperatingPoint"], qos=RELIABLE),
                      qos=RELIABLE)
    rd = Readers(dp)
    clock = T0
    seen = []  # (start, end, latest /clock published when received)

    def tick(running):
        nonlocal clock
        if running:
            clock += CLOCK_STEP
            clock_w.write(T["Clock"](clock=T["Time"](sec=clock // 10**9, nanosec=clock % 10**9)))
        op_w.write(op_msg(clock))
        for m in rd.r["bearing_loads"].take(N=1000):
            start = ns_of(m.header.stamp)
            seen.append((start, start + ns_of(m.window.duration), clock))
        time.sleep(TICK)

    try:
        deadline = time.time() + 120
        while not seen and time.time() < deadline:
            tick(True)
        check(seen, "bearing_loads windows arrive under use_sim_time driven by a Cyclone Clock_")
        first_clock = clock
        while clock < first_clock + 1_500_000_000:
            tick(True)
        wall = time.time_ns()
        bad = [w for w in seen if not (w[0] >= T0 and w[1] <= w[2])]
        check(not bad, f"{len(seen)} windows stamped on /clock, none past the latest /clock "
                       f"published (first {seen[0]}, wall {wall} ns); bad: {bad[:3]}")
        check(abs(seen[-1][1] - wall) > 10**18, "stamps are sim time, not wall time")
        check(seen[-1][1] - seen[0][1] > 0, "model time advances with /clock")
        frozen = clock
        for _ in range(100):
            tick(False)
        drained = len(seen)
        for _ in range(200):
            tick(False)
        check(len(seen) == drained and all(w[1] <= frozen for w in seen),
              f"no window while /clock stands still at {frozen} ns ({len(seen) - drained} came)")
        deadline = time.time() + 60
        while len(seen) < drained + 5 and time.time() < deadline:
            tick(True)
        check(len(seen) >= drained + 5 and all(w[1] > frozen and w[1] <= w[2]
                                               for w in seen[drained:]),
              "windows resume on /clock after it resumes")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    return finish(proc, code)


def qos_status(diag):
    for s in diag.status:
        if s.name.endswith(": qos"):
            return s
    return None


def wait(rd, pred, seconds, feed=None):
    end = time.time() + seconds
    while time.time() < end:
        if feed:
            feed()
        rd.poll()
        for k, msgs in rd.got.items():
            for m in msgs:
                if pred(k, m):
                    return m
        time.sleep(0.02)
    return None


def qos(binary, cache):
    params = "/**:\n  ros__parameters:\n    input_timeout: 0.3\n    max_lag: 0.2\n"
    proc = start_node(binary, cache, params)
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    op_topic = Topic(dp, "rt/operating_point", T["OperatingPoint"])
    be_w = DataWriter(dp, op_topic, qos=SENSOR_QOS)
    rd = Readers(dp)
    try:
        def be_feed():
            be_w.write(op_msg(time.time_ns()))
        w = wait(rd, lambda k, m: k == "bearing_loads" and m.window.flags & 1 == 0, 120, be_feed)
        check(w is not None, "a best-effort (sensor-data) operating_point writer drives the node")
        s = wait(rd, lambda k, m: k == "status" and m.state == 1, 10, be_feed)
        check(s is not None, "status RUNNING on best-effort input")
        # Best-effort measured loads: a residual comes back.
        meas_w = DataWriter(dp, Topic(dp, "rt/measured/bearing_loads", T["BearingLoads"]),
                            qos=SENSOR_QOS)
        rd.got = {k: [] for k in rd.got}
        w = wait(rd, lambda k, m: k == "bearing_loads", 10, be_feed)
        check(w is not None, "windows keep coming")

        def meas_feed():
            be_feed()
            meas_w.write(w)
        r = wait(rd, lambda k, m: k == "residuals", 10, meas_feed)
        check(r is not None, "best-effort measured/bearing_loads give residuals")
        d = wait(rd, lambda k, m: k == "diagnostics" and qos_status(m) is not None, 5)
        check(d is not None and qos_status(d).level == 0,
              f"QoS status OK with compatible writers ({d and qos_status(d).message})")
        # The best-effort writer stops: STALE; then a reliable writer alone drives the node.
        rd.got = {k: [] for k in rd.got}
        s = wait(rd, lambda k, m: k == "status" and m.state == 2, 10)
        check(s is not None, "STALE once the best-effort writer stops")
        rel_w = DataWriter(dp, op_topic, qos=RELIABLE)
        rd.got = {k: [] for k in rd.got}

        def rel_feed():
            rel_w.write(op_msg(time.time_ns()))
        s = wait(rd, lambda k, m: k == "status" and m.state == 1, 20, rel_feed)
        check(s is not None, "a reliable operating_point writer alone drives the node (RUNNING)")
        w = wait(rd, lambda k, m: k == "bearing_loads" and m.window.flags & 1 == 0, 10, rel_feed)
        check(w is not None, "windows not STALE_INPUT on reliable input")
        # A reliable transient-local error writer (latched) is accepted.
        errors_topic = Topic(dp, "rt/manufacturing_errors", T["ManufacturingErrors"])
        latched = DataWriter(dp, errors_topic, qos=LATCHED)
        e = default(T["ManufacturingErrors"])
        e.header = T["Header"](stamp=cp.stamp_now(), frame_id="")
        e.planet_tangential = [25e-6]
        time.sleep(0.5)
        latched.write(e)
        s = wait(rd, lambda k, m: k == "status" and list(m.errors.planet_tangential) == [25e-6],
                 10, rel_feed)
        check(s is not None, "a reliable transient-local error set is applied (status)")
        # A best-effort error writer: refused by the reliable error reader, and reported.
        bad = DataWriter(dp, errors_topic, qos=SENSOR_QOS)
        d = wait(rd, lambda k, m: k == "diagnostics" and qos_status(m) is not None
                 and qos_status(m).level == 1, 10, rel_feed)
        check(d is not None, "a best-effort manufacturing_errors writer gives a QoS WARN")
        msg = qos_status(d).message
        check("`manufacturing_errors`" in msg and "RELIABILITY" in msg
              and "offered best-effort" in msg and "requested reliable" in msg,
              f"the QoS status names the topic and the policy: {msg}")
        e.planet_tangential = [99e-6]
        bad.write(e)
        s = wait(rd, lambda k, m: k == "status" and list(m.errors.planet_tangential) == [99e-6],
                 2, rel_feed)
        check(s is None, "the refused writer's error set never arrives")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    return finish(proc, code)


def names(binary, cache):
    common = "    input_timeout: 0.5\n    max_lag: 0.2\n"
    a = start_node(binary, cache,
                   "/**:\n  ros__parameters:\n" + common + "    hardware_id: gearbox A17\n",
                   "--namespace", "/plant1", "--name", "twin_a")
    b = start_node(binary, cache, "/**:\n  ros__parameters:\n" + common,
                   "--namespace", "/plant2", "--name", "twin_b")
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    op_w = DataWriter(dp, Topic(dp, "rt/plant1/operating_point", T["OperatingPoint"]),
                      qos=RELIABLE)
    meas_w = DataWriter(dp, Topic(dp, "rt/plant1/measured/bearing_loads", T["BearingLoads"]),
                        qos=RELIABLE)
    rd = Readers(dp, "/plant1")

    def feed():
        op_w.write(op_msg(time.time_ns()))

    def statuses(d):
        return {s.name: s for s in d.status}
    try:
        w = wait(rd, lambda k, m: k == "bearing_loads" and m.window.flags & 1 == 0, 120, feed)
        check(w is not None, "plant1's twin publishes windows under /plant1")
        both = {}

        def seen_both(k, m):
            if k != "diagnostics":
                return False
            for name, st in statuses(m).items():
                both[name] = st
            return ("/plant1/twin_a: engine" in both and "/plant2/twin_b: engine" in both
                    and both["/plant1/twin_a: engine"].message.startswith("RUNNING"))
        d = wait(rd, seen_both, 30, feed)
        check(d is not None, f"/diagnostics carries both nodes' statuses: {sorted(both)}")
        check(not any(n.startswith("gearbox_twin:") for n in both),
              "no status keeps the fixed `gearbox_twin:` prefix")
        for suffix in ["engine", "inputs", "qos", "residuals"]:
            check(f"/plant1/twin_a: {suffix}" in both and f"/plant2/twin_b: {suffix}" in both,
                  f"`<node>: {suffix}` named after each node's fully qualified name")
        a_engine, b_engine = both["/plant1/twin_a: engine"], both["/plant2/twin_b: engine"]
        check(a_engine.hardware_id == "gearbox A17",
              f"plant1's hardware_id from its params file ({a_engine.hardware_id!r})")
        check(b_engine.hardware_id == "OH-58 Kiowa planetary, 4 planets",
              f"plant2's hardware_id defaults to the configuration's name ({b_engine.hardware_id!r})")
        check(a_engine.level == 0 and not b_engine.message.startswith("RUNNING"),
              f"told apart: plant1 {a_engine.message.split(':')[0]} (fed), "
              f"plant2 {b_engine.message.split(':')[0]} (not fed)")

        def residual_level(level, factor):
            rd.got = {k: [] for k in rd.got}
            w = wait(rd, lambda k, m: k == "bearing_loads", 10, feed)
            m = w
            m.header.stamp = T["Time"](sec=m.header.stamp.sec,
                                       nanosec=min(m.header.stamp.nanosec + 1_000_000, 999_999_999))
            m.planets[0].mean_magnitude *= factor
            meas_w.write(m)
            got = {}

            def pred(k, x):
                if k != "diagnostics":
                    return False
                st = statuses(x)
                if "/plant1/twin_a: residuals" in st:
                    got["a"] = st["/plant1/twin_a: residuals"]
                if "/plant2/twin_b: residuals" in st:
                    got["b"] = st["/plant2/twin_b: residuals"]
                # Each node publishes its own DiagnosticArray: wait for both.
                return "a" in got and got["a"].level == level and "b" in got
            d = wait(rd, pred, 10, feed)
            return d, got
        d, got = residual_level(1, 1.15)
        check(d is not None, f"planet 1 15 % over: `/plant1/twin_a: residuals` WARN "
                             f"({got.get('a') and got['a'].message})")
        check("planet 1 normalised residual" in got["a"].message, "the breach is named")
        d, got = residual_level(2, 1.6)
        check(d is not None, f"planet 1 60 % over: ERROR ({got.get('a') and got['a'].message})")
        check(got.get("b") is not None and got["b"].level == 0,
              "plant2's residual status stays OK")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    rcs = []
    for name, proc in [("twin_a", a), ("twin_b", b)]:
        rc, out = stop_node(proc)
        rcs.append(rc)
        if code or rc != 0:
            print(f"---- {name} output ----\n" + out[-3000:])
    if code == 0 and rcs == [0, 0]:
        print("  ok: SIGTERM shuts the node down with exit code 0")
    return code or rcs != [0, 0]


def rcl_types():
    """rcl_interfaces/msg/{Log, ParameterValue, Parameter, ParameterEvent}, field by field from
    rcl_interfaces' .msg files (Jazzy), named as ROS 2 names them on DDS."""
    import dataclasses
    from cyclonedds.idl import IdlStruct
    from cyclonedds.idl import types as t

    @dataclasses.dataclass
    class Log(IdlStruct, typename="rcl_interfaces::msg::dds_::Log_"):
        stamp: T["Time"]
        level: t.uint8
        name: str
        msg: str
        file: str
        function: str
        line: t.uint32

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
    class ParameterEvent(IdlStruct, typename="rcl_interfaces::msg::dds_::ParameterEvent_"):
        stamp: T["Time"]
        node: str
        new_parameters: t.sequence[Parameter]
        changed_parameters: t.sequence[Parameter]
        deleted_parameters: t.sequence[Parameter]

    return Log, ParameterEvent


def rosout(binary, cache):
    Log, ParameterEvent = rcl_types()
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    latched_reader = Qos(Policy.Reliability.Reliable(duration(seconds=1)),
                         Policy.Durability.TransientLocal, Policy.History.KeepLast(1000))
    logs = DataReader(dp, Topic(dp, "rt/rosout", Log), qos=latched_reader)
    events = DataReader(dp, Topic(dp, "rt/parameter_events", ParameterEvent), qos=latched_reader)
    proc = start_node(binary, cache, "/**:\n  ros__parameters:\n    input_timeout: 0.5\n",
                      "--namespace", "/plant1", "--name", "twin_a")
    op_w = DataWriter(dp, Topic(dp, "rt/plant1/operating_point", T["OperatingPoint"]),
                      qos=RELIABLE)
    rd = Readers(dp, "/plant1")
    got_logs, got_events = [], []

    def poll():
        got_logs.extend(logs.take(N=1000))
        got_events.extend(events.take(N=1000))
    try:
        def feed():
            op_w.write(op_msg(time.time_ns()))
            poll()
        w = wait(rd, lambda k, m: k == "bearing_loads", 120, feed)
        check(w is not None, "the node runs")
        end = time.time() + 10
        while time.time() < end and not any(e.node == "/plant1/twin_a" and e.new_parameters
                                             for e in got_events):
            feed()
            time.sleep(0.05)
        ev = [e for e in got_events if e.node == "/plant1/twin_a" and e.new_parameters]
        check(ev, f"a new_parameters ParameterEvent from /plant1/twin_a ({len(got_events)} events)")
        names = {p.name for p in ev[0].new_parameters}
        check({"hardware_id", "use_sim_time", "publish_rate", "solver.time_step"} <= names
              and len(names) == 39, f"it announces every parameter ({len(names)}: {sorted(names)})")
        hw = [p.value for p in ev[0].new_parameters if p.name == "hardware_id"][0]
        check(hw.type == 4 and hw.string_value == "OH-58 Kiowa planetary, 4 planets",
              f"hardware_id announced as a string with its value ({hw.string_value!r})")
        bad = T["OperatingPoint"](header=T["Header"](stamp=cp.stamp_now(), frame_id=""),
                                  input_speed=float("nan"), input_torque=1412.0)
        op_w.write(bad)
        end = time.time() + 10
        warn = []
        while time.time() < end and not warn:
            poll()
            warn = [m for m in got_logs if "input_speed" in m.msg]
            time.sleep(0.05)
        check(warn, f"the rejection is logged on /rosout ({len(got_logs)} logs)")
        m = warn[0]
        check(m.name == "plant1.twin_a", f"logger name as rcl writes it: {m.name!r}")
        check(m.function == "gearbox_twin::node::twin_loop", f"function field: {m.function!r}")
        check(m.file.endswith("src/node/mod.rs") and m.line > 0 and m.level == 30,
              f"file {m.file}:{m.line}, level WARN (30): {m.level}")
        others = {(x.name, x.function) for x in got_logs}
        check(all(n == "plant1.twin_a" and f.startswith("gearbox_twin::") for n, f in others),
              f"every log of the node named so, with a real function: {sorted(others)}")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    return finish(proc, code)


def main():
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    code = {"sim-clock": sim_clock, "qos": qos, "names": names,
            "rosout": rosout}[mode](binary, cache)
    sys.exit(1 if code else 0)


if __name__ == "__main__":
    main()
