#!/usr/bin/python3
"""CPU budget of the onboard nodes (issue 14, docs/architecture.md "Nodelets"): flies
sim_flight.launch in real time with the real VO (40 Hz camera, config/camera.yaml) and the
active planner, once with each onboard node in its own process (nodelets:=false) and once as
nodelets in one manager (nodelets:=true), for each scenario, and prints the CPU time of the
onboard nodes from /proc/<pid>/stat over the mission (its status `running` to `finished`) as %
of one core, their total, and the ratio nodelets / processes. The simulator (rendering) and the
mission are shown beside them, outside the total. The machine may be shared: the load average
is printed beside each run.

Run inside the sourced workspace:
  /usr/bin/python3 scripts/cpu_budget.py [--scenarios hover square] [--port 12470] [--json out.json]
      [--imu-timeout 0.2]
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import queue
import tempfile
import threading
import time
import xmlrpc.client

ONBOARD = ["vo", "attitude_filter", "position_fuser", "controller", "active_planner"]
MANAGER = "onboard_manager"
CONTEXT = ["quad_sim", "mission"]
CLK_TCK = os.sysconf("SC_CLK_TCK")
CALLER = "/cpu_budget"
START_TIMEOUT = 120.0  # [s wall] launch to the mission's `running`

# sim_flight.launch, with the controller's IMU timeout overridden after it when asked (the last
# value of a parameter wins).
LAUNCH = """<launch>
  <include file="$(find monoquad)/launch/sim_flight.launch">
    <arg name="scenario" value="{scenario}"/>
    <arg name="vo" value="real"/>
    <arg name="realtime" value="true"/>
    <arg name="active" value="true"/>
    <arg name="nodelets" value="{nodelets}"/>
  </include>
  {timeout}
</launch>
"""

# Prints the mission's status lines (latched std_msgs/String): the window's ends.
WATCHER = """
import rospy
from monoquad_eval.ros_graph import node_process
from std_msgs.msg import String
rospy.init_node("cpu_budget_watch", disable_signals=True)
rospy.Subscriber("mission/status", String, lambda m: print(m.data, flush=True))
rospy.spin()
"""


def cpu_seconds(pid):
    """utime + stime of a process (all its threads) [s], from /proc/<pid>/stat."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def sample(pids):
    return {n: cpu_seconds(p) for n, p in pids.items()}, time.time(), os.getloadavg()


def node_pids(master_uri, names):
    processes = {name: node_process("/" + name, CALLER, master_uri) for name in names}
    return {name: p[0] for name, p in processes.items() if p is not None}


def fly(scenario, nodelets, port, log, imu_timeout):
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}")
    master_uri = env["ROS_MASTER_URI"]
    with tempfile.NamedTemporaryFile("w", prefix="cpu_budget_", suffix=".launch", delete=False) as f:
        f.write(LAUNCH.format(scenario=scenario, nodelets=str(nodelets).lower(),
                              timeout=f'<param name="controller/imu/timeout" value="{imu_timeout}"/>' if imu_timeout else ""))
    launch = subprocess.Popen(["roslaunch", f.name], env=env, stdout=log, stderr=subprocess.STDOUT,
                              start_new_session=True)
    watcher = None
    try:
        time.sleep(5.0)  # the master
        watcher = subprocess.Popen(["/usr/bin/python3", "-c", WATCHER], env=env, stdout=subprocess.PIPE,
                                   stderr=subprocess.DEVNULL, text=True, start_new_session=True)
        lines = queue.Queue()
        threading.Thread(target=lambda: [lines.put(l) for l in watcher.stdout], daemon=True).start()
        wanted = ([MANAGER] if nodelets else ONBOARD) + CONTEXT
        start = last = None
        outcome, pauses = "launch ended before the mission ran", 0
        deadline = time.time() + START_TIMEOUT
        while launch.poll() is None and (start is not None or time.time() < deadline):
            try:
                line = lines.get(timeout=1.0)
            except queue.Empty:
                line = ""
            if start is None:
                if line.startswith("running"):
                    pids = node_pids(master_uri, wanted)
                    start = last = sample(pids)
                    outcome = "launch ended before the mission finished"
                    frame_rate = xmlrpc.client.ServerProxy(master_uri).getParam(
                        CALLER, "/quad_sim/camera/render/frame_rate")[2]
                continue
            try:
                last = sample(pids)
            except FileNotFoundError:  # the launch is ending
                break
            # paused: the controller left TRACKING for a moment (late /odom under load); the
            # mission resumes, the window goes on
            pauses += line.startswith("paused")
            if line.startswith("finished"):
                outcome = "finished"
                break
        if start is None:
            raise RuntimeError(f"{scenario} nodelets:={nodelets}: {outcome} (log: {log.name})")
        end = last
        wall = end[1] - start[1]
        percent = {n: 100.0 * (end[0][n] - start[0][n]) / wall for n in pids}
        return {"scenario": scenario, "nodelets": nodelets, "wall_s": wall, "percent": percent,
                "onboard_total": sum(v for n, v in percent.items() if n not in CONTEXT),
                "load_start": start[2][0], "load_end": end[2][0], "camera_rate_hz": frame_rate,
                "missing": [n for n in wanted if n not in pids], "outcome": outcome, "pauses": pauses}
    finally:
        for p in (watcher, launch):
            if p and p.poll() is None:
                os.killpg(p.pid, signal.SIGINT)
        for p in (watcher, launch):
            if p:
                try:
                    p.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
        time.sleep(2.0)


