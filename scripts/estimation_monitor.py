#!/usr/bin/python3
"""Estimation monitor for sim_estimation.launch: attitude error of /imu/data and position,
velocity and scale error of /odom and /fusion/state against the simulator's ground truth.
Publishes the figures (latched /estimation/report, YAML) once a second; writes ~report_path."""
import threading

import numpy as np
import rospy
import yaml
from monoquad.msg import FusionState
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from monoquad_eval import align_by_heading, quat_to_matrix, quat_to_rpy, rms, wrap


class EstimationMonitor:
    def __init__(self):
        self.true_scale = rospy.get_param("~true_scale", 1.26)
        self.align_window = rospy.get_param("~align_window", 5.0)
        self.skip = rospy.get_param("~skip", 10.0)  # [s] start-up excluded from the RMS figures
        self.report_path = rospy.get_param("~report_path", "")
        self.lock = threading.Lock()
        self.truth = {}  # stamp -> (p, v_world, rpy)
        self.att = []  # (t, d_roll, d_pitch, d_yaw)
        self.pos = []  # (t, p_est, v_est, p_true, v_true)
        self.scale = []  # (t, scale, phase, origin_reset_count)
        self.phase = None
        self.origin_resets = 0  # each (re)initialisation starts a new `world` origin
        self.pub = rospy.Publisher("estimation/report", String, queue_size=1, latch=True)
        rospy.Subscriber("ground_truth/odom", Odometry, self.on_truth, queue_size=400)
        rospy.Subscriber("imu/data", Imu, self.on_imu, queue_size=400)
        rospy.Subscriber("odom", Odometry, self.on_odom, queue_size=400)
        rospy.Subscriber("fusion/state", FusionState, self.on_fusion, queue_size=100)
        rospy.Timer(rospy.Duration(1.0), self.publish)

    def on_truth(self, msg):
        q = msg.pose.pose.orientation
        p = msg.pose.pose.position
        v = msg.twist.twist.linear
        with self.lock:
            self.truth[msg.header.stamp.to_nsec()] = (np.array([p.x, p.y, p.z]),
                                                      quat_to_matrix(q) @ np.array([v.x, v.y, v.z]),
                                                      quat_to_rpy(q.w, q.x, q.y, q.z))
            if len(self.truth) > 4000:
                for k in sorted(self.truth)[:2000]:
                    del self.truth[k]

    def lookup(self, stamp):
        return self.truth.get(stamp.to_nsec())

    def on_imu(self, msg):
        q = msg.orientation
        with self.lock:
            tr = self.lookup(msg.header.stamp)
            if tr is None:
                return
            r = quat_to_rpy(q.w, q.x, q.y, q.z)
            self.att.append((msg.header.stamp.to_sec(),) + tuple(wrap(a - b) for a, b in zip(r, tr[2])))

    def on_odom(self, msg):
        p, v, q = msg.pose.pose.position, msg.twist.twist.linear, msg.pose.pose.orientation
        with self.lock:
            tr = self.lookup(msg.header.stamp)
            if tr is None or self.phase != FusionState.PHASE_HEALTHY:
                return
            self.pos.append((msg.header.stamp.to_sec(), np.array([p.x, p.y, p.z]),
                             quat_to_matrix(q) @ np.array([v.x, v.y, v.z]), tr[0], tr[1],
                             quat_to_rpy(q.w, q.x, q.y, q.z)[2], tr[2][2], self.origin_resets))

    def on_fusion(self, msg):
        with self.lock:
            self.phase = msg.phase
            self.origin_resets = msg.origin_reset_count
            self.scale.append((msg.header.stamp.to_sec(), msg.scale, msg.phase, msg.origin_reset_count))

    def figures(self):
        out = {}
        if self.att:
            t0 = self.att[0][0] + self.skip
            # Heading in the filter's own E: nothing observes the simulator's absolute heading at
            # power-on (a seed-dependent yaw0), so the yaw error of the first estimate is E's
            # definition, not an error.
            yaw0 = self.att[0][3]
            a = np.degrees(np.array([(x[1], x[2], wrap(x[3] - yaw0)) for x in self.att if x[0] >= t0]
                                    or [[np.nan] * 3]))
            out["roll_rms_deg"], out["pitch_rms_deg"], out["yaw_rms_deg"] = (rms(a[:, i]) for i in range(3))
            out["yaw_final_deg"] = float(np.degrees(wrap(self.att[-1][3] - yaw0)))
        if len(self.pos) > 50:
            # One alignment per origin, from its first seconds; scored after the start-up skip.
            t_start = self.pos[0][0]
            p_err, v_err = [], []
            for origin in sorted({x[7] for x in self.pos}):
                seg = [x for x in self.pos if x[7] == origin]
                first = [x for x in seg if x[0] <= seg[0][0] + self.align_window]
                if len(first) < 20:
                    continue
                R, t = align_by_heading([x[1] for x in first], [x[5] for x in first],
                                        [x[3] for x in first], [x[6] for x in first])
                for x in seg:
                    if x[0] >= t_start + self.skip:
                        p_err.append(np.linalg.norm(R @ x[1] + t - x[3]))
                        v_err.append(np.linalg.norm(R @ x[2] - x[4]))
            out["position_rms_m"] = rms(p_err)
            out["velocity_rms_mps"] = rms(v_err)
            out["origin_resets"] = int(self.origin_resets)
        if self.scale:
            out["scale_final"] = float(self.scale[-1][1])
            out["scale_error_pct"] = float(100.0 * (self.scale[-1][1] / self.true_scale - 1.0))
            out.update(self.convergence_figures())
        return out

    def convergence_figures(self):
        """The first initialisation (from lambda0): when it started, when it became HEALTHY, and
        how long after the start the scale entered 2 % of the truth for good (issue 5: <= 5 s)."""
        first = [x for x in self.scale if x[3] == 1]
        if not first:
            return {}
        t_init = first[0][0]
        out = {"init_time_s": float(t_init)}
        healthy = [x[0] for x in first if x[2] == FusionState.PHASE_HEALTHY]
        if healthy:
            out["healthy_after_init_s"] = float(healthy[0] - t_init)
        off = [x[0] for x in first if abs(x[1] / self.true_scale - 1.0) > 0.02]
        out["scale_within_2pct_after_init_s"] = float((off[-1] if off else t_init) - t_init)
        return out

    def publish(self, _event=None):
        with self.lock:
            text = yaml.safe_dump(self.figures(), sort_keys=False)
        self.pub.publish(String(data=text))
        if self.report_path:
            with open(self.report_path, "w") as f:
                f.write(text)


if __name__ == "__main__":
    rospy.init_node("estimation_monitor")
    EstimationMonitor()
    rospy.spin()
