#!/usr/bin/env python3
"""Issue 18 item 11: the live view of `gearbox-twin run --foxglove ADDR` read by an independent
WebSocket client. Nothing of the twin's Rust stack is used on this side: the WebSocket client is
PyPI's `websockets` (plus a raw socket for the stalled client), the Foxglove WebSocket protocol
is spoken by hand from its specification (JSON `serverInfo` / `advertise` / `subscribe`, binary
message data: opcode 0x01, subscription id u32 LE, log time u64 LE, payload), and the CDR
payload is decoded by `mcap-ros2-support` (Foxglove's Python ros2msg/CDR decoder) from the
ros2msg schema text the server advertised. Starts the node itself, so run it under
scripts/isolated (the node's DDS participant and the WebSocket stay on its loopback).

Mode `live`: a node `run --demo --foxglove 127.0.0.1:PORT`. Checks:
  - a client that offers only the protocol's old subprotocol name `foxglove.websocket.v1` is
    refused (HTTP 400), as the Foxglove SDK's server documents (it speaks `foxglove.sdk.v1`);
  - with `foxglove.sdk.v1`, `serverInfo` names the node, and `advertise` has every topic the
    twin publishes (/bearing_loads, /critical_stress, /bearing_load_waveform, /residuals,
    /status, /diagnostics) with encoding `cdr`, schema encoding `ros2msg`, schema name
    `gearbox_twin_msgs/msg/<Type>` of a msg/<Type>.msg whose text opens the schema (and
    `diagnostic_msgs/msg/DiagnosticArray` for /diagnostics, from msg/std);
  - after `subscribe`, binary message data frames carry our subscription id and a CDR payload
    that decodes with the advertised schema into a BearingLoads window whose planet loads are
    positive and finite, whose load sharing sums to 1 within 1e-9 and whose overload sharing is
    N * max(load_sharing_peak) within 1e-9, once the demo ramp has loaded the gears;
  - a second client that subscribes to every channel and then never reads (its socket's receive
    buffer full) does not hold up the twin: the first client still gets windows whose model time
    advances by 4 s, and /diagnostics, decoded from the same stream, carries the
    `/gearbox_twin: foxglove` status with the clients, the messages handed over and the
    `messages_dropped` counter;
  - SIGTERM shuts the node down with exit code 0 with both clients still connected, and the
    server closes the connection.

Usage: foxglove_client.py MODE NODE_BINARY CACHE_DIR
"""

import base64
import json
import math
import os
import socket
import struct
import subprocess
import sys
import tempfile
import time

from mcap_ros2._dynamic import generate_dynamic
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from checks import Failure, check, exit_report, stop_node

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PORT = 18765
URL = f"ws://127.0.0.1:{PORT}"
SUBPROTOCOL = "foxglove.sdk.v1"
OLD_SUBPROTOCOL = "foxglove.websocket.v1"
OUR_TOPICS = {
    "/bearing_loads": "BearingLoads",
    "/critical_stress": "CriticalStress",
    "/bearing_load_waveform": "BearingLoadWaveform",
    "/residuals": "LoadResiduals",
    "/status": "TwinStatus",
}
SEPARATOR = "\n" + "=" * 80 + "\n"


def connect_when_up(deadline):
    """The node loads its FE tables before the server starts: retry until it listens."""
    last = None
    while time.monotonic() < deadline:
        try:
            return connect(URL, subprotocols=[SUBPROTOCOL], open_timeout=10, max_size=2**24)
        except (OSError, TimeoutError) as e:
            last = e
            time.sleep(0.5)
    raise Failure(f"no Foxglove server on {URL}: {last}")


def text_messages(ws, ops, seconds):
    """Reads until a JSON message of each op in `ops` has arrived; returns them by op."""
    got = {}
    deadline = time.monotonic() + seconds
    while not all(op in got for op in ops):
        left = deadline - time.monotonic()
        if left <= 0:
            raise Failure(f"no {[o for o in ops if o not in got]} within {seconds} s: got {list(got)}")
        m = ws.recv(timeout=left)
        if isinstance(m, str):
            j = json.loads(m)
            got.setdefault(j["op"], j)
    return got


def message_data(frame):
    """Binary message data (opcode 0x01): subscription id, log time, payload."""
    if len(frame) < 13 or frame[0] != 0x01:
        raise Failure(f"not a message data frame: opcode {frame[:1].hex()}, {len(frame)} bytes")
    sub, log_time = struct.unpack_from("<IQ", frame, 1)
    return sub, log_time, frame[13:]


