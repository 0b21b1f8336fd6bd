#!/usr/bin/env python3
"""Issue 18 item 9, inputs from the types pipelines already publish, against an independent
DDS peer (Eclipse Cyclone DDS, PyPI `cyclonedds`; every type, sensor_msgs/JointState and
geometry_msgs/WrenchStamped among them, built from the .msg files by ROS 2's parser as in
cyclone_peer.py). Starts the nodes itself, so run it under scripts/isolated.

  test: two nodes in one network namespace, both under use_sim_time on one /clock that the
        peer publishes (rosgraph_msgs Clock_, from 1000 s at half the wall rate), with
        max_lag 10 s so that neither skips ahead:
          /op/gearbox_twin  input_source operating_point: OperatingPoint on operating_point,
                            measured loads as BearingLoads on measured/bearing_loads;
          /js/gearbox_twin  input_source joint_states, joint_state.joint_name input_shaft,
                            measured.wrench_topics true: sensor_msgs/JointState on joint_states
                            (three joints, ours in the middle, the others' values different),
                            WrenchStamped on measured/wrench/{sun,carrier,planet_1,planet_2}
                            and MeasuredBearingLoads on measured/load_samples (planet 3 as a
                            vector, planet 4 as a magnitude only).
        Every input is stamped 0.1 s ahead of /clock and sent before /clock reaches it, so each
        node has it before its model needs it; what the model computes depends only on the
        stamps (crates/engine/src/lib.rs, "Determinism"). The same speed and torque (varying: 1620 rpm
        +- 3 %, 1412 N*m +- 20 % at 2 Hz) go to both, as OperatingPoint and as the joint's
        velocity and effort. Two load samples per bearing per 10 ms window go to /js; /op gets,
        per window, the BearingLoads those samples amount to (computed here: mean vector,
        mean / min / max / rms magnitude, NaN for the vector of a magnitude-only planet, no
        load sharing), stamped at the window's start.
        Checks: every window of /js equals the window of /op with the same stamp within 1e-9
        (relative; acceptance of issue 18: "a JointState-driven node matches an
        OperatingPoint-driven one within 1e-9"), over at least 100 windows, with the same
        flags; every residual of /js (from WrenchStamped and MeasuredBearingLoads) equals
        /op's residual of the same window (from measured/bearing_loads) within 1e-9, NaN for
        NaN, over at least 50 windows. Then bad inputs on /js are answered on /diagnostics
        (`/js/gearbox_twin: inputs` WARN naming the field and its valid range, counted in
        rejected_inputs.joint_states / rejected_inputs.measured_samples): a JointState without
        the joint (field `name`), one with a NaN velocity (`velocity[1]`), a WrenchStamped with
        a NaN force x (`wrench.force.x`).

Usage: standard_inputs.py MODE NODE_BINARY CACHE_DIR
"""

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ros_pipeline as rp  # noqa: E402
from cyclone_peer import T, check, Failure, ns_of  # noqa: E402

from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

T0 = 1_000_000_000_000  # /clock starts at 1000 s
LEAD = 100_000_000  # inputs are stamped this far ahead of /clock [ns]
STEP = 5_000_000  # /clock advance per tick [ns] (a tick is 10 ms of wall time: half rate)
WINDOW = 10_000_000  # the nodes' publish window (100 Hz) [ns]
JOINTS = ["wheel_left", "input_shaft", "output_shaft"]
COMMON = ("    use_sim_time: true\n    input_timeout: 60.0\n    max_lag: 10.0\n"
          "    publish_rate: 100.0\n")


