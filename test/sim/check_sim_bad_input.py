#!/usr/bin/python3
"""Scripted controller answering every /imu/data_raw sample (lockstep) with, in turn: valid
commands, NaN, out-of-range values, then armed = false; checks /sim/status after each phase."""
import time
import unittest

import rospy
import rostest
from monoquad.msg import MotorCommand, SimStatus
from sensor_msgs.msg import Imu

HOVER = 0.55
PHASES = [("valid", 200), ("nan", 200), ("out_of_range", 200), ("valid2", 200), ("disarmed", 200)]


class BadInput(unittest.TestCase):
    def test_bad_commands_are_counted_and_never_spin_the_motors(self):
        self.status = {}
        self.count = 0
        self.latest = None
        pub = rospy.Publisher("motor_command", MotorCommand, queue_size=10, tcp_nodelay=True)

        def on_status(s):
            self.latest = s

        def on_imu(m):
            total = 0
            for name, n in PHASES:
                total += n
                if self.count < total:
                    break
            else:
                name = "done"
            if name != getattr(self, "phase", None):
                if self.latest is not None:
                    self.status[getattr(self, "phase", None)] = self.latest
                self.phase = name
            c = MotorCommand()
            c.header.stamp = m.header.stamp
            c.armed = name != "disarmed"
            c.delta = {"nan": [float("nan")] * 4, "out_of_range": [HOVER, 1.5, -0.2, HOVER]}.get(name, [HOVER] * 4)
            self.count += 1
            pub.publish(c)

        rospy.Subscriber("sim/status", SimStatus, on_status, queue_size=10)
        rospy.Subscriber("imu/data_raw", Imu, on_imu, queue_size=10, tcp_nodelay=True)
        end = time.time() + 30.0
        while "disarmed" not in self.status and time.time() < end and not rospy.is_shutdown():
            time.sleep(0.05)
        s = self.status
        self.assertIn("disarmed", s, "the run did not get through the phases")
        # status at the end of each phase (10 Hz sim time: within 0.1 s of the phase's end)
        self.assertGreater(s["valid"].thrust[0], 1.0)
        self.assertEqual(s["valid"].commands_rejected, 0)
        self.assertGreaterEqual(s["nan"].commands_rejected, 150)
        self.assertEqual(max(s["nan"].thrust), 0.0)  # the last valid one expired after 0.1 s
        self.assertGreaterEqual(s["nan"].command_timeouts, 1)
        self.assertGreaterEqual(s["out_of_range"].commands_rejected, 300)
        self.assertEqual(max(s["out_of_range"].thrust), 0.0)
        self.assertGreater(s["valid2"].thrust[0], 1.0)
        self.assertGreaterEqual(s["disarmed"].commands_disarmed, 150)
        self.assertLess(max(s["disarmed"].thrust), 1e-3)  # spun down (25 ms lag) and stopped
        self.assertEqual(s["disarmed"].lockstep_timeouts, 0)


if __name__ == "__main__":
    rospy.init_node("check_sim_bad_input")
    rostest.rosrun("monoquad", "sim_bad_input", BadInput)
