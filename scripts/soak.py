#!/usr/bin/python3
"""Resident memory, queues, deadlines and the VO's map over a long simulated run (issue 15's soak;
issue 13's VO memory).

Starts a master with topic statistics on (/enable_statistics: every subscriber reports its
delivered and dropped messages and their age), then `roslaunch monoquad <launch> ARGS`. Every
--interval seconds of wall time it samples VmRSS of every node (pid asked from the node, as
rosnode info does) with the last vo/status, sim/status and controller/status. At the end it
prints, per node, RSS after the first --skip seconds of sim time and at the end, the growth and
its slope; the VO's map size then and at the end; the launch's own report (report:=); dropped messages and the largest message age
per topic, early and late in the run; the simulator's lockstep timeouts, command timeouts and
crashes; and nodes that died or were respawned. It exits 1 when a bound fails:
growth > --max-growth on any node, a node death, a crash, a lockstep or command timeout, or a
dropped message (test tools, --tools, are measured but not bound).

  # issue 15: 30 minutes of flight with the real VO (config/sim_scenarios/soak.yaml)
  ROS_MASTER_URI=http://localhost:12811 /usr/bin/python3 scripts/soak.py --out /tmp/soak.yaml \\
      scenario:=soak
  # issue 13: the vo node alone over a 10-minute estimation run
  ROS_MASTER_URI=http://localhost:12601 /usr/bin/python3 scripts/soak.py --launch sim_estimation.launch \\
      --nodes /vo trajectory:=handheld duration:=600 seed:=1

Run it in a sourced workspace (scripts/env.sh, then devel/setup.bash). Arguments of the form
name:=value go to the launch file."""
import argparse
import collections
import os
import subprocess
import sys
import tempfile
import threading
import time
from urllib.parse import urlparse

import numpy as np
import rosgraph
import rospy
import yaml
from monoquad_eval.ros_graph import node_process
from monoquad.msg import ControllerStatus, SimStatus, VoStatus
from rosgraph_msgs.msg import TopicStatistics

CALLER = "/soak"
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


def graph_nodes(master):
    """Every node name the master knows (publishers, subscribers, services)."""
    try:
        state = master.getSystemState()
    except Exception:
        return set()
    return {n for group in state for _, nodes in group for n in nodes}


class Latest:
    """The last message of a topic, and a callback hook."""

    def __init__(self, topic, msg_type, on_msg=None):
        self.lock = threading.Lock()
        self.last = None
        self.on_msg = on_msg
        rospy.Subscriber(topic, msg_type, self._cb, queue_size=50)

    def _cb(self, msg):
        with self.lock:
            self.last = msg
            if self.on_msg:
                self.on_msg(msg)

    def get(self):
        with self.lock:
            return self.last


class TopicStats:
    """Per (topic, subscriber): dropped messages and the largest stamp age, over the first and
    the last third of the run's sim time (a queue that grows shows as an age that grows)."""

    def __init__(self):
        self.rows = []  # (sim s at window stop, topic, node_sub, delivered, dropped, age max [s])

    def add(self, msg):
        self.rows.append((msg.window_stop.to_sec(), msg.topic, msg.node_sub, msg.delivered_msgs,
                          msg.dropped_msgs, msg.stamp_age_max.to_sec()))

    def summary(self, t_from, t_to):
        span = max(t_to - t_from, 1e-9)
        early_end, late_start = t_from + span / 3.0, t_to - span / 3.0
        out = collections.defaultdict(lambda: {"delivered": 0, "dropped": 0, "age_max_early_s": 0.0,
                                               "age_max_late_s": 0.0})
        for t, topic, sub, delivered, dropped, age in self.rows:
            if t < t_from or sub == CALLER or topic == "/rosout":  # the tool's own run on wall time
                continue
            row = out[f"{topic} -> {sub}"]
            row["delivered"] += delivered
            row["dropped"] += dropped
            if t <= early_end:
                row["age_max_early_s"] = max(row["age_max_early_s"], age)
            if t >= late_start:
                row["age_max_late_s"] = max(row["age_max_late_s"], age)
        return dict(out)


