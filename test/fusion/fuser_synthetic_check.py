#!/usr/bin/python3
"""rostest driver for the position_fuser node: plays a hand-held-like Lissajous motion in sim
time the way the attitude filter and the VO emulator publish it (/imu/data at 400 Hz with raw
accelerometer and orientation, /vo/pose + /vo/status at 40 Hz, unscaled by 1.26, stamped with
the image time and sent 20 ms later), then a 1.5 s VO loss (0.7 s RELOCALIZING, then LOST) and a VO re-initialisation at
the current position. Checks the topic contract: /odom in world -> base_link with the twist in
base_link, finite, with covariance; the scale converged from lambda0 = 10; NaN input dropped and
counted; the loss detected, /vo/reset called, the origin counter incremented; TF published."""
import math
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseWithCovarianceStamped
from monoquad.msg import FusionState, VoStatus
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from std_srvs.srv import Trigger, TriggerResponse

IMU_RATE = 400.0
FRAME_EVERY = 10            # VO at 40 Hz
LAMBDA = 1.26
LATENCY = 0.02              # [s]
VO_SIGMA = 0.005            # [VO units]
ACC_SIGMA = 0.078           # [m/s^2] per sample
BIAS = np.array([0.08, -0.06, 0.05])
LOSS = (9.0, 10.5)          # [s] VO relocalising, then re-initialised at the current position
RELOCALIZE = 0.7  # [s] of the loss reported as RELOCALIZING (the fuser's loss timeout is 0.5 s)
DURATION = 14.0
NAN_AT = 5.0
G = 9.80665


