#!/usr/bin/env python3
"""Issue 18 item 13, many gearboxes: several twins on one DDS domain, one per gearbox, each in
its own namespace, against independent Cyclone DDS peers (PyPI `cyclonedds`, types from
msg/*.msg through ROS 2's parser as in cyclone_peer.py). Starts the nodes itself, so run it
under scripts/isolated. Modes:

  test:   three nodes /plant1/gearbox_twin, /plant2/gearbox_twin, /plant3/gearbox_twin (one
          node name, three namespaces, hardware_id "gearbox K" from each one's params file),
          each driven by its own publisher (a DomainParticipant of its own) at 1620 rpm and its
          own torque: 1412, 1000 and 600 N*m. Each twin's windows come under its namespace, and
          its mean planet load follows its own input: by statics the mean pin force of a planet
          is T (1 + z_r / z_s) / (N r_c), proportional to the input torque, so the ratio of two
          plants' mean planet loads (20 windows each, all planets) is their torque ratio within
          1% (the window means' residual mesh-frequency content and the contact's stiffening
          are below 0.5%). On /diagnostics the three engine statuses are told apart by name
          (`/plantK/gearbox_twin: engine`) and hardware_id, each fed and computing (RUNNING,
          or CATCHING_UP / SKIPPED_AHEAD on a loaded machine; not STALE).
  bench:  `fleet.py bench N SECONDS NODE_BINARY CACHE_DIR`: N twins (4 planets, the presets'
          step) at real time, each fed 1 kHz operating points by its own publisher, for SECONDS
          after they all run; prints per twin its CPU share, the steps it skipped and its state
          counts, and the machine's load. A benchmark, not a test: nothing is asserted.

Usage: fleet.py MODE NODE_BINARY CACHE_DIR   (bench: fleet.py bench N SECONDS NODE_BINARY CACHE_DIR)
"""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ros_pipeline as rp  # noqa: E402
from cyclone_peer import T, check, Failure  # noqa: E402

from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

SPEED = 169.65  # rad/s: 1620 rpm
STATES = {0: "STARTING", 1: "RUNNING", 2: "STALE", 3: "CATCHING_UP", 4: "SKIPPED_AHEAD",
          5: "FAULT"}


def op(stamp_ns, torque):
    m = rp.op_msg(stamp_ns)
    m.input_speed, m.input_torque = SPEED, torque
    return m


class Plant:
    """One gearbox: its node, its own publisher (own participant) and readers."""

    def __init__(self, k, torque, binary, cache, params=""):
        self.ns, self.torque = f"/plant{k}", torque
        self.proc = rp.start_node(
            binary, cache,
            "/**:\n  ros__parameters:\n    input_timeout: 0.5\n"
            f"    hardware_id: gearbox {k}\n" + params,
            "--namespace", self.ns)
        domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
        self.dp = DomainParticipant(domain)
        self.writer = DataWriter(
            self.dp, Topic(self.dp, f"rt{self.ns}/operating_point", T["OperatingPoint"]),
            qos=rp.RELIABLE)
        self.rd = rp.Readers(self.dp, self.ns)

    def feed(self):
        self.writer.write(op(time.time_ns(), self.torque))


def wait_all(plants, pred, seconds, what):
    """Feeds every plant and polls until pred(plant) holds for each."""
    end = time.time() + seconds
    while time.time() < end:
        pending = []
        for p in plants:
            p.feed()
            p.rd.poll()
            if not pred(p):
                pending.append(p.ns)
        if not pending:
            return
        time.sleep(0.01)
    raise Failure(f"{what}: not for {pending} within {seconds} s")


def settled_windows(p):
    """Windows of plant p past settling (flag bit 0 clear)."""
    return [m for m in p.rd.got["bearing_loads"] if m.window.flags & 1 == 0]


def finish_all(plants, code):
    for p in plants:
        code = rp.finish(p.proc, code) or code
    return code


