#!/usr/bin/env python3
"""An independent DDS peer of the gearbox_twin node: Eclipse Cyclone DDS (PyPI `cyclonedds`).

The IDL types are built at run time from our msg/*.msg files with ROS 2's own parser
(rosidl_adapter, Debian python3-rosidl), so a value that decodes here decodes with the types of
the .msg definitions, not with our Rust code generator. Starts the node itself (so that both run
in the same network namespace: run this under scripts/isolated), then checks, per mode:

  interop:   outputs decode on reliable and best-effort readers, values are plausible, stamps
             ascend, tile model time and lie on the ROS (wall) clock; a planet tangential error
             published mid-run raises planet 1's load sharing within a few windows; measured
             loads give residuals with an alarm; the node goes STALE after the input stops and
             resumes; SIGTERM shuts it down with exit code 0.
  bad-input: each bad input (NaN / infinite / negative speed, absurd speed, torque beyond
             ±10 kN·m, errors beyond 0.2 mm, 5 planets on a 4-planet box, undecodable message,
             another type on an input topic) is answered on /diagnostics naming the field and its valid range, while the
             node keeps publishing with the last valid input.

Usage: cyclone_peer.py MODE NODE_BINARY CACHE_DIR
Exit code 0 when every check passes; otherwise the failed check is printed.
"""

import dataclasses
import math
import os
import subprocess
import sys
import tempfile
import time
import types

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration
from rosidl_adapter.parser import parse_message_file

from checks import Failure, check, run_scenario  # noqa: F401 (the peers use them as cp.*)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PRIMITIVES = {
    "float64": t.float64, "float32": t.float32, "int8": t.int8, "uint8": t.uint8,
    "int16": t.int16, "uint16": t.uint16, "int32": t.int32, "uint32": t.uint32,
    "int64": t.int64, "uint64": t.uint64, "bool": bool, "string": str, "byte": t.uint8,
    "char": t.uint8,
}


def load_types():
    """Every message of msg/ and msg/std/<pkg>/ as a Cyclone IdlStruct named as ROS 2 does."""
    specs = {}
    for pkg, d in [("gearbox_twin_msgs", os.path.join(ROOT, "msg"))] + [
        (p, os.path.join(ROOT, "msg", "std", p))
        for p in sorted(os.listdir(os.path.join(ROOT, "msg", "std")))
        if os.path.isdir(os.path.join(ROOT, "msg", "std", p))
    ]:
        for f in sorted(os.listdir(d)):
            if f.endswith(".msg"):
                spec = parse_message_file(pkg, os.path.join(d, f))
                specs[(pkg, spec.base_type.type)] = spec
    built = {}

    def build(key):
        if key in built:
            return built[key]
        spec = specs[key]
        ann = {}
        for field in spec.fields:
            ft = field.type
            if ft.is_primitive_type():
                base = PRIMITIVES[ft.type]
            else:
                base = build((ft.pkg_name or key[0], ft.type))
            if ft.is_array and ft.array_size and not ft.is_upper_bound:
                base = t.array[base, ft.array_size]
            elif ft.is_array:
                base = t.sequence[base]
            ann[field.name] = base
        pkg, name = key
        cls = types.new_class(
            name, (IdlStruct,), {"typename": f"{pkg}::msg::dds_::{name}_"},
            lambda ns: ns.update({"__annotations__": ann}),
        )
        cls = dataclasses.dataclass(cls)
        built[key] = cls
        return cls

    for key in specs:
        build(key)
    return {name: cls for (pkg, name), cls in built.items()}


T = load_types()
RELIABLE = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.History.KeepLast(10),
    Policy.DataRepresentation(use_cdrv0_representation=True),
)
BEST_EFFORT = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(100))
READER_RELIABLE = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100))


def default(cls):
    """An instance with every field at its zero value."""
    kw = {}
    for f in dataclasses.fields(cls):
        a = cls.__annotations__[f.name]
        if a is str:
            kw[f.name] = ""
        elif a is bool:
            kw[f.name] = False
        elif isinstance(a, type) and issubclass(a, IdlStruct):
            kw[f.name] = default(a)
        elif "sequence" in repr(a):
            kw[f.name] = []
        elif "float" in repr(a):
            kw[f.name] = 0.0
        else:
            kw[f.name] = 0
    return cls(**kw)


