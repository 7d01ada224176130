#!/usr/bin/python3
"""Flight monitor: measures how well the vehicle flew a sim_flight scenario, against the
simulator's ground truth, and publishes the figures (latched /flight/report, YAML text) once a
second and when the scenario ends; also writes them to ~report_path.

The estimator's `world` frame starts where the VO initialised, so setpoints (in `world`) are
mapped into the simulator's frame by the yaw and translation between /odom and
/ground_truth/odom over the first healthy seconds after each origin reset (the estimator's own
later error then shows up as tracking error).
"""
import bisect
import threading

import numpy as np
import rospy
import yaml
from monoquad.msg import ControllerStatus, FusionState, PositionTarget, SimContact
from nav_msgs.msg import Odometry
from std_msgs.msg import String

from monoquad_eval import align_by_heading, quat_to_rpy

HOLD_STATES = (ControllerStatus.STATE_POSITION_HOLD, ControllerStatus.STATE_TRACKING)


class FlightMonitor:
    def __init__(self):
        self.duration = rospy.get_param("~duration", 0.0) or rospy.get_param("~scenario/duration", 0.0)
        self.complete_margin = rospy.get_param("~complete_margin", 2.0)  # [s] sim time before the end
        self.align_window = rospy.get_param("~align_window", 3.0)
        self.settle_time = rospy.get_param("~settle_time", 5.0)
        self.report_path = rospy.get_param("~report_path", "")
        self.pushes = rospy.get_param("~scenario/pushes", [])  # [{t, duration, force}] from the scenario
        self.lock = threading.Lock()
        self.truth_at = {}  # stamp [ns] -> true position, for pairing with /odom
        self.state = None
        self.state_log = []  # (t, state_name)
        self.hold_since = None
        self.setpoints = []  # the last (t, p*, v*, a*), sorted by t
        self.setpoint_stamps = []
        self.pairs = []  # (t, p_est, p_true) for the alignment
        self.align = None
        self.align_resets = -1
        self.origin_resets = 0
        self.fusion_phase = None
        self.errors = []  # (t, error vector in sim frame, phase tag)
        self.est_errors = []
        self.last_true = None
        self.complete = False
        self.open_loop_entry = None  # truth position when the estimate was lost
        self.open_loop_drift = 0.0
        self.open_loop_periods = 0
        self.resumed_after_loss = False
        self.crashes = 0
        self.touchdowns = []  # impact speeds [m/s]
        self.pub = rospy.Publisher("/flight/report", String, queue_size=1, latch=True)
        rospy.Subscriber("/ground_truth/odom", Odometry, self.on_truth, queue_size=100)
        rospy.Subscriber("/odom", Odometry, self.on_odom, queue_size=100)
        rospy.Subscriber("/setpoint", PositionTarget, self.on_setpoint, queue_size=100)
        rospy.Subscriber("/controller/status", ControllerStatus, self.on_status, queue_size=100)
        rospy.Subscriber("/fusion/state", FusionState, self.on_fusion, queue_size=100)
        rospy.Subscriber("/sim/contact", SimContact, self.on_contact, queue_size=10)
        rospy.Timer(rospy.Duration(1.0), self.publish)

    @staticmethod
    def vec(p):
        return np.array([p.x, p.y, p.z])

    def on_truth(self, msg):
        t = msg.header.stamp.to_sec()
        if not self.complete and self.duration > 0 and t >= self.duration - self.complete_margin:
            # Report before the simulator ends the launch, so a rostest checker sees it.
            with self.lock:
                self.complete = True
            self.publish()
        with self.lock:
            self.last_true = (t, self.vec(msg.pose.pose.position))
            if self.state == ControllerStatus.STATE_OPEN_LOOP_HOVER:
                if self.open_loop_entry is None:
                    self.open_loop_entry = self.last_true[1]
                    self.open_loop_periods += 1
                drift = float(np.linalg.norm(self.last_true[1] - self.open_loop_entry))
                self.open_loop_drift = max(self.open_loop_drift, drift)
            else:
                self.open_loop_entry = None
            q = msg.pose.pose.orientation
            self.truth_at[msg.header.stamp.to_nsec()] = (self.last_true[1], quat_to_rpy(q.w, q.x, q.y, q.z)[2])
            if len(self.truth_at) > 4000:
                for k in sorted(self.truth_at)[:2000]:
                    del self.truth_at[k]
            if self.setpoints and self.align is not None and self.hold_since is not None:
                R, tr = self.align
                # rospy runs each subscription in its own thread, so truth may be processed late:
                # compare it with the setpoint of its own time, not the newest one.
                k = bisect.bisect_right(self.setpoint_stamps, t) - 1
                if k < 0:
                    return
                t_sp, p, v, a = self.setpoints[k]
                dt = min(max(t - t_sp, 0.0), 0.1)  # the setpoint's own trajectory at the truth's time
                p_sp = R @ (p + v * dt + 0.5 * a * dt * dt) + tr
                self.errors.append((t, self.last_true[1] - p_sp, self.state))

    def on_odom(self, msg):
        with self.lock:
            truth = self.truth_at.get(msg.header.stamp.to_nsec())
            if truth is None or self.fusion_phase != FusionState.PHASE_HEALTHY:
                return  # /odom stamps are IMU stamps, which the simulator also stamps truth with
            p_true, yaw_true = truth
            t = msg.header.stamp.to_sec()
            p_est = self.vec(msg.pose.pose.position)
            q = msg.pose.pose.orientation
            yaw_est = quat_to_rpy(q.w, q.x, q.y, q.z)[2]
            if self.align_resets != self.origin_resets:
                self.pairs = []
                self.align = None
                self.align_resets = self.origin_resets
                self.align_start = t
            if t - self.align_start <= self.align_window or len(self.pairs) < 20:
                self.pairs.append((p_est, yaw_est, p_true, yaw_true))
                if len(self.pairs) >= 20:
                    self.align = align_by_heading(*zip(*self.pairs))
            if self.align is not None:
                R, tr = self.align
                self.est_errors.append((t, p_true - (R @ p_est + tr)))

    def on_setpoint(self, msg):
        with self.lock:
            t = msg.header.stamp.to_sec()
            if self.setpoint_stamps and t < self.setpoint_stamps[-1]:
                return  # out of order: keep the history sorted
            self.setpoints.append((t, self.vec(msg.position), self.vec(msg.velocity), self.vec(msg.acceleration)))
            self.setpoint_stamps.append(t)
            del self.setpoints[:-500], self.setpoint_stamps[:-500]

    def on_status(self, msg):
        with self.lock:
            t = msg.header.stamp.to_sec()
            if msg.state != self.state:
                self.state_log.append((round(t, 3), msg.state_name))
            if msg.state in HOLD_STATES and self.hold_since is None:
                self.hold_since = t
            if msg.state in HOLD_STATES and self.open_loop_periods > 0:
                self.resumed_after_loss = True
            self.state = msg.state

    def on_contact(self, msg):
        with self.lock:
            if msg.event == SimContact.CRASH:
                self.crashes += 1
            elif msg.event == SimContact.TOUCHDOWN:
                self.touchdowns.append(float(msg.impact_speed))

    def on_fusion(self, msg):
        with self.lock:
            self.origin_resets = msg.origin_reset_count
            self.fusion_phase = msg.phase

    def figures(self):
        out = {"complete": self.complete, "states": [f"{t}: {s}" for t, s in self.state_log]}
        if self.hold_since is None or not self.errors:
            out["flying"] = False
            return out
        out["flying"] = True
        t0 = self.hold_since + self.settle_time
        errs = [(t, e, s) for t, e, s in self.errors if t >= t0]
        if errs:
            e = np.array([x[1] for x in errs])
            norms = np.linalg.norm(e, axis=1)
            in_hold = np.array([x[2] in HOLD_STATES for x in errs])
            out["tracking_rms_m"] = float(np.sqrt(np.mean(norms[in_hold] ** 2))) if in_hold.any() else None
            out["tracking_max_m"] = float(norms[in_hold].max()) if in_hold.any() else None
            out["samples"] = len(errs)
        if self.est_errors:
            ee = np.array([np.linalg.norm(x[1]) for x in self.est_errors if x[0] >= t0])
            if ee.size:
                out["estimate_rms_m"] = float(np.sqrt(np.mean(ee ** 2)))
        starts = [p["start"] for p in self.pushes[1:]] + [float("inf")]
        out["pushes"] = [self.push_recovery(p, until) for p, until in zip(self.pushes, starts)]
        out["origin_resets"] = int(self.origin_resets)
        out["open_loop_periods"] = self.open_loop_periods
        out["open_loop_drift_max_m"] = self.open_loop_drift
        out["resumed_hold_after_loss"] = self.resumed_after_loss
        out["crashes"] = self.crashes
        out["touchdown_speeds_mps"] = self.touchdowns
        out["final_state"] = self.state_log[-1][1] if self.state_log else None
        return out

    def push_recovery(self, push, until):
        """Recovery after a scripted push: time from the end of the push until the error stays
        within 5 cm, the peak displacement, and the overshoot past the setpoint (fraction)."""
        t_end = push["start"] + push.get("duration", 0.0)
        after = [(t, e) for t, e, _ in self.errors if push["start"] <= t < until]
        if not after:
            return {"start": push["start"], "measured": False}
        e = np.array([x[1] for x in after])
        ts = np.array([x[0] for x in after])
        norms = np.linalg.norm(e, axis=1)
        k_peak = int(np.argmax(norms))
        direction = e[k_peak] / max(norms[k_peak], 1e-9)
        along = e[k_peak:] @ direction
        overshoot = max(0.0, -float(along.min())) / max(float(norms[k_peak]), 1e-9)
        outside = np.nonzero(norms > 0.05)[0]
        t_settled = ts[outside[-1]] if outside.size else ts[0]
        settled_in_window = outside.size == 0 or outside[-1] < len(ts) - 1
        return {"start": push["start"], "measured": True, "peak_m": float(norms[k_peak]),
                "recovery_s": float(t_settled - t_end) if settled_in_window else None,
                "overshoot": overshoot}

    def publish(self, _event=None):
        with self.lock:
            text = yaml.safe_dump(self.figures(), sort_keys=False)
        self.pub.publish(String(data=text))
        if self.report_path:
            with open(self.report_path, "w") as f:
                f.write(text)


if __name__ == "__main__":
    rospy.init_node("flight_monitor")
    FlightMonitor()
    rospy.spin()