def table(runs):
    cols = ONBOARD + [MANAGER]
    head = f"{'scenario':9} {'mode':10} " + " ".join(f"{c[:14]:>14}" for c in cols) + \
        f" {'ONBOARD TOTAL':>14} {'quad_sim':>9} {'mission':>8} {'load 1min':>10} {'wall s':>7}"
    lines = ["CPU as % of one core (from /proc/<pid>/stat over the mission, real time, VO real, active planner)", head]
    for r in runs:
        cells = " ".join(f"{r['percent'][c]:14.1f}" if c in r["percent"] else f"{'-':>14}" for c in cols)
        lines.append(f"{r['scenario']:9} {'nodelets' if r['nodelets'] else 'processes':10} {cells} "
                     f"{r['onboard_total']:14.1f} {r['percent'].get('quad_sim', float('nan')):9.1f} "
                     f"{r['percent'].get('mission', float('nan')):8.1f} "
                     f"{r['load_start']:4.1f}-{r['load_end']:<4.1f} {r['wall_s']:7.1f}"
                     + f"  {r['outcome']}, {r['pauses']} pause(s)")
    for scenario in dict.fromkeys(r["scenario"] for r in runs):
        by = {r["nodelets"]: r for r in runs if r["scenario"] == scenario}
        if True in by and False in by:
            ratio = by[True]["onboard_total"] / by[False]["onboard_total"]
            lines.append(f"{scenario}: nodelets / processes = {ratio:.3f} ({100 * (1 - ratio):+.1f} % less with nodelets)"
                         f"; camera {by[True]['camera_rate_hz']} Hz")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenarios", nargs="+", default=["hover", "square"])
    parser.add_argument("--port", type=int, default=12470, help="ROS master port of the runs")
    parser.add_argument("--json", help="also write the figures here")
    parser.add_argument("--attempts", type=int, default=3, help="flights per configuration until one runs its mission")
    parser.add_argument("--imu-timeout", type=float, default=0.2, help=(
        "[s] the controller's IMU failsafe timeout for the runs (config/controller.yaml: 0.025; 0: that): on a loaded "
        "shared machine a 25 ms scheduling gap in real time ends the flight, which says nothing about CPU use"))
    args = parser.parse_args()
    runs = []
    log = tempfile.NamedTemporaryFile("w", prefix="cpu_budget_", suffix=".log", delete=False)
    print(f"cpu_budget: roslaunch output in {log.name}", flush=True)
    for scenario in args.scenarios:
        for nodelets in (False, True):
            print(f"cpu_budget: {scenario}, nodelets:={str(nodelets).lower()} ...", flush=True)
            for attempt in range(1, args.attempts + 1):
                try:
                    runs.append(fly(scenario, nodelets, args.port, log, args.imu_timeout))
                    break
                except RuntimeError as e:  # a flight that never got to its mission (the machine's load)
                    print(f"cpu_budget: attempt {attempt}: {e}", flush=True)
            else:
                continue
            if runs[-1]["missing"]:
                print(f"cpu_budget: no pid for {runs[-1]['missing']}", flush=True)
    print(table(runs))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(runs, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
