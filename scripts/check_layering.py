#!/usr/bin/env python3
"""Fails when a core file (no-ROS libraries and their gtests) includes a ROS header.

Debian installs ROS's headers in /usr/include, where no per-target include path can hide them,
so the build runs this check before the core libraries compile (CMakeLists.txt,
monoquad_layering). Usage: check_layering.py PACKAGE_ROOT
"""
import pathlib
import re
import sys

# Folders whose C++ is core (plain C++17, no ROS): include/monoquad/<module>, src/<module>,
# sim/include, sim/src, and the gtest/benchmark sources under test/.
ROS_SIDE = {"include/monoquad/ros", "src/ros", "src/nodes", "sim/nodes"}
ROS_HEADER = re.compile(
    r'^\s*#\s*include\s*[<"]('
    r"ros/|rosbag/|rostest/|tf2[a-z_]*/|cv_bridge/|image_transport/|nodelet/|pluginlib/|"
    r"dynamic_reconfigure/|diagnostic_updater/|urdf/|[a-z_]+_msgs/|[a-z_]+_srvs/|"
    r"monoquad/ros/|monoquad/[A-Z]\w*\.h|monoquad/\w+Config\.h)")


def core_files(root):
    for top in ("include/monoquad", "src", "sim/include", "sim/src", "test"):
        for path in sorted((root / top).rglob("*")):
            if path.suffix not in (".h", ".hpp", ".cpp", ".cc"):
                continue
            rel = path.relative_to(root).as_posix()
            if any(rel.startswith(side + "/") for side in ROS_SIDE):
                continue
            yield rel, path


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    bad = []
    for rel, path in core_files(root):
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if ROS_HEADER.match(line):
                bad.append(f"{rel}:{n}: {line.strip()}")
    if bad:
        print("monoquad layering: core code (no ROS) includes a ROS header; move the ROS side to "
              "src/nodes/ or include/monoquad/ros/:", file=sys.stderr)
        print("\n".join("  " + b for b in bad), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
