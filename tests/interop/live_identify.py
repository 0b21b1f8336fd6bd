#!/usr/bin/env python3
"""The node's live estimator (identify.enabled) seen from an independent DDS peer (Eclipse
Cyclone DDS, with the types of msg/*.msg: see cyclone_peer.py, whose helpers this uses).

Starts the node (`gearbox-twin run`, the 4-planet OH-58 preset, with identify.enabled and a
tolerance file of planet_tangential: 20 um and planet_thickness: 40 um; run this under scripts/isolated). While nothing is
published the node computes its sensitivities at its configured operating point; the peer
waits for `/diagnostics` to say they are ready (`<node>: identify` with
sensitivity_model_runs), then publishes, in real time, the operating points and measured
bearing loads of the data file $LIVE_IDENTIFY_DATA (made by
tests/node_estimates_errors_live.rs: the twin's real-time tier with planet 2 tangential
31 um, 0.1 s of settling then 7 s, noisy), stamped from now on. It checks:

  - estimated_errors arrive at >= 1 Hz: at least 5 messages; consecutive ones end 1 s of
    measured time apart (+- 20 ms) and arrive on average at most 1.2 s of wall time apart;
    each window spans 2 s (+- 20 ms);
  - every one has one estimated error and names planet 2's tangential error within +-3 um of
    31 um, as the offline acceptance names it: estimated itself (planet_tangential[1],
    VERDICT_ESTIMATED, outside its 20 um tolerance), or listed as indistinguishable from the
    estimated one with that value (planet 2's tooth thickness error loads the planet as twice
    its tangential error: docs/identify.md; its tolerance here is 40 um, twice); at least one of
    them the tangential error itself;
  - /diagnostics carries the WARN `<node>: identify` worded "planet 2 tangential position
    error ... exceeds 20.0 um";
  - no measured window was dropped (dropped_windows 0);
  - SIGTERM shuts the node down with exit code 0;
  - the node's recording (`run --record`), read by rosbags (an independent reader, with the
    types the bag's own schemas declare), holds /estimated_errors as
    gearbox_twin_msgs/msg/EstimatedErrors: every estimate the peer received, by its window end,
    with the same estimated errors and values.

Mode `bad-tolerances`: the tolerance file has a negative band; `/diagnostics` says ERROR on
`<node>: identify`, naming the file, the field (planet_tangential) and its valid range, and the
node keeps publishing bearing_loads.

Usage: live_identify.py MODE NODE_BINARY CACHE_DIR (MODE: `live` or `bad-tolerances`)
"""

import json
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cyclone_peer as cp  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

TRUE = 31e-6
TOL = 20e-6
NAME = "/gearbox_twin: identify"


