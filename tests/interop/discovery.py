#!/usr/bin/env python3
"""Issue 18 item 8: the node follows ROS 2's discovery range, seen from an independent peer
(Cyclone DDS from Python, PyPI `cyclonedds`; types from msg/*.msg as in cyclone_peer.py).
Starts the nodes itself, so run it under scripts/isolated (only `lo`, so LOCALHOST and SUBNET
reach the same peers here; what tells them apart is which interfaces are used, not tested).

  range:  three nodes, each fed operating points by this peer:
          /local  with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST: discovered, windows arrive;
          /legacy with ROS_LOCALHOST_ONLY=1 and ROS_AUTOMATIC_DISCOVERY_RANGE=OFF: rcl honours
                  the deprecated variable and ignores the range, so it is discovered too;
          /off    with ROS_AUTOMATIC_DISCOVERY_RANGE=OFF: never discovered, no window and no
                  participant of it in the peer's DCPSParticipant builtin topic, while the
                  other two are (10 s more after both ran: a deadline, not a timed assertion).
          A bad value (`lan`) makes `run` exit 1 before DDS starts, naming the variable and the
          valid values.

Usage: discovery.py MODE NODE_BINARY CACHE_DIR
"""

import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ros_pipeline as rp  # noqa: E402
from cyclone_peer import T, check, Failure  # noqa: E402

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsParticipant  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402


def start(binary, cache, ns, env):
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write("/**:\n  ros__parameters:\n    input_timeout: 0.5\n")
    f.close()
    full = {k: v for k, v in os.environ.items()
            if k not in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOCALHOST_ONLY")}
    full.update(env)
    return subprocess.Popen([binary, "run", "--params-file", f.name, "--cache-dir", cache,
                             "--namespace", ns],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=full)


def range_mode(binary, cache):
    bad = subprocess.run([binary, "run", "--cache-dir", cache],
                         env={**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "lan"},
                         capture_output=True, text=True, timeout=120)
    check(bad.returncode == 1 and "ROS_AUTOMATIC_DISCOVERY_RANGE" in bad.stderr
          and "`lan`" in bad.stderr and "LOCALHOST" in bad.stderr,
          f"a bad range is refused naming the variable and the valid values: "
          f"{bad.stderr.strip()[:200]!r}")
    nodes = {
        "/local": start(binary, cache, "/local", {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}),
        "/legacy": start(binary, cache, "/legacy", {"ROS_LOCALHOST_ONLY": "1",
                                                    "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}),
        "/off": start(binary, cache, "/off", {"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}),
    }
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    writers = {ns: DataWriter(dp, Topic(dp, f"rt{ns}/operating_point", T["OperatingPoint"]),
                              qos=rp.RELIABLE) for ns in nodes}
    readers = {ns: rp.Readers(dp, ns) for ns in nodes}
    participants = BuiltinDataReader(dp, BuiltinTopicDcpsParticipant)
    seen = set()

    def feed_and_poll():
        for ns, w in writers.items():
            w.write(rp.op_msg(time.time_ns()))
            readers[ns].poll()
        for p in participants.take(N=100):
            seen.add(str(p.key))

    def windows(ns):
        return len(readers[ns].got["bearing_loads"])
    code = 1
    try:
        end = time.time() + 180
        while time.time() < end and not (windows("/local") and windows("/legacy")):
            feed_and_poll()
            time.sleep(0.01)
        check(windows("/local") > 0, "LOCALHOST: the node is discovered and its windows arrive")
        check(windows("/legacy") > 0,
              "ROS_LOCALHOST_ONLY=1 prevails over ROS_AUTOMATIC_DISCOVERY_RANGE=OFF (rcl)")
        end = time.time() + 10
        while time.time() < end:
            feed_and_poll()
            time.sleep(0.01)
        check(windows("/off") == 0, f"OFF: no window of /off ({windows('/off')})")
        others = seen - {str(dp.guid)}
        check(len(others) == 2,
              f"OFF: the peer discovers two participants, not three ({len(others)})")
        code = 0
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
    for ns, proc in nodes.items():
        code = rp.finish(proc, code) or code
    return code


def main():
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    sys.exit(1 if {"range": range_mode}[mode](binary, cache) else 0)


if __name__ == "__main__":
    main()
