#!/usr/bin/python3
"""Watcher of one fault-matrix run (scripts/fault_matrix.py, docs/reliability.md): counts the
messages of every output topic of the stack and the non-finite numbers in them (every float
field, recursively), and checks that no node died or was restarted during the run (a node that
is gone, or registered again under another URI, as a respawn would be, counts as a crash).

Ends when flight/report says the scenario is complete: writes its findings (YAML) to
~result_path and then publishes sim/report_done, so that quad_sim keeps the launch up until
then. Topic names are relative (a launch may use a namespace)."""
import math
import threading
import time
import xmlrpc.client

import rosgraph
import rospy
import yaml
from geometry_msgs.msg import PoseWithCovarianceStamped
from monoquad.msg import ControllerStatus, FusionState, MotorCommand, PositionTarget, VoStatus
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from std_msgs.msg import Header, String

OUTPUTS = {  # topic -> type: what the stack publishes (the simulator's own topics are inputs)
    "motor_command": MotorCommand,
    "imu/data": Imu,
    "odom": Odometry,
    "fusion/state": FusionState,
    "vo/pose": PoseWithCovarianceStamped,
    "vo/status": VoStatus,
    "setpoint": PositionTarget,
    "controller/status": ControllerStatus,
}
WAIT_CLOCK = 120.0  # [s wall] for the simulation to start


def non_finite(msg):
    """Paths of the float fields of a message that are NaN or infinite."""
    out = []

    def walk(value, path):
        if isinstance(value, float):
            if not math.isfinite(value):
                out.append(path)
        elif isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                if isinstance(v, float):
                    if not math.isfinite(v):
                        out.append(f"{path}[{i}]")
                elif hasattr(v, "__slots__"):
                    walk(v, f"{path}[{i}]")
        elif hasattr(value, "__slots__"):
            for name in value.__slots__:
                walk(getattr(value, name), f"{path}.{name}" if path else name)

    walk(msg, "")
    return out


class FaultCheck:
    def __init__(self):
        self.result_path = rospy.get_param("~result_path", "")
        self.timeout = rospy.get_param("~timeout", 900.0)
        self.lock = threading.Lock()
        self.counts = {t: 0 for t in OUTPUTS}
        self.nan = {}  # topic -> {count, first: (stamp, fields)}
        self.done_pub = rospy.Publisher("sim/report_done", Header, queue_size=1, latch=True)
        self.report = None
        for topic, kind in OUTPUTS.items():
            rospy.Subscriber(topic, kind, self.on_message, callback_args=topic, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("flight/report", String, self.on_report, queue_size=1)

    def on_message(self, msg, topic):
        bad = non_finite(msg)
        with self.lock:
            self.counts[topic] += 1
            if bad:
                entry = self.nan.setdefault(topic, {"count": 0, "first_stamp": None, "first_fields": None})
                entry["count"] += 1
                if entry["first_fields"] is None:
                    entry["first_stamp"] = msg.header.stamp.to_sec() if hasattr(msg, "header") else None
                    entry["first_fields"] = bad[:5]

    def on_report(self, msg):
        report = yaml.safe_load(msg.data)
        if report.get("complete"):
            self.report = report

    @staticmethod
    def nodes():
        """{node name: URI} of every node registered with the master."""
        master = rosgraph.Master(rospy.get_name())
        names = set()
        for _, nodes in sum(master.getSystemState(), []):
            names.update(nodes)
        out = {}
        for name in names:
            try:
                out[name] = master.lookupNode(name)
            except (rosgraph.MasterError, xmlrpc.client.Fault):
                out[name] = None
        return out

    def run(self):
        start = time.time()
        while rospy.get_rostime().is_zero() and time.time() - start < WAIT_CLOCK and not rospy.is_shutdown():
            time.sleep(0.05)
        rospy.sleep(0.5)  # sim time: every node is up and connected by now
        before = self.nodes()
        while self.report is None and time.time() - start < self.timeout and not rospy.is_shutdown():
            time.sleep(0.2)
        after = self.nodes()
        died = sorted(n for n in before if n not in after or after[n] is None)
        restarted = sorted(n for n in before if n in after and after[n] is not None and after[n] != before[n])
        with self.lock:
            result = {"complete": self.report is not None, "nodes": sorted(before), "died": died,
                      "restarted": restarted, "messages": dict(self.counts), "non_finite": dict(self.nan)}
        if self.result_path:
            with open(self.result_path, "w") as f:
                yaml.safe_dump(result, f, sort_keys=False)
        self.done_pub.publish(Header(frame_id=rospy.get_name()))
        time.sleep(0.5)  # wall: the clock stops with the simulation


if __name__ == "__main__":
    rospy.init_node("fault_check")
    FaultCheck().run()
