#!/usr/bin/python3
"""rostest node for the close-to-ground take-off and landing on flow and range (issue 17,
docs/flow.md, scenario low_takeoff): waits for the flight monitor's complete report, then checks

- the VO was unavailable whenever the vehicle was below ~min_height (the scenario's camera
  blackouts cover every ground-truth sample under that height);
- the launch happened before the VO's first map (the controller held position in the first
  blackout) and the vehicle climbed above ~min_climb;
- the estimate's drift in each blackout while flying (the flow-and-range-only phases, up to the
  first sample not flying): the largest change of (estimate - truth) from the phase's first
  sample, in one origin frame, at most ~max_drift;
- no crash, no open-loop period above ~ground_height (on the floor the flow camera sees no
  texture any more and the range is out of its span: the estimate may be lost there), DISARMED on
  the floor at the end.

It publishes sim/report_done once it has the report (quad_sim waits for it)."""
import bisect
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import yaml
from monoquad.msg import ControllerStatus, FusionState
from nav_msgs.msg import Odometry
from std_msgs.msg import Header, String

FLYING = (ControllerStatus.STATE_LAUNCH, ControllerStatus.STATE_POSITION_HOLD, ControllerStatus.STATE_TRACKING)


def position(msg):
    p = msg.pose.pose.position
    return np.array([p.x, p.y, p.z])


class CheckLowTakeoff(unittest.TestCase):
    def test_low_takeoff_and_landing(self):
        timeout = rospy.get_param("~timeout", 300.0)
        min_height = rospy.get_param("~min_height", 0.5)
        min_climb = rospy.get_param("~min_climb", 0.9)
        max_drift = rospy.get_param("~max_drift", 0.10)
        ground_height = rospy.get_param("~ground_height", 0.08)
        with open(rospy.get_param("~scenario_file")) as f:
            blackouts = [(b["start"], b["start"] + b["duration"]) for b in yaml.safe_load(f).get("camera_blackouts", [])]
        truth, est, resets, states, reports = {}, {}, {}, [], []
        rospy.Subscriber("ground_truth/odom", Odometry, lambda m: truth.__setitem__(m.header.stamp.to_nsec(), position(m)),
                         queue_size=None)
        rospy.Subscriber("odom", Odometry, lambda m: est.__setitem__(m.header.stamp.to_nsec(), position(m)), queue_size=None)
        rospy.Subscriber("fusion/state", FusionState,
                         lambda m: resets.__setitem__(m.header.stamp.to_nsec(), (m.origin_reset_count, m.phase)),
                         queue_size=None)
        rospy.Subscriber("controller/status", ControllerStatus,
                         lambda m: states.append((m.header.stamp.to_sec(), m.state)), queue_size=None)
        rospy.Subscriber("flight/report", String, lambda m: reports.append(yaml.safe_load(m.data)))
        done = rospy.Publisher("sim/report_done", Header, queue_size=1, latch=True)
        start = time.time()
        while time.time() - start < timeout and not rospy.is_shutdown():
            if reports and reports[-1].get("complete"):
                break
            time.sleep(0.2)
        time.sleep(1.0)  # the last samples in flight
        done.publish(Header(frame_id=rospy.get_name()))
        self.assertTrue(reports and reports[-1].get("complete"), "no complete flight report")
        report = reports[-1]
        rospy.loginfo("flight report:\n" + yaml.safe_dump(report, sort_keys=False))

        def blacked_out(t):
            return any(a <= t < b for a, b in blackouts)

        state_t = [s[0] for s in states]

        def state_at(t):
            i = bisect.bisect_right(state_t, t) - 1
            return states[i][1] if i >= 0 else None

        # The VO had no image whenever the vehicle was low.
        low_seen = [s * 1e-9 for s, p in truth.items() if p[2] < min_height and not blacked_out(s * 1e-9)]
        self.assertFalse(low_seen, f"below {min_height} m with the camera on at {low_seen[:5]} s")
        self.assertGreater(max(p[2] for p in truth.values()), min_climb, "did not climb")
        first_flying = next((t for t, s in states if s in FLYING), None)
        self.assertIsNotNone(first_flying, "never launched")
        self.assertTrue(blacked_out(first_flying), f"launched at {first_flying} s, not in the first blackout")

        results = []
        for a, b in blackouts:
            # From the first flying sample to the first that is not (the end of the landing: on the
            # floor the estimate may be lost and restart, see ~ground_height).
            samples = []
            for stamp in sorted(s for s in est if a * 1e9 <= s < b * 1e9):
                t = stamp * 1e-9
                if stamp not in truth or stamp not in resets:
                    continue
                if state_at(t) not in FLYING:
                    if samples:
                        break
                    continue
                samples.append((t, resets[stamp][0], est[stamp] - truth[stamp], truth[stamp][2]))
            if not samples:
                continue
            origins = {o for _, o, _, _ in samples}
            ref = samples[0][2]
            drift = max(np.linalg.norm(d - ref) for _, _, d, _ in samples)
            results.append({"blackout": [a, b], "flying": [samples[0][0], samples[-1][0]], "drift_m": float(drift),
                            "lowest_m": float(min(z for _, _, _, z in samples)),
                            "origins": sorted(origins)})
        rospy.loginfo("flow-and-range phases: " + yaml.safe_dump(results, sort_keys=False))
        self.assertEqual(len(results), 2, f"expected a low phase at take-off and one at landing: {results}")
        for r in results:
            self.assertEqual(len(r["origins"]), 1, f"origin reset inside a flow-only phase: {r}")
            self.assertLessEqual(r["drift_m"], max_drift, f"drift in a flow-only phase: {r}")
        self.assertEqual(report.get("crashes"), 0, "crashed")
        airborne_open_loop = [s * 1e-9 for s, p in truth.items()
                              if p[2] > ground_height and state_at(s * 1e-9) == ControllerStatus.STATE_OPEN_LOOP_HOVER]
        self.assertFalse(airborne_open_loop, f"open loop above {ground_height} m at {airborne_open_loop[:5]} s")
        self.assertEqual(states[-1][1], ControllerStatus.STATE_DISARMED, "not disarmed at the end")
        final = truth[max(truth)]
        self.assertLess(final[2], 0.05, f"not on the floor at the end: {final}")


if __name__ == "__main__":
    rospy.init_node("check_flow_low_takeoff")
    rostest.rosrun("monoquad", "check_flow_low_takeoff", CheckLowTakeoff, sys.argv)
