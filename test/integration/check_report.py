#!/usr/bin/python3
"""rostest node: waits until a monitor's latched YAML report (default flight/report, relative: a test in a namespace reads its own) says the
scenario is complete, then checks each figure against its bound. It publishes sim/report_done
once it has the complete report, so that quad_sim does not end the launch before.

~bounds: {figure: {max: x} | {min: x} | {equals: x}}, figure may be a dotted path
          ("pushes.0.recovery_s"); a missing or null figure fails.
~timeout: wall seconds to wait for completion."""
import sys
import time
import unittest

import rospy
import rostest
import yaml
from std_msgs.msg import Header, String


def lookup(report, path):
    node = report
    for part in path.split("."):
        if isinstance(node, list):
            node = node[int(part)] if int(part) < len(node) else None
        elif isinstance(node, dict):
            node = node.get(part)
        else:
            return None
    return node


class CheckReport(unittest.TestCase):
    def test_report_within_bounds(self):
        topic = rospy.get_param("~topic", "flight/report")
        bounds = rospy.get_param("~bounds", {})
        timeout = rospy.get_param("~timeout", 300.0)
        reports = []
        done = rospy.Publisher("sim/report_done", Header, queue_size=1, latch=True)
        rospy.Subscriber(topic, String, lambda m: reports.append(yaml.safe_load(m.data)))

        start = time.time()
        while time.time() - start < timeout and not rospy.is_shutdown():
            if reports and reports[-1].get("complete"):
                break
            time.sleep(0.2)
        done.publish(Header(frame_id=rospy.get_name()))
        self.assertTrue(reports, f"no report on {topic}")
        report = reports[-1]
        print(yaml.safe_dump(report, sort_keys=False))
        self.assertTrue(report.get("complete"), f"scenario did not complete in {timeout} s: {report}")
        failures = []
        for name, bound in bounds.items():
            value = lookup(report, name)
            if value is None:
                failures.append(f"{name}: missing")
                continue
            if "max" in bound and not value <= bound["max"]:
                failures.append(f"{name} = {value} > {bound['max']}")
            if "min" in bound and not value >= bound["min"]:
                failures.append(f"{name} = {value} < {bound['min']}")
            if "equals" in bound and value != bound["equals"]:
                failures.append(f"{name} = {value} != {bound['equals']}")
        self.assertFalse(failures, "; ".join(failures))


if __name__ == "__main__":
    rospy.init_node("check_report")
    rostest.rosrun("monoquad", "check_report", CheckReport, sys.argv)
