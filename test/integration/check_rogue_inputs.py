#!/usr/bin/python3
"""rostest node for rogue_inputs.test (docs/security.md): this node is the rogue. On the sim
clock (the hover scenario: the simulator presses the button at 12 s, the hand lets go at 13 s):
- 3 s to 11 s: short /button presses every 2 s; controller/arm with a wrong confirmation, then at
  once with the right one (rate limited): the controller must stay DISARMED until the press of
  quad_sim, the allowed driver;
- 16 s to 26 s: /setpoint 3 m away at 50 Hz, a 3 s /button hold from 18 s (a disarm, if taken),
  controller/arm with the right confirmation (not DISARMED or ARMED): the vehicle must keep
  flying, within HOLD_BOUND of the hover point horizontally (the mission only climbs).
Every refused message is counted in controller/status rejected_input_count, and the
controller's position error (p - p*, its own setpoint) stays small. The flight report
(flight/report) must say the hover flew.

~timeout [s wall], ~confirmation: the controller's arm_service/confirmation."""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
import yaml
from monoquad.msg import ControllerStatus, PositionTarget
from monoquad.srv import Arm
from nav_msgs.msg import Odometry
from std_msgs.msg import Bool, Header, String

FLYING = (ControllerStatus.STATE_LAUNCH, ControllerStatus.STATE_POSITION_HOLD, ControllerStatus.STATE_TRACKING)
ROGUE_TARGET = (3.0, 3.0, 2.0)  # [m] where the rogue's setpoints would take the vehicle
SIM_PRESS_AT = 12.0            # [s] sim: the scenario's press (config/sim_scenarios/hover.yaml)
HOLD_BOUND = 0.3                # [m] horizontally from the hover point while the rogue publishes (the mission climbs 0.5 m)
# [m] the controller's |p - p*| while the rogue publishes (the flight report's tracking error
# compares with every /setpoint on the topic, the rogue's included: no figure for this test).
POSITION_ERROR_MAX = 0.1


