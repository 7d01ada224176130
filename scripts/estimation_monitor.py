#!/usr/bin/python3
"""Estimation monitor for sim_estimation.launch: attitude error of /imu/data and position,
velocity and scale error of /odom and /fusion/state against the simulator's ground truth.
Publishes the figures (latched estimation/report, YAML) once a second; writes ~report_path.
Samples are paired by stamp (imu/data and odom with the ground truth of the same stamp, an odom
sample scored only if the fusion/state of its own stamp is HEALTHY), in whatever order rospy's
per-topic threads deliver them, on unbounded queues: identical runs give identical figures.
The true scale is each VO map's own (a real VO's, or the emulator's in depth mode, changes at
every new map): a Sim(3) fit of that map's vo/pose positions to the truth at their stamps; the
fused scale is scored against the map current at its stamp."""
import threading

import numpy as np
import rospy
import yaml
from geometry_msgs.msg import PoseWithCovarianceStamped
from monoquad.msg import FusionState, VoStatus
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from monoquad_eval import align_by_heading, interpolate_positions, quat_to_matrix, quat_to_rpy, rms, sim3_align, wrap


class EstimationMonitor:
    def __init__(self):
        self.align_window = rospy.get_param("~align_window", 5.0)
        self.skip = rospy.get_param("~skip", 10.0)  # [s] start-up excluded from the RMS figures
        self.report_path = rospy.get_param("~report_path", "")
        self.lock = threading.Lock()
        self.truth = {}  # stamp [ns] -> (p, v_world, rpy)
        self.fusion = {}  # stamp [ns] -> (scale, phase, origin_reset_count)
        self.vo_pose = {}  # stamp [ns] -> p_VS [VO units]
        self.vo_map = {}  # stamp [ns] -> VO reset_count (which map)
        self.vo_status = {}  # stamp [ns] -> VO stage
        self.imu_waiting = {}  # stamp [ns] -> rpy, until its truth is in
        self.odom_waiting = {}  # stamp [ns] -> (p, v_world, yaw), until its truth and fusion/state are in
        self.att = []  # (t, d_roll, d_pitch, d_yaw)
        self.pos = []  # (t, p_est, v_est, p_true, v_true, yaw_est, yaw_true, origin_reset_count)
        self.pub = rospy.Publisher("estimation/report", String, queue_size=1, latch=True)
        rospy.Subscriber("ground_truth/odom", Odometry, self.on_truth, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("imu/data", Imu, self.on_imu, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("odom", Odometry, self.on_odom, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("fusion/state", FusionState, self.on_fusion, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("vo/pose", PoseWithCovarianceStamped, self.on_vo_pose, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("vo/status", VoStatus, self.on_vo_status, queue_size=None, tcp_nodelay=True)
        rospy.Timer(rospy.Duration(1.0), self.publish)

    def on_truth(self, msg):
        q = msg.pose.pose.orientation
        p = msg.pose.pose.position
        v = msg.twist.twist.linear
        stamp = msg.header.stamp.to_nsec()
        with self.lock:
            self.truth[stamp] = (np.array([p.x, p.y, p.z]), quat_to_matrix(q) @ np.array([v.x, v.y, v.z]),
                                 quat_to_rpy(q.w, q.x, q.y, q.z))
            self.match(stamp)

    def on_imu(self, msg):
        q = msg.orientation
        stamp = msg.header.stamp.to_nsec()
        with self.lock:
            self.imu_waiting[stamp] = quat_to_rpy(q.w, q.x, q.y, q.z)
            self.match(stamp)

    def on_odom(self, msg):
        p, v, q = msg.pose.pose.position, msg.twist.twist.linear, msg.pose.pose.orientation
        stamp = msg.header.stamp.to_nsec()
        with self.lock:
            self.odom_waiting[stamp] = (np.array([p.x, p.y, p.z]), quat_to_matrix(q) @ np.array([v.x, v.y, v.z]),
                                        quat_to_rpy(q.w, q.x, q.y, q.z)[2])
            self.match(stamp)

    def on_fusion(self, msg):
        stamp = msg.header.stamp.to_nsec()
        with self.lock:
            self.fusion[stamp] = (msg.scale, msg.phase, msg.origin_reset_count)
            self.match(stamp)

    def on_vo_pose(self, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.vo_pose[msg.header.stamp.to_nsec()] = (p.x, p.y, p.z)

    def on_vo_status(self, msg):
        with self.lock:
            self.vo_map[msg.header.stamp.to_nsec()] = msg.reset_count
            self.vo_status[msg.header.stamp.to_nsec()] = msg.stage

    def map_fits(self):
        """Per VO map (reset_count) with enough motion: its Sim(3) fit to the truth (scale [VO
        units/m], R_VE, t) and its (stamp [ns], p_true, p_VS) samples."""
        if not self.truth or not self.vo_pose:
            return {}
        t_truth = sorted(self.truth)
        p_truth = np.array([self.truth[k][0] for k in t_truth])
        stamps = sorted(k for k in self.vo_pose if k in self.vo_map)
        p_true = interpolate_positions(np.array(stamps) * 1e-9, np.array(t_truth) * 1e-9, p_truth)
        samples = {}
        for k, p in zip(stamps, p_true):
            if np.all(np.isfinite(p)):
                samples.setdefault(self.vo_map[k], []).append((k, p, np.array(self.vo_pose[k])))
        fits = {}
        for reset, ss in samples.items():
            fit = sim3_align([x[1] for x in ss], [x[2] for x in ss])
            if fit is not None:
                fits[reset] = (fit, ss)
        return fits

    def vo_figures(self, fits):
        """The VO's own figures: share of frames with a pose after its first TRACKING status,
        and the largest error of the motion between consecutive poses of one map while it
        tracked (after its scale: issue 13's "honest quality", <= 2 cm)."""
        out = {}
        statuses = sorted(self.vo_status)
        tracking = [k for k in statuses if self.vo_status[k] == VoStatus.STAGE_TRACKING]
        if tracking:
            after = [k for k in statuses if k >= tracking[0]]
            out["vo_tracked_pct"] = float(100.0 * sum(1 for k in after if k in self.vo_pose) / len(after))
        steps = []
        for (scale, R_VE, t_VE), ss in fits.values():
            p_est = (np.array([x[2] for x in ss]) - t_VE) @ R_VE / scale
            p_true = np.array([x[1] for x in ss])
            steps.extend(np.linalg.norm(np.diff(p_est, axis=0) - np.diff(p_true, axis=0), axis=1))
        if steps:
            out["vo_step_error_max_m"] = float(np.max(steps))
        return out

    def true_scale_at(self, scales, map_stamps):
        """The true scale of the VO map current at a stamp [s] (None if unknown)."""
        def at(t):
            i = np.searchsorted(map_stamps[0], t, side="right") - 1
            return scales.get(map_stamps[1][i]) if i >= 0 else None
        return at

    def match(self, stamp):
        """Scores what the samples of this stamp complete (called with the lock held)."""
        truth = self.truth.get(stamp)
        if truth is None:
            return
        t = stamp * 1e-9
        if stamp in self.imu_waiting:
            r = self.imu_waiting.pop(stamp)
            self.att.append((t,) + tuple(wrap(a - b) for a, b in zip(r, truth[2])))
        state = self.fusion.get(stamp)
        if stamp in self.odom_waiting and state is not None:
            p, v, yaw = self.odom_waiting.pop(stamp)
            if state[1] == FusionState.PHASE_HEALTHY:
                self.pos.append((t, p, v, truth[0], truth[1], yaw, truth[2][2], state[2]))

    def figures(self):
        out = {}
        self.att.sort(key=lambda x: x[0])
        self.pos.sort(key=lambda x: x[0])
        scale = [(k * 1e-9,) + self.fusion[k] for k in sorted(self.fusion)]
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
            out["origin_resets"] = int(scale[-1][3]) if scale else 0
        fits = self.map_fits()
        scales = {reset: fit[0][0] for reset, fit in fits.items()}
        if scale and scales:
            map_keys = sorted(self.vo_map)
            true_at = self.true_scale_at(scales, (np.array(map_keys) * 1e-9, [self.vo_map[k] for k in map_keys]))
            out["vo_maps"] = len(set(self.vo_map.values()))
            out["true_scale_final"] = true_at(scale[-1][0])
            out["scale_final"] = float(scale[-1][1])
            if out["true_scale_final"] is not None:
                out["scale_error_pct"] = float(100.0 * (scale[-1][1] / out["true_scale_final"] - 1.0))
            out.update(self.convergence_figures(scale, true_at))
        out.update(self.vo_figures(fits))
        return out

    def convergence_figures(self, scale, true_at):
        """The first initialisation (from lambda0): when it started, when it became HEALTHY, and
        how long after the start the scale entered 2 % of the truth for good (issue 5: <= 5 s)."""
        first = [x for x in scale if x[3] == 1]
        if not first:
            return {}
        t_init = first[0][0]
        out = {"init_time_s": float(t_init)}
        healthy = [x[0] for x in first if x[2] == FusionState.PHASE_HEALTHY]
        if healthy:
            out["healthy_after_init_s"] = float(healthy[0] - t_init)
        off = [x[0] for x in first if true_at(x[0]) is None or abs(x[1] / true_at(x[0]) - 1.0) > 0.02]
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
