#!/usr/bin/python3
"""Checks ground_truth_estimator against the simulator's raw IMU and ground truth, by stamp."""
import time
import unittest

import rospy
import rostest
from monoquad.msg import FusionState
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu


class GroundTruthEstimator(unittest.TestCase):
    def test_truth_behind_the_estimator_topics(self):
        topics = {"imu/data_raw": Imu, "imu/data": Imu, "ground_truth/odom": Odometry, "odom": Odometry,
                  "fusion/state": FusionState}
        got = {t: {} for t in topics}
        subs = [rospy.Subscriber(t, cls, lambda m, t=t: got[t].__setitem__(m.header.stamp.to_nsec(), m),
                                 queue_size=2000) for t, cls in topics.items()]
        end = time.time() + 30.0
        while len(got["imu/data"]) < 800 and time.time() < end and not rospy.is_shutdown():
            time.sleep(0.05)
        time.sleep(0.3)
        for s in subs:
            s.unregister()
        self.assertGreaterEqual(len(got["imu/data"]), 800)
        matched = 0
        for stamp, imu in got["imu/data"].items():
            raw, truth = got["imu/data_raw"].get(stamp), got["ground_truth/odom"].get(stamp)
            odom, state = got["odom"].get(stamp), got["fusion/state"].get(stamp)
            if raw is None or truth is None or odom is None or state is None:
                continue  # the subscriptions started and stopped at slightly different samples
            matched += 1
            self.assertEqual(imu.angular_velocity, raw.angular_velocity)
            self.assertEqual(imu.linear_acceleration, raw.linear_acceleration)
            self.assertEqual(imu.orientation, truth.pose.pose.orientation)
            self.assertEqual((odom.header.frame_id, odom.child_frame_id), ("world", "base_link"))
            self.assertEqual(odom.pose.pose, truth.pose.pose)
            self.assertEqual(state.phase, FusionState.PHASE_HEALTHY)
            self.assertEqual(state.scale, 1.0)
        self.assertGreater(matched, 700)


if __name__ == "__main__":
    rospy.init_node("ground_truth_estimator_check")
    rostest.rosrun("monoquad", "ground_truth_estimator_check", GroundTruthEstimator)
