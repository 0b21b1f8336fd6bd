#!/usr/bin/env python3
"""A node started with ROS command-line arguments, driven and read by Eclipse Cyclone DDS.

The node runs as `gearbox-twin run --name gearbox_twin --ros-args -r __ns:=/plant1 -r
__node:=twin_b -r operating_point:=feed/op -p publish_rate:=50 --params-file F -- ...`, where F
has a section `/plant1/twin_b` (the final, remapped name) with hardware_id "remapped A", and a
`gearbox_twin:` section (the name as given, root namespace) that must not apply. Types from
msg/*.msg by ROS 2's parser (cyclone_peer.py's loader); Cyclone matches endpoints on type names.
Checks:
  - operating points on the old name, rt/plant1/operating_point, drive nothing: no
    bearing_loads window in 4 s, while /diagnostics names the node `/plant1/twin_b`;
  - on the remapped name, rt/plant1/feed/op, they do: bearing_loads windows on
    rt/plant1/bearing_loads (the remapped namespace), of 200 steps of 1e-4 s (publish_rate 50
    from `-p`, not the params file's 25 of the `gearbox_twin:` section);
  - /diagnostics statuses are named `/plant1/twin_b: ...` with hardware_id "remapped A";
  - SIGTERM shuts the node down with exit code 0.

Usage: ros_args.py MODE NODE_BINARY CACHE_DIR   (MODE: remap)
"""

import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cyclone_peer import T, check, Failure, RELIABLE  # noqa: E402
from ros_pipeline import finish, op_msg  # noqa: E402

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

READER = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100))
PARAMS = """\
/plant1/twin_b:
  ros__parameters:
    hardware_id: remapped A
    input_timeout: 0.5
gearbox_twin:
  ros__parameters:
    publish_rate: 25
    hardware_id: not this one
"""


def remap(binary, cache):
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write(PARAMS)
    f.close()
    proc = subprocess.Popen(
        [binary, "run", "--name", "gearbox_twin", "--ros-args", "-r", "__ns:=/plant1", "-r",
         "__node:=twin_b", "-r", "operating_point:=feed/op", "-p", "publish_rate:=50",
         "--params-file", f.name, "--", "--cache-dir", cache],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    old_w = DataWriter(dp, Topic(dp, "rt/plant1/operating_point", T["OperatingPoint"]),
                       qos=RELIABLE)
    new_w = DataWriter(dp, Topic(dp, "rt/plant1/feed/op", T["OperatingPoint"]), qos=RELIABLE)
    loads = DataReader(dp, Topic(dp, "rt/plant1/bearing_loads", T["BearingLoads"]), qos=READER)
    diag = DataReader(dp, Topic(dp, "rt/diagnostics", T["DiagnosticArray"]), qos=READER)
    got_diag = []

    def statuses():
        got_diag.extend(diag.take(N=1000))
        return {s.name: s for d in got_diag for s in d.status}

    try:
        # The node is up once it publishes /diagnostics under its remapped name.
        end = time.time() + 120
        while time.time() < end and "/plant1/twin_b: engine" not in statuses():
            old_w.write(op_msg(time.time_ns()))
            time.sleep(0.05)
        names = sorted(statuses())
        check("/plant1/twin_b: engine" in names,
              f"/diagnostics names the node /plant1/twin_b ({names})")
        check(not any(n.startswith("/gearbox_twin") or n.startswith("/plant1/gearbox_twin")
                      for n in names), "no status under the name as given")
        end = time.time() + 4
        early = []
        while time.time() < end:
            old_w.write(op_msg(time.time_ns()))
            early.extend(loads.take(N=100))
            time.sleep(0.02)
        check(not early, f"operating points on the old name drive nothing ({len(early)} windows)")
        end = time.time() + 60
        windows = []
        while time.time() < end and len(windows) < 5:
            new_w.write(op_msg(time.time_ns()))
            windows.extend(loads.take(N=100))
            time.sleep(0.02)
        check(len(windows) >= 5, f"operating points on rt/plant1/feed/op drive it: {len(windows)} "
                                 "bearing_loads windows on rt/plant1/bearing_loads")
        steps = {w.window.step_count for w in windows}
        check(steps == {200}, f"windows of 200 steps: publish_rate 50 from -p ({steps})")
        s = statuses()["/plant1/twin_b: engine"]
        check(s.hardware_id == "remapped A",
              f"hardware_id from the /plant1/twin_b section ({s.hardware_id!r})")
        code = 0
    except Failure as e:
        print(f"FAILED: {e}", flush=True)
        code = 1
    return finish(proc, code)


def main():
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    code = {"remap": remap}[mode](binary, cache)
    sys.exit(1 if code else 0)


if __name__ == "__main__":
    main()