def slope_per_min(t, y):
    """Least-squares slope of y against t [s], per minute."""
    if len(t) < 2:
        return float("nan")
    return float(np.polyfit(np.asarray(t), np.asarray(y), 1)[0] * 60.0)


def start_master(log):
    """A master on ROS_MASTER_URI's port with topic statistics on, before any node starts."""
    port = urlparse(os.environ.get("ROS_MASTER_URI", "http://localhost:11311")).port or 11311
    core = subprocess.Popen(["roscore", "-p", str(port)], stdout=log, stderr=subprocess.STDOUT)
    master = rosgraph.Master(CALLER)
    deadline = time.monotonic() + 60.0
    while not master.is_online():
        if core.poll() is not None or time.monotonic() > deadline:
            sys.exit("soak: the master did not come up (port in use?)")
        time.sleep(0.3)
    master.setParam("/enable_statistics", True)
    master.setParam("/statistics_window_min_elapsed", 2)  # [s]: fewer, fuller windows
    master.setParam("/statistics_window_max_elapsed", 10)
    return core, master


def sample_loop(args, launch, master, watch, wall0):
    """RSS of every watched node until the launch ends. Returns (samples, pids per node)."""
    samples = []  # dicts: wall, sim, rss {node: MB}, vo stage, keyframes, map points
    pids = collections.defaultdict(list)  # node -> every pid seen (a respawn adds one)
    next_sample = time.monotonic()
    while launch.poll() is None:
        names = set(args.nodes) if args.nodes else graph_nodes(master) - {CALLER, "/rosout"}
        rss = {}
        for name in sorted(names):
            process = node_process(name, CALLER)
            if process is None:
                continue
            pid = process[0]
            if not pids[name] or pids[name][-1] != pid:
                pids[name].append(pid)
            kb = proc_status_kb(pid, "VmRSS")
            if kb is not None:
                rss[name] = kb / 1024.0
        vo, sim = watch["vo"].get(), watch["sim"].get()
        clock = sim or vo
        samples.append({"wall": time.monotonic() - wall0,
                        "sim": clock.header.stamp.to_sec() if clock else float("nan"), "rss": rss,
                        "stage": STAGES.get(vo.stage, "?") if vo else "-",
                        "keyframes": vo.n_keyframes if vo else 0, "points": vo.n_map_points if vo else 0})
        s = samples[-1]
        print(f"  wall {s['wall']:6.0f} s  sim {s['sim']:7.1f} s  nodes {len(rss):2d}  RSS total "
              f"{sum(rss.values()):7.1f} MB  vo {s['stage']:<12} keyframes {s['keyframes']:3d}  "
              f"points {s['points']:5d}", flush=True)
        next_sample += args.interval
        while time.monotonic() < next_sample and launch.poll() is None:
            time.sleep(0.2)
    return samples, pids


