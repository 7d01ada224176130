#!/usr/bin/python3
"""Synthetic flight bags for test_flight_report.py (written with the rosbag API, no simulator):

    make_report_bag.py OUT.bag [--minimal] [--ns /uav1/]

The full bag: 20 s at 100 Hz of a scripted flight whose figures are known by construction:
the estimator's `world` is the truth's rotated by YAW about z and moved by OFFSET; the
estimate is the truth plus a fixed-seed noise; the fuser goes WAITING -> INITIALISING at 2 s ->
HEALTHY at 4 s, loses the VO at 12 s, re-initialises at 13 s with its origin moved by
ORIGIN_SHIFT (the setpoint with it) and is HEALTHY again at 14 s; the controller is DISARMED,
LAUNCH at 3 s, POSITION_HOLD at 4 s, TRACKING at 12 s (hover setpoint until 12 s, then a line
along x with a sine in y). --minimal writes only /odom and /fusion/state (a bag without truth,
setpoint, controller or VO topics: the plots that need them must be skipped); --ns /uav1/ puts
the stack's topics in a namespace."""
import argparse
import math
import os

import numpy as np
import rosbag
import rospy
from geometry_msgs.msg import PoseWithCovarianceStamped, Quaternion
from monoquad.msg import ControllerDebug, ControllerStatus, FusionState, PositionTarget, VoStatus
from nav_msgs.msg import Odometry
from sensor_msgs.msg import BatteryState, Imu

def diagnostic_classes():
    """diagnostic_msgs' Python classes: Debian ships the message files (diagnostic_updater
    needs them) but not always their Python package, so they are generated from the files."""
    try:
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
        return DiagnosticArray, DiagnosticStatus, KeyValue
    except ImportError:
        import genpy.dynamic
        import rospkg
        rule = "\n" + "=" * 80 + "\nMSG: "
        files = [(t, os.path.join(rospkg.RosPack().get_path(t.split("/")[0]), "msg", t.split("/")[1] + ".msg"))
                 for t in ("diagnostic_msgs/DiagnosticArray", "std_msgs/Header", "diagnostic_msgs/DiagnosticStatus",
                           "diagnostic_msgs/KeyValue")]
        text = open(files[0][1]).read() + "".join(rule + t + "\n" + open(f).read() for t, f in files[1:])
        classes = genpy.dynamic.generate_dynamic(files[0][0], text)
        return (classes["diagnostic_msgs/DiagnosticArray"], classes["diagnostic_msgs/DiagnosticStatus"],
                classes["diagnostic_msgs/KeyValue"])


RATE = 100.0  # [Hz] truth, odom, fusion/state, imu/data, setpoint, controller/*
VO_EVERY = 5  # a VO frame every 5th sample (20 Hz)
DURATION = 20.0  # [s]
YAW = 0.3  # [rad] truth frame = R_z(YAW) * estimator world + OFFSET
OFFSET = np.array([1.0, -0.5, 0.0])
ORIGIN_SHIFT = np.array([0.5, -0.3, 1.0])  # [m] the fuser's new origin at T_REINIT, in its first world
NOISE = 0.01  # [m] std of the estimate's position noise per axis
SEED = 7
T_INIT, T_HEALTHY, T_LOST, T_WAIT, T_REINIT, T_BACK = 2.0, 4.0, 12.0, 12.5, 13.0, 14.0
T_LAUNCH, T_HOLD, T_TRACK = 3.0, 4.0, 12.0
STATES = [(0.0, ControllerStatus.STATE_DISARMED, "DISARMED"), (T_LAUNCH, ControllerStatus.STATE_LAUNCH, "LAUNCH"),
          (T_HOLD, ControllerStatus.STATE_POSITION_HOLD, "POSITION_HOLD"),
          (T_TRACK, ControllerStatus.STATE_TRACKING, "TRACKING")]


def stamps():
    return np.arange(int(DURATION * RATE)) / RATE


def setpoint(t):
    """(p*, v*) in the estimator's world: hover at 1 m, then 0.2 m/s along x with a sine in y."""
    if t < T_TRACK:
        return np.array([0.0, 0.0, 1.0]), np.zeros(3)
    s = t - T_TRACK
    return (np.array([0.2 * s, 0.5 * math.sin(0.5 * s), 1.0]),
            np.array([0.2, 0.25 * math.cos(0.5 * s), 0.0]))


def position(t):
    """True position in the estimator's world: on the ground, climbing during the launch,
    then the setpoint plus a small tracking error."""
    if t < T_LAUNCH:
        return np.zeros(3)
    if t < T_HOLD:
        return np.array([0.0, 0.0, t - T_LAUNCH])
    return setpoint(t)[0] + 0.02 * np.array([math.sin(1.3 * t), math.cos(0.7 * t), 0.5 * math.sin(2.0 * t)])


PHASES = [(T_INIT, FusionState.PHASE_WAITING), (T_HEALTHY, FusionState.PHASE_INITIALISING),
          (T_LOST, FusionState.PHASE_HEALTHY), (T_WAIT, FusionState.PHASE_LOST), (T_REINIT, FusionState.PHASE_WAITING),
          (T_BACK, FusionState.PHASE_INITIALISING), (math.inf, FusionState.PHASE_HEALTHY)]  # (until, phase)


def phase(t):
    return next(p for until, p in PHASES if t < until)


