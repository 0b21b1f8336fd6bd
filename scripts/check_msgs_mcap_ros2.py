#!/usr/bin/env python3
"""Decodes and encodes our CDR messages with an independent implementation: Foxglove's
mcap-ros2-support, driven only by the MCAP `ros2msg` schema text we generate.

Input (JSON, written by tests/msgs_decode_with_mcap_ros2.rs): a list of
{"name": "pkg/msg/Type", "schema": schema text, "cdr": hex of our CDR bytes, "value": our value
as JSON}. For each, the decoder that mcap_ros2 builds from the schema text must turn our bytes
into exactly our value, and its encoder must turn our value into exactly our bytes.

Exit code 0 when every message agrees; 1 with one line per disagreement; 2 when the package is
missing (install it with scripts/setup).
"""

import json
import math
import sys

try:
    from mcap_ros2._dynamic import generate_dynamic, serialize_dynamic
except ImportError as e:
    print(f"mcap-ros2-support missing ({e}): run scripts/setup and use its .venv", file=sys.stderr)
    sys.exit(2)


def plain(v):
    """A decoded value as JSON-like data (SimpleNamespace -> dict, bytes/arrays -> list)."""
    if hasattr(v, "__slots__") or hasattr(v, "__dict__"):
        names = getattr(v, "__slots__", None) or vars(v).keys()
        return {n: plain(getattr(v, n)) for n in names}
    if isinstance(v, (bytes, bytearray)):
        return list(v)
    if isinstance(v, (list, tuple)) or type(v).__name__ == "array":
        return [plain(x) for x in v]
    return v


def differences(ours, theirs, at):
    if isinstance(ours, dict) and isinstance(theirs, dict):
        out = []
        if set(ours) != set(theirs):
            out.append(f"{at}: fields {sorted(ours)} != {sorted(theirs)}")
        for k in ours:
            if k in theirs:
                out += differences(ours[k], theirs[k], f"{at}.{k}")
        return out
    if isinstance(ours, list) and isinstance(theirs, list):
        if len(ours) != len(theirs):
            return [f"{at}: length {len(ours)} != {len(theirs)}"]
        return [d for i, (a, b) in enumerate(zip(ours, theirs)) for d in differences(a, b, f"{at}[{i}]")]
    if isinstance(ours, float) or isinstance(theirs, float):
        same = float(ours) == float(theirs) or (math.isnan(ours) and math.isnan(theirs))
        return [] if same else [f"{at}: {ours!r} != {theirs!r}"]
    return [] if ours == theirs else [f"{at}: {ours!r} != {theirs!r}"]


def main():
    cases = json.load(open(sys.argv[1]))
    failures = []
    for c in cases:
        name, data = c["name"], bytes.fromhex(c["cdr"])
        try:
            decoded = plain(generate_dynamic(name, c["schema"])[name](data))
            failures += differences(c["value"], decoded, name)
            encoded = serialize_dynamic(name, c["schema"])[name](c["value"])
            if encoded != data:
                failures.append(f"{name}: mcap_ros2 encodes {encoded.hex()}, we encode {data.hex()}")
        except Exception as e:
            failures.append(f"{name}: mcap_ros2 failed: {type(e).__name__}: {e}")
    for f in failures:
        print(f, file=sys.stderr)
    print(f"mcap_ros2: {len(cases)} messages checked, {len(failures)} failures")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
