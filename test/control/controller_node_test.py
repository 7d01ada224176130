#!/usr/bin/python3
"""Drives the controller and mission nodes with a vehicle held still at 1 m (wall time)."""
import math
import threading
import time
import unittest

import rospy
import rostest
from monoquad.msg import ControllerStatus, FusionState, MotorCommand, PositionTarget
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from std_msgs.msg import Bool, String


class ControllerNodeTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.sent, self.commands, self.states, self.setpoints = [], {}, [], []
        self.mission = []
        self.nan_odom = False
        rospy.Subscriber("motor_command", MotorCommand, self.on_command, queue_size=1000)
        rospy.Subscriber("controller/status", ControllerStatus, self.on_status, queue_size=100)
        rospy.Subscriber("setpoint", PositionTarget, self.on_setpoint, queue_size=100)
        rospy.Subscriber("mission/status", String, lambda m: self.mission.append(m.data), queue_size=10)
        self.imu_pub = rospy.Publisher("imu/data", Imu, queue_size=100)
        self.odom_pub = rospy.Publisher("odom", Odometry, queue_size=100)
        self.fusion_pub = rospy.Publisher("fusion/state", FusionState, queue_size=10)
        self.button_pub = rospy.Publisher("button", Bool, queue_size=10)
        deadline = time.time() + 20.0
        while self.imu_pub.get_num_connections() == 0 or self.button_pub.get_num_connections() == 0:
            self.assertLess(time.time(), deadline, "controller did not subscribe")
            time.sleep(0.05)
        time.sleep(0.5)

    def on_command(self, m):
        with self.lock:
            self.commands[m.header.stamp.to_nsec()] = m

    def on_status(self, m):
        with self.lock:
            self.states.append(m.state)

    def on_setpoint(self, m):
        with self.lock:
            self.setpoints.append(m)

    def feed(self, seconds, button=None):
        """Publishes /imu/data (400 Hz), /odom and /fusion/state for `seconds` of wall time."""
        t_end = time.time() + seconds
        k = 0
        while time.time() < t_end and not rospy.is_shutdown():
            stamp = rospy.Time.now()
            imu = Imu()
            imu.header.stamp = stamp
            imu.orientation.w = 1.0
            imu.linear_acceleration.z = 9.80665
            odom = Odometry()
            odom.header.stamp = stamp
            odom.header.frame_id = "world"
            odom.pose.pose.orientation.w = 1.0
            odom.pose.pose.position.x = float("nan") if self.nan_odom else 0.0
            self.odom_pub.publish(odom)
            self.imu_pub.publish(imu)
            self.sent.append(stamp.to_nsec())
            if k % 20 == 0:
                f = FusionState()
                f.header.stamp = stamp
                f.phase = FusionState.PHASE_HEALTHY
                self.fusion_pub.publish(f)
            if button is not None and k % 20 == 0:
                self.button_pub.publish(Bool(data=button))
            k += 1
            time.sleep(0.0025)

    def test_lockstep_launch_mission_and_nan(self):
        self.feed(1.0)
        time.sleep(0.3)
        with self.lock:
            received = [s for s in self.sent if s in self.commands]
            self.assertGreater(len(received), 0.95 * len(self.sent))
            self.assertEqual(len(self.commands), len(set(self.commands)))
            self.assertTrue(all(not c.armed and max(c.delta) == 0.0 for c in self.commands.values()))
            self.assertEqual(self.states[-1], ControllerStatus.STATE_DISARMED)
        # Short press with a healthy estimate: LAUNCH, then POSITION_HOLD, then the mission.
        self.feed(0.3, button=True)
        self.feed(0.3, button=False)
        with self.lock:
            self.assertIn(ControllerStatus.STATE_LAUNCH, self.states)
        self.feed(4.0)
        with self.lock:
            self.assertIn(ControllerStatus.STATE_POSITION_HOLD, self.states)
            self.assertIn(ControllerStatus.STATE_TRACKING, self.states)
            self.assertGreater(len(self.setpoints), 20)
            z = [s.position.z for s in self.setpoints]
            self.assertTrue(all(-0.01 < v < 0.51 for v in z))
            armed = [c for c in self.commands.values() if c.armed]
            self.assertGreater(len(armed), 100)
        self.assertTrue(any(m.startswith("running square") for m in self.mission))
        # NaN odometry: motors stay finite, the controller goes open loop.
        self.nan_odom = True
        self.feed(0.5)
        time.sleep(0.2)
        with self.lock:
            self.assertIn(ControllerStatus.STATE_OPEN_LOOP_HOVER, self.states)
            for c in self.commands.values():
                self.assertTrue(all(math.isfinite(d) and 0.0 <= d <= 1.0 for d in c.delta))


if __name__ == "__main__":
    rospy.init_node("controller_node_test")
    rostest.rosrun("monoquad", "controller_node", ControllerNodeTest)