def t_of(ns):
    return T["Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def header(ns):
    return T["Header"](stamp=t_of(ns), frame_id="")


def op_at(ns):
    """Speed [rad/s] and torque [N*m] at ROS time ns."""
    s = (ns - T0) * 1e-9
    return (169.65 * (1 + 0.03 * math.sin(2 * math.pi * 2 * s)),
            1412.0 * (1 + 0.2 * math.sin(2 * math.pi * 2 * s + 1.0)))


def vec(x, y, z=0.0):
    return T["Vector3"](x=x, y=y, z=z)


def sample_force(bearing, k, j):
    """Sample j (0, 1) of window k of bearing 0 sun, 1 carrier, 2.. planets: (x, y) [N]."""
    base = [(15.0, -8.0), (40.0, 12.0), (6000.0, 300.0), (5900.0, -250.0), (6100.0, 50.0),
            (6050.0, 0.0)][bearing]
    return (base[0] + 3.0 * math.sin(0.3 * k + bearing) + 7.0 * j,
            base[1] + 2.0 * math.cos(0.2 * k) - 4.0 * j)


def equivalent(stamp, k):
    """The BearingLoads that window k's samples amount to (what the twin assembles)."""
    nan = float("nan")

    def stats(bearing, vector):
        fs = [sample_force(bearing, k, j) for j in (0, 1)]
        mags = [math.hypot(*f) for f in fs]
        mean = ((sum(f[0] for f in fs) / 2, sum(f[1] for f in fs) / 2) if vector
                else (nan, nan))
        return mean, dict(mean_magnitude=sum(mags) / 2, min_magnitude=min(mags),
                          peak_magnitude=max(mags),
                          rms_magnitude=math.sqrt(sum(m * m for m in mags) / 2))

    def load(bearing):
        """The sun's or the carrier's: a vector in the header's (fixed) frame."""
        (x, y), mags = stats(bearing, True)
        return T["BearingLoad"](mean_force=vec(x, y), **mags)

    def planet(bearing, vector=True):
        """A planet's: its samples' (x, y) are (radial, tangential), as the pin frame's."""
        (x, y), mags = stats(bearing, vector)
        return T["PlanetBearingLoad"](mean_radial_force=x, mean_tangential_force=y, **mags)
    window = T["PublishWindow"](duration=T["Duration"](sec=0, nanosec=WINDOW), first_step=0,
                                step_count=2, step_size=T["Duration"](sec=0, nanosec=0), flags=0)
    return T["BearingLoads"](
        header=T["Header"](stamp=t_of(stamp), frame_id="gearbox"), window=window,
        sun=load(0), carrier=load(1),
        planets=[planet(2), planet(3), planet(4), planet(5, vector=False)],
        load_sharing=[], load_sharing_peak=[], overload_sharing=nan)


def same(a, b, tol=1e-9):
    if isinstance(a, float) or isinstance(b, float):
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        return abs(a - b) <= tol * max(1.0, abs(a), abs(b))
    return a == b


def differing(a, b, stamps):
    """(stamp, first four differences) of the messages of `a` and `b` (by stamp) that differ."""
    bad = []
    for t in stamps:
        d = differences(a[t], b[t])
        if d:
            bad.append((t, d[:4]))
    return bad


def differences(a, b, at=""):
    """Field paths where a and b differ (dataclasses, lists, numbers)."""
    if hasattr(a, "__dataclass_fields__"):
        out = []
        for f in a.__dataclass_fields__:
            out += differences(getattr(a, f), getattr(b, f), f"{at}.{f}")
        return out
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{at}: {len(a)} vs {len(b)} entries"]
        out = []
        for i, (x, y) in enumerate(zip(a, b)):
            out += differences(x, y, f"{at}[{i}]")
        return out
    return [] if same(a, b) else [f"{at}: {a!r} vs {b!r}"]


class Peer:
    def __init__(self):
        dp = self.dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))

        def writer(name, typ, qos=rp.RELIABLE):
            return DataWriter(dp, Topic(dp, name, T[typ], qos=qos), qos=qos)
        self.clock = writer("rt/clock", "Clock", rp.CLOCK_QOS)
        self.op = writer("rt/op/operating_point", "OperatingPoint")
        self.measured = writer("rt/op/measured/bearing_loads", "BearingLoads")
        self.js = writer("rt/js/joint_states", "JointState")
        self.wrench = [writer(f"rt/js/measured/wrench/{b}", "WrenchStamped")
                       for b in ("sun", "carrier", "planet_1", "planet_2")]
        # Each wrench in the frame its topic needs: the fixed frame, or the planet's pin frame.
        self.wrench_frames = ["gearbox", "gearbox", "gearbox_planet_1_pin",
                              "gearbox_planet_2_pin"]
        self.samples = writer("rt/js/measured/load_samples", "MeasuredBearingLoads")
        self.rd = {"op": rp.Readers(dp, "/op"), "js": rp.Readers(dp, "/js")}
        self.now = T0
        self.fed = T0  # inputs are published up to this stamp
        self.first = None  # the first operating point's stamp: the windows start there

    def all_writers(self):
        return [self.clock, self.op, self.measured, self.js, self.samples] + self.wrench

    def joint_state(self, stamp, speed, torque, names=JOINTS, velocity=None):
        return T["JointState"](
            header=header(stamp), name=list(names), position=[0.1, 2.0, 0.4],
            velocity=velocity if velocity is not None else [3.0, speed, speed / 4.667],
            effort=[-1.0, torque, -4.667 * torque])

    def feed_until(self, stamp):
        """Operating points every 5 ms and load samples at 2.5 and 7.5 ms of every window, up
        to `stamp` (each input once, in stamp order)."""
        while self.fed + 2_500_000 <= stamp:
            self.fed += 2_500_000
            t = self.fed
            if self.first is None:
                self.first = t
            if (t - self.first) % 5_000_000 == 0:
                speed, torque = op_at(t)
                self.op.write(T["OperatingPoint"](header=header(t), input_speed=speed,
                                                  input_torque=torque))
                self.js.write(self.joint_state(t, speed, torque))
            else:
                k, r = divmod(t - self.first, WINDOW)
                j = 0 if r == 2_500_000 else 1
                for b, w in enumerate(self.wrench):
                    x, y = sample_force(b, k, j)
                    # z and the torque are ignored by the twin: give them values.
                    frame = self.wrench_frames[b]
                    w.write(T["WrenchStamped"](header=T["Header"](stamp=t_of(t), frame_id=frame),
                                               wrench=T["Wrench"](force=vec(x, y, 123.0),
                                                                  torque=vec(1.0, 2.0, 3.0))))
                x3, y3 = sample_force(4, k, j)
                x4, y4 = sample_force(5, k, j)
                M = T["MeasuredBearingLoad"]
                # Planets only: their components need no frame, so frame_id is not read.
                self.samples.write(T["MeasuredBearingLoads"](header=header(t), loads=[
                    M(bearing=2, planet=2, quantity=0, force=vec(0.0, 0.0, -9.0),
                      radial_force=x3, tangential_force=y3, magnitude=0.0),
                    M(bearing=2, planet=3, quantity=1, force=vec(0.0, 0.0), radial_force=0.0,
                      tangential_force=0.0, magnitude=math.hypot(x4, y4))]))
                if j == 1:
                    self.measured.write(equivalent(self.first + k * WINDOW, k))

    def tick(self):
        self.feed_until(self.now + LEAD)
        self.now += STEP
        self.clock.write(T["Clock"](clock=t_of(self.now)))
        for r in self.rd.values():
            r.poll()
        time.sleep(0.01)


