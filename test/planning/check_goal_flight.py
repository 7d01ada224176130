#!/usr/bin/python3
"""A planner flight toward a goal (issue 12, docs/planning.md), in sim_flight: counts the VO's
losses of track after release (vo/status leaving TRACKING after it first tracked) and measures
the arrival at the mission's last goal: the goal is the last /goal (active) or the mission's
last /setpoint (passive); the traverse starts when it first moves sideways (> 2 cm); arrival is
the first /odom within ~goal_tolerance of it. Path: ground truth from the traverse start to the
arrival, against the straight line between those two true positions. Time: traverse start to
arrival, against the rest-to-rest straight-line time d / v_max + v_max / a_max (~v_max, ~a_max:
the planner's limits). Prints one YAML line; the ~max_* parameters (< 0: off) make it a test."""
import math
import sys
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from monoquad.msg import PlannerStatus, PositionTarget, VoStatus
from nav_msgs.msg import Odometry

SIDEWAYS = 0.02  # [m] the goal moved off its first position in x, y: the traverse starts


def xyz(p):
    return (p.x, p.y, p.z)


class GoalFlight(unittest.TestCase):
    def test_goal_flight(self):
        duration = rospy.get_param("~duration", 46.0)
        start = rospy.get_param("~start", 14.0)  # [s] released and holding
        active = rospy.get_param("~active", True)
        tol = rospy.get_param("~goal_tolerance", 0.15)
        v_max = rospy.get_param("~v_max", 0.5)
        a_max = rospy.get_param("~a_max", 1.0)
        s = {"tracked": False, "losses": 0, "stage": None, "goal": None, "goal0": None, "t_move": None,
             "odom": [], "truth": [], "status": None, "rows": []}

        def on_vo(m):
            if m.stage == VoStatus.STAGE_TRACKING:
                s["tracked"] = True
            elif s["tracked"] and s["stage"] == VoStatus.STAGE_TRACKING and m.header.stamp.to_sec() > start:
                s["losses"] += 1
            s["stage"] = m.stage

        def on_goal(p, t):
            if t < start:
                return
            if s["goal0"] is None:
                s["goal0"] = p
            if s["t_move"] is None and math.dist(p[:2], s["goal0"][:2]) > SIDEWAYS:
                s["t_move"] = t
            s["goal"] = p

        rospy.Subscriber("vo/status", VoStatus, on_vo)
        if active:
            rospy.Subscriber("goal", PoseStamped, lambda m: on_goal(xyz(m.pose.position), m.header.stamp.to_sec()))
        else:
            rospy.Subscriber("setpoint", PositionTarget, lambda m: on_goal(xyz(m.position), m.header.stamp.to_sec()))
        def on_odom(m):
            t, p = m.header.stamp.to_sec(), xyz(m.pose.pose.position)
            s["odom"].append((t, p))
            st = s["status"] or PlannerStatus(fallback="no_planner", view_share=-1.0)  # passive: no planner
            if s["truth"] and (not s["rows"] or t - s["rows"][-1][0] >= 0.1):
                s["rows"].append((t,) + p + s["truth"][-1][1] + xyz(st.chosen_point) + xyz(st.goal) +
                                 (st.predicted_trace_cov, st.current_trace_cov, s["stage"], st.fallback, st.view_share) +
                                 xyz(st.route_target) + (st.route_length,))

        rospy.Subscriber("odom", Odometry, on_odom)
        rospy.Subscriber("planner/status", PlannerStatus, lambda m: s.__setitem__("status", m))
        rospy.Subscriber("ground_truth/odom", Odometry,
                         lambda m: s["truth"].append((m.header.stamp.to_sec(), xyz(m.pose.pose.position))))
        t_wall = time.time()
        while not rospy.is_shutdown() and time.time() - t_wall < rospy.get_param("~timeout", 900.0):
            if rospy.Time.now().to_sec() >= duration:
                break
            time.sleep(0.5)

        goal, t0 = s["goal"], s["t_move"]
        t_arrive = None
        if goal is not None and t0 is not None:
            t_arrive = next((t for t, p in s["odom"] if t >= t0 and math.dist(p, goal) < tol), None)
        path = straight = time_ratio = path_ratio = None
        final_error = None
        if t_arrive is not None:
            track = [p for t, p in s["truth"] if t0 <= t <= t_arrive]
            if len(track) >= 2:
                path = sum(math.dist(a, b) for a, b in zip(track, track[1:]))
                straight = math.dist(track[0], track[-1])
                path_ratio = path / straight if straight > 0 else None
            t_straight = None
            if straight:
                t_straight = straight / v_max + v_max / a_max
                time_ratio = (t_arrive - t0) / t_straight
            tail = [p for t, p in s["odom"] if t >= s["odom"][-1][0] - 3.0]
            final_error = max(math.dist(p, goal) for p in tail)
        fmt = lambda v: "null" if v is None else "%.3f" % v
        line = ("goal_flight: {losses: %d, reached: %s, path_m: %s, straight_m: %s, path_ratio: %s, "
                "time_s: %s, time_ratio: %s, final_error_m: %s}"
                % (s["losses"], t_arrive is not None, fmt(path), fmt(straight), fmt(path_ratio),
                   fmt(None if t_arrive is None else t_arrive - t0), fmt(time_ratio), fmt(final_error)))
        print(line)
        rospy.loginfo(line)
        dump = rospy.get_param("~dump", "")
        if dump:  # t, odom xyz, true xyz, planned point xyz, goal xyz, predicted / current Tr, VO stage, fallback, view share, route target xyz, route length
            with open(dump, "w") as f:
                f.writelines(" ".join(str(v) for v in r) + "\n" for r in s["rows"])
        max_losses = rospy.get_param("~max_losses", -1)
        if max_losses >= 0:
            self.assertLessEqual(s["losses"], max_losses)
        max_path_ratio = rospy.get_param("~max_path_ratio", -1.0)
        if max_path_ratio >= 0:
            self.assertIsNotNone(t_arrive, "goal not reached")
            self.assertLessEqual(path_ratio, max_path_ratio)
        max_time_ratio = rospy.get_param("~max_time_ratio", -1.0)
        if max_time_ratio >= 0:
            self.assertIsNotNone(t_arrive, "goal not reached")
            self.assertLessEqual(time_ratio, max_time_ratio)
        max_final_error = rospy.get_param("~max_final_error", -1.0)
        if max_final_error >= 0:
            self.assertIsNotNone(final_error, "goal not reached")
            self.assertLessEqual(final_error, max_final_error)


if __name__ == "__main__":
    rospy.init_node("check_goal_flight")
    rostest.rosrun("monoquad", "goal_flight", GoalFlight, sys.argv)
