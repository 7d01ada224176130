#!/usr/bin/python3
"""rostest of the active_planner node on synthetic inputs (no simulator): setpoints toward the
goal from a textured floor map, status figures, and the bad inputs of issue 12 (goal outside the
flight volume, NaN map point, map in another frame, no covariance) never give NaN."""
import math
import sys
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from monoquad.msg import FusionState, MapPoint, MapPoints, PlannerStatus, PositionTarget, VoStatus
from nav_msgs.msg import Odometry

SCALE = 2.0  # VO units per metre


class PlannerNodeTest(unittest.TestCase):
    def setUp(self):
        self.setpoints, self.statuses = [], []
        rospy.Subscriber("setpoint", PositionTarget, self.setpoints.append)
        rospy.Subscriber("planner/status", PlannerStatus, self.statuses.append)
        self.odom_pub = rospy.Publisher("odom", Odometry, queue_size=10)
        self.fusion_pub = rospy.Publisher("fusion/state", FusionState, queue_size=10)
        self.vo_pub = rospy.Publisher("vo/status", VoStatus, queue_size=10)
        self.map_pub = rospy.Publisher("vo/map", MapPoints, queue_size=2, latch=True)
        self.goal_pub = rospy.Publisher("goal", PoseStamped, queue_size=2)
        rospy.sleep(1.0)

    def feed(self, seconds, cov=1e-4, frame="vision", nan_point=False):
        m = MapPoints()
        m.header.frame_id = frame
        m.header.stamp = rospy.Time.now()
        k = 0
        for i in range(-10, 11):
            for j in range(-10, 11):
                p = MapPoint(id=k)
                k += 1
                p.position.x, p.position.y, p.position.z = SCALE * 0.15 * i, SCALE * 0.15 * j, 0.0
                p.covariance = [SCALE * SCALE * 1e-4 if r == c else 0.0 for r in range(3) for c in range(3)]
                m.points.append(p)
        if nan_point:
            m.points[5].position.x = float("nan")
        self.map_pub.publish(m)
        end = rospy.Time.now() + rospy.Duration(seconds)
        rate = rospy.Rate(50)
        while rospy.Time.now() < end and not rospy.is_shutdown():
            now = rospy.Time.now()
            f = FusionState(phase=FusionState.PHASE_HEALTHY, scale=SCALE)
            f.header.stamp = now
            self.fusion_pub.publish(f)
            v = VoStatus(stage=VoStatus.STAGE_TRACKING)
            v.header.stamp = now
            self.vo_pub.publish(v)
            o = Odometry()
            o.header.stamp = now
            o.header.frame_id = "world"
            o.pose.pose.position.z = 1.0
            o.pose.pose.orientation.w = 1.0
            o.pose.covariance = [cov if r == c else 0.0 for r in range(6) for c in range(6)]
            self.odom_pub.publish(o)
            rate.sleep()

    def goal(self, x, y, z):
        g = PoseStamped()
        g.header.frame_id = "world"
        g.header.stamp = rospy.Time.now()
        g.pose.position.x, g.pose.position.y, g.pose.position.z = x, y, z
        g.pose.orientation.w = 1.0
        self.goal_pub.publish(g)

    def finite(self, sp):
        vals = [sp.position.x, sp.position.y, sp.position.z, sp.velocity.x, sp.velocity.y, sp.velocity.z,
                sp.acceleration.x, sp.acceleration.y, sp.acceleration.z, sp.heading]
        return all(math.isfinite(v) for v in vals)

    def test_planner_node(self):
        self.goal(2.0, 0.0, 1.0)
        self.feed(3.0)
        self.assertGreater(len(self.setpoints), 5, "no setpoints")
        self.assertTrue(all(self.finite(s) for s in self.setpoints))
        self.assertTrue(any(s.velocity.x > 0.05 for s in self.setpoints), "not heading for the goal")
        st = self.statuses[-1]
        self.assertTrue(st.active)
        self.assertEqual(st.fallback, "none")
        self.assertGreater(st.points_used, 50)
        self.assertGreater(st.iterations, 1)
        self.assertLess(st.current_trace_cov, 1.0)
        self.assertAlmostEqual(st.goal.x, 2.0)

        rejected = st.rejected_inputs
        self.goal(2.0, 0.0, 10.0)  # outside the flight volume
        self.feed(1.0, nan_point=True)
        st = self.statuses[-1]
        self.assertAlmostEqual(st.goal.z, 1.0, msg="goal outside the volume was accepted")
        self.assertGreater(st.rejected_inputs, rejected)
        self.assertTrue(all(self.finite(s) for s in self.setpoints))

        self.feed(1.0, frame="odom")  # map in another frame
        self.assertEqual(self.statuses[-1].fallback, "empty_map")
        self.feed(1.0, cov=0.0)  # no covariance
        self.assertEqual(self.statuses[-1].fallback, "no_covariance")
        self.assertTrue(all(self.finite(s) for s in self.setpoints))


if __name__ == "__main__":
    rospy.init_node("check_planner_node")
    rostest.rosrun("monoquad", "planner_node", PlannerNodeTest, sys.argv)
