"""Shared evaluation helpers for the monitors (flight_monitor.py, estimation_monitor.py)."""
import math

import numpy as np


def align_by_heading(p_est, yaw_est, p_true, yaw_true):
    """Yaw + translation with p_true ~= R_z(yaw) p_est + t, the yaw taken from the heading
    difference of the two orientation streams (well determined even when the vehicle hovers),
    the translation from the mean position offset."""
    d = np.asarray(yaw_true, dtype=float) - np.asarray(yaw_est, dtype=float)
    yaw = math.atan2(np.mean(np.sin(d)), np.mean(np.cos(d)))
    R = np.array([[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    t = np.mean(np.asarray(p_true, dtype=float) - np.asarray(p_est, dtype=float) @ R.T, axis=0)
    return R, t


def quat_to_matrix(q):
    """Rotation matrix of a unit quaternion message (fields w, x, y, z)."""
    w, x, y, z = q.w, q.x, q.y, q.z
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def quat_to_rpy(w, x, y, z):
    """ZYX roll, pitch, yaw [rad] of a unit quaternion."""
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def rms(values):
    v = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(v ** 2))) if v.size else None


def sim3_align(p_from, p_to, min_spread=0.1):
    """Sim(3) fit p_to ~= s R p_from + t (Umeyama 1991) as (s, R, t), or None when the points of
    p_from spread less than min_spread (RMS distance from their centroid, p_from's units). With
    p_from the truth [m] and p_to a VO map's positions, s is the map's true scale [VO units/m]."""
    a = np.asarray(p_from, dtype=float)
    b = np.asarray(p_to, dtype=float)
    if len(a) < 3 or np.mean(np.sum((a - a.mean(axis=0)) ** 2, axis=1)) < min_spread ** 2:
        return None
    return umeyama_align(a, b, with_scale=True)


def rotation_offset(R_to, R_from):
    """The rotation R with R_to[k] ~= R @ R_from[k] (chordal mean over the pairs): a VO's
    `vision` against `world` from the orientations themselves, so that what is left is the
    VO's rotation error, not a position fit's."""
    U, _, Vt = np.linalg.svd(sum(a @ b.T for a, b in zip(R_to, R_from)))
    return U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt


def interpolate_positions(t_query, t, p):
    """Positions p (N x 3, at sorted times t) linearly interpolated at t_query; rows outside
    [t[0], t[-1]] are NaN."""
    t_query = np.asarray(t_query, dtype=float)
    out = np.column_stack([np.interp(t_query, t, p[:, i]) for i in range(3)])
    out[(t_query < t[0]) | (t_query > t[-1])] = np.nan
    return out


def umeyama_align(p_from, p_to, with_scale=False):
    """Least-squares fit p_to ~= s R p_from + t (Umeyama 1991) as (s, R, t), s = 1 unless
    with_scale: the SE(3) (or Sim(3)) alignment evo_ape applies with -a (-as)."""
    a = np.asarray(p_from, dtype=float)
    b = np.asarray(p_to, dtype=float)
    mean_a, mean_b = a.mean(axis=0), b.mean(axis=0)
    a_c, b_c = a - mean_a, b - mean_b
    U, d, Vt = np.linalg.svd(b_c.T @ a_c / len(a))
    S = np.eye(3)
    if np.linalg.det(U) * np.linalg.det(Vt) < 0:
        S[2, 2] = -1.0
    R = U @ S @ Vt
    scale = float(np.trace(np.diag(d) @ S) / np.mean(np.sum(a_c ** 2, axis=1))) if with_scale else 1.0
    return scale, R, mean_b - scale * R @ mean_a
