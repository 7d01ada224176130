#!/usr/bin/python3
"""Speed of the whole closed loop in lockstep (issue 14: >= 1.5 x real time with rendering and
all onboard nodes on a 2-core machine): flies sim_flight.launch realtime:=false with the real VO
(rendered camera) and, as the same-run baseline, with the VO emulator (no rendering, no image
processing), each with the onboard nodes as processes and as nodelets, and prints quad_sim's own
figure (sim seconds over wall seconds from the first to the last sample: start-up and shutdown
are not in it) with the load average beside it: on a shared machine the load moves the figures.

Run inside the sourced workspace:
  /usr/bin/python3 scripts/loop_speed.py [--scenarios hover square] [--duration S] [--port 12480] [--json out.json]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time

DONE = re.compile(r"quad_sim: done, ([0-9.]+) s simulated in ([0-9.]+) s wall")
CONFIGS = [("real", False), ("real", True), ("emulated", False), ("emulated", True)]


def fly(scenario, vo, nodelets, port, timeout, duration):
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}")
    load = os.getloadavg()[0]
    start = time.time()
    proc = subprocess.run(["roslaunch", "monoquad", "sim_flight.launch", f"scenario:={scenario}", f"vo:={vo}",
                           f"nodelets:={str(nodelets).lower()}", "realtime:=false", f"duration:={duration}"],
                          env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    match = DONE.search(proc.stdout)
    run = {"scenario": scenario, "vo": vo, "nodelets": nodelets, "load_start": load, "load_end": os.getloadavg()[0],
           "launch_wall_s": time.time() - start, "exit": proc.returncode}
    if match:
        run["sim_s"], run["wall_s"] = float(match.group(1)), float(match.group(2))
        run["speed"] = run["sim_s"] / run["wall_s"]
    return run


def table(runs):
    lines = ["lockstep speed (sim s / wall s, first to last sample; quad_sim's figure)",
             f"{'scenario':9} {'vo':9} {'mode':10} {'speed':>7} {'wall s':>7} {'launch s':>9} {'load 1min':>10}"]
    for r in runs:
        speed = f"{r['speed']:6.2f}x" if "speed" in r else "   fail"
        lines.append(f"{r['scenario']:9} {r['vo']:9} {'nodelets' if r['nodelets'] else 'processes':10} {speed:>7} "
                     f"{r.get('wall_s', float('nan')):7.1f} {r['launch_wall_s']:9.1f} "
                     f"{r['load_start']:4.1f}-{r['load_end']:<4.1f}")
    for scenario in dict.fromkeys(r["scenario"] for r in runs):
        by = {(r["vo"], r["nodelets"]): r.get("speed") for r in runs if r["scenario"] == scenario}
        for nodelets in (False, True):
            real, emulated = by.get(("real", nodelets)), by.get(("emulated", nodelets))
            if real and emulated:
                lines.append(f"{scenario} {'nodelets' if nodelets else 'processes'}: real VO / emulator = "
                             f"{real / emulated:.2f}")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenarios", nargs="+", default=["hover", "square"])
    parser.add_argument("--port", type=int, default=12480, help="ROS master port of the runs")
    parser.add_argument("--timeout", type=float, default=600.0, help="[s wall] per run")
    parser.add_argument("--duration", type=float, default=0.0, help="[s sim] per run; 0: the scenario's own")
    parser.add_argument("--json", help="also write the figures here")
    args = parser.parse_args()
    runs = []
    for scenario in args.scenarios:
        for vo, nodelets in CONFIGS:
            print(f"loop_speed: {scenario}, vo:={vo}, nodelets:={str(nodelets).lower()} ...", flush=True)
            runs.append(fly(scenario, vo, nodelets, args.port, args.timeout, args.duration))
    print(table(runs))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(runs, f, indent=2)
    return 0 if all("speed" in r for r in runs) else 1


if __name__ == "__main__":
    sys.exit(main())
