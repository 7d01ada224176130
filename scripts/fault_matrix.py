#!/usr/bin/python3
"""The fault matrix (issue 15, docs/reliability.md): every fault of the simulator
(docs/sim.md "Faults") on the hover and on the square, each run checked against what the design
promises for it.

  fault_matrix.py --write-scenarios      writes config/sim_scenarios/faults/BASE_FAULT.yaml
  fault_matrix.py --run [--vo emulated|real] [--cells hover_camera_frozen,...] [--port 12200]
                  [--results FILE]      runs the cells one after the other (a master of their
                                         own on --port), prints and appends one JSON line per cell
  fault_matrix.py --table FILE...        prints the docs/reliability.md table from result lines
  fault_matrix.py --rejudge FILE... --out DIR   the result lines again from the stored reports

A cell is test/integration/fault_cell.launch: sim_flight (estimator full, lockstep) on the
cell's scenario with the base's mission, its flight report (scripts/flight_monitor.py) and
test/integration/fault_check.py (non-finite numbers on every output topic; nodes that died or
restarted). Needs the workspace sourced (scripts/env.sh, then devel/setup.bash)."""
import argparse
import copy
import json
import os
import re
import sys
import tempfile
import time

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "test", "integration"))
from run_util import roslaunch  # noqa: E402
SCENARIO_DIR = os.path.join(ROOT, "config", "sim_scenarios")
BOUND_M = 2.0  # [m] the vehicle never leaves this distance from its setpoint (issue 15)
ESTIMATE_RMS_M = 0.25  # [m] the estimate converged (again) where the design says it does
HOLD = ("POSITION_HOLD", "TRACKING")
MAX_STATES = 8  # state transitions shown per cell

# Each base: the shipped scenario it copies, the sim time the fault starts, the run's length.
BASES = {
    "hover": {"file": "hover.yaml", "fault_start": 22.0, "duration": 36.0},
    "square": {"file": "square.yaml", "fault_start": 24.0, "duration": 46.0},
}

# name: faults (start relative to the base's fault_start), the promise, and optionally the
# bases it applies to and a world. Promises:
#   hold       position hold kept: never OPEN_LOOP_HOVER, ends holding, the estimate converged
#   open_loop  OPEN_LOOP_HOVER while the images are unusable, then position hold again and the
#              estimate re-initialised and converged
#   recover    position hold kept, or lost (the fuser's innovation gate) and back: every
#              OPEN_LOOP_HOVER ends in position hold, ends holding, the estimate converged
#   land_or_hold  OPEN_LOOP_HOVER, then position hold again or LANDING (open_loop_timeout), no crash
FAULTS = {
    "camera_blackout": ([{"kind": "camera_blackout", "start": 0.0, "duration": 2.0}], "open_loop"),
    "camera_frozen": ([{"kind": "camera_frozen", "start": 0.0, "duration": 1.0}], "recover"),
    "camera_drop30": ([{"kind": "camera_drop", "start": 0.0, "duration": 5.0, "probability": 0.3}], "hold"),
    "exposure_half": ([{"kind": "exposure_step", "start": 0.0, "duration": 4.0, "gain": 0.5}], "hold"),
    "exposure_double": ([{"kind": "exposure_step", "start": 0.0, "duration": 4.0, "gain": 2.0}], "hold"),
    "exposure_hunting": ([{"kind": "exposure_hunting", "start": 0.0, "duration": 4.0, "amplitude": 2.0,
                           "period": 1.0}], "hold"),
    "motion_blur": ([{"kind": "motion_blur", "start": 0.0, "duration": 1.0, "exposure": 0.03}], "hold"),
    "textureless_floor": ([], "land_or_hold", ("square",), "config/worlds/fault_textureless.yaml"),
    "imu_bias_step": ([{"kind": "imu_bias", "start": 0.0, "duration": 100.0, "gyro": [0.02, -0.01, 0.01],
                        "accel": [0.2, -0.1, 0.2]}], "hold"),
    # The step split into its parts (hover only): which one the estimator does not carry.
    "imu_gyro_bias_step": ([{"kind": "imu_bias", "start": 0.0, "duration": 100.0, "gyro": [0.02, -0.01, 0.01]}],
                           "hold", ("hover",)),
    "imu_accel_bias_step": ([{"kind": "imu_bias", "start": 0.0, "duration": 100.0, "accel": [0.2, -0.1, 0.2]}],
                            "hold", ("hover",)),
    "imu_noise_burst": ([{"kind": "imu_noise", "start": 0.0, "duration": 2.0, "gyro_sigma": 0.1,
                          "accel_sigma": 2.0}], "hold"),
    "imu_nan": ([{"kind": "imu_nan", "start": 0.0, "duration": 0.01}], "hold"),
    "imu_jitter": ([{"kind": "imu_jitter", "start": 0.0, "duration": 5.0, "max": 0.001}], "hold"),
    "imu_time_jump": ([{"kind": "imu_time_jump", "start": 0.0, "duration": 2.0, "offset": 0.01}], "hold"),
    "vo_latency": ([{"kind": "vo_latency", "start": 0.0, "duration": 0.025, "latency": 0.1}], "hold"),
    "wind_gust": ([{"kind": "wind", "start": 0.0, "duration": 1.0, "velocity": [3.0, 0.0, 0.0]}], "hold"),
    "wind_constant": ([{"kind": "wind", "start": 0.0, "duration": 100.0, "velocity": [0.0, 1.0, 0.0]}], "hold"),
    "push": ([{"kind": "push", "start": 0.0, "duration": 0.2, "force": [4.0, 0.0, 0.0]}], "hold"),
    "rotor_loss": ([{"kind": "rotor_loss", "start": 0.0, "duration": 100.0, "rotor": 0, "loss": 0.15}], "hold"),
}


