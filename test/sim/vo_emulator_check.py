#!/usr/bin/python3
"""rostest driver for the vo_emulator node: plays a hand-held-like ground truth in sim time the
way quad_sim does in lockstep (odom and /imu/data at 200 Hz, camera_info at 40 Hz, waiting for
the /vo/status of frame j before frame j+1; every other camera_info arrives after the truth
already passed its stamp + latency) and checks the topic contract: one status per frame
stamped with the image time and released only once the ground truth passed stamp + latency,
poses only while tracking, the first pose at the origin with the given orientation, the scale,
the map, /vo/reset, and that bad input is dropped and counted."""
import math
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseWithCovarianceStamped
from monoquad.msg import MapPoints, VoStatus
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Imu, PointCloud2
from std_srvs.srv import Trigger

RATE = 200.0          # ground truth and IMU [Hz]
FRAME_EVERY = 5       # camera at 40 Hz
DURATION = 9.0        # [s] sim time
RESET_AT = 6.0        # [s] /vo/reset call
YAW_GIVEN_OFFSET = 0.3  # [rad] /imu/data yaw minus the true yaw: the VO must take the given one
LAMBDA = 1.26
LATENCY = 0.02


def truth(t):
    p = (0.3 * math.sin(1.1 * t), 0.25 * math.sin(0.7 * t + 1.0), 1.0 + 0.1 * math.sin(1.3 * t))
    return p, 0.3 * math.sin(0.5 * t)


def yaw_quat(yaw):  # (w, x, y, z)
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


