#!/usr/bin/env python3
"""Checks the exported package's launch file against ROS 2's launch XML format and prints the
command it runs, for tests/msgs_export_launch_file_starts_the_twin.rs.

  check_launch.py PACKAGE_DIR KEY=VALUE...

ros2launch (launch_xml) is not installable here (no PyPI wheel, no Debian package), so the
file is checked against the format as documented (design.ros2.org "ROS 2 launch XML format",
docs.ros.org "Using Substitutions" / "Launch file different formats"): root <launch>; <arg>
with `name` (required), `default`, `description`; <executable> with `cmd` (required) and the
action attributes `name`, `output` (screen | log | both), `if` / `unless`; substitutions
$(var NAME) of a declared arg and $(find-pkg-share PKG) of this package (package.xml's
name); a condition is "true" or "false" after substitution (launch's condition values are
true/false, 1/0). Then it evaluates the file as launch would (the defaults, overridden by
KEY=VALUE as `ros2 launch PKG FILE KEY:=VALUE` does; $(find-pkg-share) = PACKAGE_DIR, an
installed share directory's layout) and prints the argv of the one <executable> whose
condition holds, as JSON. Exit 1 with the reason when the file breaks the format.
"""

import json
import re
import shlex
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

ARG_ATTRS = {"name", "default", "description"}
EXECUTABLE_ATTRS = {"cmd", "cwd", "name", "shell", "output", "launch-prefix", "if", "unless",
                    "emulate_tty", "sigterm_timeout", "sigkill_timeout"}
OUTPUTS = {"screen", "log", "both"}
SUBST = re.compile(r"\$\(([a-z-]+)\s+([^()\s]+)\)")
TRUE, FALSE = {"true", "1"}, {"false", "0"}


def fail(why):
    print(f"launch file: {why}", file=sys.stderr)
    sys.exit(1)


def main():
    pkg_dir = Path(sys.argv[1])
    overrides = dict(kv.split("=", 1) for kv in sys.argv[2:])
    package = ET.parse(pkg_dir / "package.xml").getroot().findtext("name")
    files = list((pkg_dir / "launch").glob("*.launch.xml"))
    if len(files) != 1:
        fail(f"expected one launch/*.launch.xml, found {files}")
    root = ET.parse(files[0]).getroot()
    if root.tag != "launch":
        fail(f"root element <{root.tag}>, not <launch>")
    args, executables = {}, []
    for el in root:
        if el.tag == "arg":
            extra = set(el.attrib) - ARG_ATTRS
            if extra or "name" not in el.attrib:
                fail(f"<arg> attributes {sorted(el.attrib)}: name required, allowed {sorted(ARG_ATTRS)}")
            args[el.attrib["name"]] = el.attrib.get("default")
        elif el.tag == "executable":
            extra = set(el.attrib) - EXECUTABLE_ATTRS
            if extra or "cmd" not in el.attrib:
                fail(f"<executable> attributes {sorted(el.attrib)}: cmd required, unknown {sorted(extra)}")
            if el.attrib.get("output", "log") not in OUTPUTS:
                fail(f"<executable output={el.attrib['output']!r}>: one of {sorted(OUTPUTS)}")
            executables.append(el)
        else:
            fail(f"<{el.tag}>: this file uses only <arg> and <executable>")
    for k in overrides:
        if k not in args:
            fail(f"argument {k!r} is not declared (declared: {sorted(args)})")
    values = {}

    def subst(text, where):
        def one(m):
            kind, ref = m.group(1), m.group(2)
            if kind == "var":
                if ref not in args:
                    fail(f"{where}: $(var {ref}) of an undeclared arg")
                if ref not in values:
                    raw = overrides.get(ref, args[ref])
                    if raw is None:
                        fail(f"{where}: arg {ref!r} has no default and was not given")
                    values[ref] = subst(raw, f"arg {ref}")
                return values[ref]
            if kind == "find-pkg-share":
                if ref != package:
                    fail(f"{where}: $(find-pkg-share {ref}), not this package ({package})")
                return str(pkg_dir)
            fail(f"{where}: substitution $({kind} ...) is not used by this file's format check")
        out = SUBST.sub(one, text)
        if "$(" in out:
            fail(f"{where}: a malformed substitution in {text!r}")
        return out

    chosen = []
    for el in executables:
        run = True
        for attr, want in (("if", True), ("unless", False)):
            if attr in el.attrib:
                v = subst(el.attrib[attr], f"<executable {attr}>").lower()
                if v not in TRUE | FALSE:
                    fail(f"<executable {attr}={v!r}>: a condition is true/false or 1/0")
                run = run and ((v in TRUE) == want)
        if run:
            chosen.append(shlex.split(subst(el.attrib["cmd"], "<executable cmd>")))
    if len(chosen) != 1:
        fail(f"{len(chosen)} executables run for {overrides}; expected one")
    print(json.dumps(chosen[0]))


if __name__ == "__main__":
    main()