def fault_spec(name):
    entry = FAULTS[name]
    faults, promise = entry[0], entry[1]
    bases = entry[2] if len(entry) > 2 else tuple(BASES)
    world = entry[3] if len(entry) > 3 else None
    return faults, promise, bases, world


def cells():
    return [f"{base}_{name}" for name in FAULTS for base in fault_spec(name)[2]]


def split_cell(cell):
    base, name = cell.split("_", 1)
    return base, name


def scenario_of(cell):
    """The cell's scenario (a dict): the base's with its length, world and faults."""
    base, name = split_cell(cell)
    faults, _, _, world = fault_spec(name)
    b = BASES[base]
    with open(os.path.join(SCENARIO_DIR, b["file"])) as f:
        scenario = yaml.safe_load(f)
    scenario["duration"] = b["duration"]
    if world:
        scenario["world"] = world
    for fault in faults:
        fault = copy.deepcopy(fault)
        fault["start"] = b["fault_start"] + fault["start"]
        fault["duration"] = min(fault["duration"], b["duration"] - fault["start"])
        # The older keys where flight_monitor scores them (vo_after_blackouts, push recovery).
        if fault["kind"] == "camera_blackout":
            scenario.setdefault("camera_blackouts", []).append({"start": fault["start"], "duration": fault["duration"]})
        elif fault["kind"] == "push":
            scenario.setdefault("pushes", []).append({k: fault[k] for k in ("start", "duration", "force")})
        else:
            scenario.setdefault("faults", []).append(fault)
    return scenario


def write_scenarios():
    out_dir = os.path.join(SCENARIO_DIR, "faults")
    os.makedirs(out_dir, exist_ok=True)
    for cell in cells():
        base, name = split_cell(cell)
        path = os.path.join(out_dir, cell + ".yaml")
        with open(path, "w") as f:
            f.write(f"# Fault-matrix cell {cell}: the {base} scenario with the fault '{name}' (docs/reliability.md).\n"
                    "# Written by scripts/fault_matrix.py --write-scenarios: edit the table there, not this file.\n")
            yaml.safe_dump(scenario_of(cell), f, sort_keys=False, default_flow_style=None)
        print(path)


def command(cell, vo):
    base, _ = split_cell(cell)
    return (f"roslaunch monoquad fault_cell.launch scenario:=faults/{cell} mission:={base} vo:={vo} "
            "report:=REPORT.yaml result:=CHECK.yaml")


