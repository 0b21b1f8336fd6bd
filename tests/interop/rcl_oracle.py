#!/usr/bin/env python3
"""rcl's reading of ROS command lines and params files, through rclpy (PyPI
`ros-jazzy-rclpy[fastrtps]`, .venv-rclpy): for each case of the JSON file CASES (a list of
{"args": [...], "name": NODE_NAME, "namespace": NS, "topics": [...]}), rclpy is initialised with
`args` (rcl_parse_arguments), a node NODE_NAME in NS is created (rcl applies `__ns` / `__node`
and collects the parameter overrides of `-p` and `--params-file` that select the node's final
fully qualified name: rclpy's _rclpy.cpp, the same rule as rclcpp's parameter_map_from), and
prints one JSON line: the node's fully qualified name, each topic resolved with
`Node.resolve_topic_name` (rcl expansion and remapping), and every parameter override as
[type name, value]. Opens a DDS participant per case: run it under scripts/isolated.

Usage: rcl_oracle.py CASES
"""

import json
import os
import sys

os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.node import Node  # noqa: E402


def main():
    with open(sys.argv[1]) as f:
        cases = json.load(f)
    for case in cases:
        ctx = Context()
        try:
            rclpy.init(args=["gearbox-twin", *case["args"]], context=ctx)
        except Exception as e:  # an argument rcl refuses
            print(json.dumps({"error": f"{type(e).__name__}: {e}"}), flush=True)
            continue
        try:
            node = Node(case["name"], namespace=case["namespace"], context=ctx)
            out = {
                "fqn": node.get_fully_qualified_name(),
                "topics": {t: node.resolve_topic_name(t) for t in case["topics"]},
                "params": {n: [p.type_.name, p.value]
                           for n, p in sorted(node._parameter_overrides.items())},
            }
            node.destroy_node()
        except Exception as e:  # an argument rcl refuses
            out = {"error": f"{type(e).__name__}: {e}"}
        finally:
            rclpy.shutdown(context=ctx)
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
