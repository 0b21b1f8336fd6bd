#!/usr/bin/env python3
"""The soak of scripts/soak (run it through that script: it runs this inside scripts/isolated).

An independent DDS peer (Eclipse Cyclone DDS; types from msg/*.msg via ROS 2's parser, as in
tests/interop/cyclone_peer.py) starts the node with --record and, for DURATION seconds of wall
time, publishes operating points at 1 kHz (stamped now; speed and torque varying slowly around
1620 rpm and 1412 N·m), a new error set every second (planet 1 tangential 0, 25, 50 µm in turn)
and measured bearing loads at 100 Hz (the node's latest window, planet 1 +5 %). Every second it
samples the node's RSS (/proc/PID/status VmRSS) and CPU (utime + stime from /proc/PID/stat),
the latest `status` (lag, skipped steps, state, real-time factor), and what can explain a
skip: the machine's CPU steal time (the `steal` column of /proc/stat: the VM's hypervisor
running something else on our CPUs) and the twin thread's run-queue delay (the 2nd field of
/proc/PID/task/TID/schedstat: ns it was runnable but waiting for a CPU; the thread is found by
its name, `twin`, in /proc/PID/task/*/comm), both per second. The recorder's own counts come
from the latest `<node>: recording` status on /diagnostics. At the end it stops the node with
SIGTERM and prints a summary, with, for each skip event (consecutive seconds in which the
skipped-step count grew), the steal and run-queue delay in the seconds around it.

Usage: soak.py DURATION_S NODE_BINARY OUT_DIR
"""

import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "interop"))
from cyclone_peer import T, default  # noqa: E402

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

RELIABLE = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10))
READER = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(200))
STATES = {0: "STARTING", 1: "RUNNING", 2: "STALE", 3: "CATCHING_UP", 4: "SKIPPED_AHEAD", 5: "FAULT"}
TICK = 0.001
WARMUP_S = 60.0
TWIN_THREAD = "twin"  # std::thread::Builder::name in src/node/mod.rs
AROUND_S = (2, 1)  # seconds before and after a skip event shown with it