def stamp(ns):
    return cp.T["Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def bearing(b):
    """The sun's or the carrier's load [x, y, |F|]: a vector in the header's frame."""
    x = cp.default(cp.T["BearingLoad"])
    x.mean_force = cp.T["Vector3"](x=b[0], y=b[1], z=0.0)
    x.mean_magnitude = b[2]
    x.min_magnitude = float("nan")
    x.peak_magnitude = float("nan")
    x.rms_magnitude = float("nan")
    return x


def planet(b):
    """A planet's load [radial, tangential, |F|]: components along its pin."""
    x = cp.default(cp.T["PlanetBearingLoad"])
    x.mean_radial_force = b[0]
    x.mean_tangential_force = b[1]
    x.mean_magnitude = b[2]
    x.min_magnitude = float("nan")
    x.peak_magnitude = float("nan")
    x.rms_magnitude = float("nan")
    return x


def live(peer, data):
    est_r = DataReader(peer.dp, Topic(peer.dp, "rt/estimated_errors", cp.T["EstimatedErrors"]),
                       qos=cp.READER_RELIABLE)
    got = []

    def poll():
        peer.poll()
        for m in est_r.take(N=100):
            got.append((time.time(), m))

    def identify_status(pred):
        for arr in reversed(peer.got["diagnostics"][0]):
            for s in getattr(arr, "status", []):
                if s.name == NAME and pred(s):
                    return s
        return None

    print("waiting for the sensitivities at the configured operating point", flush=True)
    end = time.time() + 900
    ready = None
    shown = time.time()
    while time.time() < end and ready is None:
        poll()
        ready = identify_status(lambda s: any(v.key == "sensitivity_model_runs" for v in s.values))
        if time.time() > shown + 15:
            shown = time.time()
            last = identify_status(lambda s: True)
            names = {s.name for arr in peer.got["diagnostics"][0] for s in getattr(arr, "status", [])}
            print(f"  still waiting; {len(peer.got['diagnostics'][0])} diagnostics, statuses {sorted(names)}; "
                  f"identify: {last.level if last else None} {last.message if last else ''} "
                  f"{[(v.key, v.value) for v in last.values] if last else ''}", flush=True)
        time.sleep(0.2)
    cp.check(ready is not None, "/diagnostics says the sensitivities are ready")
    print("  " + "; ".join(f"{v.key}={v.value}" for v in ready.values), flush=True)
    peer.clear()
    got.clear()

    # Publish the data in real time from now: operating points at their stamps, measured
    # windows at their ends.
    events = [(o[0], "op", o) for o in data["ops"]]
    events += [(w["stamp"] + w["duration"], "w", w) for w in data["windows"]]
    events.sort(key=lambda e: e[0])
    t0_wall = time.time_ns()
    base = t0_wall - data["ops"][0][0]
    for at, kind, e in events:
        while time.time_ns() < base + at:
            time.sleep(0.001)
        if kind == "op":
            peer.writers["operating_point"].write(cp.T["OperatingPoint"](
                header=cp.T["Header"](stamp=stamp(base + e[0]), frame_id=""),
                input_speed=e[1], input_torque=e[2]))
        else:
            m = cp.default(cp.T["BearingLoads"])
            m.header = cp.T["Header"](stamp=stamp(base + e["stamp"]), frame_id="gearbox")
            m.window.duration = cp.T["Duration"](sec=e["duration"] // 1_000_000_000,
                                                 nanosec=e["duration"] % 1_000_000_000)
            m.sun = bearing(e["sun"])
            m.carrier = bearing(e["carrier"])
            m.planets = [planet(p) for p in e["planets"]]
            total = sum(p[2] for p in e["planets"])
            m.load_sharing = [p[2] / total for p in e["planets"]]
            m.load_sharing_peak = [float("nan")] * len(e["planets"])
            m.overload_sharing = float("nan")
            peer.writers["measured/bearing_loads"].write(m)
        poll()
    # The last estimates and diagnostics.
    end = time.time() + 10
    while time.time() < end:
        poll()
        time.sleep(0.05)

    cp.check(len(got) >= 5, f"{len(got)} estimated_errors messages for 7 s of measured data")
    ends = [cp.ns_of(m.window_end) for _, m in got]
    gaps = [(b - a) * 1e-9 for a, b in zip(ends, ends[1:])]
    # ±20 ms inclusive: a gap of two 10 ms windows more is 1.02 s, which is 1.0200000000000000178
    # in binary; 1e-9 s keeps the boundary inside.
    cp.check(all(abs(g - 1.0) <= 0.02 + 1e-9 for g in gaps), f"estimates 1 s of measured time apart {gaps}")
    walls = [t for t, _ in got]
    mean_wall = (walls[-1] - walls[0]) / (len(walls) - 1)
    cp.check(mean_wall <= 1.2, f"estimates arrive every {mean_wall:.2f} s of wall time (>= 1 Hz)")
    tangential = []
    for _, m in got:
        span = (cp.ns_of(m.window_end) - cp.ns_of(m.window_start)) * 1e-9
        cp.check(abs(span - 2.0) <= 0.02 + 1e-9, f"window of {m.windows} measured windows spans {span:.3f} s")
        est = [e for e in m.errors if e.verdict == 0]
        names = [f"{e.name} {e.value * 1e6:+.2f} +- {e.sigma * 1e6:.2f} um (alternatives "
                 f"{list(zip(e.alternatives, [round(v * 1e6, 2) for v in e.alternative_values]))})"
                 for e in est]
        # Named as the offline acceptance names it: the estimated error is the true one, or
        # lists the true one as indistinguishable (a planet's tooth thickness error loads it
        # as twice its tangential error), with the true one's value.
        cp.check(len(est) == 1, f"one estimated error: {names}")
        e = est[0]
        if e.name == "planet_tangential[1]":
            value = e.value
            cp.check(e.kind == "planet_tangential" and e.planet == 1, "kind and planet index")
            cp.check(e.outside_tolerance and abs(e.tolerance - TOL) < 1e-12,
                     "outside its 20 um tolerance with confidence")
            tangential.append(e)
        else:
            alt = dict(zip(e.alternatives, e.alternative_values))
            cp.check("planet_tangential[1]" in alt,
                     f"{names[0]} lists planet 2's tangential error as indistinguishable")
            value = alt["planet_tangential[1]"]
            cp.check(e.name != "planet_thickness[1]" or
                     (e.outside_tolerance and abs(e.tolerance - 2 * TOL) < 1e-12),
                     "planet 2's thickness error outside its 40 um tolerance with confidence")
        cp.check(abs(value - TRUE) <= 3e-6,
                 f"planet 2's tangential error {value * 1e6:+.2f} um within +-3 um of 31 um ({names[0]})")
        cp.check(m.dropped_windows == 0, "no measured window dropped")
    cp.check(len(tangential) >= 1,
             f"{len(tangential)} of {len(got)} estimates name the tangential error itself")
    warn = identify_status(lambda s: s.level == 1)
    cp.check(warn is not None, f"/diagnostics `{NAME}` WARN")
    cp.check("planet 2 tangential position error" in warn.message
             and "exceeds 20.0 µm" in warn.message, f"worded: {warn.message}")
    return [m for _, m in got]


def same(errors):
    """What must match between a published and a recorded estimate: each error's name, verdict
    and value (bit for bit; a value not identifiable is NaN, compared as its repr)."""
    return [(e.name, int(e.verdict), repr(float(e.value))) for e in errors]


def recorded_estimates(bag, got):
    """The node's bag holds every estimate the peer received (rosbags reads it)."""
    from pathlib import Path
    from rosbags.highlevel import AnyReader
    with AnyReader([Path(bag)]) as reader:
        conns = [c for c in reader.connections if c.topic == "/estimated_errors"]
        cp.check(len(conns) == 1 and conns[0].msgtype == "gearbox_twin_msgs/msg/EstimatedErrors",
                 f"the bag has /estimated_errors as gearbox_twin_msgs/msg/EstimatedErrors "
                 f"({[(c.topic, c.msgtype) for c in reader.connections]})")
        recorded = {}
        for conn, _, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, conn.msgtype)
            end = m.window_end.sec * 1_000_000_000 + m.window_end.nanosec
            recorded[end] = same(m.errors)
    for m in got:
        end = cp.ns_of(m.window_end)
        cp.check(end in recorded, f"the estimate of the window ending at {end} ns is recorded")
        cp.check(recorded[end] == same(m.errors),
                 f"the recorded estimate ending at {end} ns is the one published: "
                 f"{recorded[end]} against {same(m.errors)}")
    print(f"  ok: the bag holds all {len(got)} estimates published ({len(recorded)} recorded)")


