#!/usr/bin/env python3
"""Issue 20 items 2-4 against an independent DDS peer (Eclipse Cyclone DDS, PyPI `cyclonedds`,
types from msg/*.msg through ROS 2's parser as in cyclone_peer.py). Starts the node itself, so
run it under scripts/isolated. Modes:

  flood:   while a reliable writer keeps a valid operating point coming at 50 Hz, a best-effort
           writer sends NaN operating points as fast as Python can for FLOOD_S seconds (tens of
           thousands). Reference: the rate limit of rejection reports (one per second,
           src/node/diagnostics.rs), beside the 1 Hz /diagnostics: the node's /diagnostics and
           /rosout messages over the flood and 2 s after it are at most 3 per second (before the
           limit there was one of each per rejected input); windows keep coming during the flood
           (at least one per second: the model is not starved; no rate is asserted); the
           rosout summary names the count and the field; afterwards, with valid inputs only, the
           inputs status is OK and its `rejected_inputs` is the node's count (> 0, at most what
           was sent), not 0, and with `lost_inputs` (the gaps in the writers' sequence numbers:
           what DDS dropped below the node) it accounts for 95% to 100% of what was sent.
  future:  an error set stamped 1e6 s ahead is rejected on /diagnostics naming `header.stamp`
           and "at most 2 s ahead"; a valid set stamped now, sent after it, is in force (status
           `errors`) within 10 s instead of waiting behind it; then 2000 sets stamped 1e6 s
           ahead (1 ms apart) leave `pending_error_sets` at 0 and add between 1000 and 2000
           to `rejected_inputs.manufacturing_errors` (the reader keeps the last 10: what a
           node slower than this peer never takes is dropped by DDS, not by the node; the
           exact count is tests/reliability_inputs_are_bounded_and_counted.rs'), and the
           valid set stays in force.

Usage: input_flood.py MODE NODE_BINARY CACHE_DIR
"""

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cyclone_peer as cp  # noqa: E402
from cyclone_peer import T, check, Failure, default  # noqa: E402
import ros_pipeline as rp  # noqa: E402

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

FLOOD_S = 5.0
# Generous: the node under two CPU hogs may take long to start; nothing here is a speed check.
START_S = 180.0


def values(status):
    return {kv.key: kv.value for kv in status.values}


def inputs_status(d):
    for s in d.status:
        if s.name.endswith(": inputs"):
            return s
    return None


