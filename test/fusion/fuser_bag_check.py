#!/usr/bin/python3
"""rostest driver: the position_fuser node on test/data/fusion_handheld.bag (quad_sim +
vo_emulator + attitude_filter on the estimation_handheld trajectory, inputs only). Checks the
contract (initialisation after 20 VO frames, /odom frames, finite values and covariances,
latency from the stamps, no input rejected) and issue 5's numbers on this simulator data: the
scale from lambda0 = 10 within 2 % of the emulator's 1.26 within 5 s of the initialisation, and
after HEALTHY position RMS <= 2 cm and velocity RMS <= 5 cm/s against /ground_truth/odom (the
estimator's `world` aligned to the simulator's frame by heading and offset over the first 3 s
of HEALTHY, as scripts/estimation_monitor.py does). Bounds come from the .test file."""
import math
import sys
import threading
import time
import unittest

import numpy as np
import rosbag
import rosgraph
import rospy
import rostest
from monoquad.msg import FusionState
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

from monoquad_eval import align_by_heading, quat_to_matrix, quat_to_rpy, rms


class PositionFuserBagTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.acked = threading.Condition(self.lock)  # a /fusion/state arrived
        self.odoms, self.states, self.truth = [], [], {}
        self.bag_end = rospy.get_param("~bag_end")
        self.vo_tracking = rospy.get_param("~vo_tracking")
        rospy.Subscriber("/odom", Odometry, lambda m: self.add(self.odoms, m), queue_size=5000)
        rospy.Subscriber("/fusion/state", FusionState, lambda m: self.add(self.states, m), queue_size=5000)
        rospy.Subscriber("/ground_truth/odom", Odometry, self.on_truth, queue_size=5000)

    def add(self, store, msg):
        with self.lock:
            store.append(msg)
            self.acked.notify_all()

    def on_truth(self, msg):
        with self.lock:
            self.truth[msg.header.stamp.to_nsec()] = msg

    def wait_for_fuser(self):
        master = rosgraph.Master(rospy.get_name())
        deadline = time.time() + 20.0
        while time.time() < deadline:
            subs = dict(master.getSystemState()[1])
            if all("/position_fuser" in subs.get(t, []) for t in ("/imu/data", "/vo/pose", "/vo/status")):
                return
            time.sleep(0.2)
        self.fail("position_fuser did not subscribe")

    def play(self):
        # The bag is replayed in lockstep, as the simulator runs the fuser (docs/architecture.md
        # "Time and lockstep"): /clock follows the recorded arrival times, and after each
        # /imu/data the next message waits for the fuser's /fusion/state of that stamp. A loaded
        # machine then slows the replay down instead of starving the fuser, which with
        # `rosbag play` saw its inputs late and re-initialised on clean data.
        self.wait_for_fuser()
        bag = rosbag.Bag(rospy.get_param("~bag"))
        clock_pub = rospy.Publisher("/clock", Clock, queue_size=100)
        pubs = {}
        for topic in bag.get_type_and_topic_info().topics:
            first = next(bag.read_messages(topics=[topic]))[1]
            pubs[topic] = rospy.Publisher(topic, type(first), queue_size=10000)
        deadline = time.time() + 20.0
        fuser_inputs = ("/imu/data", "/vo/pose", "/vo/status")
        while time.time() < deadline and not all(pubs[t].get_num_connections() > 0 for t in fuser_inputs):
            time.sleep(0.05)
        deadline = time.time() + rospy.get_param("~timeout", 60.0)
        for topic, msg, t in bag.read_messages():
            if time.time() > deadline:
                break
            clock_pub.publish(Clock(clock=t))
            pubs[topic].publish(msg)
            if topic == "/imu/data":
                stamp = msg.header.stamp.to_sec()
                with self.acked:
                    self.acked.wait_for(lambda: self.states and self.states[-1].header.stamp.to_sec() >= stamp - 1e-9,
                                        timeout=2.0)
        bag.close()
        time.sleep(0.5)

    def test_bag(self):
        self.play()
        with self.lock:
            odoms, states, truth = list(self.odoms), list(self.states), dict(self.truth)
        self.assertTrue(states, "no /fusion/state")
        self.assertGreaterEqual(states[-1].header.stamp.to_sec(), self.bag_end - 0.5, "bag not played to its end")

        # Contract.
        init = [s for s in states if s.phase != FusionState.PHASE_WAITING]
        self.assertTrue(init, "never initialised")
        t_init = init[0].header.stamp.to_sec()
        # 20 frames at 40 Hz from the first tracking frame, plus the VO latency.
        self.assertAlmostEqual(t_init, self.vo_tracking + 19 * 0.025 + 0.02, delta=0.05)
        last = states[-1]
        self.assertEqual(last.origin_reset_count, 1, "re-initialised on clean data")
        self.assertEqual(last.bad_input_count, 0)
        self.assertGreater(last.vo_latency, 0.01)
        self.assertLess(last.vo_latency, 0.04)
        for s in states:
            self.assertTrue(all(math.isfinite(v) for v in (s.scale, s.scale_variance, s.position_std, s.time_since_vo)))
        for o in odoms:
            self.assertEqual(o.header.frame_id, "world")
            self.assertEqual(o.child_frame_id, "base_link")
            p = o.pose.pose.position
            self.assertTrue(all(math.isfinite(v) for v in (p.x, p.y, p.z, o.twist.twist.linear.x)))
            self.assertGreater(o.pose.covariance[0], 0.0)

        # Scale convergence from lambda0 = 10.
        true_scale = rospy.get_param("~true_scale")
        running = [s for s in states if s.phase in (FusionState.PHASE_INITIALISING, FusionState.PHASE_HEALTHY)]
        off = [s.header.stamp.to_sec() for s in running if abs(s.scale / true_scale - 1.0) > 0.02]
        t_scale = (off[-1] if off else t_init) - t_init
        healthy = [s.header.stamp.to_sec() for s in states if s.phase == FusionState.PHASE_HEALTHY]
        self.assertTrue(healthy, "never HEALTHY")

        # Accuracy after HEALTHY, world aligned to the simulator's frame over its first 3 s.
        pairs = []
        for o in odoms:
            g = truth.get(o.header.stamp.to_nsec())
            if g is not None and o.header.stamp.to_sec() >= healthy[0]:
                pairs.append((o, g))
        self.assertGreater(len(pairs), 400)
        first = [(o, g) for o, g in pairs if o.header.stamp.to_sec() <= healthy[0] + 3.0]
        pos = lambda m: np.array([m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z])
        yaw = lambda m: quat_to_rpy(m.pose.pose.orientation.w, m.pose.pose.orientation.x,
                                    m.pose.pose.orientation.y, m.pose.pose.orientation.z)[2]
        R, t = align_by_heading([pos(o) for o, _ in first], [yaw(o) for o, _ in first],
                                [pos(g) for _, g in first], [yaw(g) for _, g in first])
        vel = lambda m: quat_to_matrix(m.pose.pose.orientation) @ np.array(
            [m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z])
        p_rms = rms([np.linalg.norm(R @ pos(o) + t - pos(g)) for o, g in pairs])
        v_rms = rms([np.linalg.norm(R @ vel(o) - vel(g)) for o, g in pairs])
        summary = ("fuser on bag: init %.3f s, HEALTHY %.3f s, scale within 2 %% %.3f s after init, final scale "
                   "%.4f (true %.2f), after HEALTHY position RMS %.4f m, velocity RMS %.4f m/s over %d samples, "
                   "VO gated %d" % (t_init, healthy[0], t_scale, last.scale, true_scale, p_rms, v_rms, len(pairs),
                                    last.vo_rejected_count))
        rospy.loginfo(summary)
        print(summary, file=sys.stderr)
        self.assertLess(t_scale, rospy.get_param("~max_scale_convergence_s"))
        self.assertLess(abs(last.scale / true_scale - 1.0), 0.02)
        self.assertLess(p_rms, rospy.get_param("~max_position_rms_m"))
        self.assertLess(v_rms, rospy.get_param("~max_velocity_rms_mps"))


if __name__ == "__main__":
    rospy.init_node("fuser_bag_check")
    rostest.rosrun("monoquad", "position_fuser_bag", PositionFuserBagTest)