class RogueInputs(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.statuses = []      # (sim t, state, rejected_input_count)
        self.sim_presses = []   # sim t of quad_sim's button changes
        self.positions = []     # (sim t, x, y, z) ground truth
        self.reports = []
        rospy.Subscriber("controller/status", ControllerStatus, self.on_status, queue_size=100)
        rospy.Subscriber("button", Bool, self.on_button, queue_size=100)
        rospy.Subscriber("ground_truth/odom", Odometry, self.on_truth, queue_size=100)
        rospy.Subscriber("flight/report", String, lambda m: self.reports.append(yaml.safe_load(m.data)))
        self.button = rospy.Publisher("button", Bool, queue_size=10)
        self.setpoint = rospy.Publisher("setpoint", PositionTarget, queue_size=10)
        self.done = rospy.Publisher("sim/report_done", Header, queue_size=1, latch=True)
        self.sent = {"button": 0, "setpoint": 0}

    def on_status(self, m):
        with self.lock:
            e = m.position_error
            self.statuses.append((m.header.stamp.to_sec(), m.state, m.rejected_input_count, math.sqrt(e.x ** 2 + e.y ** 2 + e.z ** 2)))

    def on_button(self, m):
        if m._connection_header.get("callerid") != rospy.get_name():
            with self.lock:
                self.sim_presses.append(rospy.Time.now().to_sec())

    def on_truth(self, m):
        p = m.pose.pose.position
        with self.lock:
            self.positions.append((m.header.stamp.to_sec(), p.x, p.y, p.z))

    def wait_sim(self, t, deadline):
        while rospy.Time.now().to_sec() < t:
            self.assertLess(time.time(), deadline, f"sim time did not reach {t} s")
            time.sleep(0.002)

    def press(self, pressed):
        self.button.publish(Bool(data=pressed))
        self.sent["button"] += 1

    def arm(self, confirmation):
        return rospy.ServiceProxy("controller/arm", Arm)(confirmation=confirmation)

    def test_rogue_inputs_refused_and_flight_flies(self):
        timeout = rospy.get_param("~timeout", 380.0)
        confirmation = rospy.get_param("~confirmation")
        deadline = time.time() + timeout
        rospy.wait_for_service("controller/arm", timeout=60)
        # Before the launch: presses and arm requests from the rogue.
        for t in (3.0, 5.0, 7.0, 9.0):
            self.wait_sim(t, deadline)
            self.press(True)
            self.wait_sim(t + 0.2, deadline)
            self.press(False)
        wrong = self.arm("please arm")
        early = self.arm(confirmation)
        self.assertFalse(wrong.accepted, wrong.message)
        self.assertIn("wrong confirmation", wrong.message)
        self.assertFalse(early.accepted, early.message)
        self.assertIn("rate limited", early.message)
        self.wait_sim(11.0, deadline)
        with self.lock:
            before_launch = [st for st in self.statuses if st[0] < SIM_PRESS_AT]
        self.assertTrue(before_launch, "no controller/status")
        self.assertTrue(all(s == ControllerStatus.STATE_DISARMED for _, s, _, _ in before_launch),
                        f"the controller left DISARMED on the rogue's input: {sorted({s for _, s, _, _ in before_launch})}")
        refused_before = before_launch[-1][2]
        rospy.loginfo(f"rogue: {self.sent['button']} /button messages, 2 arm requests; rejected_input_count {refused_before}")

        # In flight: far setpoints, a disarming hold, an arm request.
        self.wait_sim(16.0, deadline)
        time.sleep(0.6)  # past the service's min_interval (wall clock)
        in_flight = self.arm(confirmation)
        self.assertFalse(in_flight.accepted, in_flight.message)
        self.assertIn("not DISARMED or ARMED", in_flight.message)
        rate = rospy.Rate(50.0)
        held = False
        while rospy.Time.now().to_sec() < 26.0:
            self.assertLess(time.time(), deadline, "sim time did not reach 26 s")
            t = rospy.Time.now().to_sec()
            sp = PositionTarget()
            sp.header.stamp = rospy.Time.now()
            sp.header.frame_id = "world"
            sp.position.x, sp.position.y, sp.position.z = ROGUE_TARGET
            self.setpoint.publish(sp)
            self.sent["setpoint"] += 1
            if (18.0 <= t < 21.0) != held:
                held = not held
                self.press(held)
            rate.sleep()
        if held:
            self.press(False)
        self.assertGreater(self.sent["setpoint"], 100, "the rogue's setpoint window passed unused (the sim ran ahead)")

        while time.time() < deadline and not (self.reports and self.reports[-1].get("complete")):
            time.sleep(0.2)
        self.done.publish(Header(frame_id=rospy.get_name()))
        with self.lock:
            statuses, presses, positions = list(self.statuses), list(self.sim_presses), list(self.positions)
        self.assertTrue(presses, "no /button from quad_sim")
        launched = [t for t, s, _, _ in statuses if s in FLYING]
        self.assertTrue(launched, "the simulator's press did not launch the vehicle")
        self.assertGreaterEqual(launched[0], presses[0] - 1e-6, "launched before the simulator's press")
        rogue_window = [s for t, s, _, _ in statuses if 15.0 <= t <= 27.0]
        self.assertTrue(rogue_window and all(s in FLYING for s in rogue_window),
                        f"left flight while the rogue published: {sorted(set(rogue_window))}")
        hover = [p for p in positions if 14.0 <= p[0] <= 27.0]
        self.assertTrue(hover, "no ground truth while the rogue published")
        _, x0, y0, _ = hover[0]
        worst = max(math.hypot(x - x0, y - y0) for _, x, y, _ in hover)
        rospy.loginfo(f"rogue: max horizontal distance from the hover point while it published: {worst:.3f} m")
        self.assertLess(worst, HOLD_BOUND, "the vehicle moved with the rogue's setpoints")
        refused = statuses[-1][2]
        rogue_total = self.sent["button"] + self.sent["setpoint"] + 3  # + the arm requests
        rospy.loginfo(f"rogue: sent {self.sent} + 3 arm requests; rejected_input_count {refused}")
        # Queues may drop some of the rogue's messages before the controller sees them; every
        # one it saw is counted.
        self.assertGreater(refused_before, 0, "the rogue's presses were not counted")
        self.assertGreaterEqual(refused, refused_before + self.sent["setpoint"] // 2, "the rogue's setpoints were not counted")
        self.assertLessEqual(refused, rogue_total, "more rejections than rogue messages: the legitimate input was refused")
        self.assertTrue(self.reports and self.reports[-1].get("complete"), "the flight report did not complete")
        report = self.reports[-1]
        self.assertTrue(report.get("flying"), f"not flying: {report}")
        error = max(e for t, _, _, e in statuses if 16.0 <= t <= 27.0)
        rospy.loginfo(f"rogue: max |p - p*| of the controller while the rogue published: {error:.3f} m")
        self.assertLess(error, POSITION_ERROR_MAX, "the controller's setpoint moved with the rogue's")


if __name__ == "__main__":
    rospy.init_node("rogue_inputs")
    rostest.rosrun("monoquad", "rogue_inputs", RogueInputs, sys.argv)
