"""Shared evaluation helpers for the monitors (flight_monitor.py, estimation_monitor.py)."""
import math

import numpy as np


def fit_yaw_translation(p_est, p_true):
    """Least-squares yaw + translation with p_true ~= R_z(yaw) p_est + t (both frames z up)."""
    a, b = np.asarray(p_est, dtype=float), np.asarray(p_true, dtype=float)
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    da, db = a - ca, b - cb
    s = np.sum(da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0])
    c = np.sum(da[:, 0] * db[:, 0] + da[:, 1] * db[:, 1])
    yaw = math.atan2(s, c)
    R = np.array([[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    return R, cb - R @ ca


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
