#!/usr/bin/python3
"""rostest node for the dead-IMU scenarios (config/sim_scenarios/dead_imu_*.yaml): the vehicle
hovers after the hand launch, the simulator's IMU dies at ~fault_start (NaN samples or no
samples), and the controller's IMU failsafe must switch the motors off within ~max_latency
(docs/control.md "IMU failsafe"). Checked from what the simulator receives and does:

- before the fault the vehicle flies (armed commands, above the floor);
- between the fault and the failsafe every /motor_command is finite (the last command held);
- the first disarmed /motor_command comes at most ~max_latency after the fault, by its stamp
  (the sample it answers) and by its arrival on the ROS clock;
- from then on every /motor_command is disarmed (the failsafe holds; the IMU coming back does
  not re-arm);
- /ground_truth/odom: the vehicle reaches the floor within ~max_fall_time of the failsafe (the
  rotors really stopped) and is at rest on it at the end; /controller/status reported the
  failsafe and ends DISARMED.

~duration: sim seconds of the scenario; ~timeout: wall seconds to wait for it."""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from monoquad.msg import ControllerStatus, MotorCommand, SimContact
from nav_msgs.msg import Odometry


class CheckDeadImu(unittest.TestCase):
    def test_failsafe(self):
        fault_start = rospy.get_param("~fault_start")
        max_latency = rospy.get_param("~max_latency")
        max_fall_time = rospy.get_param("~max_fall_time", 1.0)
        duration = rospy.get_param("~duration")
        timeout = rospy.get_param("~timeout", 580.0)
        lock = threading.Lock()
        commands = []  # (arrival on the ROS clock, stamp, armed, delta)
        truth = []  # (t, z, |v|)
        statuses = []  # (t, state, imu_failsafe)
        contacts = []  # (t, event, impact speed)

        def on_command(m):
            with lock:
                commands.append((rospy.get_rostime().to_sec(), m.header.stamp.to_sec(), m.armed, list(m.delta)))

        def on_truth(m):
            v = m.twist.twist.linear
            with lock:
                truth.append((m.header.stamp.to_sec(), m.pose.pose.position.z, math.sqrt(v.x**2 + v.y**2 + v.z**2)))

        def on_status(m):
            with lock:
                statuses.append((m.header.stamp.to_sec(), m.state, m.imu_failsafe))

        def on_contact(m):
            with lock:
                contacts.append((m.header.stamp.to_sec(), m.event, m.impact_speed))

        rospy.Subscriber("motor_command", MotorCommand, on_command, queue_size=2000)
        rospy.Subscriber("ground_truth/odom", Odometry, on_truth, queue_size=2000)
        rospy.Subscriber("controller/status", ControllerStatus, on_status, queue_size=100)
        rospy.Subscriber("sim/contact", SimContact, on_contact, queue_size=100)

        start = time.time()
        while time.time() - start < timeout and not rospy.is_shutdown():
            with lock:
                if truth and truth[-1][0] >= duration - 0.5:
                    break
            time.sleep(0.2)
        with lock:
            commands, truth, statuses, contacts = list(commands), list(truth), list(statuses), list(contacts)
        self.assertTrue(truth and truth[-1][0] >= duration - 0.5, f"scenario did not reach {duration - 0.5} s in {timeout} s")

        before = [c for c in commands if c[1] < fault_start]
        self.assertTrue(before and before[-1][2], "not flying (armed) when the IMU failed")
        z_floor = min(z for _, z, _ in truth)
        z_fault = min((s for s in truth if s[0] >= fault_start), key=lambda s: s[0])[1]
        self.assertGreater(z_fault - z_floor, 0.5, "not in the air when the IMU failed")

        after = [c for c in commands if c[1] >= fault_start]
        off = [i for i, c in enumerate(after) if not c[2]]
        self.assertTrue(off, "no disarmed /motor_command after the IMU failed")
        first = after[off[0]]
        for c in after[: off[0]]:
            self.assertTrue(all(math.isfinite(d) and 0.0 <= d <= 1.0 for d in c[3]), f"bad command {c}")
        by_stamp = first[1] - fault_start
        by_arrival = first[0] - fault_start
        held_on = [c for c in after[off[0]:] if c[2]]
        t_ground = next((t for t, z, _ in truth if t > first[1] and z < z_floor + 0.02), None)
        impacts = [(t, e, s) for t, e, s in contacts if t >= fault_start and e != SimContact.LIFTOFF]
        final_z, final_speed = truth[-1][1], truth[-1][2]
        failsafe_reported = any(f for _, _, f in statuses)
        final_state = statuses[-1][1] if statuses else None
        print(f"[ figure ] failsafe {1e3 * by_stamp:.1f} ms after the fault by stamp, {1e3 * by_arrival:.1f} ms "
              f"by arrival (bound {1e3 * max_latency:.1f} ms); {off[0]} commands held before; on the floor "
              f"{(t_ground - first[1]) if t_ground else float('nan'):.3f} s later from {z_fault - z_floor:.2f} m; "
              f"impacts {[(round(t, 3), e, round(s, 2)) for t, e, s in impacts]}")

        self.assertLessEqual(by_stamp, max_latency)
        self.assertLessEqual(by_arrival, max_latency)
        self.assertFalse(held_on, f"{len(held_on)} armed commands after the failsafe, first {held_on[:1]}")
        self.assertIsNotNone(t_ground, "never reached the floor")
        self.assertLessEqual(t_ground - first[1], max_fall_time, "came down slower than with the rotors off")
        self.assertLess(final_z - z_floor, 0.05)
        self.assertLess(final_speed, 0.05)
        self.assertTrue(failsafe_reported, "/controller/status never reported imu_failsafe")
        self.assertEqual(final_state, ControllerStatus.STATE_DISARMED)


if __name__ == "__main__":
    rospy.init_node("check_dead_imu")
    rostest.rosrun("monoquad", "check_dead_imu", CheckDeadImu, sys.argv)
