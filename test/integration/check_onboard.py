#!/usr/bin/python3
"""rostest node for onboard_bag.test: onboard.launch against recorded sensor topics. Every node
it starts comes up, and the chain publishes: imu/data (attitude filter, one per imu/data_raw),
fusion/state (position fuser), motor_command (controller, one per imu/data) and vo/status (the
VO, one per camera frame: at least MIN_FRAMES).

~nodes: names that must be registered; ~timeout [s wall]."""
import sys
import threading
import time
import unittest

import rosgraph
import rospy
import rostest
from monoquad.msg import FusionState, MotorCommand, VoStatus
from sensor_msgs.msg import Imu

MIN_MESSAGES = 100  # 0.25 s of a 400 Hz stream
MIN_FRAMES = 20  # 1 s of a 20 Hz camera


class Onboard(unittest.TestCase):
    def test_nodes_up_and_publishing(self):
        names = rospy.get_param("~nodes", ["attitude_filter", "position_fuser", "controller", "robot_state_publisher"])
        timeout = rospy.get_param("~timeout", 40.0)
        counts, lock = {}, threading.Lock()

        def counter(topic):
            def cb(_msg):
                with lock:
                    counts[topic] = counts.get(topic, 0) + 1
            return cb

        topics = {"imu/data": Imu, "fusion/state": FusionState, "motor_command": MotorCommand, "vo/status": VoStatus}
        needed = {t: MIN_FRAMES if t == "vo/status" else MIN_MESSAGES for t in topics}
        subs = [rospy.Subscriber(t, cls, counter(t), queue_size=None) for t, cls in topics.items()]
        master = rosgraph.Master(rospy.get_name())
        deadline = time.time() + timeout
        while time.time() < deadline and not rospy.is_shutdown():
            with lock:
                enough = all(counts.get(t, 0) >= needed[t] for t in topics)
            if enough:
                break
            time.sleep(0.2)
        registered = {n for _, nodes in master.getSystemState()[0] for n in nodes} | \
                     {n for _, nodes in master.getSystemState()[1] for n in nodes}
        missing = [n for n in names if rospy.resolve_name(n) not in registered]
        rospy.loginfo(f"messages {counts}, nodes missing {missing}")
        self.assertFalse(missing, f"nodes not up: {missing}")
        for t in topics:
            self.assertGreaterEqual(counts.get(t, 0), needed[t], f"{t}: {counts.get(t, 0)} messages in {timeout} s")
        for s in subs:
            s.unregister()


if __name__ == "__main__":
    rospy.init_node("check_onboard")
    rostest.rosrun("monoquad", "onboard_bag", Onboard, sys.argv)