def schema_checks(channels):
    by_topic = {c["topic"]: c for c in channels}
    for topic, typ in OUR_TOPICS.items():
        c = by_topic.get(topic)
        check(c is not None, f"advertise has {topic}")
        name = f"gearbox_twin_msgs/msg/{typ}"
        path = os.path.join(ROOT, "msg", f"{typ}.msg")
        with open(path) as f:
            definition = f.read()
        check(c["encoding"] == "cdr" and c["schemaEncoding"] == "ros2msg"
              and c["schemaName"] == name,
              f"{topic}: encoding cdr, schema encoding ros2msg, schema {name} (msg/{typ}.msg)")
        first = c["schema"].split(SEPARATOR)[0]
        check(first.strip() == definition.strip(),
              f"{topic}: the schema text opens with msg/{typ}.msg as it is")
    d = by_topic.get("/diagnostics")
    check(d is not None and d["encoding"] == "cdr" and d["schemaEncoding"] == "ros2msg"
          and d["schemaName"] == "diagnostic_msgs/msg/DiagnosticArray"
          and "MSG: diagnostic_msgs/DiagnosticStatus" in d["schema"],
          "/diagnostics: cdr, ros2msg schema diagnostic_msgs/msg/DiagnosticArray with its "
          "dependencies")
    return by_topic


def decoder(channel):
    return generate_dynamic(channel["schemaName"], channel["schema"])[channel["schemaName"]]


def physical(b):
    """Planet loads positive and finite, load sharing summing to 1, overload sharing N*max."""
    mags = [p.mean_magnitude for p in b.planets]
    if not mags or not all(math.isfinite(m) and m > 0 for m in mags):
        return False
    n = len(b.planets)
    return (len(b.load_sharing) == n and abs(sum(b.load_sharing) - 1.0) <= 1e-9
            and abs(b.overload_sharing - n * max(b.load_sharing_peak)) <= 1e-9)