def standard_inputs(binary, cache):
    op = rp.start_node(binary, cache, "/**:\n  ros__parameters:\n" + COMMON, "--namespace", "/op")
    js = rp.start_node(
        binary, cache,
        "/**:\n  ros__parameters:\n" + COMMON + "    input_source: joint_states\n"
        "    joint_state:\n      joint_name: input_shaft\n"
        "    measured:\n      wrench_topics: true\n",
        "--namespace", "/js")
    code = 1
    try:
        p = Peer()
        deadline = time.time() + 300
        while time.time() < deadline and not all(
                w.get_publication_matched_status().current_count >= 2
                for w in p.all_writers()):
            time.sleep(0.1)
        check(all(w.get_publication_matched_status().current_count >= 1
                  for w in p.all_writers()),
              "both nodes match every writer: OperatingPoint, JointState, WrenchStamped x4, "
              "MeasuredBearingLoads, BearingLoads, Clock")
        deadline = time.time() + 240
        while time.time() < deadline and (len(p.rd["js"].got["bearing_loads"]) < 150
                                          or len(p.rd["op"].got["bearing_loads"]) < 150):
            p.tick()
        for _ in range(100):  # let the residuals of the last windows arrive
            p.tick()
        wo = {ns_of(m.header.stamp): m for m in p.rd["op"].got["bearing_loads"]}
        wj = {ns_of(m.header.stamp): m for m in p.rd["js"].got["bearing_loads"]}
        both = sorted(set(wo) & set(wj))
        check(min(wo) == min(wj) == p.first,
              f"both nodes start their windows at the first operating point's stamp "
              f"({p.first} ns; first windows: {min(wo)} and {min(wj)} ns)")
        check(len(both) >= 100, f"{len(both)} windows of both nodes with the same stamps")
        bad = differing(wo, wj, both)
        check(not bad, f"JointState-driven windows equal the OperatingPoint-driven ones within "
                       f"1e-9 (all fields, {len(both)} windows; first differences: {bad[:2]})")
        check(all(wj[s].window.flags & 2 == 0 for s in both), "no window skipped ahead")
        loads = [pl.mean_magnitude for s in both for pl in wj[s].planets]
        check(max(loads) - min(loads) > 100.0,
              f"the input varies the loads (planet mean {min(loads):.0f}..{max(loads):.0f} N)")
        ro = {ns_of(r.header.stamp): r for r in p.rd["op"].got["residuals"]}
        rj = {ns_of(r.header.stamp): r for r in p.rd["js"].got["residuals"]}
        rboth = sorted(set(ro) & set(rj))
        check(len(rboth) >= 50 and len(rj) >= len(ro) - 5,
              f"{len(rboth)} residuals of both ({len(ro)} from measured/bearing_loads, "
              f"{len(rj)} from WrenchStamped and MeasuredBearingLoads)")
        bad = differing(ro, rj, rboth)
        check(not bad, f"residuals from WrenchStamped / MeasuredBearingLoads equal those from "
                       f"the equivalent measured/bearing_loads within 1e-9 ({len(rboth)}; "
                       f"first differences: {bad[:2]})")
        r = rj[rboth[-1]]
        check(not math.isnan(r.planets[0].mean_magnitude)
              and math.isnan(r.planets[3].mean_radial_force)
              and not math.isnan(r.planets[3].mean_magnitude),
              "a vector gives a vector residual, a magnitude only a magnitude residual")

        # Bad inputs on /js, each answered on /diagnostics naming the field and its range.
        seen = []

        def warned(field):
            for d in p.rd["js"].got["diagnostics"]:
                for st in d.status:
                    if st.name != "/js/gearbox_twin: inputs" or st.level != 1:
                        continue
                    kv = {v.key: v.value for v in st.values}
                    if kv.get("field") == field:
                        seen.append(kv)
                        return kv
            return None

        def bad_input(send, field, what):
            p.rd["js"].got["diagnostics"] = []
            send()
            end = time.time() + 30
            while time.time() < end and warned(field) is None:
                p.tick()
            kv = warned(field)
            check(kv is not None, f"{what}: WARN on /diagnostics naming field `{field}`")
            print(f"    {kv['topic']}: {kv['field']} = {kv['value']}; valid range: "
                  f"{kv['valid_range']}", flush=True)
            return kv
        t = p.now + LEAD
        kv = bad_input(lambda: p.js.write(p.joint_state(t, 100.0, 10.0,
                                                        names=["a", "b", "c"])),
                       "name", "a JointState without joint input_shaft")
        check(kv["topic"] == "joint_states" and "\"input_shaft\"" in kv["valid_range"]
              and "joint_state.joint_name" in kv["valid_range"],
              "it names the joint and the parameter")
        time.sleep(1.2)  # past the rejection rate limit
        kv = bad_input(lambda: p.js.write(p.joint_state(t, 0.0, 0.0,
                                                        velocity=[1.0, float("nan"), 1.0])),
                       "velocity[1]", "a JointState with a NaN velocity")
        check(kv["value"] == "NaN rad/s" and "[0, 1000] rad/s" in kv["valid_range"],
              "it gives the value and the range in rad/s")
        time.sleep(1.2)
        kv = bad_input(lambda: p.wrench[0].write(T["WrenchStamped"](
            header=T["Header"](stamp=t_of(t), frame_id="gearbox"),
            wrench=T["Wrench"](force=vec(float("nan"), 1.0), torque=vec(0.0, 0.0)))),
            "wrench.force.x", "a WrenchStamped with a NaN force x")
        check(kv["topic"] == "measured/wrench/sun" and kv["valid_range"] == "a finite force [N]",
              "it names the bearing's topic and the range")
        time.sleep(1.2)
        kv = bad_input(lambda: p.wrench[2].write(T["WrenchStamped"](
            header=T["Header"](stamp=t_of(t), frame_id="gearbox"),
            wrench=T["Wrench"](force=vec(6000.0, 300.0), torque=vec(0.0, 0.0)))),
            "header.frame_id", "planet 1's WrenchStamped in the fixed frame")
        check(kv["topic"] == "measured/wrench/planet_1" and kv["value"] == '"gearbox"'
              and '"gearbox_planet_1_pin"' in kv["valid_range"],
              "it names the planet's pin frame that the wrench must be in")
        counts = {}
        for d in p.rd["js"].got["diagnostics"]:
            for st in d.status:
                if st.name == "/js/gearbox_twin: inputs":
                    counts = {v.key: v.value for v in st.values}
        check(int(counts.get("rejected_inputs.joint_states", 0)) >= 2
              and int(counts.get("rejected_inputs.measured_samples", 0)) >= 1,
              f"counted per input (joint_states {counts.get('rejected_inputs.joint_states')}, "
              f"measured_samples {counts.get('rejected_inputs.measured_samples')})")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    code = rp.finish(op, code) or code
    return rp.finish(js, code) or code


def main():
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    code = {"test": standard_inputs}[mode](binary, cache)
    sys.exit(1 if code else 0)


if __name__ == "__main__":
    main()
