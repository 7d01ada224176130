#!/usr/bin/env python3
"""Square and circle tracking: rotorpy's SE3 controller vs monoquad's controller.

rotorpy (PyPI, the UPenn multirotor simulator) flies the two trajectories with its own
SE3Control on this airframe: mass, inertia and rotor positions from config/airframe.urdf,
thrust limit, yaw-moment ratio and motor time constant from config/propulsion.yaml. Ours comes
from the controller test plant (test/control/closed_loop.h: RK4 rigid body, 25 ms motor lag,
perfect state, the same trajectories), printed by the gtest ClosedLoop.CompareTrajectoriesWithRotorpy.
Both: trajectory starts at rest at the hold point, 400 Hz control, error |p - p*(t)|.
With --sim-bag, ours also comes from recorded sim_flight scenario:=square and scenario:=circle
flights in our simulator (Bullet, with drag; /setpoint against /ground_truth/odom, so fly them
with estimator:=ground_truth), over the part where the setpoint moves horizontally.

  python3 scripts/compare_rotorpy.py [--test-binary PATH] [--sim-bag square=sq.bag --sim-bag circle=ci.bag]

rotorpy is installed on first use into build/venv_rotorpy (git-ignored); the script re-runs
itself with that interpreter.
"""
import argparse
import math
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.path.join(ROOT, "build", "venv_rotorpy")
VENV_PY = os.path.join(VENV, "bin", "python")


def ensure_venv():
    if os.path.abspath(sys.prefix) == os.path.abspath(VENV):
        return
    if not os.path.exists(VENV_PY):
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
        subprocess.check_call([VENV_PY, "-m", "pip", "install", "-q", "rotorpy", "pyyaml"])
    os.execv(VENV_PY, [VENV_PY] + sys.argv)


# --- trajectories (the same formulas as SmoothProfile / SetpointScript in monoquad_control) ---

class SmoothProfile:
    """Rest-to-rest motion over `length` at `speed` with raised-cosine ramps of `ramp`."""

    def __init__(self, length, speed, ramp):
        self.length, self.speed, self.ramp = length, speed, ramp
        if ramp > 0 and length < speed * ramp:
            self.speed = length / ramp

    def duration(self):
        return self.length / self.speed + self.ramp

    def sample(self, tau):
        D, V, Tr = self.duration(), self.speed, self.ramp
        if tau <= 0:
            return 0.0, 0.0, 0.0
        if tau >= D:
            return self.length, 0.0, 0.0

        def ramp(u):
            w = math.pi / Tr
            return 0.5 * V * (u - math.sin(w * u) / w), 0.5 * V * (1 - math.cos(w * u)), 0.5 * V * w * math.sin(w * u)

        if tau < Tr:
            return ramp(tau)
        if tau > D - Tr:
            s, v, a = ramp(D - tau)
            return self.length - s, v, -a
        return 0.5 * V * Tr + V * (tau - Tr), V, 0.0


def square_trajectory(np):
    """2 m x 2 m at 0.5 m/s, corners blended (next side starts during the ramp-down)."""
    corners = [(2, 0), (2, 2), (0, 2), (0, 0)]
    segs, start, t = [], np.zeros(3), 0.0
    for i, (x, y) in enumerate(corners):
        to = np.array([x, y, 0.0])
        d = to - start
        L = np.linalg.norm(d)
        prof = SmoothProfile(L, 0.5, 1.0)
        segs.append((start.copy(), d / L, prof, t))
        t += prof.duration() - (prof.ramp if i < len(corners) - 1 else -0.5)
        start = to
    T = t

    def f(tt):
        p, v, a = np.zeros(3), np.zeros(3), np.zeros(3)
        for s0, u, prof, ts in segs:
            s, sv, sa = prof.sample(tt - ts)
            p += u * s
            v += u * sv
            a += u * sa
        return p, v, a
    return f, T


