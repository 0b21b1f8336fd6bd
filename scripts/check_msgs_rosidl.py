#!/usr/bin/env python3
"""Checks every .msg definition with ROS 2's own rosidl tooling, independently of our build script.

For each package directory given (the package name is the directory's name, or --package for the
first one), every NAME.msg is converted to NAME.idl by rosidl_adapter (what
rosidl_generate_interfaces does first) and the .idl is parsed by rosidl_parser (what every rosidl
generator reads). Both validate names, types, bounds and constant values.

With --package-xml FILE, the package manifest is parsed and validated by catkin_pkg (what colcon
reads), and must declare what an interface package needs.

With --expect FILE (JSON written by the Rust test from the build script's parse), the structure
rosidl_parser found (member names, types and order; constant names, types and values) must equal
ours, so a type our generator maps differently from ROS fails here.

Exit code 0 when every definition passes; 1 with one line per failure otherwise; 2 when the
tooling is missing (install it with scripts/setup).
"""

import argparse
import json
import pathlib
import sys
import tempfile

try:
    import rosidl_adapter.msg
    from rosidl_adapter import convert_to_idl
    from rosidl_parser import definition
    from rosidl_parser.parser import parse_idl_file
except ImportError as e:  # the test must fail, loudly, rather than skip
    print(
        f"rosidl tooling missing ({e}): run scripts/setup (Debian packages python3-rosidl, "
        "python3-empy) and use its .venv interpreter",
        file=sys.stderr,
    )
    sys.exit(2)

# rosidl_adapter prints a line per file it reads and writes; silence it in its own module (not
# by redirecting sys.stdout, which EmPy, its template engine, replaces with its own proxy).
rosidl_adapter.msg.print = lambda *args, **kwargs: None


def type_string(t):
    """Canonical spelling of a rosidl_parser type, matched by the Rust side."""
    if isinstance(t, definition.Array):
        return f"{type_string(t.value_type)}[{t.size}]"
    if isinstance(t, definition.BoundedSequence):
        return f"{type_string(t.value_type)}[<={t.maximum_size}]"
    if isinstance(t, definition.UnboundedSequence):
        return f"{type_string(t.value_type)}[]"
    if isinstance(t, definition.BoundedString):
        return f"string<={t.maximum_size}"
    if isinstance(t, definition.UnboundedString):
        return "string"
    if isinstance(t, definition.BoundedWString):
        return f"wstring<={t.maximum_size}"
    if isinstance(t, definition.UnboundedWString):
        return "wstring"
    if isinstance(t, definition.NamespacedType):
        return "/".join(t.namespaced_name())
    if isinstance(t, definition.BasicType):
        return t.typename
    raise TypeError(f"unexpected rosidl type {t!r}")


def value_string(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def check_package(pkg_dir, pkg_name, out_dir):
    """Returns {pkg/msg/Name: structure} for every .msg file in pkg_dir."""
    found = {}
    for msg in sorted(pkg_dir.glob("*.msg")):
        idl = convert_to_idl(pkg_dir.resolve(), pkg_name, pathlib.Path(msg.name), out_dir)
        content = parse_idl_file(definition.IdlLocator(out_dir, idl.relative_to(out_dir)))
        messages = content.content.get_elements_of_type(definition.Message)
        if len(messages) != 1:
            raise ValueError(f"{msg}: rosidl found {len(messages)} messages, expected 1")
        m = messages[0]
        name = "/".join(m.structure.namespaced_type.namespaced_name())
        found[name] = {
            "fields": [[mem.name, type_string(mem.type)] for mem in m.structure.members],
            "constants": [[c.name, type_string(c.type), value_string(c.value)] for c in m.constants],
        }
    return found


def check_package_xml(path):
    """Failures of an interface package's package.xml, as catkin_pkg (colcon's parser) sees it."""
    try:
        from catkin_pkg.package import parse_package
    except ImportError as e:
        print(f"catkin_pkg missing ({e}): run scripts/setup (python3-catkin-pkg)", file=sys.stderr)
        sys.exit(2)
    pkg = parse_package(str(path))  # raises InvalidPackage, with the reason, when malformed
    pkg.validate()
    failures = []
    names = lambda deps: {d.name for d in deps}
    if "rosidl_default_generators" not in names(pkg.buildtool_depends):
        failures.append(f"{path}: no buildtool_depend rosidl_default_generators")
    if "rosidl_default_runtime" not in names(pkg.exec_depends):
        failures.append(f"{path}: no exec_depend rosidl_default_runtime")
    if "rosidl_interface_packages" not in {g.name for g in pkg.member_of_groups}:
        failures.append(f"{path}: not a member_of_group rosidl_interface_packages")
    if pkg.get_build_type() != "ament_cmake":
        failures.append(f"{path}: build_type {pkg.get_build_type()}, expected ament_cmake")
    return pkg.name, failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", type=pathlib.Path, help="package directories of .msg files")
    ap.add_argument("--package", help="package name of the first directory (default: its name)")
    ap.add_argument("--expect", type=pathlib.Path, help="JSON of the structures we generate")
    ap.add_argument("--package-xml", type=pathlib.Path, help="package.xml to validate")
    args = ap.parse_args()

    failures = []
    if args.package_xml:
        try:
            name, bad = check_package_xml(args.package_xml)
            failures += bad
            print(f"catkin_pkg: {args.package_xml}: package {name}")
        except Exception as e:
            failures.append(f"{args.package_xml}: catkin_pkg rejected it: {type(e).__name__}: {e}")
    found = {}
    with tempfile.TemporaryDirectory() as tmp:
        for i, d in enumerate(args.dirs):
            pkg = args.package if (i == 0 and args.package) else d.resolve().name
            out = pathlib.Path(tmp) / pkg
            out.mkdir()
            try:
                found.update(check_package(d, pkg, out))
            except Exception as e:  # report every package, not only the first failure
                failures.append(f"{d}: rosidl rejected a definition: {type(e).__name__}: {e}")

    if args.expect:
        expected = json.loads(args.expect.read_text())
        for name in sorted(set(expected) | set(found)):
            if name not in found:
                failures.append(f"{name}: generated by us but not found by rosidl")
            elif name not in expected:
                failures.append(f"{name}: found by rosidl but not generated by us")
            elif expected[name] != found[name]:
                failures.append(
                    f"{name}: structure differs\n  ours:   {expected[name]}\n  rosidl: {found[name]}"
                )

    for f in failures:
        print(f, file=sys.stderr)
    print(f"rosidl: {len(found)} definitions parsed, {len(failures)} failures")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