def vo_stage(t):
    if t < T_INIT - 0.5 or T_WAIT <= t < T_REINIT - 0.3:
        return VoStatus.STAGE_INITIALIZING
    if T_LOST <= t < T_LOST + 0.4:
        return VoStatus.STAGE_RELOCALIZING
    if T_LOST + 0.4 <= t < T_WAIT:
        return VoStatus.STAGE_LOST
    return VoStatus.STAGE_TRACKING


def yaw_quat(yaw):
    return Quaternion(w=math.cos(yaw / 2), x=0.0, y=0.0, z=math.sin(yaw / 2))


def R_truth():
    c, s = math.cos(YAW), math.sin(YAW)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def origin(t):
    """The estimator's origin in its first world: moved at the re-initialisation."""
    return ORIGIN_SHIFT if t >= T_REINIT else np.zeros(3)


def flight():
    """Per sample: (t, p_true in the truth frame, p_est in the estimator's world, phase)."""
    rng = np.random.default_rng(SEED)
    out = []
    for t in stamps():
        p = position(t)
        out.append((t, R_truth() @ p + OFFSET, p - origin(t) + rng.normal(0.0, NOISE, 3), phase(t)))
    return out


def odometry(stamp, frame, child, p, yaw):
    m = Odometry()
    m.header.stamp, m.header.frame_id, m.child_frame_id = stamp, frame, child
    m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = p
    m.pose.pose.orientation = yaw_quat(yaw)
    return m


def write(path, minimal=False, ns="/"):
    """ns: the stack's namespace, with both slashes (/diagnostics stays global)."""
    DiagnosticArray, DiagnosticStatus, KeyValue = diagnostic_classes()
    with rosbag.Bag(path, "w") as bag:
        for k, (t, p_true, p_est, ph) in enumerate(flight()):
            stamp = rospy.Time.from_sec(t)
            heading = 0.1 * math.sin(0.2 * t)
            f = FusionState(phase=ph, scale=1.5 + 0.5 * math.exp(-(t - T_INIT)) if ph else 0.0,
                            scale_variance=1e-4, origin_reset_count=1 if t < T_REINIT else 2)
            f.header.stamp = stamp
            bag.write(ns + "fusion/state", f, stamp)
            if ph != FusionState.PHASE_WAITING:
                bag.write(ns + "odom", odometry(stamp, "world", "base_link", p_est, heading), stamp)
            if minimal:
                continue
            bag.write(ns + "ground_truth/odom", odometry(stamp, "world", "base_link_gt", p_true, heading + YAW), stamp)
            imu = Imu(orientation=yaw_quat(heading))
            imu.header.stamp = stamp
            bag.write(ns + "imu/data", imu, stamp)
            state = [s for s in STATES if s[0] <= t + 1e-9][-1]
            status = ControllerStatus(state=state[1], state_name=state[2])
            status.header.stamp = stamp
            bag.write(ns + "controller/status", status, stamp)
            if t >= T_LAUNCH:
                debug = ControllerDebug(attitude_desired=yaw_quat(heading + 0.01))
                debug.header.stamp = stamp
                bag.write(ns + "controller/debug", debug, stamp)
            if t >= T_HOLD:
                p_sp, v_sp = setpoint(t)
                sp = PositionTarget(heading=0.0)
                sp.header.stamp = stamp
                sp.position.x, sp.position.y, sp.position.z = p_sp - origin(t)
                sp.velocity.x, sp.velocity.y, sp.velocity.z = v_sp
                bag.write(ns + "setpoint", sp, stamp)
            if k % VO_EVERY == 0:
                stage = vo_stage(t)
                vo = VoStatus(stage=stage, tracking_quality=0.9 if stage == VoStatus.STAGE_TRACKING else 0.0,
                              n_tracked_features=120 if stage == VoStatus.STAGE_TRACKING else 0, n_map_points=300,
                              processing_time=0.002 + 0.001 * (k % 7) / 7, reset_count=0 if t < T_WAIT else 1)
                vo.header.stamp = stamp
                bag.write(ns + "vo/status", vo, stamp)
                if stage == VoStatus.STAGE_TRACKING:
                    pose = PoseWithCovarianceStamped()
                    pose.header.stamp = stamp
                    # Each VO map has its own scale and origin (the second one's from T_WAIT).
                    scale, vo_origin = (1.5, np.zeros(3)) if t < T_WAIT else (2.0, ORIGIN_SHIFT)
                    pose.pose.pose.position.x, pose.pose.pose.position.y, pose.pose.pose.position.z = \
                        scale * (p_est + origin(t) - vo_origin)
                    bag.write(ns + "vo/pose", pose, stamp)
            if k % VO_EVERY == 0:
                power = BatteryState(voltage=12.4 - 0.01 * t, current=-8.0 if t >= T_LAUNCH else -0.5, location="battery")
                power.header.stamp = stamp
                bag.write(ns + "power/state", power, stamp)
            if k % int(RATE) == 0:
                diag = DiagnosticArray()
                diag.header.stamp = stamp
                diag.status.append(DiagnosticStatus(name="attitude_filter: attitude", values=[
                    KeyValue(key=f"gyro_bias_{a} [rad/s]", value=str(0.001 * (i + 1))) for i, a in enumerate("xyz")]))
                diag.status.append(DiagnosticStatus(name="position_fuser: cpu", values=[
                    KeyValue(key="cpu_time [s]", value=str(0.05 * t))]))
                bag.write("/diagnostics", diag, stamp)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out")
    parser.add_argument("--minimal", action="store_true", help="only /odom and /fusion/state")
    parser.add_argument("--ns", default="/", help="the stack's namespace, e.g. /uav1/")
    args = parser.parse_args()
    write(args.out, args.minimal, args.ns)