def circle_trajectory(np):
    """Radius 1 m at 0.5 m/s, two laps, from and to rest at the start point."""
    r = 1.0
    prof = SmoothProfile(2 * 2 * math.pi, 0.5 / r, 2.0)

    def f(tt):
        th, thd, thdd = prof.sample(tt)
        d = np.array([-math.sin(th), math.cos(th), 0.0])
        dd = np.array([-math.cos(th), -math.sin(th), 0.0])
        return (r * np.array([math.cos(th) - 1, math.sin(th), 0.0]), r * d * thd,
                r * (dd * thd * thd + d * thdd))
    return f, prof.duration()


# --- airframe ---

def airframe(np, yaml):
    urdf = ET.parse(os.path.join(ROOT, "config", "airframe.urdf")).getroot()
    base = urdf.find("link[@name='base_link']/inertial")
    inertia = base.find("inertia").attrib
    rotors = {}
    for j in urdf.findall("joint"):
        child = j.find("child").attrib["link"]
        if child.startswith("rotor_"):
            xyz = [float(v) for v in j.find("origin").attrib["xyz"].split()]
            rotors[child] = np.array([xyz[0], xyz[1], 0.0])
    with open(os.path.join(ROOT, "config", "propulsion.yaml")) as f:
        prop = yaml.safe_load(f)["propulsion"]
    t_max = prop["c_T"] * (1.0 - prop["c_o"]) ** 2  # thrust at full command, thesis (3.16)
    w_max = 1000.0                                    # [rad/s]; only k_eta w_max^2 = t_max matters
    k_eta = t_max / w_max ** 2
    return {
        "mass": float(base.find("mass").attrib["value"]),
        "Ixx": float(inertia["ixx"]), "Iyy": float(inertia["iyy"]), "Izz": float(inertia["izz"]),
        "Ixy": 0.0, "Iyz": 0.0, "Ixz": 0.0,
        "num_rotors": 4,
        "rotor_pos": {"r%d" % (i + 1): rotors["rotor_%d" % (i + 1)] for i in range(4)},
        # rotorpy's yaw moment is +k_m w^2 dir; ours is -spin c_Q T.
        "rotor_directions": -np.array(prop["rotor_spin"], dtype=float),
        "rI": np.zeros(3),
        "c_Dx": 0.0, "c_Dy": 0.0, "c_Dz": 0.0,
        "k_eta": k_eta, "k_m": prop["c_Q"] * k_eta, "k_d": 0.0, "k_z": 0.0, "k_h": 0.0, "k_flap": 0.0,
        "tau_m": prop["motor_time_constant"],
        "rotor_speed_min": 0.0, "rotor_speed_max": w_max, "motor_noise_std": 0.0,
        "k_w": 1, "k_v": 10, "kp_att": 310.0, "kd_att": 57.0,  # rotorpy's SE3 defaults
    }


def fly_rotorpy(np, params, traj, duration):
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.vehicles.multirotor import Multirotor
    w_hover = math.sqrt(params["mass"] * 9.81 / 4 / params["k_eta"])
    state = {"x": np.zeros(3), "v": np.zeros(3), "q": np.array([0, 0, 0, 1.0]), "w": np.zeros(3),
             "wind": np.zeros(3), "rotor_speeds": np.full(4, w_hover)}
    vehicle = Multirotor(params, initial_state=state, control_abstraction="cmd_motor_speeds", aero=False)
    ctrl = SE3Control(params)
    dt, t, errs = 0.0025, 0.0, []
    while t < duration:
        p, v, a = traj(t)
        flat = {"x": p, "x_dot": v, "x_ddot": a, "x_dddot": np.zeros(3), "x_ddddot": np.zeros(3),
                "yaw": 0.0, "yaw_dot": 0.0}
        cmd = ctrl.update(t, state, flat)
        state = vehicle.step(state, cmd, dt)
        t += dt
        errs.append(np.linalg.norm(state["x"] - traj(t)[0]))
    errs = np.array(errs)
    return errs.max(), math.sqrt(np.mean(errs ** 2))


