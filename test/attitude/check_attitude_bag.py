#!/usr/bin/python3
"""rostest node: compares /imu/data of the attitude filter (fed by a recorded simulator bag)
with the bag's /ground_truth/odom and checks issue 4's bounds (heading in the filter's own E,
whose heading is the one at power-on) and the one-output-per-input contract. Raw stamps and
truth are read from the bag file (~bag) rather than subscribed, so this Python node only has to
keep up with /imu/data; it plays the bag itself once the filter is connected."""
import bisect
import math
import subprocess
import sys
import time
import unittest

import rosbag
import rospy
import rostest
from sensor_msgs.msg import Imu


def rpy(q):
    w, x, y, z = q
    return (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
            math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))),
            math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


class AttitudeBagTest(unittest.TestCase):
    def setUp(self):
        self.out_stamps, self.estimates, self.truth, self.raw_stamps = [], {}, {}, []
        self.sub = rospy.Subscriber("/imu/data", Imu, self.on_imu, queue_size=2000)
        self.bag = rospy.get_param("~bag")
        with rosbag.Bag(self.bag) as bag:
            for topic, m, _ in bag.read_messages(topics=["/imu/data_raw", "/ground_truth/odom"]):
                if topic == "/imu/data_raw":
                    self.raw_stamps.append(m.header.stamp.to_nsec())
                else:
                    o = m.pose.pose.orientation
                    self.truth[m.header.stamp.to_nsec()] = (o.w, o.x, o.y, o.z)

    def on_imu(self, m):
        self.out_stamps.append(m.header.stamp.to_nsec())
        o = m.orientation
        self.estimates[m.header.stamp.to_nsec()] = (o.w, o.x, o.y, o.z)

    def play(self):
        """Plays the bag once the filter's /imu/data is connected (no start-up race)."""
        limit = time.time() + 30.0
        while self.sub.get_num_connections() == 0 and time.time() < limit:
            time.sleep(0.2)
        subprocess.run(["rosbag", "play", "--clock", "-q", "-d", "1", "-r", "2", self.bag,
                        "--topics", "/imu/data_raw", "/vo/pose", "/vo/status"],
                       check=True, timeout=rospy.get_param("~timeout", 45.0))
        time.sleep(1.0)

    def test_bounds(self):
        self.play()
        self.assertGreater(len(self.out_stamps), 0.9 * len(self.raw_stamps), "too little /imu/data")
        # One /imu/data per raw sample, with the raw sample's stamp.
        raw = set(self.raw_stamps)
        self.assertEqual([s for s in self.out_stamps if s not in raw], [])
        lo, hi = min(self.out_stamps), max(self.out_stamps)
        expected = sum(1 for s in self.raw_stamps if lo <= s <= hi)
        self.assertGreaterEqual(len(set(self.out_stamps)), 0.99 * expected)
        skip = rospy.get_param("~skip", 5.0)
        t0 = min(self.raw_stamps)
        truth_stamps = sorted(self.truth)
        errs, yaw_offset = [], None
        for stamp, q in sorted(self.estimates.items()):
            # Nearest truth sample, at most 1.5 ms away.
            i = bisect.bisect_left(truth_stamps, stamp)
            near = [s for s in truth_stamps[max(0, i - 1):i + 1] if abs(s - stamp) <= 1.5e6]
            if not near:
                continue
            truth = self.truth[min(near, key=lambda s: abs(s - stamp))]
            e = [wrap(a - b) for a, b in zip(rpy(q), rpy(truth))]
            # The filter's E has the heading it had at power-on (0, where the vehicle pointed);
            # the simulator's heading then is not observable: heading is scored in the filter's E.
            if yaw_offset is None:
                yaw_offset = e[2]
            if stamp - t0 < skip * 1e9:
                continue
            errs.append([e[0], e[1], wrap(e[2] - yaw_offset)])
        self.assertGreater(len(errs), 100, "no truth at the estimate stamps")
        rms = [math.degrees(math.sqrt(sum(e[i] ** 2 for e in errs) / len(errs))) for i in range(3)]
        end_yaw = math.degrees(abs(errs[-1][2]))
        rospy.loginfo("attitude vs truth over %d samples: roll/pitch/yaw RMS %.3f %.3f %.3f deg, |yaw| end %.3f deg",
                      len(errs), rms[0], rms[1], rms[2], end_yaw)
        self.assertLessEqual(rms[0], rospy.get_param("~max_tilt_rms_deg", 0.5))
        self.assertLessEqual(rms[1], rospy.get_param("~max_tilt_rms_deg", 0.5))
        self.assertLessEqual(end_yaw, rospy.get_param("~max_end_yaw_deg", 1.0))


if __name__ == "__main__":
    rospy.init_node("check_attitude_bag")
    rostest.rosrun("monoquad", "check_attitude_bag", AttitudeBagTest, sys.argv)
