"""The checks and exit report of the interop peers (tests/interop/*.py), in one place.

Imports only the standard library, nothing of Cyclone DDS, rclpy or websockets: the peers that
run in .venv-rclpy (param_services.py's `fastdds` mode) or speak only WebSocket
(foxglove_client.py) import it without loading the Cyclone DDS types that cyclone_peer.py
builds at import.

- `check(cond, what)` prints `  ok: what` or raises `Failure(what)`.
- `stop_node(proc, timeout)` sends SIGTERM to the node and waits for it (killing it after
  `timeout` s); returns its exit code ("killed" if it had to be) and its output (None when
  its output went to a file).
- `exit_report(code, rc, out)` prints the node's output when anything failed and the verdict
  on its exit code; returns the peer's exit code (0: every check held and the node exited 0).
- `run_scenario(proc, scenario, timeout)` runs `scenario()`, a Failure making it fail, then
  stops the node and reports: the whole of a peer whose node writes to a pipe.
"""

import signal
import subprocess


class Failure(Exception):
    pass


def check(cond, what):
    if not cond:
        raise Failure(what)
    print(f"  ok: {what}", flush=True)


def stop_node(proc, timeout):
    proc.send_signal(signal.SIGTERM)
    try:
        out, _ = proc.communicate(timeout=timeout)
        return proc.returncode, out
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        return "killed", out


def exit_report(code, rc, out):
    if (code or rc != 0) and out is not None:
        print("---- node output ----\n" + out[-4000:])
    if code == 0:
        if rc == 0:
            print("  ok: SIGTERM shuts the node down with exit code 0")
        else:
            print(f"FAILED: node exit code after SIGTERM: {rc}")
            code = 1
    return code


def run_scenario(proc, scenario, timeout):
    code = 0
    rc, out = 0, None
    try:
        scenario()
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    finally:
        rc, out = stop_node(proc, timeout)
    return exit_report(code, rc, out)
