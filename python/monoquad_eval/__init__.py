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