def fleet_test(binary, cache):
    plants = [Plant(k, t, binary, cache) for k, t in ((1, 1412.0), (2, 1000.0), (3, 600.0))]
    try:
        wait_all(plants, lambda p: len(settled_windows(p)) >= 20, 180,
                 "each twin publishes settled windows under its namespace")
        print("  ok: three twins publish windows under /plant1, /plant2, /plant3", flush=True)
        means = {}
        for p in plants:
            w = settled_windows(p)[-20:]
            loads = [pl.mean_magnitude for m in w for pl in m.planets]
            means[p.ns] = sum(loads) / len(loads)
            check(len(w[-1].planets) == 4, f"{p.ns}: 4 planets")
        ref = plants[0]
        for p in plants[1:]:
            ratio = means[p.ns] / means[ref.ns]
            want = p.torque / ref.torque
            check(abs(ratio / want - 1) <= 0.01,
                  f"{p.ns} follows its own input: mean planet load {means[p.ns]:.1f} N, "
                  f"{ratio:.4f} of {ref.ns}'s ({means[ref.ns]:.1f} N), torque ratio "
                  f"{want:.4f} (statics; 1%)")

        def engines_seen(p):
            st = {}
            for d in p.rd.got["diagnostics"]:
                for s in d.status:
                    if s.name.endswith(": engine"):
                        st[s.name] = s
            p.engines = st
            # Fed and computing: RUNNING, or behind its clock on a loaded machine (not STALE,
            # STARTING or FAULT).
            return all(f"{q.ns}/gearbox_twin: engine" in st
                       and st[f"{q.ns}/gearbox_twin: engine"].message.split(":")[0]
                       in ("RUNNING", "CATCHING_UP", "SKIPPED_AHEAD")
                       for q in plants)
        try:
            wait_all(plants, engines_seen, 180, "every engine status fed and computing on /diagnostics")
        except Failure:
            for p in plants:
                print(f"  {p.ns} sees: "
                      + "; ".join(f"{n}: {s.message[:60]!r}" for n, s in p.engines.items()))
            raise
        st = plants[0].engines
        for q in plants:
            s = st[f"{q.ns}/gearbox_twin: engine"]
            k = q.ns[len("/plant"):]
            check(s.hardware_id == f"gearbox {k}",
                  f"{q.ns}: told apart by name and hardware_id ({s.hardware_id!r})")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    return finish_all(plants, code)


def cpu_seconds(pid):
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def fleet_bench(n, seconds, binary, cache):
    # max_lag wide: a twin that falls behind is counted by its skipped steps, not its start.
    plants = [Plant(k, 1412.0, binary, cache, "    max_lag: 0.1\n") for k in range(1, n + 1)]
    try:
        wait_all(plants, lambda p: len(settled_windows(p)) >= 1, 300, "every twin runs")
        for p in plants:
            p.rd.got = {k: [] for k in p.rd.got}
        cpu0 = {p.ns: cpu_seconds(p.proc.pid) for p in plants}
        first = {}
        t0 = time.time()
        next_tick, next_poll = t0, t0
        loads = []
        while time.time() < t0 + seconds:
            for p in plants:
                p.feed()
            next_tick += 0.001
            if time.time() >= next_poll:
                next_poll += 0.1
                for p in plants:
                    p.rd.poll()
                    if p.rd.got["status"]:
                        first.setdefault(p.ns, p.rd.got["status"][0])
            if len(loads) < time.time() - t0:
                loads.append(float(open("/proc/loadavg").read().split()[0]))
            delay = next_tick - time.time()
            if delay > 0:
                time.sleep(delay)
        wall = time.time() - t0
        print(f"fleet bench: {n} twins, {wall:.0f} s, {os.cpu_count()} cores, 1-min load "
              f"median {sorted(loads)[len(loads) // 2]:.1f}")
        print("| twin | CPU (one core = 100 %) | skipped steps | steps | states |")
        print("|---|---|---|---|---|")
        for p in plants:
            p.rd.poll()
            sts = p.rd.got["status"]
            last = sts[-1] if sts else None
            skipped = (last.skipped_steps - first[p.ns].skipped_steps) if last else -1
            steps = (last.step_count - first[p.ns].step_count) if last else 0
            states = {}
            for s in sts:
                states[STATES.get(s.state, s.state)] = states.get(STATES.get(s.state, s.state), 0) + 1
            cpu = 100 * (cpu_seconds(p.proc.pid) - cpu0[p.ns]) / wall
            print(f"| {p.ns} | {cpu:.1f} % | {skipped} | {steps} | {states} |")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    return finish_all(plants, code)


def main():
    if sys.argv[1] == "bench":
        n, seconds, binary, cache = int(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5]
        sys.exit(1 if fleet_bench(n, seconds, binary, cache) else 0)
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    code = {"test": fleet_test}[mode](binary, cache)
    sys.exit(1 if code else 0)


if __name__ == "__main__":
    main()