def yaw_of(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class VoEmulatorNodeTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Condition()
        self.statuses = []   # (stamp, stage, reset_count, rejected, newest truth stamp sent at receipt)
        self.poses = []      # (stamp, msg)
        self.maps = []
        self.clouds = []
        self.truth_sent = -1.0
        rospy.Subscriber("vo/status", VoStatus, self.on_status, queue_size=1000, tcp_nodelay=True)
        rospy.Subscriber("vo/pose", PoseWithCovarianceStamped, self.on_pose, queue_size=1000, tcp_nodelay=True)
        rospy.Subscriber("vo/map", MapPoints, lambda m: self.maps.append(m), queue_size=100)
        rospy.Subscriber("vo/points", PointCloud2, lambda m: self.clouds.append(m), queue_size=100)
        self.clock = rospy.Publisher("/clock", Clock, queue_size=10)
        self.odom = rospy.Publisher("ground_truth/odom", Odometry, queue_size=1000, tcp_nodelay=True)
        self.imu = rospy.Publisher("imu/data", Imu, queue_size=1000, tcp_nodelay=True)
        self.info = rospy.Publisher("camera/camera_info", CameraInfo, queue_size=100, tcp_nodelay=True)
        # Wall-clock waits: sim time does not run before this test publishes /clock.
        for pub in (self.odom, self.imu, self.info):
            for _ in range(400):
                if pub.get_num_connections() > 0:
                    break
                time.sleep(0.05)
        rospy.wait_for_service("vo/reset", timeout=20.0)

    def on_status(self, msg):
        with self.lock:
            self.statuses.append((msg.header.stamp.to_sec(), msg.stage, msg.reset_count, msg.rejected_inputs,
                                  self.truth_sent))
            self.lock.notify_all()

    def on_pose(self, msg):
        with self.lock:
            self.poses.append((msg.header.stamp.to_sec(), msg))

    def send_truth(self, t, p, yaw, nan=False):
        m = Odometry()
        m.header.stamp = rospy.Time.from_sec(t)
        m.header.frame_id = "world"
        m.child_frame_id = "base_link_gt"
        m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = p
        if nan:
            m.pose.pose.position.x = float("nan")
        q = yaw_quat(yaw)
        m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y, m.pose.pose.orientation.z = q
        with self.lock:
            self.truth_sent = max(self.truth_sent, t)
        self.odom.publish(m)

    def send_frame(self, t):
        c = CameraInfo()
        c.header.stamp = rospy.Time.from_sec(t)
        c.header.frame_id = "camera"
        c.width, c.height = 640, 480
        c.K = [400.0, 0.0, 320.0, 0.0, 400.0, 240.0, 0.0, 0.0, 1.0]
        self.info.publish(c)

    def wait_status(self, stamp):
        with self.lock:
            return self.lock.wait_for(lambda: any(s[0] >= stamp - 1e-6 for s in self.statuses[-3:]), timeout=3.0)

    def test_contract(self):
        n = int(DURATION * RATE)
        frames = []
        reset_time = None
        late = False
        for i in range(n + 1):
            t = i / RATE
            self.clock.publish(Clock(clock=rospy.Time.from_sec(t)))
            p, yaw = truth(t)
            if i % FRAME_EVERY == 0:
                if frames:  # lockstep: the previous frame's status first
                    self.assertTrue(self.wait_status(frames[-1]), "no /vo/status for frame %.3f" % frames[-1])
                if reset_time is None and t >= RESET_AT:
                    res = rospy.ServiceProxy("vo/reset", Trigger)()
                    self.assertTrue(res.success, res.message)
                    reset_time = t
                # Every other frame arrives after the truth passed stamp + latency: topics come
                # in any order, and the truth then waits for this frame's status.
                late = (i // FRAME_EVERY) % 2 == 1
                if not late:
                    self.send_frame(t)
                frames.append(t)
                if abs(t - 3.0) < 1e-9:
                    self.send_frame(t)  # duplicate stamp: dropped and counted
            self.send_truth(t, p, yaw)
            if abs(t - 4.0) < 1e-9:
                self.send_truth(t + 0.5 / RATE, p, yaw, nan=True)  # NaN: dropped and counted
            imu = Imu()
            imu.header.stamp = rospy.Time.from_sec(t)
            q = yaw_quat(yaw + YAW_GIVEN_OFFSET)
            imu.orientation.w, imu.orientation.x, imu.orientation.y, imu.orientation.z = q
            self.imu.publish(imu)
            if late and i % FRAME_EVERY == FRAME_EVERY - 1:
                self.send_frame(frames[-1])
        self.assertTrue(self.wait_status(frames[-2]))
        time.sleep(0.3)

        with self.lock:
            statuses = list(self.statuses)
            poses = list(self.poses)
        # One status per frame (the last may still wait for its latency), image stamps, in order.
        stamps = [s[0] for s in statuses]
        self.assertGreaterEqual(len(stamps), len(frames) - 1)
        for s, f in zip(stamps, frames):
            self.assertAlmostEqual(s, f, delta=1e-6)
        # Released only after the ground truth passed stamp + latency.
        for s in statuses:
            self.assertGreaterEqual(s[4], s[0] + LATENCY - 1e-6)
        # Stages: initialising, then tracking; poses exactly on tracking frames, frame vision.
        self.assertEqual(statuses[0][1], VoStatus.STAGE_INITIALIZING)
        tracking = {round(s[0], 6) for s in statuses if s[1] == VoStatus.STAGE_TRACKING}
        self.assertGreater(len(tracking), 100)
        self.assertEqual({round(p[0], 6) for p in poses}, tracking)
        self.assertTrue(all(p[1].header.frame_id == "vision" for p in poses))
        # First pose: origin and the given orientation (thesis 5.2.2); then scaled motion.
        for epoch in (0, 1):
            epoch_poses = [p for p in poses
                           if any(abs(s[0] - p[0]) < 1e-6 and s[2] == epoch for s in statuses)]
            self.assertTrue(epoch_poses, "no pose with reset_count %d" % epoch)
            t0, first = epoch_poses[0]
            pos = first.pose.pose.position
            self.assertLess(math.sqrt(pos.x ** 2 + pos.y ** 2 + pos.z ** 2), 0.03)
            yaw_err = yaw_of(first.pose.pose.orientation) - (truth(t0)[1] + YAW_GIVEN_OFFSET)
            self.assertLess(abs(math.atan2(math.sin(yaw_err), math.cos(yaw_err))), 2.0 * math.pi / 180)
            if epoch == 0:
                p0, yaw0 = truth(t0)
                num = den = 0.0
                for t, m in epoch_poses:
                    p, _ = truth(t)
                    d = math.sqrt(sum((a - b) ** 2 for a, b in zip(p, p0)))
                    v = m.pose.pose.position
                    num += d * math.sqrt(v.x ** 2 + v.y ** 2 + v.z ** 2)
                    den += d * d
                self.assertAlmostEqual(num / den, LAMBDA, delta=0.02 * LAMBDA)
        # reset_count steps at the reset, and the bad inputs were counted.
        self.assertEqual(statuses[-1][2], 1)
        self.assertTrue(all(s[2] == 0 for s in statuses if s[0] < reset_time - 0.03))
        self.assertGreaterEqual(statuses[-1][3], 2)
        # Map per keyframe, in vision.
        self.assertTrue(self.maps and self.clouds)
        self.assertTrue(all(m.header.frame_id == "vision" for m in self.maps))
        self.assertGreater(max(len(m.points) for m in self.maps), 20)
        self.assertTrue(all(c.header.frame_id == "vision" for c in self.clouds))


if __name__ == "__main__":
    rospy.init_node("vo_emulator_check")
    rostest.rosrun("monoquad", "vo_emulator_check", VoEmulatorNodeTest)
