#!/usr/bin/python3
"""rostest node: a recorded (paced) sim_estimation run under a busy loop on every core must end
by itself within a bounded wall time, and its bag must hold every IMU-rate message, and no
message of any recorded topic may be missing: each publisher's header.seq runs without a hole
(run_util.sequence_report) from its first recorded message to its last.

~trajectory, ~duration [s sim], ~record_speed: the run; ~timeout [s wall]: its bound."""
import os
import sys
import tempfile
import time
import unittest

import rospy
import rostest

from run_util import SEQUENCE_EXEMPT, cpu_load, gaps, read_stamped, roslaunch, sequence_report

# Published once per IMU sample by the simulator and the estimator chain.
PER_SAMPLE = ("/imu/data_raw", "/ground_truth/odom", "/imu/data", "/fusion/state")


class PacedRecording(unittest.TestCase):
    def test_recorded_run_ends_and_keeps_everything(self):
        trajectory = rospy.get_param("~trajectory", "figure8")
        duration = float(rospy.get_param("~duration", 15.0))
        speed = float(rospy.get_param("~record_speed", 1.0))
        timeout = float(rospy.get_param("~timeout", 240.0))
        with tempfile.TemporaryDirectory() as tmp:
            bag = os.path.join(tmp, "run.bag")
            start = time.time()
            with cpu_load(timeout) as cores:
                code, out = roslaunch(["sim_estimation.launch", f"trajectory:={trajectory}", "vo:=emulated", f"duration:={duration}",
                                       f"bag:={bag}", f"record_speed:={speed}"], timeout)
            wall = time.time() - start
            rospy.loginfo(f"{duration} s simulated at record_speed {speed} under {cores} busy loops: {wall:.1f} s wall")
            self.assertIsNotNone(code, f"the recorded run did not end within {timeout} s wall:\n{out[-3000:]}")
            self.assertEqual(code, 0, out[-3000:])
            self.assertTrue(os.path.exists(bag), f"no closed bag at {bag}: {os.listdir(tmp)}")
            expected = round(duration * 1e9 / 2500000)
            for topic in PER_SAMPLE:
                stamps = read_stamped(bag, topic)
                missing = gaps(stamps)
                rospy.loginfo(f"{topic}: {len(stamps)} messages, gaps {missing[:5]}")
                self.assertFalse(missing, f"{topic}: samples missing in the bag {missing[:10]}")
                self.assertGreaterEqual(len(stamps), expected - 1, f"{topic}: {len(stamps)} of {expected}")
            report = sequence_report(bag)
            for topic, (count, holes, counted) in sorted(report.items()):
                rospy.loginfo(f"{topic}: {count} messages, " + (f"{len(holes)} holes in header.seq {holes[:5]}" if counted
                                                                 else "no sequence number (counted only)"))
            lost = {t: holes[:5] for t, (_, holes, _) in report.items() if holes and t not in SEQUENCE_EXEMPT}
            self.assertFalse(lost, f"messages missing (publisher, after seq, count): {lost}")
            uncounted = {t for t, (_, _, counted) in report.items() if not counted}
            self.assertFalse(uncounted & set(PER_SAMPLE), f"no header.seq on {uncounted & set(PER_SAMPLE)}")


if __name__ == "__main__":
    rospy.init_node("check_paced_recording")
    rostest.rosrun("monoquad", "paced_recording", PacedRecording, sys.argv)
