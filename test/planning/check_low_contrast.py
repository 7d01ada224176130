#!/usr/bin/python3
"""Low-contrast avoidance (issue 12) in sim_flight scenario:=low_contrast: counts the VO's losses
of track (vo/status leaving TRACKING after it first tracked), the flown path length and the
farthest x reached (ground truth), and whether the mission finished. Prints one YAML line;
with ~max_losses >= 0 asserts at most that many losses."""
import math
import sys
import time
import unittest

import rospy
import rostest
from monoquad.msg import VoStatus
from nav_msgs.msg import Odometry
from std_msgs.msg import String


class LowContrast(unittest.TestCase):
    def test_low_contrast(self):
        duration = rospy.get_param("~duration", 46.0)
        max_losses = rospy.get_param("~max_losses", -1)
        start = rospy.get_param("~start", 14.0)  # [s] released and holding
        s = {"tracked": False, "losses": 0, "stage": None, "path": 0.0, "last": None, "max_x": -1e9,
             "finished": False}

        def on_vo(m):
            if m.stage == VoStatus.STAGE_TRACKING:
                s["tracked"] = True
            elif s["tracked"] and s["stage"] == VoStatus.STAGE_TRACKING and m.header.stamp.to_sec() > start:
                s["losses"] += 1
            s["stage"] = m.stage

        def on_truth(m):
            if m.header.stamp.to_sec() < start:
                return
            p = m.pose.pose.position
            if s["last"] is not None:
                s["path"] += math.dist((p.x, p.y, p.z), s["last"])
            s["last"] = (p.x, p.y, p.z)
            s["max_x"] = max(s["max_x"], p.x)

        def on_mission(m):
            s["finished"] = s["finished"] or m.data.startswith("finished")

        rospy.Subscriber("vo/status", VoStatus, on_vo)
        rospy.Subscriber("ground_truth/odom", Odometry, on_truth)
        rospy.Subscriber("mission/status", String, on_mission)
        t_wall = time.time()
        while not rospy.is_shutdown() and time.time() - t_wall < rospy.get_param("~timeout", 900.0):
            if rospy.Time.now().to_sec() >= duration:
                break
            time.sleep(0.5)
        line = ("low_contrast: {losses: %d, path_m: %.2f, max_x_m: %.2f, mission_finished: %s}"
                % (s["losses"], s["path"], s["max_x"], s["finished"]))
        print(line)
        rospy.loginfo(line)
        if max_losses >= 0:
            self.assertLessEqual(s["losses"], max_losses)


if __name__ == "__main__":
    rospy.init_node("check_low_contrast")
    rostest.rosrun("monoquad", "low_contrast", LowContrast, sys.argv)
