#!/usr/bin/python3
"""rostest node: runs one closed-loop sim_flight scenario twice with the same seed, the second
time under a busy loop on every core, and checks that the lockstep made the load irrelevant:
the ground-truth trajectories (every /ground_truth/odom sample, received here on an unbounded
queue: rosbag record's per-topic queue of 100 drops samples on a loaded machine) agree within
~tolerance and the flight monitor's reports are equal.

~scenario, ~estimator, ~vo (real or emulated), ~flow (the flow sensors and node), ~duration [s sim, 0: the
scenario's], ~tolerance [m; quaternion components], ~timeout [s wall per run]."""
import math
import os
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest
import yaml
from nav_msgs.msg import Odometry

from run_util import cpu_load, gaps, roslaunch


def pose(msg):
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    return (p.x, p.y, p.z), (q.w, q.x, q.y, q.z)


class LockstepDeterminism(unittest.TestCase):
    def run_once(self, tmp, name, loaded):
        report = os.path.join(tmp, name + ".yaml")
        args = ["sim_flight.launch", f"scenario:={self.scenario}", f"estimator:={self.estimator}",
                f"vo:={self.vo}", f"flow:={str(self.flow).lower()}", f"duration:={self.duration}", f"report:={report}"]
        truth, lock = {}, threading.Lock()

        def on_truth(msg):
            with lock:
                truth[msg.header.stamp.to_nsec()] = msg

        sub = rospy.Subscriber("ground_truth/odom", Odometry, on_truth, queue_size=None, tcp_nodelay=True)
        start = time.time()
        if loaded:
            with cpu_load(self.timeout):
                code, out = roslaunch(args, self.timeout)
        else:
            code, out = roslaunch(args, self.timeout)
        rospy.loginfo(f"run {name}{' (busy loop on every core)' if loaded else ''}: {time.time() - start:.1f} s wall")
        time.sleep(1.0)  # the last samples in flight
        sub.unregister()
        self.assertEqual(code, 0, f"run {name} failed or did not end:\n{out[-3000:]}")
        missing = gaps(truth)
        self.assertFalse(missing, f"run {name}: ground truth missing in the bag {missing[:10]}")
        with open(report) as f:
            return truth, yaml.safe_load(f)

    def test_same_seed_same_flight_under_load(self):
        self.scenario = rospy.get_param("~scenario", "square")
        self.estimator = rospy.get_param("~estimator", "ground_truth")
        self.vo = rospy.get_param("~vo", "emulated")
        self.flow = bool(rospy.get_param("~flow", False))
        self.duration = float(rospy.get_param("~duration", 0.0))
        self.timeout = float(rospy.get_param("~timeout", 400.0))
        tolerance = float(rospy.get_param("~tolerance", 1e-9))
        with tempfile.TemporaryDirectory() as tmp:
            a, report_a = self.run_once(tmp, "quiet", loaded=False)
            b, report_b = self.run_once(tmp, "loaded", loaded=True)
        self.assertEqual(sorted(a), sorted(b), "the runs recorded different ground-truth stamps")
        dp = dq = 0.0
        first_diff = None
        for stamp in sorted(a):
            (pa, qa), (pb, qb) = pose(a[stamp]), pose(b[stamp])
            d_p = math.dist(pa, pb)
            d_q = min(math.dist(qa, qb), math.dist(qa, [-x for x in qb]))
            if first_diff is None and max(d_p, d_q) > tolerance:
                first_diff = stamp * 1e-9
            dp, dq = max(dp, d_p), max(dq, d_q)
        rospy.loginfo(f"{self.scenario}/{self.estimator}: {len(a)} ground-truth samples, largest difference "
              f"{dp:.3g} m, {dq:.3g} (quaternion); first above {tolerance:g} at {first_diff} s")
        rospy.loginfo("report:\n" + yaml.safe_dump(report_a, sort_keys=False))
        self.assertTrue(report_a.get("flying"), "the vehicle did not fly")
        self.assertLessEqual(dp, tolerance, f"positions differ by {dp} m (first at {first_diff} s)")
        self.assertLessEqual(dq, tolerance, f"orientations differ by {dq} (first at {first_diff} s)")
        diff = {k: (report_a.get(k), report_b.get(k)) for k in set(report_a) | set(report_b)
                if report_a.get(k) != report_b.get(k)}
        self.assertFalse(diff, f"the flight reports differ: {diff}")


if __name__ == "__main__":
    rospy.init_node("check_lockstep_determinism")
    rostest.rosrun("monoquad", "lockstep_determinism", LockstepDeterminism, sys.argv)