def stamp(ns):
    return T["Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def flood(binary, cache):
    Log, _ = rp.rcl_types()
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    logs = DataReader(dp, Topic(dp, "rt/rosout", Log),
                      qos=Qos(Policy.Reliability.Reliable(duration(seconds=1)),
                              Policy.History.KeepLast(100000)))
    # input_timeout long and max_lag wide: this is about reports, not about pacing.
    proc = rp.start_node(binary, cache,
                         "/**:\n  ros__parameters:\n    input_timeout: 2.0\n    max_lag: 1.0\n")
    op_topic = Topic(dp, "rt/operating_point", T["OperatingPoint"])
    good = DataWriter(dp, op_topic, qos=rp.RELIABLE)
    bad_w = DataWriter(dp, op_topic, qos=rp.SENSOR_QOS)
    rd = rp.Readers(dp)
    got_logs = []
    good_sent = [0]

    def feed():
        good.write(rp.op_msg(time.time_ns()))
        good_sent[0] += 1
        got_logs.extend(logs.take(N=100000))
    try:
        w = rp.wait(rd, lambda k, m: k == "bearing_loads", START_S, feed)
        check(w is not None, "the node runs")
        rd.poll()
        got_logs.extend(logs.take(N=100000))
        rd.got = {k: [] for k in rd.got}
        got_logs.clear()
        nan = T["OperatingPoint"](header=T["Header"](stamp=cp.stamp_now(), frame_id=""),
                                  input_speed=math.nan, input_torque=1412.0)
        sent, start = 0, time.time()
        next_good = start
        windows_per_second = {}
        while time.time() < start + FLOOD_S:
            for _ in range(200):
                bad_w.write(nan)
            sent += 200
            if time.time() >= next_good:
                feed()
                rd.poll()
                for m in rd.got["bearing_loads"]:
                    windows_per_second.setdefault(int(time.time() - start), 0)
                    windows_per_second[int(time.time() - start)] += 1
                rd.got["bearing_loads"] = []
                next_good += 0.02
        flood_end = time.time()
        tail_end = flood_end + 2.0
        while time.time() < tail_end:
            feed()
            rd.poll()
            time.sleep(0.02)
        span = time.time() - start
        print(f"  sent {sent} NaN operating points in {flood_end - start:.1f} s", flush=True)
        check(sent > 10 * FLOOD_S * 1000 / 10, f"a flood: {sent} rejected inputs sent")
        ours = [d for d in rd.got["diagnostics"]
                if any(s.name == "/gearbox_twin: engine" for s in d.status)]
        check(len(ours) <= 3 * span + 3,
              f"{len(ours)} /diagnostics in {span:.1f} s for {sent} rejections (at most 3/s)")
        node_logs = [m for m in got_logs if m.name == "gearbox_twin"]
        check(len(node_logs) <= 3 * span + 3,
              f"{len(node_logs)} /rosout logs in {span:.1f} s (at most 3/s)")
        summaries = [m for m in node_logs if "more inputs rejected" in m.msg]
        check(summaries and "`input_speed`" in summaries[-1].msg
              and "on `operating_point`" in summaries[-1].msg,
              f"rosout summarises the held rejections: {summaries[-1].msg if summaries else None}")
        seconds = [windows_per_second.get(k, 0) for k in range(int(FLOOD_S))]
        check(all(n >= 1 for n in seconds),
              f"windows keep coming in every second of the flood: {seconds}")
        # Valid inputs only: the inputs status is OK and counts what was rejected.
        rd.got = {k: [] for k in rd.got}
        d = rp.wait(rd, lambda k, m: k == "diagnostics" and inputs_status(m) is not None
                    and inputs_status(m).level == 0, 10, feed)
        check(d is not None, "inputs status OK once only valid inputs come")
        v = values(inputs_status(d))
        n = int(v["rejected_inputs"])
        check(0 < n <= sent and int(v["rejected_inputs.operating_point"]) == n,
              f"rejected_inputs = {n} after valid inputs (not 0; at most the {sent} sent; "
              f"DDS keeps the rest from the node: best-effort, keep-last 100)")
        # What DDS kept from the node is counted too: the gaps in the writers' sequence
        # numbers (the flooding writer's, and the valid writer's samples the flood pushed out
        # of the reader's history). Rejected + lost is at least 95% of the flood (its tail
        # that never arrived shows no gap: no later sample) and at most the flood plus the
        # valid samples.
        lost = int(v["lost_inputs.operating_point"])
        print(f"  rejected {n} + lost {lost} = {n + lost} of {sent} NaN and "
              f"{good_sent[0]} valid sent", flush=True)
        check(int(v["lost_inputs"]) == lost, f"lost_inputs = {v['lost_inputs']} is the sum")
        check(0.95 * sent <= n + lost <= sent + good_sent[0],
              f"rejected {n} + lost {lost} accounts for the {sent} NaN sent (at least 95%, "
              f"at most with the {good_sent[0]} valid ones)")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    return rp.finish(proc, code)


def future(binary, cache):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    proc = rp.start_node(binary, cache,
                         "/**:\n  ros__parameters:\n    input_timeout: 2.0\n    max_lag: 1.0\n")
    op_w = DataWriter(dp, Topic(dp, "rt/operating_point", T["OperatingPoint"]), qos=rp.RELIABLE)
    err_q = Qos(Policy.Reliability.Reliable(duration(seconds=10)), Policy.History.KeepAll)
    err_w = DataWriter(dp, Topic(dp, "rt/manufacturing_errors", T["ManufacturingErrors"]),
                       qos=err_q)
    rd = rp.Readers(dp)

    def feed():
        op_w.write(rp.op_msg(time.time_ns()))

    def error_set(ahead_s, tangential):
        e = default(T["ManufacturingErrors"])
        e.header = T["Header"](stamp=stamp(time.time_ns() + int(ahead_s * 1e9)), frame_id="")
        e.planet_tangential = [tangential]
        return e
    try:
        w = rp.wait(rd, lambda k, m: k == "bearing_loads", START_S, feed)
        check(w is not None, "the node runs")
        err_w.write(error_set(1e6, 100e-6))
        d = rp.wait(rd, lambda k, m: k == "diagnostics" and inputs_status(m) is not None
                    and "`header.stamp`" in inputs_status(m).message
                    and "manufacturing_errors" in inputs_status(m).message, 10, feed)
        check(d is not None, "an error set stamped 1e6 s ahead is rejected naming header.stamp")
        msg = inputs_status(d).message
        check("at most 2 s ahead" in msg, f"with the valid range: {msg}")
        err_w.write(error_set(0.0, 50e-6))
        s = rp.wait(rd, lambda k, m: k == "status" and list(m.errors.planet_tangential) == [50e-6],
                    10, feed)
        check(s is not None, "a valid set sent after it is in force (it does not wait behind it)")
        before = None
        rd.got = {k: [] for k in rd.got}
        d = rp.wait(rd, lambda k, m: k == "diagnostics" and inputs_status(m) is not None, 5, feed)
        before = int(values(inputs_status(d))["rejected_inputs.manufacturing_errors"])
        for k in range(2000):
            err_w.write(error_set(1e6, 10e-6))
            time.sleep(0.001)
            if k % 20 == 0:
                feed()
        want = before + 2000
        last = {}
        seen = []

        def counted(k, m):
            if k != "diagnostics" or inputs_status(m) is None:
                return False
            last.update(values(inputs_status(m)))
            seen.append((time.time(), int(last["rejected_inputs.manufacturing_errors"])))
            # All counted, or no change over the last 3 s (every delivered set is counted).
            steady = [n for t, n in seen if t > time.time() - 3.0]
            return seen[-1][1] >= want or (seen[-1][0] - seen[0][0] > 4.0
                                           and len(set(steady)) == 1)
        rd.got = {k: [] for k in rd.got}
        d = rp.wait(rd, counted, 60, feed)
        n = int(last.get("rejected_inputs.manufacturing_errors", before)) - before
        check(d is not None and 1000 <= n <= 2000,
              f"{n} of 2000 future-stamped sets delivered and every one rejected and counted")
        check(last["pending_error_sets"] == "0", f"none waits: {last['pending_error_sets']}")
        s = rp.wait(rd, lambda k, m: k == "status", 5, feed)
        check(s is not None and list(s.errors.planet_tangential) == [50e-6],
              "the valid set stays in force")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    return rp.finish(proc, code)


def main():
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    code = {"flood": flood, "future": future}[mode](binary, cache)
    sys.exit(1 if code else 0)


if __name__ == "__main__":
    main()