def stamp_now():
    ns = time.time_ns()
    return T["Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def ns_of(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Peer:
    def __init__(self):
        self.dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
        self.writers = {}
        self.readers = {}
        for name, typ in [("operating_point", "OperatingPoint"),
                          ("manufacturing_errors", "ManufacturingErrors"),
                          ("measured/bearing_loads", "BearingLoads")]:
            topic = Topic(self.dp, f"rt/{name}", T[typ], qos=RELIABLE)
            self.writers[name] = DataWriter(self.dp, topic, qos=RELIABLE)
        for name, typ in [("bearing_loads", "BearingLoads"), ("critical_stress", "CriticalStress"),
                          ("bearing_load_waveform", "BearingLoadWaveform"),
                          ("residuals", "LoadResiduals"), ("status", "TwinStatus"),
                          ("diagnostics", "DiagnosticArray")]:
            topic = Topic(self.dp, f"rt/{name}", T[typ])
            self.readers[name] = (DataReader(self.dp, topic, qos=READER_RELIABLE),
                                  DataReader(self.dp, topic, qos=BEST_EFFORT))
        self.got = {name: ([], []) for name in self.readers}

    def poll(self):
        for name, pair in self.readers.items():
            for k, reader in enumerate(pair):
                self.got[name][k].extend(reader.take(N=1000))

    def op(self, speed, torque):
        self.writers["operating_point"].write(T["OperatingPoint"](
            header=T["Header"](stamp=stamp_now(), frame_id=""),
            input_speed=speed, input_torque=torque))

    def run(self, seconds, speed=169.65, torque=1412.0, feed=True):
        """Publishes the operating point at 50 Hz (if `feed`) and collects for `seconds`."""
        end = time.time() + seconds
        while time.time() < end:
            if feed:
                self.op(speed, torque)
            self.poll()
            time.sleep(0.02)
        self.poll()

    def collect(self, enough, seconds, feed=True):
        """Publishes and collects (as `run`) until `enough()` holds or `seconds` have passed:
        a count of windows rather than a span of wall time, so that a node slowed down by a
        loaded machine is given the time it needs (the deadline only bounds a hung one)."""
        end = time.time() + seconds
        while time.time() < end and not enough():
            if feed:
                self.op(169.65, 1412.0)
            self.poll()
            time.sleep(0.02)
        self.poll()
        return enough()

    def clear(self):
        for name in self.got:
            self.got[name] = ([], [])

    def wait_for(self, pred, seconds, feed=True):
        end = time.time() + seconds
        while time.time() < end:
            if feed:
                self.op(169.65, 1412.0)
            self.poll()
            for name, (rel, be) in self.got.items():
                for m in rel:
                    if pred(name, m):
                        return m
            time.sleep(0.02)
        return None


def start_node(binary, cache, params, extra=()):
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write(params)
    f.close()
    proc = subprocess.Popen([binary, "run", "--params-file", f.name, "--cache-dir", cache,
                             *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return proc


def diag_with(peer, *words, seconds=20.0, feed=True):
    def pred(name, m):
        if name != "diagnostics":
            return False
        return any(all(w in s.message for w in words) for s in m.status)
    return peer.wait_for(pred, seconds, feed=feed)


def frames(peer, rel):
    """One frame per message: every output's header names the fixed frame (the node's
    frame_id, default `gearbox`), the only vectors (sun, carrier) are in it, and the planets'
    loads are components along their pins, steady at a steady operating point."""
    for name in ["bearing_loads", "critical_stress", "bearing_load_waveform", "status"]:
        ids = {m.header.frame_id for k in (0, 1) for m in peer.got[name][k]}
        check(ids == {"gearbox"}, f"{name}: header.frame_id {sorted(ids)} is the fixed frame")
    p, b = T["PlanetBearingLoad"].__dataclass_fields__, T["BearingLoad"].__dataclass_fields__
    check("mean_force" not in p and "mean_radial_force" in p and "mean_tangential_force" in p
          and "mean_force" in b and "frame" not in b,
          "planets carry scalar radial / tangential components, sun and carrier a vector")
    # Steady input (169.65 rad/s, 1412 N·m): the windows after the start-up transient.
    steady = [m for m in rel if m.window.flags == 0][-10:]
    check(len(steady) >= 5, f"{len(steady)} steady windows (no flag)")
    for i in range(4):
        rad = [m.planets[i].mean_radial_force for m in steady]
        tan = [m.planets[i].mean_tangential_force for m in steady]
        mag = [m.planets[i].mean_magnitude for m in steady]
        spread = (max(tan) - min(tan)) / (sum(tan) / len(tan))
        # The body pushes its pin forward, in the direction of carrier (positive) rotation,
        # and the components are those of the load's vector: |(r, t)| of the window means is
        # at most the mean magnitude (|mean of F| <= mean of |F|), and within the load's
        # fluctuation over a window of it (0.9999 in a simulation at this operating point).
        check(all(t > 0 for t in tan) and all(abs(r) < t for r, t in zip(rad, tan)),
              f"planet {i + 1}: tangential {sum(tan) / len(tan):.0f} N > 0 dominates radial "
              f"{sum(rad) / len(rad):.0f} N")
        # A simulation at this operating point varies it by 0.25% across windows (the mesh
        # content inside a 10 ms window that is no whole number of mesh periods).
        check(spread < 0.02, f"planet {i + 1}: tangential component steady "
              f"(spread {100 * spread:.2f}% over {len(steady)} windows)")
        ratio = [math.hypot(r, t) / m for r, t, m in zip(rad, tan, mag)]
        check(all(0.99 < x <= 1.0 + 1e-9 for x in ratio),
              f"planet {i + 1}: |(radial, tangential)| / mean_magnitude in "
              f"[{min(ratio):.4f}, {max(ratio):.4f}]")


def interop(peer):
    print("startup: waiting for the first bearing_loads", flush=True)
    first = peer.wait_for(lambda n, m: n == "bearing_loads", 180.0)
    check(first is not None, "bearing_loads arrive after the first operating_point")
    peer.clear()
    peer.run(3.0)
    rel, be = peer.got["bearing_loads"]
    peer.collect(lambda: len(rel) >= 20 and len(be) >= 10
                 and all(len(peer.got[n][k]) > 0 for n in ["critical_stress", "status"]
                         for k in (0, 1)), 60.0)
    check(len(rel) >= 20, f"reliable reader got {len(rel)} bearing_loads windows")
    check(len(be) >= 10, f"best-effort reader got {len(be)} bearing_loads windows")
    for name in ["critical_stress", "bearing_load_waveform", "status"]:
        check(len(peer.got[name][0]) > 0 and len(peer.got[name][1]) > 0,
              f"{name} decodes on reliable and best-effort readers")
    last = rel[-1]
    check(len(last.planets) == 4 and len(last.load_sharing) == 4, "4 planets, 4 LS values")
    check(abs(sum(last.load_sharing) - 1.0) < 1e-6, f"LS sums to 1 ({sum(last.load_sharing)})")
    p1 = last.planets[0].mean_magnitude
    check(5e3 < p1 < 5e4, f"planet 1 mean bearing load at 1412 N·m is {p1:.0f} N")
    frames(peer, rel)
    check(ns_of(last.window.step_size) == 100_000, "step_size a Duration of 1e-4 s (the presets')")
    wf = peer.got["bearing_load_waveform"][0][-1]
    steps = wf.window.step_count
    check(len(wf.time_offset) == steps and len(wf.planets[0].radial) == steps
          and len(wf.planets[0].tangential) == steps and len(wf.sun.x) == steps,
          f"waveform carries every step ({steps})")
    check([ns_of(d) for d in wf.time_offset] == [k * 100_000 for k in range(steps)],
          "waveform time_offset: Durations k * step_size after header.stamp")
    stamps = [ns_of(m.header.stamp) for m in rel]
    check(all(b > a for a, b in zip(stamps, stamps[1:])), "stamps strictly ascending")
    tiled = all(ns_of(b.header.stamp) == ns_of(a.header.stamp) + ns_of(a.window.duration)
                for a, b in zip(rel, rel[1:]) if b.window.flags & 2 == 0)
    check(tiled, "windows tile model time (except after a SKIPPED_AHEAD)")
    # On the ROS (wall) clock, not on another time line (e.g. from 0): within seconds of now.
    lagging = abs(stamps[-1] - time.time_ns()) * 1e-9
    check(lagging < 10.0, f"stamps are model time on the ROS clock ({lagging:.3f} s from now)")
    st = peer.got["status"][0][-1]
    check(st.state in (1, 3, 4), f"status state {st.state} (RUNNING / CATCHING_UP / SKIPPED_AHEAD)")

    # Planet tangential error mid-run raises planet 1's load sharing (paper §3.2).
    base = sum(m.load_sharing[0] for m in rel[-10:]) / 10
    e = default(T["ManufacturingErrors"])
    e.header = T["Header"](stamp=stamp_now(), frame_id="")
    e.planet_tangential = [50e-6]
    peer.writers["manufacturing_errors"].write(e)
    flagged = peer.wait_for(lambda n, m: n == "bearing_loads" and m.window.flags & 8, 20.0)
    check(flagged is not None, "a window is flagged ERRORS_CHANGED")
    peer.clear()
    # 0.5 s of model time after the flagged window (50 windows), however long that takes.
    settled = ns_of(flagged.header.stamp) + 500_000_000
    after = peer.got["bearing_loads"][0]
    peer.collect(lambda: sum(ns_of(m.header.stamp) >= settled for m in after) >= 5, 60.0)
    after = [m for m in after if ns_of(m.header.stamp) >= settled]
    check(len(after) >= 5, f"{len(after)} windows 0.5 s of model time after the error")
    ls = sum(m.load_sharing[0] for m in after[:5]) / 5
    check(ls > base + 0.002, f"planet 1 LS {base:.4f} -> {ls:.4f} 0.5 s (model time) after a 50 µm error")
    st = peer.got["status"][0][-1]
    check(list(st.errors.planet_tangential) == [50e-6], "status reports the error set in force")

    # Measured loads: planet 1 20 % above the prediction gives an alarm.
    m = after[-1]
    m.header.stamp = T["Time"](sec=m.header.stamp.sec, nanosec=m.header.stamp.nanosec + 1_000_000 if m.header.stamp.nanosec < 998_000_000 else m.header.stamp.nanosec)
    m.planets[0].mean_magnitude *= 1.2
    peer.writers["measured/bearing_loads"].write(m)
    r = peer.wait_for(lambda n, x: n == "residuals", 20.0)
    check(r is not None, "residuals arrive for a measured BearingLoads")
    check(r.alarm and r.planets[0].alarm and not r.planets[1].alarm,
          f"alarm on planet 1 only (normalised {r.planets[0].normalized_mean_magnitude:.3f})")
    check(ns_of(r.measured_stamp) == ns_of(m.header.stamp), "residual names the measured stamp")
    check(r.header.frame_id == "gearbox" and all(abs(x.mean_radial_force) < 1e-9
                                                 and abs(x.mean_tangential_force) < 1e-9
                                                 for x in r.planets),
          "residuals in the fixed frame; the planets' components unchanged by the magnitude")

    # Input stops: STALE, then resumes.
    stale = peer.wait_for(lambda n, x: n == "status" and x.state == 2, 20.0, feed=False)
    check(stale is not None, "status STALE after the input stops")
    # The idle status compares the input's age with the clock, a window with its own model
    # time, which lags the clock by up to a window and max_lag (0.2 s): the flag may come later.
    flagged = peer.wait_for(lambda n, x: n == "bearing_loads" and x.window.flags & 1, 20.0,
                            feed=False)
    check(flagged is not None, "windows flagged STALE_INPUT")
    d = diag_with(peer, "STALE", seconds=20.0, feed=False)
    check(d is not None, "/diagnostics says STALE")
    peer.clear()
    back = peer.wait_for(lambda n, x: n == "status" and x.state in (1, 3, 4), 20.0)
    check(back is not None, "RUNNING again once the input resumes")


def bad_input(peer):
    first = peer.wait_for(lambda n, m: n == "bearing_loads", 180.0)
    check(first is not None, "bearing_loads arrive")
    peer.run(1.0)
    ref = peer.got["bearing_loads"][0][-1].planets[0].mean_magnitude

    def still_running(what):
        peer.clear()
        peer.run(0.6, feed=False)
        got = peer.got["bearing_loads"][0]
        peer.collect(lambda: len(got) > 0, 20.0, feed=False)
        check(len(got) > 0, f"{what}: the node keeps publishing")
        p1 = got[-1].planets[0].mean_magnitude
        check(abs(p1 - ref) < 0.1 * ref, f"{what}: last valid input in force (planet 1 {p1:.0f} N vs {ref:.0f} N)")
        peer.run(0.3)

    for what, speed, torque, field, rng in [
        ("NaN speed", math.nan, 1412.0, "input_speed", "valid range is a finite value in [0, 1000] rad/s"),
        ("infinite torque", 169.65, math.inf, "input_torque", "valid range is a finite value in [-10000, 10000] N*m"),
        ("negative speed", -10.0, 1412.0, "input_speed", "[0, 1000] rad/s"),
        # A braking torque is valid (coast flanks, torque_reversal.py); beyond -10 kN*m it is not.
        ("absurd braking torque", 169.65, -2e4, "input_torque", "[-10000, 10000] N*m"),
        ("absurd speed", 1e6, 1412.0, "input_speed", "[0, 1000] rad/s"),
        ("absurd torque", 169.65, 1e9, "input_torque", "[-10000, 10000] N*m"),
    ]:
        peer.op(speed, torque)
        d = diag_with(peer, f"`{field}`", rng)
        check(d is not None, f"{what}: /diagnostics names `{field}` and '{rng}'")
        still_running(what)

    for what, fieldname, value, words in [
        ("error beyond 0.2 mm", "planet_tangential", [1.5e-3], ["`planet_tangential[0]`", "200 µm"]),
        ("5 planets on a 4-planet box", "planet_radial", [0.0] * 5, ["`planet_radial`", "at most one entry per planet (4)"]),
        ("non-finite error", "sun_runout", math.nan, ["`sun_runout`", "finite"]),
    ]:
        e = default(T["ManufacturingErrors"])
        setattr(e, fieldname, value)
        peer.writers["manufacturing_errors"].write(e)
        d = diag_with(peer, *words)
        check(d is not None, f"{what}: /diagnostics names {' '.join(words)}")
        still_running(what)

    # Measured loads whose vectors are in another frame: the twin applies no transform, so it
    # refuses them, naming the field and the frame it needs.
    m = peer.got["bearing_loads"][0][-1]
    m.header.frame_id = "base_link"
    peer.writers["measured/bearing_loads"].write(m)
    d = diag_with(peer, "measured/bearing_loads", "`header.frame_id`", '"base_link"', '"gearbox"')
    check(d is not None, "measured loads in frame base_link: /diagnostics names header.frame_id "
                         "and the fixed frame gearbox")
    still_running("measured loads in another frame")

    # A message of an incompatible layout under our type name: undecodable.
    @dataclasses.dataclass
    class Short(IdlStruct, typename="gearbox_twin_msgs::msg::dds_::OperatingPoint_"):
        x: t.uint8
    q = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10),
            Policy.DataRepresentation(use_cdrv0_representation=True))
    w = DataWriter(peer.dp, Topic(peer.dp, "rt/operating_point", Short, qos=q), qos=q)
    time.sleep(0.5)
    w.write(Short(x=7))
    d = diag_with(peer, "operating_point", "undecodable", "gearbox_twin_msgs/msg/OperatingPoint")
    check(d is not None, "undecodable message: /diagnostics names the topic and the expected type")
    still_running("undecodable message")

    # Another type on an input topic (DDS does not deliver it; discovery shows it).
    @dataclasses.dataclass
    class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
        data: str
    w2 = DataWriter(peer.dp, Topic(peer.dp, "rt/manufacturing_errors", String, qos=q), qos=q)
    w2.write(String(data="not an error set"))
    d = diag_with(peer, "manufacturing_errors", "std_msgs::msg::dds_::String_", seconds=20.0)
    check(d is not None, "another type on manufacturing_errors: /diagnostics names it and the expected type")
    still_running("another type on an input topic")


def main():
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    # input_timeout 1 s: a peer slowed by a loaded machine must not look like a stopped input.
    params = "/**:\n  ros__parameters:\n    input_timeout: 1.0\n    max_lag: 0.2\n"
    proc = start_node(binary, cache, params)
    peer = Peer()
    sys.exit(run_scenario(proc, lambda: (interop if mode == "interop" else bad_input)(peer), 10))


if __name__ == "__main__":
    main()
