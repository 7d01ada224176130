#!/usr/bin/python3
"""rostest node for the power scenarios (docs/power.md): listens to power/state,
ground_truth/odom, controller/status and sim/contact for the whole run (it is in the
simulator's expect_extra, so it sees the first sample), then checks what its parameters ask.
It publishes sim/report_done at the end, so that quad_sim does not end the launch before.

~end_time           [s sim] the checks run once the clock passes it
~timeout            [s wall]
~converter_trips    {min: n} / {max: n}: tether/reset episodes seen on power/state
~height_windows     [[t0, t1, max_dev], ...]: |z(t) - z(t0)| <= max_dev over [t0, t1] (ground truth)
~hold_height_max_dev  max |z - z_ref| [m] in POSITION_HOLD/TRACKING from hold_after [s] until
                    the first LANDING, z_ref the height at hold_after
~hold_after         [s sim]
~landing            {after: t [s], within: s}: LANDING entered after t, then DISARMED on the
                    ground by t + within, without a crash
~min_voltage        [V] lowest bus voltage (after the first power/state)
~flying_at          [s sim] the controller is in POSITION_HOLD or TRACKING then"""
import sys
import time
import unittest

import rospy
import rostest
from monoquad.msg import ControllerStatus, SimContact
from nav_msgs.msg import Odometry
from sensor_msgs.msg import BatteryState
from std_msgs.msg import Header

FLYING = (ControllerStatus.STATE_POSITION_HOLD, ControllerStatus.STATE_TRACKING)


class CheckPowerFlight(unittest.TestCase):
    def test_power_flight(self):
        self.z = []            # (t, z)
        self.states = []       # (t, state)
        self.trips = 0
        self.resetting = False
        self.voltages = []     # (t, V, location)
        self.crash = False
        self.touchdown_t = []
        rospy.Subscriber("power/state", BatteryState, self.on_power, queue_size=200)
        rospy.Subscriber("ground_truth/odom", Odometry, self.on_odom, queue_size=500)
        rospy.Subscriber("controller/status", ControllerStatus, self.on_status, queue_size=200)
        rospy.Subscriber("sim/contact", SimContact, self.on_contact, queue_size=20)
        done = rospy.Publisher("sim/report_done", Header, queue_size=1, latch=True)
        end_time = rospy.get_param("~end_time")
        timeout = rospy.get_param("~timeout", 500.0)
        start = time.time()
        while time.time() - start < timeout and not rospy.is_shutdown():
            if self.z and self.z[-1][0] >= end_time:
                break
            time.sleep(0.2)
        done.publish(Header(frame_id=rospy.get_name()))
        self.assertTrue(self.z and self.z[-1][0] >= end_time, f"the run did not reach {end_time} s in {timeout} s")
        failures = []
        print(f"converter trips seen: {self.trips}")
        trips = rospy.get_param("~converter_trips", None)
        if trips is not None:
            if "min" in trips and self.trips < trips["min"]:
                failures.append(f"converter trips {self.trips} < {trips['min']}")
            if "max" in trips and self.trips > trips["max"]:
                failures.append(f"converter trips {self.trips} > {trips['max']}")
        for t0, t1, max_dev in rospy.get_param("~height_windows", []):
            dev = self.height_deviation(t0, t1, self.height_at(t0))
            print(f"height window [{t0}, {t1}] s: max deviation {dev:.4f} m")
            if dev is None or dev > max_dev:
                failures.append(f"height deviation over [{t0}, {t1}] s {dev} > {max_dev}")
        if rospy.has_param("~hold_height_max_dev"):
            t0 = rospy.get_param("~hold_after")
            landing = [t for t, s in self.states if t > t0 and s == ControllerStatus.STATE_LANDING]
            t1 = landing[0] if landing else self.z[-1][0]
            dev = self.height_deviation(t0, t1, self.height_at(t0), FLYING)
            print(f"hold height over [{t0:.1f}, {t1:.1f}] s (until LANDING): max deviation {dev:.4f} m, "
                  f"bus {self.voltage_at(t0):.2f} -> {self.voltage_at(t1):.2f} V")
            if dev is None or dev > rospy.get_param("~hold_height_max_dev"):
                failures.append(f"hold height deviation {dev}")
        landing = rospy.get_param("~landing", None)
        if landing is not None:
            after, within = landing["after"], landing["within"]
            t_land = next((t for t, s in self.states if t > after and s == ControllerStatus.STATE_LANDING), None)
            t_off = next((t for t, s in self.states if t_land and t > t_land and s == ControllerStatus.STATE_DISARMED), None)
            print(f"LANDING at {t_land}, DISARMED at {t_off}, touchdowns {self.touchdown_t}, crash {self.crash}")
            if t_land is None or t_off is None or t_off > after + within:
                failures.append(f"no landing and disarm within {within} s after {after} s (LANDING {t_land}, DISARMED {t_off})")
            if self.crash:
                failures.append("crashed")
            if t_off is not None and self.height_at(t_off) > 0.1:
                failures.append(f"disarmed at {self.height_at(t_off):.2f} m above the floor")
        if rospy.has_param("~min_voltage"):
            armed_v = [v for _, v, _ in self.voltages]
            low = min(armed_v) if armed_v else None
            print(f"lowest bus voltage {low}")
            if low is None or low < rospy.get_param("~min_voltage"):
                failures.append(f"bus voltage {low} < {rospy.get_param('~min_voltage')}")
        if rospy.has_param("~flying_at"):
            t = rospy.get_param("~flying_at")
            state = self.state_at(t)
            print(f"state at {t} s: {state}, height {self.height_at(t):.2f} m")
            if state not in FLYING:
                failures.append(f"not flying at {t} s (state {state})")
        self.assertFalse(failures, "; ".join(failures))

    def on_power(self, m):
        resetting = m.location == "tether/reset"
        if resetting and not self.resetting:
            self.trips += 1
        self.resetting = resetting
        self.voltages.append((m.header.stamp.to_sec(), m.voltage, m.location))

    def on_odom(self, m):
        self.z.append((m.header.stamp.to_sec(), m.pose.pose.position.z))

    def on_status(self, m):
        self.states.append((m.header.stamp.to_sec(), m.state))

    def on_contact(self, m):
        if m.event == SimContact.CRASH:
            self.crash = True
        if m.event == SimContact.TOUCHDOWN:
            self.touchdown_t.append(m.header.stamp.to_sec())

    def height_at(self, t):
        return min(self.z, key=lambda s: abs(s[0] - t))[1] if self.z else None

    def voltage_at(self, t):
        return min(self.voltages, key=lambda s: abs(s[0] - t))[1] if self.voltages else float("nan")

    def state_at(self, t):
        before = [s for ts, s in self.states if ts <= t]
        return before[-1] if before else None

    def height_deviation(self, t0, t1, z0, states=None):
        if z0 is None:
            return None
        devs = [abs(z - z0) for t, z in self.z if t0 <= t <= t1 and (states is None or self.state_at(t) in states)]
        return max(devs) if devs else None


if __name__ == "__main__":
    rospy.init_node("check_power_flight")
    rostest.rosrun("monoquad", "check_power_flight", CheckPowerFlight, sys.argv)