def rot_rpy(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def quat_of(R):  # (w, x, y, z), R proper rotation with w > 0 here (small angles)
    w = math.sqrt(max(1e-12, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2.0
    return (w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w))


def truth(t):
    A, w, ph = np.array([0.9, 0.9, 0.6]), np.array([1.3, 1.7, 1.1]), np.array([0.3, 1.1, 2.0])
    p = A * np.sin(w * t + ph)
    v = A * w * np.cos(w * t + ph)
    a = -A * w * w * np.sin(w * t + ph)
    R = rot_rpy(0.3 * math.sin(0.9 * t), 0.3 * math.sin(1.2 * t + 0.5), 0.8 * math.sin(0.5 * t + 1.0))
    return p, v, a, R


class PositionFuserNodeTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.odoms = []
        self.states = []
        self.resets = []
        rospy.Subscriber("/odom", Odometry, self.on_odom, queue_size=2000)
        rospy.Subscriber("/fusion/state", FusionState, self.on_state, queue_size=2000)
        rospy.Service("/vo/reset", Trigger, self.on_reset)
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.imu_pub = rospy.Publisher("/imu/data", Imu, queue_size=1000)
        self.vo_pub = rospy.Publisher("/vo/pose", PoseWithCovarianceStamped, queue_size=100)
        self.status_pub = rospy.Publisher("/vo/status", VoStatus, queue_size=100)
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.rng = np.random.default_rng(1)

    def on_odom(self, msg):
        with self.lock:
            self.odoms.append(msg)

    def on_state(self, msg):
        with self.lock:
            self.states.append(msg)

    def on_reset(self, _req):
        with self.lock:
            self.resets.append(self.now)
        return TriggerResponse(success=True, message="ok")

    def wait_connected(self):
        deadline = time.time() + 20.0
        while time.time() < deadline:
            if self.imu_pub.get_num_connections() and self.vo_pub.get_num_connections() \
                    and self.status_pub.get_num_connections():
                return
            time.sleep(0.1)
        self.fail("position_fuser did not subscribe")

    def test_contract(self):
        self.wait_connected()
        self.now = 0.0
        origin = truth(0.1)[0]
        reset_count = 0
        pending = []  # (release time, message, publisher)
        n = int(DURATION * IMU_RATE)
        for k in range(1, n + 1):
            t = k / IMU_RATE
            self.now = t
            stamp = rospy.Time.from_sec(100.0 + t)
            self.clock_pub.publish(Clock(clock=stamp))
            p, v, a, R = truth(t)
            imu = Imu()
            imu.header.stamp = stamp
            imu.header.frame_id = "base_link"
            imu.orientation.w, imu.orientation.x, imu.orientation.y, imu.orientation.z = quat_of(R)
            acc = R.T @ (a + np.array([0.0, 0.0, G])) + BIAS + ACC_SIGMA * self.rng.standard_normal(3)
            if abs(t - NAN_AT) < 1e-9:
                acc[0] = float("nan")
            imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = acc
            self.imu_pub.publish(imu)
            if abs(t - NAN_AT) < 1e-9:
                self.imu_pub.publish(imu)  # and a duplicate stamp
            if k % FRAME_EVERY == 0 and t >= 0.1:
                st = VoStatus()
                st.header.stamp = stamp
                lost = LOSS[0] <= t < LOSS[1]
                if not lost and t >= LOSS[1] and reset_count == 0:
                    reset_count = 1
                    origin = p.copy()
                st.reset_count = reset_count
                # The VO relocalises for RELOCALIZE s, then gives up (LOST): only then does the fuser
                # ask for /vo/reset (it leaves a relocalising VO its map).
                if not lost:
                    st.stage = VoStatus.STAGE_TRACKING
                else:
                    st.stage = VoStatus.STAGE_RELOCALIZING if t < LOSS[0] + RELOCALIZE else VoStatus.STAGE_LOST
                pending.append((t + LATENCY, st, self.status_pub))
                if not lost:
                    vo = PoseWithCovarianceStamped()
                    vo.header.stamp = stamp
                    vo.header.frame_id = "vision"
                    pbar = LAMBDA * (p - origin) + VO_SIGMA * self.rng.standard_normal(3)
                    vo.pose.pose.position.x, vo.pose.pose.position.y, vo.pose.pose.position.z = pbar
                    q = quat_of(R)
                    vo.pose.pose.orientation.w, vo.pose.pose.orientation.x = q[0], q[1]
                    vo.pose.pose.orientation.y, vo.pose.pose.orientation.z = q[2], q[3]
                    pending.append((t + LATENCY, vo, self.vo_pub))
            while pending and pending[0][0] <= t + 1e-9:
                _, msg, pub = pending.pop(0)
                pub.publish(msg)
            if k % 4 == 0:
                time.sleep(0.004)  # ~2.5x real time: the node keeps up
        time.sleep(1.0)

        with self.lock:
            odoms, states, resets = list(self.odoms), list(self.states), list(self.resets)
        self.assertGreater(len(odoms), 0.5 * n)
        for o in odoms:
            self.assertEqual(o.header.frame_id, "world")
            self.assertEqual(o.child_frame_id, "base_link")
            vals = [o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z,
                    o.twist.twist.linear.x, o.twist.twist.linear.y, o.twist.twist.linear.z]
            self.assertTrue(all(math.isfinite(x) for x in vals))
            self.assertGreater(o.pose.covariance[0], 0.0)
            self.assertGreater(o.twist.covariance[0], 0.0)

        def state_at(t):
            return min(states, key=lambda s: abs(s.header.stamp.to_sec() - 100.0 - t))

        s8 = state_at(8.5)
        self.assertEqual(s8.phase, FusionState.PHASE_HEALTHY)
        self.assertAlmostEqual(s8.scale, LAMBDA, delta=0.03 * LAMBDA)
        self.assertGreaterEqual(s8.bad_input_count, 2)
        self.assertAlmostEqual(s8.vo_latency, LATENCY, delta=0.005)

        # Accuracy before the loss, twist in base_link.
        errs, verrs = [], []
        for o in odoms:
            t = o.header.stamp.to_sec() - 100.0
            if 5.0 < t < 9.0:
                p, v, _, R = truth(t)
                o0 = truth(0.1)[0]
                est = np.array([o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z])
                errs.append(np.linalg.norm(est - (p - o0)))
                v_b = np.array([o.twist.twist.linear.x, o.twist.twist.linear.y, o.twist.twist.linear.z])
                verrs.append(np.linalg.norm(R @ v_b - v))
        self.assertLess(math.sqrt(np.mean(np.square(errs))), 0.03)
        self.assertLess(math.sqrt(np.mean(np.square(verrs))), 0.08)

        lost = [s for s in states if s.phase == FusionState.PHASE_LOST and s.header.stamp.to_sec() - 100.0 > LOSS[0]]
        self.assertTrue(lost)
        self.assertLess(lost[0].header.stamp.to_sec() - 100.0 - LOSS[0], 0.6)
        self.assertTrue(resets)
        final = states[-1]
        self.assertEqual(final.origin_reset_count, 2)
        self.assertIn(final.phase, (FusionState.PHASE_INITIALISING, FusionState.PHASE_HEALTHY))
        tf = self.tf_buffer.lookup_transform("world", "base_link", rospy.Time(0), rospy.Duration(2.0))
        self.assertTrue(math.isfinite(tf.transform.translation.x))


if __name__ == "__main__":
    rospy.init_node("fuser_synthetic_check")
    rostest.rosrun("monoquad", "position_fuser_contract", PositionFuserNodeTest)