def load(path):
    try:
        with open(path) as f:
            return yaml.safe_load(f) or {}
    except OSError:
        return {}


def judge(cell, report, check, code, output):
    """(passed, [failed promises], outcome summary) of one cell."""
    _, name = split_cell(cell)
    promise = fault_spec(name)[1]
    failures = []

    def need(ok, why):
        if not ok:
            failures.append(why)

    states = [s.split(": ", 1)[1] for s in report.get("states", [])]
    after_hold = states[states.index("POSITION_HOLD"):] if "POSITION_HOLD" in states else []
    need(report.get("complete"), "the run did not complete")
    need(check.get("complete"), "fault_check did not see the end")
    need(code == 0, f"roslaunch exit code {code}")
    died = [line.strip() for line in output.splitlines() if "process has died" in line or "respawning" in line]
    need(not died and not check.get("died") and not check.get("restarted"),
         f"node crash: {died[:2] or check.get('died') or check.get('restarted')}")
    need(not check.get("non_finite"), f"non-finite output: {check.get('non_finite')}")
    need(report.get("crashes", 1) == 0, f"{report.get('crashes')} crashes")
    dev, dev_xy = report.get("deviation_max_m"), report.get("deviation_xy_max_m")
    need(dev is not None and dev <= BOUND_M and dev_xy is not None and dev_xy <= BOUND_M,
         f"left the {BOUND_M} m bound (max {dev}, horizontal {dev_xy})")
    final = report.get("final_state")
    est = report.get("estimate_rms_m")
    if promise == "hold":
        need("OPEN_LOOP_HOVER" not in after_hold, "position hold lost (OPEN_LOOP_HOVER)")
        need(final in HOLD, f"ends in {final}")
        need(est is not None and est <= ESTIMATE_RMS_M, f"estimate rms {est}")
    elif promise in ("open_loop", "recover"):
        lost = report.get("open_loop_periods", 0) >= 1
        need(lost or promise == "recover", "no OPEN_LOOP_HOVER")
        need(not lost or report.get("resumed_hold_after_loss"), "position hold not resumed")
        need(final in HOLD, f"ends in {final}")
        need(est is not None and est <= ESTIMATE_RMS_M, f"estimate rms {est}")
    elif promise == "land_or_hold":
        need(final in HOLD or (final == "DISARMED" and "LANDING" in after_hold), f"ends in {final}")
    summary = {
        "states": (" > ".join(after_hold[:MAX_STATES]) + (" > ..." if len(after_hold) > MAX_STATES else "")
                   if after_hold else "never held"),
        "final": final, "deviation_max_m": dev, "deviation_xy_max_m": dev_xy, "estimate_rms_m": est,
        "open_loop_periods": report.get("open_loop_periods"), "open_loop_longest_s": report.get("open_loop_longest_s"),
        "origin_resets": report.get("origin_resets"), "tracking_rms_m": report.get("tracking_rms_m"),
        "touchdown_speeds_mps": report.get("touchdown_speeds_mps"),
        "motor_commands": (check.get("messages") or {}).get("motor_command"),
        # Lockstep timeouts make a run depend on the machine's load (docs/architecture.md).
        "lockstep_timeouts": sum(int(n) for n in re.findall(r"(\d+) lockstep timeouts", output)),
    }
    return not failures, failures, summary


def files(cell, vo, out_dir):
    return tuple(os.path.join(out_dir, f"{cell}_{vo}_{kind}") for kind in ("report.yaml", "check.yaml", "launch.log"))


def result_of(cell, vo, out_dir, code, wall):
    """The cell's result line from its stored report, findings and launch output."""
    report_path, check_path, log_path = files(cell, vo, out_dir)
    with open(log_path) as f:
        output = f.read()
    passed, failures, summary = judge(cell, load(report_path), load(check_path), code, output)
    return {"cell": cell, "vo": vo, "promise": fault_spec(split_cell(cell)[1])[1], "passed": passed,
            "failures": failures, "wall_s": round(wall, 1), "code": code, "command": command(cell, vo), **summary}