def stalled_client(channel_ids):
    """A client that subscribes to every channel, then never reads: handshake and subscribe by
    hand over a socket with a small receive buffer."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.connect(("127.0.0.1", PORT))
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall((f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{PORT}\r\nUpgrade: websocket\r\n"
               f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
               f"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {SUBPROTOCOL}\r\n\r\n")
              .encode())
    head = b""
    while b"\r\n\r\n" not in head:
        chunk = s.recv(1)
        if not chunk:
            raise Failure("the stalled client's handshake was closed")
        head += chunk
    if not head.startswith(b"HTTP/1.1 101"):
        raise Failure(f"the stalled client's handshake: {head[:80]!r}")
    payload = json.dumps({"op": "subscribe", "subscriptions": [
        {"id": 100 + i, "channelId": c} for i, c in enumerate(channel_ids)]}).encode()
    mask = os.urandom(4)
    header = bytes([0x81])  # FIN, text
    n = len(payload)
    if n < 126:
        header += bytes([0x80 | n])
    else:
        header += bytes([0x80 | 126]) + struct.pack(">H", n)
    s.sendall(header + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))
    return s


def live(binary, cache):
    log = tempfile.NamedTemporaryFile("w+", suffix=".log", delete=False)
    proc = subprocess.Popen([binary, "run", "--demo", "--cache-dir", cache,
                             "--foxglove", f"127.0.0.1:{PORT}"],
                            stdout=log, stderr=subprocess.STDOUT, text=True)
    code, ws, stalled = 0, None, None
    try:
        deadline = time.monotonic() + 600
        while True:
            try:
                connect(URL, subprotocols=[OLD_SUBPROTOCOL], open_timeout=10).close()
                raise Failure(f"a client offering only {OLD_SUBPROTOCOL} was accepted")
            except InvalidStatus as e:
                check(e.response.status_code == 400,
                      f"a client offering only {OLD_SUBPROTOCOL} is refused (HTTP 400)")
                break
            except (OSError, TimeoutError):
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise Failure(f"no Foxglove server on {URL}")
                time.sleep(0.5)
        ws = connect_when_up(deadline)
        check(ws.subprotocol == SUBPROTOCOL, f"the server speaks {SUBPROTOCOL}")
        first = text_messages(ws, ["serverInfo", "advertise"], 30)
        check(first["serverInfo"].get("name") == "/gearbox_twin",
              f"serverInfo names the node: {first['serverInfo'].get('name')!r}")
        channels = first["advertise"]["channels"]
        by_topic = schema_checks(channels)
        loads, diags = by_topic["/bearing_loads"], by_topic["/diagnostics"]
        ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": 7, "channelId": loads["id"]}, {"id": 8, "channelId": diags["id"]}]}))
        decode_loads, decode_diags = decoder(loads), decoder(diags)

        window, frames, last_time, windows = None, 0, 0, 0
        end = time.monotonic() + 120
        while window is None:
            if time.monotonic() > end:
                raise Failure(f"no physical bearing_loads window within 120 s ({windows} windows)")
            m = ws.recv(timeout=max(0.1, end - time.monotonic()))
            if isinstance(m, str):
                continue
            sub, log_time, payload = message_data(m)
            frames += 1
            if sub != 7:
                continue
            b = decode_loads(payload)
            windows += 1
            if log_time < last_time:
                raise Failure(f"log time went back: {log_time} < {last_time}")
            last_time = log_time
            if physical(b):
                window = b
        ls = ", ".join(f"{v:.6f}" for v in window.load_sharing)
        check(True, f"a bearing_loads window decodes with the advertised schema: planets "
                    f"{[round(p.mean_magnitude, 1) for p in window.planets]} N, load sharing [{ls}] "
                    f"(sum - 1 = {sum(window.load_sharing) - 1:.1e}), overload sharing "
                    f"{window.overload_sharing:.6f}")
        check(window.header.frame_id != "" and window.window.step_count > 0,
              f"its header frame `{window.header.frame_id}` and window of "
              f"{window.window.step_count} steps")

        stalled = stalled_client([c["id"] for c in channels])
        t0 = None
        status = None
        end = time.monotonic() + 120
        while True:
            if time.monotonic() > end:
                raise Failure(f"with a stalled client, model time advanced "
                              f"{0 if t0 is None else (latest - t0) * 1e-9:.2f} s in 120 s")
            m = ws.recv(timeout=max(0.1, end - time.monotonic()))
            if isinstance(m, str):
                continue
            sub, _, payload = message_data(m)
            if sub == 7:
                b = decode_loads(payload)
                stamp = b.header.stamp.sec * 10**9 + b.header.stamp.nanosec
                t0 = stamp if t0 is None else t0
                latest = stamp
            elif sub == 8:
                d = decode_diags(payload)
                for s in d.status:
                    if s.name == "/gearbox_twin: foxglove":
                        values = {kv.key: kv.value for kv in s.values}
                        if int(values.get("clients", "0")) >= 2:
                            status = (s, values)
            if t0 is not None and latest - t0 >= 4 * 10**9 and status is not None:
                break
        check(True, "with a second client subscribed to everything and never reading, windows "
                    "keep coming (model time advanced 4 s)")
        s, values = status
        level = s.level if isinstance(s.level, int) else s.level[0]
        check(all(k in values for k in ("messages_handed_over", "messages_dropped", "url"))
              and int(values["messages_handed_over"]) > 0 and values["url"] == URL,
              f"/diagnostics `/gearbox_twin: foxglove` ({['OK', 'WARN', 'ERROR', 'STALE'][level]}"
              f": {s.message}): clients {values['clients']}, handed over "
              f"{values['messages_handed_over']}, dropped {values['messages_dropped']}")
    except Failure as f:
        print(f"FAILED: {f}", flush=True)
        code = 1
    except (OSError, TimeoutError, ConnectionClosed, ValueError, KeyError) as e:
        print(f"FAILED: {type(e).__name__}: {e}", flush=True)
        code = 1
    finally:
        rc, _ = stop_node(proc, 30)
        if ws is not None and code == 0:
            try:
                while True:
                    ws.recv(timeout=10)
            except ConnectionClosed:
                check(True, "the server closed the connection when the node stopped")
            except TimeoutError:
                print("FAILED: the connection stayed open after the node stopped")
                code = 1
            ws.close()
        if stalled is not None:
            stalled.close()
        log.seek(0)
        out = log.read()
    return exit_report(code, rc, out)


def main():
    mode, binary, cache = sys.argv[1], sys.argv[2], sys.argv[3]
    if mode != "live":
        raise SystemExit(f"unknown mode {mode}")
    sys.exit(live(binary, cache))


if __name__ == "__main__":
    main()
