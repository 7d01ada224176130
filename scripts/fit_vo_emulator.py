#!/usr/bin/python3
"""Fits the VO emulator's error model (config/vo_emulator.yaml, docs/vo_emulator.md) to what a
VO reported in recorded simulator runs: bags with /vo/pose, /vo/status and /ground_truth/odom
(sim_estimation.launch vo:=real bag:=...). Per VO map (reset_count), the poses are aligned to
the truth by a Sim(3) fit (its scale is the map's true scale); the position error e(t) [VO units]
is then split into white noise and a random walk from its structure function,
  D(tau) = E|e(t + tau) - e(t)|^2 per axis = 2 sigma^2 + q^2 tau,
fitted over lags from one frame to 5 s (sigma -> noise/position_sigma, q -> drift/position); the
same for the rotation error (noise/orientation_sigma_deg, drift/yaw_deg from the yaw axis).
Also printed: the map's scale against 1 / (camera height at initialisation), which decides the
emulator's scale mode, and how far the camera moved between the start of an initialisation and
TRACKING (init/translation).

usage: fit_vo_emulator.py BAG [BAG...]"""
import math
import sys

import numpy as np
import rosbag

sys.path.insert(0, __file__.rsplit("/scripts/", 1)[0] + "/python")
from monoquad_eval import interpolate_positions, quat_to_matrix, rotation_offset, sim3_align  # noqa: E402

LAGS = (1, 2, 4, 10, 20, 40, 80, 200)  # [frames]
STAGE_INITIALIZING, STAGE_TRACKING = 1, 2


def rotation_vector(R):
    angle = math.acos(max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0)))
    if angle < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return angle / (2.0 * math.sin(angle)) * w


def structure_fit(t, e):
    """(sigma, q): white noise and random-walk rate of the error series e (N x 3, at times t)
    from D(tau) = 2 sigma^2 + q^2 tau, per axis averaged (least squares over LAGS)."""
    dt = float(np.median(np.diff(t)))
    taus, d = [], []
    for lag in LAGS:
        if lag >= len(e):
            break
        diff = e[lag:] - e[:-lag]
        taus.append(lag * dt)
        d.append(float(np.mean(diff ** 2)))
    if len(taus) < 2:
        return None
    A = np.column_stack([np.full(len(taus), 2.0), taus])
    (s2, q2), *_ = np.linalg.lstsq(A, np.array(d), rcond=None)
    return math.sqrt(max(s2, 0.0)), math.sqrt(max(q2, 0.0))


def read(path):
    poses, stages, truth_t, truth_p, truth_R = {}, {}, [], [], []
    with rosbag.Bag(path) as bag:
        for topic, m, _ in bag.read_messages(topics=["/vo/pose", "/vo/status", "/ground_truth/odom"]):
            k = m.header.stamp.to_nsec()
            if topic == "/vo/pose":
                p = m.pose.pose.position
                poses[k] = (np.array([p.x, p.y, p.z]), quat_to_matrix(m.pose.pose.orientation))
            elif topic == "/vo/status":
                stages[k] = (m.stage, m.reset_count)
            else:
                p = m.pose.pose.position
                truth_t.append(m.header.stamp.to_sec())
                truth_p.append((p.x, p.y, p.z))
                truth_R.append(quat_to_matrix(m.pose.pose.orientation))
    return poses, stages, np.array(truth_t), np.array(truth_p), truth_R


def fit_bag(path):
    poses, stages, truth_t, truth_p, truth_R = read(path)
    out = []
    for reset in sorted({r for _, r in stages.values()}):
        keys = sorted(k for k in poses if k in stages and stages[k][1] == reset)
        if len(keys) < 50:
            continue
        t = np.array(keys) * 1e-9
        p_vo = np.array([poses[k][0] for k in keys])
        p_true = interpolate_positions(t, truth_t, truth_p)
        fit = sim3_align(p_true, p_vo)
        if fit is None:
            continue
        scale, R_VE, t_VE = fit
        e_p = p_vo - (scale * p_true @ R_VE.T + t_VE)  # [VO units]
        idx = [int(np.argmin(np.abs(truth_t - tk))) for tk in t]
        R_VE_rot = rotation_offset([poses[k][1] for k in keys], [truth_R[i] for i in idx])
        e_r = np.array([rotation_vector(R_VE_rot.T @ poses[k][1] @ truth_R[i].T) for k, i in zip(keys, idx)])
        # Initialisation: from the first INITIALIZING status of this map to its first TRACKING.
        st = sorted((k, s) for k, (s, r) in stages.items() if r == reset)
        init = [k for k, s in st if s == STAGE_INITIALIZING]
        track = [k for k, s in st if s == STAGE_TRACKING]
        init_move = None
        if init and track:
            a, b = interpolate_positions(np.array([init[0], track[0]]) * 1e-9, truth_t, truth_p)
            init_move = (float(np.linalg.norm(b - a)), (track[0] - init[0]) * 1e-9)
        height = interpolate_positions(np.array([t[0]]), truth_t, truth_p)[0][2]
        out.append(dict(bag=path, map=reset, frames=len(keys), seconds=float(t[-1] - t[0]), scale=scale,
                        scale_x_height=scale * height, position=structure_fit(t, e_p),
                        rotation=structure_fit(t, np.degrees(e_r)), yaw=structure_fit(t, np.degrees(e_r[:, 2:3])),
                        ate=float(np.sqrt(np.mean(np.sum(e_p ** 2, axis=1)))), init=init_move))
    return out


def main(paths):
    maps = [m for p in paths for m in fit_bag(p)]
    if not maps:
        sys.exit("no VO map with enough poses in " + " ".join(paths))
    for m in maps:
        ps, pq = m["position"]
        rs, rq = m["rotation"]
        init = f"{m['init'][0] * 100:.1f} cm in {m['init'][1]:.2f} s" if m["init"] else "n/a"
        print(f"{m['bag']} map {m['map']}: {m['frames']} frames over {m['seconds']:.1f} s, scale {m['scale']:.4f} "
              f"VO units/m (x height at init {m['scale_x_height']:.3f}), ATE {1000 * m['ate']:.2f} mm(VO), "
              f"white {1000 * ps:.3f} mm(VO), walk {1000 * pq:.3f} mm(VO)/sqrt(s), rotation white {rs:.4f} deg, "
              f"walk {rq:.4f} deg/sqrt(s), yaw walk {m['yaw'][1]:.4f} deg/sqrt(s); init after {init}")
    w = [m["frames"] for m in maps]
    mean = lambda f: float(np.average([f(m) for m in maps], weights=w))  # noqa: E731
    print("\nconfig/vo_emulator.yaml (frame-weighted over the maps):")
    print("scale:\n  mode: depth" if abs(mean(lambda m: m["scale_x_height"]) - 1.0) < 0.2 else "scale:\n  mode: fixed")
    print(f"noise:\n  position_sigma: {mean(lambda m: m['position'][0]):.5f}\n"
          f"  orientation_sigma_deg: {mean(lambda m: m['rotation'][0]):.4f}")
    print(f"drift:\n  position: {mean(lambda m: m['position'][1]):.5f}\n  yaw_deg: {mean(lambda m: m['yaw'][1]):.4f}")
    inits = [m["init"][0] for m in maps if m["init"]]
    if inits:
        print(f"init:\n  translation: {float(np.median(inits)):.3f}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