def summarise(args, samples, pids, watch, stats, launch_log):
    timed = [s for s in samples if np.isfinite(s["sim"])]
    if not timed:
        sys.exit("soak: no sim/status or vo/status received")
    # Once the simulator's clock stops the launch is shutting down: the end is its first sample.
    while len(timed) > 1 and timed[-2]["sim"] >= timed[-1]["sim"]:
        timed.pop()
    after = [s for s in timed if s["sim"] >= args.skip] or timed[-1:]
    t0, t1 = after[0]["sim"], timed[-1]["sim"]
    failures = []
    nodes = {}
    for name in sorted({n for s in timed for n in s["rss"]}):
        series = [(s["sim"], s["wall"], s["rss"][name]) for s in after if name in s["rss"]]
        if not series:
            continue
        first, last = series[0][2], series[-1][2]
        growth = (last - first) / first if first > 0 else 0.0
        nodes[name] = {"rss_after_skip_mb": round(first, 1), "rss_end_mb": round(last, 1),
                       "rss_peak_mb": round(max(r for _, _, r in series), 1), "growth": round(growth, 4),
                       "slope_mb_per_min_sim": round(slope_per_min([x[0] for x in series], [x[2] for x in series]), 3),
                       "slope_mb_per_min_wall": round(slope_per_min([x[1] for x in series], [x[2] for x in series]), 3),
                       "pids": pids.get(name, [])}
        if growth > args.max_growth and name not in args.tools:
            failures.append(f"{name}: RSS grew {100 * growth:.1f} % (bound {100 * args.max_growth:.0f} %)")
        if len(pids.get(name, [])) > 1:
            failures.append(f"{name}: respawned (pids {pids[name]})")
    ended_early = [n for n in nodes if n not in timed[-1]["rss"]]
    for n in ended_early:
        failures.append(f"{n}: gone before the end of the run")
    sim = watch["sim"].get()
    sim_summary = {}
    if sim:
        sim_summary = {"sim_time_s": round(sim.header.stamp.to_sec(), 1), "crashed": bool(sim.crashed),
                       "lockstep_timeouts": sim.lockstep_timeouts, "command_timeouts": sim.command_timeouts,
                       "commands_rejected": sim.commands_rejected, "real_time_factor": round(sim.real_time_factor, 3)}
        for key in ("crashed", "lockstep_timeouts", "command_timeouts"):
            if sim_summary[key]:
                failures.append(f"sim/status {key}: {sim_summary[key]}")
    else:
        failures.append("no sim/status received")
    ctl = watch["controller"].get()
    vo_first, vo_last = after[0], timed[-1]
    vo_summary = {"keyframes_after_skip": vo_first["keyframes"], "keyframes_end": vo_last["keyframes"],
                  "keyframes_max": max(s["keyframes"] for s in after), "points_after_skip": vo_first["points"],
                  "points_end": vo_last["points"], "points_max": max(s["points"] for s in after),
                  "stage_end": vo_last["stage"], "resets": watch["vo_resets"][0]}
    topics = stats.summary(t0, t1)
    dropped = {k: v["dropped"] for k, v in topics.items()
               if v["dropped"] and k.rsplit(" -> ", 1)[1] not in args.tools}
    if dropped:
        failures.append(f"dropped messages: {dropped}")
    with open(launch_log, errors="replace") as f:
        died = [line.strip() for line in f if "process has died" in line or "respawning" in line]
    failures += [f"launch: {line}" for line in died]
    return {"command": " ".join(sys.argv), "samples": len(samples), "wall_s": round(samples[-1]["wall"], 0),
            "skip_sim_s": args.skip, "window_sim_s": [round(t0, 1), round(t1, 1)], "nodes": nodes,
            "vo_map": vo_summary, "sim": sim_summary,
            "controller_state_end": ctl.state_name if ctl else None, "topics": topics,
            "failures": failures, "passed": not failures}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--interval", type=float, default=10.0, help="[s wall] between samples")
    parser.add_argument("--skip", type=float, default=60.0, help="[s sim] start-up excluded from the growth")
    parser.add_argument("--nodes", nargs="*", default=[], help="node names to sample (default: every node)")
    parser.add_argument("--max-growth", type=float, default=0.05, help="RSS growth bound after --skip (0.05 = 5 %%)")
    parser.add_argument("--tools", nargs="*", default=["/flight_monitor", "/estimation_monitor"],
                        help="test tools sampled but not bound (they keep the whole flight for their report)")
    parser.add_argument("--launch", default="sim_flight.launch")
    parser.add_argument("--samples", default="", help="write the RSS samples (CSV) to this path")
    parser.add_argument("--out", default="", help="write the summary (YAML) to this path")
    parser.add_argument("--log", default="", help="roscore's and roslaunch's output (default: a temporary file)")
    parser.add_argument("launch_args", nargs="*", help="name:=value arguments of the launch file")
    args = parser.parse_args()

    log_path = args.log
    if not log_path:
        fd, log_path = tempfile.mkstemp(prefix="soak_launch_", suffix=".log")
        os.close(fd)
    log = open(log_path, "w")
    core, master = start_master(log)
    fd, report_path = tempfile.mkstemp(prefix="soak_report_", suffix=".yaml")
    os.close(fd)
    # Both sim launches write their end-of-run figures (flight or estimation monitor) to report:=.
    cmd = ["roslaunch", "monoquad", args.launch, *args.launch_args, f"report:={report_path}"]
    print("soak: " + " ".join(cmd), flush=True)
    print(f"soak: ROS_MASTER_URI={os.environ.get('ROS_MASTER_URI', '')}, log {log_path}", flush=True)
    launch = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    wall0 = time.monotonic()
    try:
        rospy.init_node("soak", disable_signals=True)
        stats = TopicStats()
        vo_resets = [0]
        watch = {"vo": Latest("vo/status", VoStatus, lambda m: vo_resets.__setitem__(0, m.reset_count)),
                 "sim": Latest("sim/status", SimStatus), "controller": Latest("controller/status", ControllerStatus),
                 "vo_resets": vo_resets}
        rospy.Subscriber("/statistics", TopicStatistics, stats.add, queue_size=1000)
        samples, pids = sample_loop(args, launch, master, watch, wall0)
        launch.wait()
    finally:
        if launch.poll() is None:
            launch.terminate()
            launch.wait()
        core.terminate()
        core.wait()
        log.close()

    if args.samples:
        names = sorted({n for s in samples for n in s["rss"]})
        with open(args.samples, "w") as f:
            f.write("wall_s,sim_s,stage,keyframes,map_points," + ",".join(f"rss_mb{n}" for n in names) + "\n")
            for s in samples:
                f.write(f"{s['wall']:.1f},{s['sim']:.2f},{s['stage']},{s['keyframes']},{s['points']},"
                        + ",".join(f"{s['rss'].get(n, float('nan')):.1f}" for n in names) + "\n")
    result = summarise(args, samples, pids, watch, stats, log_path)
    with open(report_path) as f:
        result["run_report"] = yaml.safe_load(f) or {}
    os.remove(report_path)
    print(f"soak: {result['samples']} samples over {result['wall_s']:.0f} s wall, sim {result['window_sim_s']}")
    print(f"  {'node':<28} {'RSS@skip':>9} {'RSS end':>9} {'growth':>8} {'MB/min sim':>11}")
    for name, n in result["nodes"].items():
        print(f"  {name:<28} {n['rss_after_skip_mb']:9.1f} {n['rss_end_mb']:9.1f} {100 * n['growth']:7.2f}% "
              f"{n['slope_mb_per_min_sim']:+11.3f}")
    print(f"  vo map: {result['vo_map']}")
    print(f"  sim: {result['sim']}  controller at the end: {result['controller_state_end']}")
    worst_age = sorted(result["topics"].items(), key=lambda kv: -kv[1]["age_max_late_s"])[:5]
    for k, v in worst_age:
        print(f"  oldest message {k}: {v['age_max_early_s']:.3f} s early, {v['age_max_late_s']:.3f} s late, "
              f"{v['delivered']} delivered, {v['dropped']} dropped")
    print(f"  the launch's report: {result['run_report'] or 'none (see the log)'}")
    if args.out:
        with open(args.out, "w") as f:
            yaml.safe_dump(result, f, sort_keys=False)
    for failure in result["failures"]:
        print(f"  FAILED: {failure}")
    print("soak: " + ("passed" if result["passed"] else "FAILED"))
    return 0 if result["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