def run_cell(cell, vo, out_dir, timeout=900.0):
    """Runs one cell on the master of ROS_MASTER_URI (roslaunch starts one there if none is up)."""
    report_path, check_path, log_path = files(cell, vo, out_dir)
    for p in (report_path, check_path):
        if os.path.exists(p):
            os.remove(p)
    base, _ = split_cell(cell)
    args = ["fault_cell.launch", f"scenario:=faults/{cell}", f"mission:={base}", f"vo:={vo}",
            f"report:={report_path}", f"result:={check_path}"]
    start = time.time()
    code, output = roslaunch(args, timeout)
    wall = time.time() - start
    with open(log_path, "w") as f:
        f.write(output)
    return result_of(cell, vo, out_dir, code, wall)


def rejudge(paths, out_dir):
    """The result lines again from the stored files (after a change of the judgement)."""
    for path in paths:
        with open(path) as f:
            for line in f:
                if line.strip():
                    r = json.loads(line)
                    print(json.dumps(result_of(r["cell"], r["vo"], out_dir, r.get("code", 0), r["wall_s"])))


def run(args):
    os.environ["ROS_MASTER_URI"] = f"http://localhost:{args.port}"
    selected = args.cells.split(",") if args.cells else cells()
    out_dir = args.out or tempfile.mkdtemp(prefix="fault_matrix_")
    ok = True
    for cell in selected:
        result = run_cell(cell, args.vo, out_dir)
        ok = ok and result["passed"]
        line = json.dumps(result)
        print(line, flush=True)
        if args.results:
            with open(args.results, "a") as f:
                f.write(line + "\n")
    return 0 if ok else 1


def fmt(x, digits=2):
    return "—" if x is None else (f"{x:.{digits}f}" if isinstance(x, float) else str(x))


def table(paths):
    """Markdown rows, the newest result of each (cell, vo)."""
    results = {}
    for path in paths:
        with open(path) as f:
            for line in f:
                if line.strip():
                    r = json.loads(line)
                    results[(r["cell"], r["vo"])] = r
    print("| cell | vo | promise | result | states after the first hold | max dev. [m] (xy) | estimate rms [m] | "
          "open loop (longest s) | origin resets | ls | why it fails (or the line's note) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    order = {c: i for i, c in enumerate(cells())}
    for (cell, vo), r in sorted(results.items(), key=lambda kv: (order.get(kv[0][0], 999), kv[0][1])):
        print(f"| {cell} | {vo} | {r['promise']} | {'pass' if r['passed'] else '**FAIL**'} | {r['states']} | "
              f"{fmt(r['deviation_max_m'])} ({fmt(r['deviation_xy_max_m'])}) | {fmt(r['estimate_rms_m'], 3)} | "
              f"{fmt(r['open_loop_periods'])} ({fmt(r['open_loop_longest_s'], 1)}) | {fmt(r['origin_resets'])} | "
              f"{fmt(r.get('lockstep_timeouts'))} | {'; '.join(r['failures']) or r.get('note', '')} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--write-scenarios", action="store_true")
    parser.add_argument("--run", action="store_true")
    parser.add_argument("--table", nargs="+", metavar="RESULTS")
    parser.add_argument("--rejudge", nargs="+", metavar="RESULTS", help="print the result lines again from the files in --out")
    parser.add_argument("--list", action="store_true", help="print the cells")
    parser.add_argument("--vo", default="emulated", choices=("emulated", "real"))
    parser.add_argument("--cells", default="", help="comma-separated; default: all")
    parser.add_argument("--port", type=int, default=12200, help="the runs' ROS master port")
    parser.add_argument("--results", default="", help="append the JSON result lines to this file")
    parser.add_argument("--out", default="", help="folder for the reports and launch logs (default: a temporary one)")
    args = parser.parse_args()
    if args.write_scenarios:
        write_scenarios()
    if args.list:
        print("\n".join(cells()))
    if args.table:
        table(args.table)
    if args.rejudge:
        rejudge(args.rejudge, args.out)
    if args.run:
        return run(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
