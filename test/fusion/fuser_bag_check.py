#!/usr/bin/python3
"""rostest driver: the position_fuser node on test/data/fusion_handheld.bag (quad_sim +
vo_emulator + attitude_filter, hand-held trajectory, VO tracking from 0.8 s). Checks the
contract on real upstream data: initialisation after 20 VO frames, /odom frames, finite values
and covariances, latency measured from the stamps, no input rejected; prints the scale and
position error against /ground_truth/odom (relative to the VO origin) for the record."""
import math
import os
import subprocess
import threading
import time
import unittest

import rosgraph
import rospkg
import rospy
import rostest
from monoquad.msg import FusionState
from nav_msgs.msg import Odometry

BAG_END = 9.9        # [s] sim time of the last messages in the bag
VO_TRACKING = 0.8    # [s] first tracking frame of the recorded VO


class PositionFuserBagTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.odoms, self.states, self.truth = [], [], []
        rospy.Subscriber("/odom", Odometry, lambda m: self.add(self.odoms, m), queue_size=5000)
        rospy.Subscriber("/fusion/state", FusionState, lambda m: self.add(self.states, m), queue_size=5000)
        rospy.Subscriber("/ground_truth/odom", Odometry, lambda m: self.add(self.truth, m), queue_size=5000)

    def add(self, store, msg):
        with self.lock:
            store.append(msg)

    def wait_for_fuser(self):
        master = rosgraph.Master(rospy.get_name())
        deadline = time.time() + 20.0
        while time.time() < deadline:
            subs = dict(master.getSystemState()[1])
            if all("/position_fuser" in subs.get(t, []) for t in ("/imu/data", "/vo/pose", "/vo/status")):
                return
            time.sleep(0.2)
        self.fail("position_fuser did not subscribe")

    def test_bag(self):
        # The bag is played from here once every subscriber is connected: nothing is missed
        # however slowly the nodes start.
        self.wait_for_fuser()
        bag = os.path.join(rospkg.RosPack().get_path("monoquad"), "test", "data", "fusion_handheld.bag")
        player = subprocess.Popen(["rosbag", "play", "--clock", "-q", bag])
        deadline = time.time() + 45.0
        while time.time() < deadline:
            with self.lock:
                if self.states and self.states[-1].header.stamp.to_sec() >= BAG_END:
                    break
            time.sleep(0.2)
        player.wait(timeout=30.0)
        time.sleep(0.5)
        with self.lock:
            odoms, states, truth = list(self.odoms), list(self.states), list(self.truth)
        self.assertTrue(states, "no /fusion/state")
        self.assertGreaterEqual(states[-1].header.stamp.to_sec(), BAG_END - 0.5, "bag not played to its end")

        init = [s for s in states if s.phase != FusionState.PHASE_WAITING]
        self.assertTrue(init, "never initialised")
        t_init = init[0].header.stamp.to_sec()
        # 20 frames at 40 Hz from the first tracking frame, plus the VO latency.
        self.assertAlmostEqual(t_init, VO_TRACKING + 19 * 0.025 + 0.02, delta=0.05)
        last = states[-1]
        self.assertGreaterEqual(last.origin_reset_count, 1)
        self.assertEqual(last.bad_input_count, 0)
        self.assertGreater(last.vo_latency, 0.01)
        self.assertLess(last.vo_latency, 0.04)
        for s in states:
            self.assertTrue(all(math.isfinite(v) for v in (s.scale, s.scale_variance, s.position_std, s.time_since_vo)))

        self.assertGreater(len(odoms), 0.5 * 400 * (BAG_END - t_init) * 0.5)
        for o in odoms:
            self.assertEqual(o.header.frame_id, "world")
            self.assertEqual(o.child_frame_id, "base_link")
            p = o.pose.pose.position
            self.assertTrue(all(math.isfinite(v) for v in (p.x, p.y, p.z, o.twist.twist.linear.x)))
            self.assertGreater(o.pose.covariance[0], 0.0)

        # For the record (not asserted: it depends on the upstream attitude accuracy).
        origin = min(truth, key=lambda m: abs(m.header.stamp.to_sec() - VO_TRACKING)).pose.pose.position
        by_t = {round(m.header.stamp.to_sec(), 4): m.pose.pose.position for m in truth}
        errs = []
        for o in odoms:
            g = by_t.get(round(o.header.stamp.to_sec(), 4))
            if g is not None:
                e = (o.pose.pose.position.x - (g.x - origin.x), o.pose.pose.position.y - (g.y - origin.y),
                     o.pose.pose.position.z - (g.z - origin.z))
                errs.append(sum(v * v for v in e))
        healthy = [s for s in states if s.phase == FusionState.PHASE_HEALTHY]
        rospy.loginfo("fuser on bag: init %.3f s, first HEALTHY %s, final phase %d scale %.3f (emulator 1.26), "
                      "position RMS %.3f m over %d samples, VO rejected %d",
                      t_init, "%.3f s" % healthy[0].header.stamp.to_sec() if healthy else "never", last.phase,
                      last.scale, math.sqrt(sum(errs) / len(errs)) if errs else float("nan"), len(errs),
                      last.vo_rejected_count)


if __name__ == "__main__":
    rospy.init_node("fuser_bag_check")
    rostest.rosrun("monoquad", "position_fuser_bag", PositionFuserBagTest)
