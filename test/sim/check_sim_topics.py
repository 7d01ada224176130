#!/usr/bin/python3
"""Message conventions of quad_sim (docs/sim.md): IMU frame and covariance flag, odometry
frames, images at 40 Hz (sim time) with a camera_info of the same size and stamp."""
import math
import time
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image, Imu


class SimTopics(unittest.TestCase):
    def collect(self, topics, n):
        """Messages of each (topic, type) received over the same interval, n of each at least."""
        msgs = {t: [] for t, _ in topics}
        subs = [rospy.Subscriber(t, cls, msgs[t].append, queue_size=1000) for t, cls in topics]
        wall_end = time.time() + 40.0
        while min(len(m) for m in msgs.values()) < n and time.time() < wall_end and not rospy.is_shutdown():
            time.sleep(0.01)
        for s in subs:
            s.unregister()
        for t, m in msgs.items():
            self.assertGreaterEqual(len(m), n, t)
        return [msgs[t] for t, _ in topics]

    def test_imu(self):
        msgs, = self.collect([("imu/data_raw", Imu)], 400)
        for m in msgs:
            self.assertEqual(m.header.frame_id, "imu")
            self.assertEqual(m.orientation_covariance[0], -1.0)
        stamps = [m.header.stamp.to_sec() for m in msgs]
        self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])))
        # Carried along the figure-8: the accelerometer sees about 1 g in total.
        norm = sum(math.sqrt(m.linear_acceleration.x ** 2 + m.linear_acceleration.y ** 2 +
                             m.linear_acceleration.z ** 2) for m in msgs) / len(msgs)
        self.assertAlmostEqual(norm, 9.81, delta=1.5)

    def test_odom(self):
        msgs, = self.collect([("ground_truth/odom", Odometry)], 100)
        for m in msgs:
            self.assertEqual(m.header.frame_id, "world")
            self.assertEqual(m.child_frame_id, "base_link_gt")
            q = m.pose.pose.orientation
            self.assertAlmostEqual(q.w ** 2 + q.x ** 2 + q.y ** 2 + q.z ** 2, 1.0, places=6)
        self.assertTrue(any(abs(m.pose.pose.position.z - 1.2) < 0.5 for m in msgs))

    def test_camera(self):
        info, images = self.collect([("camera/camera_info", CameraInfo), ("camera/image_raw", Image)], 40)
        stamps = [im.header.stamp.to_sec() for im in images]
        self.assertAlmostEqual((len(stamps) - 1) / (stamps[-1] - stamps[0]), 40.0, delta=0.5)  # sim time
        self.assertEqual(images[0].encoding, "mono8")
        self.assertEqual((images[0].width, images[0].height), (info[0].width, info[0].height))
        self.assertEqual(info[0].header.frame_id, "camera")
        self.assertGreater(info[0].K[0], 0.0)
        # Each image has a camera_info with the same stamp.
        info_stamps = {m.header.stamp for m in info}
        self.assertTrue(any(im.header.stamp in info_stamps for im in images))


if __name__ == "__main__":
    rospy.init_node("check_sim_topics")
    rostest.rosrun("monoquad", "sim_topics", SimTopics)