def bad_tolerances(peer):
    """A tolerance file with a negative band: /diagnostics `<node>: identify` says ERROR naming
    the file, the field and its valid range, and the node keeps publishing."""
    d = cp.diag_with(peer, "identify.tolerances", "planet_tangential", "valid range",
                     seconds=120.0)
    cp.check(d is not None, "/diagnostics names the bad tolerance field and its valid range")
    s = [s for s in d.status if s.name == NAME][0]
    cp.check(s.level == 2, f"`{NAME}` is ERROR: {s.message}")
    peer.clear()
    peer.run(1.0)
    got = peer.got["bearing_loads"][0]
    peer.collect(lambda: len(got) >= 10, 60.0)
    cp.check(len(got) >= 10, f"the node keeps running ({len(got)} bearing_loads windows)")


def main():
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    tol = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    if mode == "bad-tolerances":
        tol.write("planet_tangential: -2 um\n")
        tol.close()
        params = ("/**:\n  ros__parameters:\n    identify:\n"
                  f"      enabled: true\n      tolerances: {tol.name}\n")
        proc = cp.start_node(binary, cache, params)
        peer = cp.Peer()
        sys.exit(cp.run_scenario(proc, lambda: bad_tolerances(peer), 30))
    with open(os.environ["LIVE_IDENTIFY_DATA"]) as f:
        data = json.load(f)
    tol.write("planet_tangential: 20 um\nplanet_thickness: 40 um\n")
    tol.close()
    params = ("/**:\n  ros__parameters:\n    input_timeout: 1.0\n    identify:\n"
              f"      enabled: true\n      tolerances: {tol.name}\n")
    bag = os.path.join(tempfile.mkdtemp(), "bag")
    proc = cp.start_node(binary, cache, params, ["--record", bag])
    peer = cp.Peer()
    got = []
    code = cp.run_scenario(proc, lambda: got.extend(live(peer, data)), 30)
    if code == 0:
        try:
            recorded_estimates(bag, got)
        except cp.Failure as f:
            print(f"FAILED: {f}", flush=True)
            code = 1
    sys.exit(code)


if __name__ == "__main__":
    main()