def ours(binary):
    out = subprocess.run([binary, "--gtest_filter=ClosedLoop.CompareTrajectoriesWithRotorpy"],
                         capture_output=True, text=True, check=False).stdout
    res = {}
    for name, mx, rms in re.findall(r"\[ compare \] (\w+) max ([0-9.]+) rms ([0-9.]+)", out):
        res[name] = (float(mx), float(rms))
    if len(res) < 2:
        sys.exit("no '[ compare ]' lines from %s:\n%s" % (binary, out))
    return res


SIM_BAG_ERRORS = r"""
import sys, bisect, math, rosbag
sp, gt = [], []
for topic, m, t in rosbag.Bag(sys.argv[1]).read_messages(topics=["/setpoint", "/ground_truth/odom"]):
    s = m.header.stamp.to_sec()
    if topic == "/setpoint":
        sp.append((s, m.position.x, m.position.y, m.position.z, m.velocity.x, m.velocity.y, m.velocity.z))
    else:
        p = m.pose.pose.position
        gt.append((s, p.x, p.y, p.z))
moving = [r[0] for r in sp if math.hypot(r[4], r[5]) > 1e-6]
stamps = [r[0] for r in sp]
errs = []
for s, x, y, z in gt:
    if not moving or s < moving[0] or s > moving[-1]:
        continue
    i = bisect.bisect_right(stamps, s) - 1
    r = sp[i]
    d = s - r[0]
    errs.append(math.sqrt(sum((a - (b + v * d)) ** 2 for a, b, v in zip((x, y, z), r[1:4], r[4:7]))))
print(max(errs), math.sqrt(sum(e * e for e in errs) / len(errs)))
"""


def sim_bag_errors(path):
    """Max and RMS square tracking error from a sim_flight bag (Debian's rosbag, its python)."""
    out = subprocess.run(["/usr/bin/python3", "-c", SIM_BAG_ERRORS, path], capture_output=True, text=True, check=True)
    mx, rms = out.stdout.split()
    return float(mx), float(rms)


def main():
    ensure_venv()
    import numpy as np
    import yaml
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    build = os.environ.get("MONOQUAD_BUILD_DIR", os.path.join(ROOT, "build"))
    ap.add_argument("--test-binary", default=os.path.join(build, ".ws", "devel", "lib", "monoquad", "test_control"))
    ap.add_argument("--sim-bag", action="append", default=[], metavar="NAME=BAG",
                    help="square=BAG or circle=BAG: a sim_flight scenario:=NAME estimator:=ground_truth bag")
    args = ap.parse_args()
    params = airframe(np, yaml)
    mine = ours(args.test_binary)
    print("tracking error |p - p*| [m], 400 Hz control, 25 ms motor lag, perfect state")
    print("%-8s %22s %22s" % ("", "rotorpy SE3Control", "monoquad (test plant)"))
    print("%-8s %10s %11s %10s %11s" % ("", "max", "RMS", "max", "RMS"))
    worse = False
    rotorpy_max = {}
    for name, make in (("square", square_trajectory), ("circle", circle_trajectory)):
        traj, duration = make(np)
        r_max, r_rms = fly_rotorpy(np, params, traj, duration)
        o_max, o_rms = mine[name]
        worse |= o_max > r_max
        rotorpy_max[name] = r_max
        print("%-8s %10.4f %11.4f %10.4f %11.4f" % (name, r_max, r_rms, o_max, o_rms))
    for spec in args.sim_bag:
        name, _, path = spec.partition("=")
        if name not in rotorpy_max or not path:
            sys.exit("--sim-bag wants square=BAG or circle=BAG, got %r" % spec)
        s_max, s_rms = sim_bag_errors(path)
        worse |= s_max > rotorpy_max[name]
        print("%-8s %22s %10.4f %11.4f   (monoquad in quad_sim, ground truth, %s)" % (name, "", s_max, s_rms,
                                                                                   os.path.basename(path)))
    print("monoquad no worse than rotorpy: %s" % ("no" if worse else "yes"))
    return 1 if worse else 0


if __name__ == "__main__":
    sys.exit(main())