def stamp(ns):
    return T["Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def cpu_ticks(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])  # utime + stime (fields 14, 15)


def steal_ticks():
    """The machine's steal time since boot, all CPUs [clock ticks] (/proc/stat, `cpu` line)."""
    with open("/proc/stat") as f:
        fields = f.readline().split()
    return int(fields[8]) if len(fields) > 8 else 0  # cpu user nice system idle iowait irq softirq steal


def thread_id(pid, name):
    """The tid of the thread of `pid` named `name` (/proc/PID/task/*/comm), or None."""
    try:
        tids = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return None
    for tid in tids:
        try:
            with open(f"/proc/{pid}/task/{tid}/comm") as f:
                if f.read().strip() == name:
                    return int(tid)
        except OSError:
            continue
    return None


def runq_wait_ns(pid, tid):
    """Time thread `tid` has waited on a run queue since it started [ns] (schedstat field 2),
    or None."""
    try:
        with open(f"/proc/{pid}/task/{tid}/schedstat") as f:
            return int(f.read().split()[1])
    except (OSError, IndexError, ValueError):
        return None


def skip_events(samples):
    """Consecutive samples in which the skipped-step count grew: (first index, last index,
    steps skipped)."""
    events = []
    for i in range(1, len(samples)):
        grew = samples[i][4] - samples[i - 1][4]
        if grew <= 0:
            continue
        if events and events[-1][1] == i - 1:
            first, _, steps = events[-1]
            events[-1] = (first, i, steps + grew)
        else:
            events.append((i, i, grew))
    return events


def pct(xs, q):
    if not xs:
        return float("nan")
    s = sorted(xs)
    return s[min(len(s) - 1, int(q * (len(s) - 1) + 0.5))]


def main():
    dur, binary, out = float(sys.argv[1]), sys.argv[2], sys.argv[3]
    bag = os.path.join(out, "bag")
    if os.path.exists(bag):
        shutil.rmtree(bag)
    params = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    params.write("/**:\n  ros__parameters:\n    publish_rate: 100.0\n")
    params.close()
    log = open(os.path.join(out, "node.log"), "w")
    record = os.environ.get("SOAK_RECORD", "1") != "0"
    proc = subprocess.Popen([binary, "run", "--params-file", params.name]
                            + (["--record", bag] if record else []),
                            stdout=log, stderr=subprocess.STDOUT)
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    op_w = DataWriter(dp, Topic(dp, "rt/operating_point", T["OperatingPoint"]), qos=RELIABLE)
    err_w = DataWriter(dp, Topic(dp, "rt/manufacturing_errors", T["ManufacturingErrors"]),
                       qos=RELIABLE)
    meas_w = DataWriter(dp, Topic(dp, "rt/measured/bearing_loads", T["BearingLoads"]),
                        qos=RELIABLE)
    loads_r = DataReader(dp, Topic(dp, "rt/bearing_loads", T["BearingLoads"]), qos=READER)
    diag_r = DataReader(dp, Topic(dp, "rt/diagnostics", T["DiagnosticArray"]), qos=READER)
    status_r = DataReader(dp, Topic(dp, "rt/status", T["TwinStatus"]), qos=READER)
    resid_r = DataReader(dp, Topic(dp, "rt/residuals", T["LoadResiduals"]), qos=READER)
    sent = {"operating_point": 0, "manufacturing_errors": 0, "measured": 0}
    got = {"windows": 0, "residuals": 0, "status": 0}
    states = {}
    latest = {"loads": None, "status": None, "recording": None}
    missed_ticks = 0

    def op(now_ns):
        t = now_ns * 1e-9
        m = T["OperatingPoint"](header=T["Header"](stamp=stamp(now_ns), frame_id=""),
                                input_speed=169.65 + 5.0 * ((t % 20.0) / 20.0),
                                input_torque=1412.0 + 100.0 * ((t % 7.0) / 7.0))
        op_w.write(m)
        sent["operating_point"] += 1

    def poll():
        for m in loads_r.take(N=200):
            got["windows"] += 1
            latest["loads"] = m
        for m in status_r.take(N=200):
            got["status"] += 1
            states[STATES.get(m.state, m.state)] = states.get(STATES.get(m.state, m.state), 0) + 1
            latest["status"] = m
        got["residuals"] += len(resid_r.take(N=200))
        for d in diag_r.take(N=200):
            for st in d.status:
                if st.name.endswith(": recording"):
                    latest["recording"] = {kv.key: kv.value for kv in st.values}
                    latest["recording"]["level"] = int.from_bytes(st.level, "little") \
                        if isinstance(st.level, bytes) else int(st.level)

    # Start-up: feed until the first window (FE tables from the cache, DDS discovery).
    t_start = time.time()
    while latest["loads"] is None:
        if proc.poll() is not None or time.time() - t_start > 300:
            print(f"soak: the node did not start (exit {proc.poll()}); see {out}/node.log")
            sys.exit(1)
        op(time.time_ns())
        poll()
        time.sleep(0.01)
    print(f"soak: node running after {time.time() - t_start:.1f} s; soaking {dur:.0f} s",
          flush=True)
    states.clear()
    samples = []  # (t, rss_kb, cpu %, lag, skipped, state, rtf, steps, load, steal ms, runq ms)
    hz = os.sysconf("SC_CLK_TCK")
    t0 = time.time()
    next_tick = t0
    next_10ms = t0
    next_s = t0 + 1.0
    last_cpu, last_cpu_t = cpu_ticks(proc.pid), t0
    last_steal = steal_ticks()
    twin_tid = thread_id(proc.pid, TWIN_THREAD)
    last_runq = runq_wait_ns(proc.pid, twin_tid) if twin_tid else None
    k_err = 0
    with open(os.path.join(out, "samples.csv"), "w") as csv:
        csv.write("t_s,rss_kb,cpu_percent,lag_s,skipped_steps,state,real_time_factor,steps,"
                  "load_1min,steal_ms,twin_runq_wait_ms\n")
        while True:
            now = time.time()
            if now - t0 >= dur:
                break
            if proc.poll() is not None:
                print(f"soak: the node exited ({proc.returncode}) at {now - t0:.1f} s")
                break
            if now >= next_tick:
                op(time.time_ns())
                next_tick += TICK
                if now - next_tick > 0.05:  # more than 50 ticks behind: skip, count
                    behind = int((now - next_tick) / TICK)
                    missed_ticks += behind
                    next_tick += behind * TICK
            if now >= next_10ms:
                poll()
                m = latest["loads"]
                if m is not None:
                    s = ns_of_time(m.header.stamp) + 1_000_000
                    m.header.stamp = stamp(s)
                    m.planets[0].mean_magnitude *= 1.05
                    meas_w.write(m)
                    sent["measured"] += 1
                    latest["loads"] = None
                next_10ms += 0.01
            if now >= next_s:
                e = default(T["ManufacturingErrors"])
                e.header = T["Header"](stamp=stamp(time.time_ns()), frame_id="")
                e.planet_tangential = [25e-6 * (k_err % 3)]
                err_w.write(e)
                sent["manufacturing_errors"] += 1
                k_err += 1
                c, ct = cpu_ticks(proc.pid), time.time()
                cpu = 100.0 * (c - last_cpu) / hz / (ct - last_cpu_t)
                last_cpu, last_cpu_t = c, ct
                # Per second since the last sample: the machine's steal time (all CPUs) and
                # the twin thread's run-queue wait [ms]; NaN until the thread is found.
                st_ticks = steal_ticks()
                steal_ms = 1000.0 * (st_ticks - last_steal) / hz
                last_steal = st_ticks
                if twin_tid is None:
                    twin_tid = thread_id(proc.pid, TWIN_THREAD)
                    last_runq = runq_wait_ns(proc.pid, twin_tid) if twin_tid else None
                    runq_ms = float("nan")
                else:
                    w = runq_wait_ns(proc.pid, twin_tid)
                    runq_ms = (w - last_runq) * 1e-6 if w is not None and last_runq is not None \
                        else float("nan")
                    last_runq = w
                st = latest["status"]
                row = (now - t0, rss_kb(proc.pid), cpu,
                       st.lag.sec + st.lag.nanosec * 1e-9 if st else float("nan"),
                       st.skipped_steps if st else 0,
                       STATES.get(st.state, st.state) if st else "none",
                       st.real_time_factor if st else float("nan"),
                       st.step_count if st else 0,
                       float(open("/proc/loadavg").read().split()[0]),
                       steal_ms, runq_ms)
                samples.append(row)
                csv.write(",".join(str(x) for x in row) + "\n")
                csv.flush()
                if len(samples) % 60 == 0:
                    print(f"soak: {row[0]:7.0f} s  RSS {row[1] / 1024:6.1f} MB  CPU {cpu:5.1f} %  "
                          f"lag {row[3]:.4f} s  skipped {row[4]}  {row[5]}", flush=True)
                next_s += 1.0
            sleep = min(next_tick, next_10ms, next_s) - time.time()
            if sleep > 0:
                time.sleep(sleep)
    wall = time.time() - t0
    poll()
    proc.send_signal(signal.SIGTERM)
    try:
        rc = proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        rc = "killed"
    bag_mb = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(bag)
                 for f in fs) / 1e6 if os.path.exists(bag) else 0.0
    # `run --record` splits the bag (--max-bag-duration, default 300 s): its MCAP files.
    bag_files = len([f for f in os.listdir(bag) if f.endswith(".mcap")]) \
        if os.path.exists(bag) else 0
    if os.environ.get("SOAK_KEEP_BAG") != "1" and os.path.exists(bag):
        shutil.rmtree(bag)
    warm = [s for s in samples if s[0] >= min(WARMUP_S, 0.1 * dur)]
    rss = [s[1] / 1024 for s in warm]
    cpu = [s[2] for s in warm]
    lag = [s[3] for s in warm if s[3] == s[3]]
    skipped_first = warm[0][4] if warm else 0
    skipped_last = samples[-1][4] if samples else 0
    lines = [
        f"soak summary: {wall:.0f} s at real time, node {binary}, exit code after SIGTERM {rc}",
        f"  inputs sent: {sent['operating_point']} operating points "
        f"({sent['operating_point'] / wall:.0f} Hz; {missed_ticks} ticks missed by the peer), "
        f"{sent['manufacturing_errors']} error sets, {sent['measured']} measured loads",
        f"  received: {got['windows']} windows ({got['windows'] / wall:.1f} Hz), "
        f"{got['residuals']} residuals, {got['status']} status",
    ]
    if rss:
        lines += [
            f"  RSS after {warm[0][0]:.0f} s: first {rss[0]:.1f} MB, min {min(rss):.1f}, "
            f"max {max(rss):.1f}, last {rss[-1]:.1f} MB: drift {100 * (rss[-1] - rss[0]) / rss[0]:+.2f} %, "
            f"span {100 * (max(rss) - min(rss)) / rss[0]:.2f} % of the first",
            f"  CPU (one core = 100 %): mean {statistics.mean(cpu):.1f} %, p95 {pct(cpu, 0.95):.1f} %, "
            f"max {max(cpu):.1f} %",
        ]
    if lag:
        lines.append(f"  lag (status, sampled 1/s): median {pct(lag, 0.5) * 1e3:.2f} ms, "
                     f"p99 {pct(lag, 0.99) * 1e3:.2f} ms, max {max(lag) * 1e3:.2f} ms")
    lines += [
        f"  skipped steps: {skipped_last} in all, {skipped_last - skipped_first} after warm-up; "
        f"steps {samples[-1][7] if samples else 0}",
        f"  status states seen: {dict(sorted(states.items()))}",
    ]
    steal = [s[9] for s in samples]
    runq = [s[10] for s in samples if s[10] == s[10]]
    if steal:
        lines.append(f"  CPU steal (the hypervisor, all {os.cpu_count()} CPUs, ms per s): median "
                     f"{pct(steal, 0.5):.0f}, p99 {pct(steal, 0.99):.0f}, max {max(steal):.0f}")
    if runq:
        lines.append(f"  twin thread's run-queue wait (ms per s): median {pct(runq, 0.5):.2f}, "
                     f"p99 {pct(runq, 0.99):.2f}, max {max(runq):.2f}")
    else:
        lines.append(f"  twin thread's run-queue wait: no samples (no thread named "
                     f"{TWIN_THREAD!r} found, or no /proc/PID/task/TID/schedstat)")
    events = skip_events(samples)
    lines.append(f"  skip events (seconds in which skipped steps grew, consecutive ones joined): "
                 f"{len(events)}")
    for first, last, steps in events:
        lo, hi = max(0, first - AROUND_S[0]), min(len(samples) - 1, last + AROUND_S[1])
        around = samples[lo:hi + 1]
        lines.append(
            f"    {samples[first][0] - 1:.0f}-{samples[last][0]:.0f} s: {steps} steps; "
            f"in {around[0][0] - 1:.0f}-{around[-1][0]:.0f} s, per second: steal ms "
            f"[{' '.join(f'{s[9]:.0f}' for s in around)}], twin run-queue wait ms "
            f"[{' '.join(f'{s[10]:.1f}' for s in around)}], load "
            f"[{' '.join(f'{s[8]:.1f}' for s in around)}]")
    rec = latest["recording"]
    if not record:
        rec = None
    lines += [
        (f"  recorder (last <node>: recording status): {rec.get('messages_written')} messages "
         f"written, {rec.get('recording_dropped', '?')} dropped (queue full), queue peak "
         f"{rec.get('recording_queue_peak', '?')} messages, level {rec.get('level')}")
        if rec else ("  recorder: no <node>: recording status seen on /diagnostics" if record
                     else "  recorder: off"),
        f"  machine load (1-min load average, {os.cpu_count()} cores): median "
        f"{pct([s[8] for s in samples], 0.5):.1f}, max {max(s[8] for s in samples):.1f}"
        if samples else "  machine load: no samples",
        (f"  bag: {bag_mb:.0f} MB ({bag_mb / wall * 60:.1f} MB/min) in {bag_files} files"
         + ("" if os.environ.get("SOAK_KEEP_BAG") == "1" else ", removed"))
        if record else "  recording off (SOAK_RECORD=0)",
        f"  samples: {out}/samples.csv, node log: {out}/node.log",
    ]
    text = "\n".join(lines)
    print(text)
    with open(os.path.join(out, "summary.txt"), "w") as f:
        f.write(text + "\n")
    sys.exit(0 if rc == 0 else 1)


def ns_of_time(t):
    return t.sec * 1_000_000_000 + t.nanosec


if __name__ == "__main__":
    main()
