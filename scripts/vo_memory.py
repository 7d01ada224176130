#!/usr/bin/python3
"""Resident memory of the vo node over a sim_estimation run (issue 13: flat after the first
minute, <= 150 MB over 10 minutes).

Starts `roslaunch monoquad sim_estimation.launch` with the given arguments (vo:=real, the
default), samples the vo process's VmRSS from /proc/<pid>/status every --interval seconds of
wall time with the last vo/status (sim time, stage, keyframes, map points), and at the end
prints RSS after the first minute of sim time, at the end, the slope after the first minute
[MB per minute of sim time and of wall time], the peak (VmHWM) and the estimation monitor's
report (tracked share, accuracy).

  ROS_MASTER_URI=http://localhost:12601 /usr/bin/python3 scripts/vo_memory.py \
      --samples /tmp/rss.csv trajectory:=handheld duration:=600 seed:=1

Run it in a sourced workspace (scripts/env.sh, then devel/setup.bash). Arguments of the form
name:=value go to the launch file."""
import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client

import numpy as np
import rosgraph
import rospy
import yaml
from monoquad.msg import VoStatus

CALLER = "/vo_memory"
STAGES = {VoStatus.STAGE_PAUSED: "PAUSED", VoStatus.STAGE_INITIALIZING: "INITIALIZING",
          VoStatus.STAGE_TRACKING: "TRACKING", VoStatus.STAGE_RELOCALIZING: "RELOCALIZING",
          VoStatus.STAGE_LOST: "LOST"}


def proc_status_kb(pid, field):
    """A /proc/<pid>/status field in kB (None once the process is gone)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def node_pid(master, name):
    """The pid of a ROS node, asked from the node itself (as rosnode info does)."""
    try:
        uri = master.lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(CALLER)
        return pid if code == 1 else None
    except Exception:  # not registered yet, or going down
        return None


class StatusListener:
    def __init__(self, topic):
        self.lock = threading.Lock()
        self.last = None
        rospy.Subscriber(topic, VoStatus, self.on_status, queue_size=10)

    def on_status(self, msg):
        with self.lock:
            self.last = msg

    def get(self):
        with self.lock:
            return self.last


def slope_per_min(t, y):
    """Least-squares slope of y against t [s], per minute."""
    if len(t) < 2:
        return float("nan")
    return float(np.polyfit(np.asarray(t), np.asarray(y), 1)[0] * 60.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--interval", type=float, default=10.0, help="[s wall] between samples")
    parser.add_argument("--skip", type=float, default=60.0, help="[s sim] start-up excluded from the slope")
    parser.add_argument("--node", default="/vo", help="the VO node's name")
    parser.add_argument("--launch", default="sim_estimation.launch")
    parser.add_argument("--samples", default="", help="write the samples (CSV) to this path")
    parser.add_argument("--log", default="", help="roslaunch's output to this path (default: a temporary file)")
    parser.add_argument("launch_args", nargs="*", help="name:=value arguments of the launch file")
    args = parser.parse_args()

    fd, report_path = tempfile.mkstemp(prefix="vo_memory_report_", suffix=".yaml")
    os.close(fd)
    log_path = args.log
    if not log_path:
        fd, log_path = tempfile.mkstemp(prefix="vo_memory_launch_", suffix=".log")
        os.close(fd)
    cmd = ["roslaunch", "monoquad", args.launch, *args.launch_args, f"report:={report_path}"]
    print("vo_memory: " + " ".join(cmd), flush=True)
    print(f"vo_memory: ROS_MASTER_URI={os.environ.get('ROS_MASTER_URI', '')}, launch log {log_path}", flush=True)
    with open(log_path, "w") as log:
        launch = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    wall0 = time.monotonic()
    master = rosgraph.Master(CALLER)
    while not master.is_online():
        if launch.poll() is not None:
            sys.exit(f"vo_memory: roslaunch ended before its master came up (log {log_path})")
        time.sleep(0.5)
    rospy.init_node("vo_memory", anonymous=True, disable_signals=True)
    status = StatusListener(args.node.rstrip("/").rsplit("/", 1)[0] + "/vo/status")

    pid = None
    while pid is None and launch.poll() is None:
        pid = node_pid(master, args.node)
        time.sleep(0.5)
    if pid is None:
        sys.exit(f"vo_memory: {args.node} never came up (log {log_path})")
    print(f"vo_memory: {args.node} is pid {pid}", flush=True)

    samples = []  # (wall s, sim s, rss MB, stage, keyframes, map points, tracked features)
    hwm_mb = 0.0
    next_sample = time.monotonic()
    while launch.poll() is None:
        rss = proc_status_kb(pid, "VmRSS")
        if rss is None:
            break
        hwm_mb = max(hwm_mb, (proc_status_kb(pid, "VmHWM") or 0) / 1024.0)
        s = status.get()
        sim = s.header.stamp.to_sec() if s else float("nan")
        samples.append((time.monotonic() - wall0, sim, rss / 1024.0, STAGES.get(s.stage, "?") if s else "-",
                        s.n_keyframes if s else 0, s.n_map_points if s else 0, s.n_tracked_features if s else 0))
        w = samples[-1]
        print(f"  wall {w[0]:6.0f} s  sim {w[1]:6.1f} s  RSS {w[2]:6.1f} MB  {w[3]:<12} keyframes {w[4]:3d}  "
              f"points {w[5]:5d}  tracked {w[6]:3d}", flush=True)
        next_sample += args.interval
        while time.monotonic() < next_sample and launch.poll() is None:
            time.sleep(0.2)
    launch.wait()

    if args.samples:
        with open(args.samples, "w") as f:
            f.write("wall_s,sim_s,rss_mb,stage,keyframes,map_points,tracked\n")
            for w in samples:
                f.write(",".join(str(x) for x in w) + "\n")
    timed = [w for w in samples if np.isfinite(w[1])]
    if not timed:
        sys.exit("vo_memory: no vo/status received")
    after = [w for w in timed if w[1] >= args.skip]
    at_skip = after[0] if after else timed[-1]
    print(f"vo_memory: {len(samples)} samples, {samples[-1][0]:.0f} s wall, sim {timed[-1][1]:.0f} s")
    print(f"  RSS first sample          {samples[0][2]:7.1f} MB (sim {samples[0][1]:.0f} s)")
    print(f"  RSS after {args.skip:.0f} s of sim     {at_skip[2]:7.1f} MB (sim {at_skip[1]:.0f} s)")
    print(f"  RSS at the end            {timed[-1][2]:7.1f} MB (sim {timed[-1][1]:.0f} s)")
    print(f"  slope after {args.skip:.0f} s of sim   {slope_per_min([w[1] for w in after], [w[2] for w in after]):+7.2f} "
          f"MB/min of sim time, {slope_per_min([w[0] for w in after], [w[2] for w in after]):+7.2f} MB/min of wall time")
    print(f"  peak                      {max(w[2] for w in samples):7.1f} MB sampled, VmHWM {hwm_mb:.1f} MB")
    try:
        with open(report_path) as f:
            report = yaml.safe_load(f) or {}
        print("estimation_monitor report:")
        for k, v in report.items():
            print(f"  {k}: {v}")
        os.remove(report_path)
    except OSError:
        print(f"vo_memory: no estimation report (see {log_path})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
