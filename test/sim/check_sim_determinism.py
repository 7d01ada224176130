#!/usr/bin/python3
"""Runs quad_sim three times (seeds 7, 7, 8) and compares the recorded IMU and ground truth."""
import io
import subprocess
import time
import unittest

import roslib.packages
import rospy
import rostest
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu


def serialised(msg):
    buf = io.BytesIO()
    msg.serialize(buf)
    return buf.getvalue()


class Determinism(unittest.TestCase):
    def record(self, seed):
        log = {"imu/data_raw": {}, "ground_truth/odom": {}}
        subs = [rospy.Subscriber(t, cls, lambda m, t=t: log[t].__setitem__(m.header.stamp.to_nsec(), serialised(m)),
                                 queue_size=4000)
                for t, cls in (("imu/data_raw", Imu), ("ground_truth/odom", Odometry))]
        run = subprocess.run([self.quad_sim, "__name:=quad_sim_det", "_seed:=%d" % seed],
                             capture_output=True, text=True, timeout=30)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        time.sleep(0.5)  # the last messages in flight
        for s in subs:
            s.unregister()
        return log

    def test_same_seed_same_bits(self):
        nodes = roslib.packages.find_node("monoquad", "quad_sim")
        self.assertTrue(nodes, "quad_sim not built")
        self.quad_sim = nodes[0]
        a, b, c = self.record(7), self.record(7), self.record(8)
        for topic in a:
            self.assertGreaterEqual(len(a[topic]), 1150, topic)  # 3 s at 400 Hz, nothing lost
            self.assertEqual(sorted(a[topic]), sorted(b[topic]), topic)
            self.assertTrue(all(a[topic][s] == b[topic][s] for s in a[topic]), topic)
        self.assertNotEqual(a["imu/data_raw"], c["imu/data_raw"])


if __name__ == "__main__":
    rospy.init_node("check_sim_determinism")
    rostest.rosrun("monoquad", "sim_determinism", Determinism)
