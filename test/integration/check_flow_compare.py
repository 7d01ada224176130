#!/usr/bin/python3
"""rostest node: records a short sim_flight run with the flow sensors (flow:=true, emulated VO),
runs `flow_compare` on the bag (docs/flow.md "Side by side on a recorded flight") and checks that
the bag is small, that both flow processings gave a velocity for most frames with the flow
camera's images in it, and that their errors against the ground truth are within bounds.

~scenario, ~duration [s sim], ~max_bag_mb, ~max_flow_mean [m/s], ~timeout [s wall]."""
import os
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest
import yaml

from run_util import roslaunch


class CheckFlowCompare(unittest.TestCase):
    def test_flow_compare_on_a_recorded_bag(self):
        scenario = rospy.get_param("~scenario", "vo_dropout")
        duration = float(rospy.get_param("~duration", 6.0))
        max_bag_mb = float(rospy.get_param("~max_bag_mb", 8.0))
        max_flow_mean = float(rospy.get_param("~max_flow_mean", 0.05))
        timeout = float(rospy.get_param("~timeout", 240.0))
        with tempfile.TemporaryDirectory() as tmp:
            bag = os.path.join(tmp, "flow.bag")
            out = os.path.join(tmp, "compare.yaml")
            code, log = roslaunch([f"sim_flight.launch", f"scenario:={scenario}", "vo:=emulated", "flow:=true",
                                   f"duration:={duration}", f"bag:={bag}", "record_speed:=100"], timeout)
            self.assertEqual(code, 0, f"the recorded run failed:\n{log[-3000:]}")
            size_mb = os.path.getsize(bag) / 1e6
            run = subprocess.run(["rosrun", "monoquad", "flow_compare", bag, out], capture_output=True, text=True,
                                 timeout=120)
            rospy.loginfo(f"bag {size_mb:.1f} MB\n{run.stdout}{run.stderr}")
            self.assertEqual(run.returncode, 0, run.stderr)
            with open(out) as f:
                figures = yaml.safe_load(f)
        self.assertLessEqual(size_mb, max_bag_mb, "bag too big for a test")
        frames = figures["flow_frames"]
        self.assertGreaterEqual(frames, 0.9 * duration * 100, "flow camera frames missing in the bag")
        for key in ("flow", "px4flow"):
            self.assertGreater(figures[key]["n"], 0.5 * frames, f"{key}: velocity for too few frames")
            self.assertLess(figures[key]["mean"], max_flow_mean, f"{key}: mean error")
        self.assertEqual(figures["flow"]["n"], figures["px4flow"]["n"], "both on the same frames")
        self.assertGreater(figures["fuser"]["n"], 0)


if __name__ == "__main__":
    rospy.init_node("check_flow_compare")
    rostest.rosrun("monoquad", "check_flow_compare", CheckFlowCompare, sys.argv)
