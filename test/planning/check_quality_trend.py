#!/usr/bin/python3
"""Quality trends of thesis 6.5 on the simulator: planner/status current_trace_cov (the predicted
Tr(P*) at the current pose, from the VO emulator's map) against the true pose. Mode "edge": rank
correlation with the distance past carpet A's edge (signed, Chebyshev, 1.5 m half side) >= min_rho;
mode "height": with height >= min_rho. Every value must be finite."""
import math
import sys
import time
import unittest

import rospy
import rostest
from monoquad.msg import PlannerStatus
from nav_msgs.msg import Odometry


def ranks(v):
    order = sorted(range(len(v)), key=lambda i: v[i])
    r = [0.0] * len(v)
    i = 0
    while i < len(order):  # average ranks of ties (the prior's trace repeats)
        j = i
        while j + 1 < len(order) and v[order[j + 1]] == v[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = 0.5 * (i + j)
        i = j + 1
    return r


def spearman(a, b):
    ra, rb = ranks(a), ranks(b)
    ma, mb = sum(ra) / len(ra), sum(rb) / len(rb)
    cov = sum((x - ma) * (y - mb) for x, y in zip(ra, rb))
    va = math.sqrt(sum((x - ma) ** 2 for x in ra))
    vb = math.sqrt(sum((y - mb) ** 2 for y in rb))
    return cov / (va * vb) if va > 0 and vb > 0 else 0.0


class QualityTrend(unittest.TestCase):
    def test_trend(self):
        mode = rospy.get_param("~mode")
        min_rho = rospy.get_param("~min_rho", 0.8)
        duration = rospy.get_param("~duration", 40.0)
        start = rospy.get_param("~start", 8.0)  # [s] sim time: VO and fuser initialised
        truth = {}
        pairs = []

        def on_truth(m):
            truth["p"] = m.pose.pose.position

        def on_status(m):
            if "p" not in truth or m.header.stamp.to_sec() < start:
                return
            p = truth["p"]
            x = max(abs(p.x), abs(p.y)) - 1.5 if mode == "edge" else p.z
            pairs.append((x, m.current_trace_cov, p.x, p.y, p.z))

        rospy.Subscriber("ground_truth/odom", Odometry, on_truth)
        rospy.Subscriber("planner/status", PlannerStatus, on_status)
        timeout = rospy.get_param("~timeout", 600.0)
        t_wall = time.time()
        while not rospy.is_shutdown() and time.time() - t_wall < timeout:
            if rospy.Time.now().to_sec() >= duration:
                break
            time.sleep(0.5)
        self.assertGreater(len(pairs), 50, "too few planner/status samples")
        self.assertTrue(all(math.isfinite(s[1]) for s in pairs), "non-finite Tr(P*)")
        dump = rospy.get_param("~dump", "")
        if dump:
            with open(dump, "w") as f:
                f.writelines("%.4f %.6g %.4f %.4f %.4f\n" % s for s in pairs)
        rho = spearman([s[0] for s in pairs], [s[1] for s in pairs])
        rospy.loginfo("quality trend %s: Spearman rho %.3f over %d samples", mode, rho, len(pairs))
        print("quality trend %s: Spearman rho %.3f over %d samples" % (mode, rho, len(pairs)))
        self.assertGreaterEqual(rho, min_rho)


if __name__ == "__main__":
    rospy.init_node("check_quality_trend")
    rostest.rosrun("monoquad", "quality_trend", QualityTrend, sys.argv)
