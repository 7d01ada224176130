#!/usr/bin/python3
"""Malformed messages into every onboard node (issue 15), each node in a namespace of its own
(malformed_input.test) so this script is the only publisher of its inputs. A background thread
feeds every node a plausible stream (IMU, camera, odometry, fusion state, setpoints, a map);
the test then sends each node, kind by kind, wrong encodings, empty images, absurd sizes, zero
and non-unit quaternions, covariances with NaN or negative diagonals, stamps from 1970 and from
the future, an oversized map and a CameraInfo that changes mid-run. It asserts: every node
stays alive, no output of any node carries a NaN or an infinity (motor_command above all, which
also stays in [0, 1]), and each node's status counts the rejections."""
import math
import threading
import time
import unittest

import rosnode
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from monoquad.msg import (ControllerStatus, FusionState, MapPoint, MapPoints, MotorCommand,
                          PlannerStatus, PositionTarget, VoStatus)
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image, Imu
from std_msgs.msg import Bool

NAN, INF = float("nan"), float("inf")
NODES = {"att": "/att/attitude_filter", "vo": "/vo_ns/vo", "fuser": "/fuser/position_fuser",
         "ctrl": "/ctrl/controller", "plan": "/plan/active_planner"}
W, H = 160, 120  # the camera the test starts with (it changes to W2 x H2 mid-run)
W2, H2 = 128, 96
FUTURE = 4.0e9   # [s] stamp of 2096
PAST = 1.0       # [s] stamp of 1970


def non_finite(msg, path=""):
    """Paths of the float fields of a message (recursively) that are NaN or infinite."""
    bad = []
    if isinstance(msg, float):
        return [path] if not math.isfinite(msg) else []
    if isinstance(msg, (list, tuple)):
        for i, v in enumerate(msg):
            bad += non_finite(v, "%s[%d]" % (path, i))
        return bad
    for slot in getattr(msg, "__slots__", []):
        bad += non_finite(getattr(msg, slot), path + "." + slot)
    return bad


def texture(w, h, shift):
    return bytes(((x + shift) * 7 ^ y * 13) * 37 % 256 for y in range(h) for x in range(w))


def camera_info(stamp, w, h, fx=100.0):
    c = CameraInfo()
    c.header.stamp = stamp
    c.header.frame_id = "camera"
    c.width, c.height = w, h
    c.distortion_model = "equidistant"
    c.D = [0.0, 0.0, 0.0, 0.0]
    c.K = [fx, 0, (w - 1) / 2.0, 0, fx, (h - 1) / 2.0, 0, 0, 1]
    c.P = [fx, 0, (w - 1) / 2.0, 0, 0, fx, (h - 1) / 2.0, 0, 0, 0, 1, 0]
    return c


class MalformedInputTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.bad_outputs = []       # (topic, field paths)
        self.motor_out_of_range = []
        self.imu_failsafe = False   # the controller's, ever: a bad message must not stop the motors
        self.status = {}            # node -> latest rejection count
        self.outputs = {}           # topic -> messages received
        self.last_stamp = rospy.Time(0)
        self.camera = (W, H)
        self.running = True
        self.pub = {}
        p = self.publisher
        p("att_raw", "att/imu/data_raw", Imu)
        p("att_vo_pose", "att/vo/pose", PoseWithCovarianceStamped)
        p("vo_image", "vo_ns/camera/image_raw", Image)
        p("vo_info", "vo_ns/camera/camera_info", CameraInfo)
        p("vo_imu", "vo_ns/imu/data", Imu)
        p("fuser_imu", "fuser/imu/data", Imu)
        p("fuser_vo_pose", "fuser/vo/pose", PoseWithCovarianceStamped)
        p("fuser_vo_status", "fuser/vo/status", VoStatus)
        p("ctrl_imu", "ctrl/imu/data", Imu)
        p("ctrl_odom", "ctrl/odom", Odometry)
        p("ctrl_setpoint", "ctrl/setpoint", PositionTarget)
        p("ctrl_fusion", "ctrl/fusion/state", FusionState)
        p("ctrl_button", "ctrl/button", Bool)
        p("plan_odom", "plan/odom", Odometry)
        p("plan_fusion", "plan/fusion/state", FusionState)
        p("plan_vo_status", "plan/vo/status", VoStatus)
        p("plan_map", "plan/vo/map", MapPoints)
        p("plan_goal", "plan/goal", PoseStamped)
        for topic, cls in [("att/imu/data", Imu), ("vo_ns/vo/pose", PoseWithCovarianceStamped),
                           ("vo_ns/vo/map", MapPoints), ("fuser/odom", Odometry),
                           ("ctrl/motor_command", MotorCommand), ("plan/setpoint", PositionTarget)]:
            rospy.Subscriber(topic, cls, self.on_output, callback_args=topic, queue_size=1000)
        rospy.Subscriber("vo_ns/vo/status", VoStatus, self.on_status, callback_args=("vo", "rejected_inputs"))
        rospy.Subscriber("fuser/fusion/state", FusionState, self.on_fusion_state)
        rospy.Subscriber("ctrl/controller/status", ControllerStatus, self.on_status,
                         callback_args=("ctrl", "rejected_input_count"))
        rospy.Subscriber("plan/planner/status", PlannerStatus, self.on_status, callback_args=("plan", "rejected_inputs"))
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics)
        deadline = time.time() + 20.0
        for name, pub in self.pub.items():
            while pub.get_num_connections() == 0:
                self.assertLess(time.time(), deadline, "%s has no subscriber" % pub.resolved_name)
                time.sleep(0.05)
        self.feeder = threading.Thread(target=self.feed)
        self.feeder.start()

    def tearDown(self):
        self.running = False
        self.feeder.join()

    def publisher(self, key, topic, cls):
        self.pub[key] = rospy.Publisher(topic, cls, queue_size=200)

    # --- outputs --------------------------------------------------------------------------
    def on_output(self, msg, topic):
        bad = non_finite(msg)
        with self.lock:
            self.outputs.setdefault(topic, 0)
            self.outputs[topic] += 1
            if bad:
                self.bad_outputs.append((topic, bad[:3]))
            if topic.endswith("motor_command") and not all(0.0 <= d <= 1.0 for d in msg.delta):
                self.motor_out_of_range.append(list(msg.delta))

    def on_status(self, msg, args):
        node, field = args
        with self.lock:
            self.status[node] = getattr(msg, field)
            if node == "ctrl":
                self.imu_failsafe = self.imu_failsafe or msg.imu_failsafe
        self.on_output(msg, node + "/status")

    def on_fusion_state(self, msg):
        with self.lock:
            self.status["fuser"] = msg.bad_input_count + msg.vo_rejected_count
        self.on_output(msg, "fuser/status")

    def on_diagnostics(self, msg):
        for s in msg.status:
            if "attitude_filter" in s.name:
                values = {kv.key: kv.value for kv in s.values}
                if "rejected_total" in values:
                    with self.lock:
                        self.status["att"] = int(values["rejected_total"])

    # --- the plausible stream -------------------------------------------------------------
    def stamp(self):
        """Now, strictly after every stamp sent so far (the good stream and the bad messages
        share one clock, so a bad message is rejected for what it carries, not for its order)."""
        with self.lock:
            now = rospy.Time.now()
            if now <= self.last_stamp:
                now = self.last_stamp + rospy.Duration(0, 1000)
            self.last_stamp = now
            return now

    def imu(self, stamp, raw=False):
        m = Imu()
        m.header.stamp = stamp
        m.header.frame_id = "base_link"
        m.orientation.w = 1.0
        if raw:
            m.orientation_covariance[0] = -1.0
        m.linear_acceleration.z = 9.80665
        return m

    def odom(self, stamp):
        o = Odometry()
        o.header.stamp = stamp
        o.header.frame_id = "world"
        o.child_frame_id = "base_link"
        o.pose.pose.position.z = 1.0
        o.pose.pose.orientation.w = 1.0
        o.pose.covariance = [1e-4 if r == c else 0.0 for r in range(6) for c in range(6)]
        o.twist.covariance = list(o.pose.covariance)
        return o

    def fusion(self, stamp):
        f = FusionState(phase=FusionState.PHASE_HEALTHY, scale=2.0)
        f.header.stamp = stamp
        return f

    def vo_pose(self, stamp, x=0.0):
        v = PoseWithCovarianceStamped()
        v.header.stamp = stamp
        v.header.frame_id = "vision"
        v.pose.pose.position.x = x
        v.pose.pose.position.z = 2.0
        v.pose.pose.orientation.w = 1.0
        v.pose.covariance = [1e-4 if r == c else 0.0 for r in range(6) for c in range(6)]
        return v

    def vo_status(self, stamp):
        s = VoStatus(stage=VoStatus.STAGE_TRACKING, tracking_quality=0.8, scene_depth=2.0)
        s.header.stamp = stamp
        return s

    def image(self, stamp, w, h, shift=0, encoding="mono8", data=None, step=None):
        m = Image()
        m.header.stamp = stamp
        m.header.frame_id = "camera"
        m.width, m.height, m.encoding = w, h, encoding
        m.step = w if step is None else step
        m.data = texture(w, h, shift) if data is None else data
        return m

    def feed(self):
        k = 0
        textures = {}
        while self.running and not rospy.is_shutdown():
            t = self.stamp()
            for key in ("att_raw",):
                self.pub[key].publish(self.imu(t, raw=True))
            for key in ("vo_imu", "fuser_imu", "ctrl_imu"):
                self.pub[key].publish(self.imu(t))
            if k % 4 == 0:
                self.pub["ctrl_odom"].publish(self.odom(t))
                self.pub["plan_odom"].publish(self.odom(t))
            if k % 10 == 0:
                self.pub["ctrl_fusion"].publish(self.fusion(t))
                self.pub["plan_fusion"].publish(self.fusion(t))
                sp = PositionTarget()
                sp.header.stamp = t
                sp.header.frame_id = "world"
                sp.position.z = 1.0
                self.pub["ctrl_setpoint"].publish(sp)
            if k % 20 == 10:  # 10 Hz camera, VO outputs
                w, h = self.camera
                self.pub["vo_info"].publish(camera_info(t, w, h))
                key = (w, h, (k // 20) % 16)
                if key not in textures:
                    textures[key] = texture(w, h, key[2])
                self.pub["vo_image"].publish(self.image(t, w, h, data=textures[key]))
                self.pub["fuser_vo_pose"].publish(self.vo_pose(t, 0.01 * (k // 20)))
                self.pub["fuser_vo_status"].publish(self.vo_status(t))
                self.pub["plan_vo_status"].publish(self.vo_status(t))
                self.pub["att_vo_pose"].publish(self.vo_pose(t))
            k += 1
            time.sleep(0.005)

    # --- the bad messages -----------------------------------------------------------------
    def bad_stamps(self):
        return [rospy.Time(PAST), rospy.Time(FUTURE)]

    def send_att(self):
        for gyro, accel in [((NAN, 0, 0), (0, 0, 9.8)), ((0, 0, 0), (INF, 0, 9.8)), ((1e30, 0, 0), (0, 0, 9.8))]:
            m = self.imu(self.stamp(), raw=True)
            m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = gyro
            m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = accel
            self.pub["att_raw"].publish(m)
        for q in [(0, 0, 0, 0), (NAN, 0, 0, 1)]:
            v = self.vo_pose(self.stamp())
            o = v.pose.pose.orientation
            o.x, o.y, o.z, o.w = q
            self.pub["att_vo_pose"].publish(v)
        for s in self.bad_stamps():
            self.pub["att_raw"].publish(self.imu(s, raw=True))

    def send_vo(self):
        t = self.stamp
        w, h = self.camera
        self.pub["vo_image"].publish(self.image(t(), w, h, encoding="yuv422"))          # unknown encoding
        self.pub["vo_image"].publish(self.image(t(), w, h, encoding="mono16"))          # wrong depth
        self.pub["vo_image"].publish(self.image(t(), 0, 0, data=b""))                   # empty
        self.pub["vo_image"].publish(self.image(t(), 100000, 100000, data=b"\0" * 64))  # absurd size
        self.pub["vo_image"].publish(self.image(t(), w, h, data=b"\0" * 10))             # data short of its size
        self.pub["vo_image"].publish(self.image(t(), w, h, step=1))                      # step below a row
        self.pub["vo_image"].publish(self.image(t(), w + 8, h))                          # not the camera's size
        for s in self.bad_stamps():
            self.pub["vo_image"].publish(self.image(s, w, h))
        bad_info = camera_info(t(), w, h, fx=NAN)
        self.pub["vo_info"].publish(bad_info)
        zero_info = camera_info(t(), w, h, fx=0.0)
        self.pub["vo_info"].publish(zero_info)
        for q in [(0, 0, 0, 0), (0, 0, 0, 5)]:
            m = self.imu(t())
            m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = q
            self.pub["vo_imu"].publish(m)

    def send_fuser(self):
        t = self.stamp
        for q in [(0, 0, 0, 0), (0, 0, 0, 2)]:
            v = self.vo_pose(t())
            o = v.pose.pose.orientation
            o.x, o.y, o.z, o.w = q
            self.pub["fuser_vo_pose"].publish(v)
            m = self.imu(t())
            m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = q
            self.pub["fuser_imu"].publish(m)
        v = self.vo_pose(t())
        v.pose.covariance[0] = NAN
        self.pub["fuser_vo_pose"].publish(v)
        v = self.vo_pose(t())
        v.pose.covariance[7] = -1.0
        self.pub["fuser_vo_pose"].publish(v)
        v = self.vo_pose(t())
        v.pose.pose.position.x = INF
        self.pub["fuser_vo_pose"].publish(v)
        s = self.vo_status(t())
        s.stage = 42
        self.pub["fuser_vo_status"].publish(s)
        for s in self.bad_stamps():
            self.pub["fuser_vo_pose"].publish(self.vo_pose(s))
            self.pub["fuser_imu"].publish(self.imu(s))

    def send_ctrl(self):
        t = self.stamp
        o = self.odom(t())
        o.pose.pose.position.x = NAN
        self.pub["ctrl_odom"].publish(o)
        o = self.odom(t())
        o.pose.pose.orientation.w = 0.0
        self.pub["ctrl_odom"].publish(o)
        o = self.odom(t())
        o.pose.covariance[0] = NAN
        o.pose.covariance[7] = -1.0
        self.pub["ctrl_odom"].publish(o)
        for value in (NAN, INF, 1e12):
            sp = PositionTarget()
            sp.header.stamp = t()
            sp.header.frame_id = "world"
            sp.position.x, sp.position.z = value, 1.0
            sp.velocity.y = value
            sp.heading = value
            self.pub["ctrl_setpoint"].publish(sp)
        m = self.imu(t())
        m.orientation.w = 0.0
        self.pub["ctrl_imu"].publish(m)
        m = self.imu(t())
        m.angular_velocity.x = NAN
        self.pub["ctrl_imu"].publish(m)
        f = self.fusion(t())
        f.scale = NAN
        f.phase = 9
        self.pub["ctrl_fusion"].publish(f)
        for s in self.bad_stamps():
            self.pub["ctrl_odom"].publish(self.odom(s))
            self.pub["ctrl_imu"].publish(self.imu(s))

    def send_plan(self):
        t = self.stamp
        m = MapPoints()
        m.header.stamp = t()
        m.header.frame_id = "vision"
        for i in range(50000):  # oversized: far more points than a map holds (max_keyframes)
            p = MapPoint(id=i)
            p.position.x, p.position.y = 0.001 * i, 0.0
            p.covariance = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4]
            m.points.append(p)
        m.points[1].position.y = NAN
        m.points[2].covariance = [NAN] * 9
        m.points[3].covariance = [-1.0, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4]
        self.pub["plan_map"].publish(m)
        m2 = MapPoints()
        m2.header.stamp = t()
        m2.header.frame_id = "elsewhere"
        self.pub["plan_map"].publish(m2)
        for goal in [(NAN, 0, 1), (1e9, 0, 1)]:
            g = PoseStamped()
            g.header.stamp = t()
            g.header.frame_id = "world"
            g.pose.position.x, g.pose.position.y, g.pose.position.z = goal
            g.pose.orientation.w = 1.0
            self.pub["plan_goal"].publish(g)
        o = self.odom(t())
        o.pose.pose.orientation.w = 0.0
        self.pub["plan_odom"].publish(o)
        for s in self.bad_stamps():
            self.pub["plan_odom"].publish(self.odom(s))

    # --- the test -------------------------------------------------------------------------
    def counts(self):
        with self.lock:
            return dict(self.status)

    def wait_count_above(self, node, before, seconds=5.0):
        deadline = time.time() + seconds
        while time.time() < deadline:
            if self.counts().get(node, -1) > before:
                return True
            time.sleep(0.1)
        return False

    def test_malformed_input(self):
        time.sleep(3.0)  # the stream runs: statuses and outputs flow
        self.pub["ctrl_button"].publish(Bool(data=True))  # armed: motor_command is live
        time.sleep(0.3)
        self.pub["ctrl_button"].publish(Bool(data=False))
        time.sleep(1.5)
        start = self.counts()
        for node in NODES:
            self.assertIn(node, start, "no status with a rejection count from %s" % NODES[node])
        with self.lock:
            outputs_before = dict(self.outputs)
        for node, send in [("att", self.send_att), ("vo", self.send_vo), ("fuser", self.send_fuser),
                           ("ctrl", self.send_ctrl), ("plan", self.send_plan)]:
            before = self.counts()[node]
            for _ in range(3):
                send()
                time.sleep(0.2)
            self.assertTrue(self.wait_count_above(node, before), "%s did not count its rejections" % NODES[node])
        # A CameraInfo that changes mid-run: the VO goes on with the new camera; an image of the
        # old size after it is rejected and counted.
        self.camera = (W2, H2)
        time.sleep(1.0)
        before = self.counts()["vo"]
        self.pub["vo_image"].publish(self.image(self.stamp(), W, H))
        self.assertTrue(self.wait_count_above("vo", before), "vo did not count an image of the old camera's size")
        time.sleep(1.5)  # outputs after the last bad input
        with self.lock:
            outputs = dict(self.outputs)
            bad, out_of_range = list(self.bad_outputs), list(self.motor_out_of_range)
        rospy.loginfo("malformed_input: rejection counts before %s after %s", start, self.counts())
        rospy.loginfo("malformed_input: outputs %s", outputs)
        self.assertEqual(bad, [], "non-finite outputs")
        self.assertEqual(out_of_range, [], "motor_command outside [0, 1]")
        # Isolated bad IMU messages (NaN, a zero quaternion, a stamp of 1970 or 2096) are bridged:
        # the failsafe is for a stream that stays bad or silent (gtest ImuFailsafe.*).
        self.assertFalse(self.imu_failsafe, "the controller's IMU failsafe fired on isolated bad messages")
        # The planner's setpoints need a goal it accepts and a healthy estimate, which this feed
        # does not give it: its status stream shows that it goes on.
        for topic in ("att/imu/data", "fuser/odom", "ctrl/motor_command", "plan/status"):
            self.assertGreater(outputs.get(topic, 0), outputs_before.get(topic, 0), "%s stopped" % topic)
        for node, name in NODES.items():
            self.assertTrue(rosnode.rosnode_ping(name, max_count=1), "%s died" % name)


if __name__ == "__main__":
    rospy.init_node("malformed_input_test")
    rostest.rosrun("monoquad", "malformed_input", MalformedInputTest)
