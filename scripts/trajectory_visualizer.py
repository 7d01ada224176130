#!/usr/bin/python3
"""Turns odometry streams into what rviz shows for a flight: the true and estimated
trajectories (nav_msgs/Path), the setpoint trail, and the estimate's 3-sigma position
ellipsoid. Used by playback.launch and sim_flight.launch gui:=true.

The estimate lives in `world`, whose origin is where the VO initialised; the truth is drawn in
that frame too, moved by the heading and position offset at the first /odom (the estimator's
later error then shows as the gap between the two paths).

The VO map (/vo/points, unscaled, frame `vision`) cannot be placed by TF: `world` and `vision`
differ by a scale. It is republished metric in `world` as /viz/map_points: p_E = mu R_EV pbar_V
(thesis 4.26 and pbar = lambda p, mu = 1 / FusionState.scale), with R_EV = R_ES R_VS^T from the
orientations of /odom and /vo/pose at the same stamp."""
import math

import numpy as np
import rospy
from geometry_msgs.msg import Point, PoseStamped, PoseWithCovarianceStamped
from monoquad.msg import FusionState, PositionTarget
from nav_msgs.msg import Odometry, Path
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointCloud2
from visualization_msgs.msg import Marker

from monoquad_eval import quat_to_matrix


def remember(cache, stamp_ns, value, limit=2000):
    """Stores value under its stamp, dropping the older half once `limit` are kept."""
    cache[stamp_ns] = value
    if len(cache) > limit:
        for k in sorted(cache)[:limit // 2]:
            del cache[k]


class PathTrail:
    def __init__(self, topic, frame, min_step=0.01, max_len=20000):
        self.pub = rospy.Publisher(topic, Path, queue_size=1)
        self.path = Path()
        self.path.header.frame_id = frame
        self.min_step = min_step
        self.max_len = max_len

    def add(self, stamp, position, orientation=None):
        p = np.array([position.x, position.y, position.z])
        if self.path.poses:
            q = self.path.poses[-1].pose.position
            if np.linalg.norm(p - np.array([q.x, q.y, q.z])) < self.min_step:
                return
        ps = PoseStamped()
        ps.header.stamp = stamp
        ps.header.frame_id = self.path.header.frame_id
        ps.pose.position = position
        if orientation is not None:
            ps.pose.orientation = orientation
        else:
            ps.pose.orientation.w = 1.0
        self.path.poses.append(ps)
        del self.path.poses[:-self.max_len]
        self.path.header.stamp = stamp
        self.pub.publish(self.path)


class TruthInWorld:
    """Ground truth moved into the estimator's `world` at the first /odom."""

    def __init__(self, trail):
        self.trail = trail
        self.recent = {}  # stamp [ns] -> truth pose, to pair with /odom
        self.offset = None  # (yaw, R, t): p_world = R p_truth + t

    @staticmethod
    def yaw(q):
        return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))

    def on_truth(self, msg):
        remember(self.recent, msg.header.stamp.to_nsec(), msg.pose.pose)
        if self.offset is None:
            return
        _, R, t = self.offset
        p = msg.pose.pose.position
        q = R @ np.array([p.x, p.y, p.z]) + t
        self.trail.add(msg.header.stamp, Point(*q))

    def on_odom(self, msg):
        truth = self.recent.get(msg.header.stamp.to_nsec())
        if self.offset is not None or truth is None:
            return
        yaw = self.yaw(msg.pose.pose.orientation) - self.yaw(truth.orientation)
        R = np.array([[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
        e, p = msg.pose.pose.position, truth.position
        self.offset = (yaw, R, np.array([e.x, e.y, e.z]) - R @ np.array([p.x, p.y, p.z]))


class MapInWorld:
    """vo/points (vision, VO units) -> viz/map_points (world, metres) while the fuser runs."""
    USABLE = (FusionState.PHASE_INITIALISING, FusionState.PHASE_HEALTHY)

    def __init__(self, world_frame):
        self.world_frame = world_frame
        self.pub = rospy.Publisher("viz/map_points", PointCloud2, queue_size=1, latch=True)
        self.odom_R = {}     # stamp [ns] -> R_ES
        self.R_EV = None
        self.mu = None       # 1 / lambda [m per VO unit]

    def on_odom(self, msg):
        remember(self.odom_R, msg.header.stamp.to_nsec(), quat_to_matrix(msg.pose.pose.orientation))

    def on_vo_pose(self, msg):
        R_ES = self.odom_R.get(msg.header.stamp.to_nsec())
        if R_ES is not None:
            self.R_EV = R_ES @ quat_to_matrix(msg.pose.pose.orientation).T

    def on_fusion(self, msg):
        self.mu = 1.0 / msg.scale if msg.phase in self.USABLE and msg.scale > 0 else None

    def on_points(self, msg):
        if self.R_EV is None or self.mu is None:
            return
        pts = np.array(list(point_cloud2.read_points(msg, field_names=("x", "y", "z"), skip_nans=True)))
        if pts.size == 0:
            return
        header = msg.header
        header.frame_id = self.world_frame
        self.pub.publish(point_cloud2.create_cloud_xyz32(header, (self.mu * pts @ self.R_EV.T).tolist()))


def on_odom(msg, args):
    trail, ellipsoid, truth = args
    trail.add(msg.header.stamp, msg.pose.pose.position, msg.pose.pose.orientation)
    truth.on_odom(msg)
    cov = np.array(msg.pose.covariance).reshape(6, 6)[:3, :3]
    if not np.all(np.isfinite(cov)):
        return
    w, v = np.linalg.eigh(0.5 * (cov + cov.T))
    if np.linalg.det(v) < 0:
        v[:, 0] = -v[:, 0]
    m = Marker()
    m.header = msg.header
    m.ns, m.id, m.type, m.action = "uncertainty", 0, Marker.SPHERE, Marker.ADD
    m.pose.position = msg.pose.pose.position
    # rotation matrix -> quaternion (Shepperd) for the ellipsoid axes
    tr = np.trace(v)
    qw = np.sqrt(max(0.0, 1.0 + tr)) / 2.0
    qx = np.copysign(np.sqrt(max(0.0, 1 + v[0, 0] - v[1, 1] - v[2, 2])) / 2, v[2, 1] - v[1, 2])
    qy = np.copysign(np.sqrt(max(0.0, 1 - v[0, 0] + v[1, 1] - v[2, 2])) / 2, v[0, 2] - v[2, 0])
    qz = np.copysign(np.sqrt(max(0.0, 1 - v[0, 0] - v[1, 1] + v[2, 2])) / 2, v[1, 0] - v[0, 1])
    m.pose.orientation.w, m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z = qw, qx, qy, qz
    sigma3 = 6.0 * np.sqrt(np.maximum(w, 0.0)) + 0.005  # diameter of the 3-sigma ellipsoid
    m.scale.x, m.scale.y, m.scale.z = sigma3
    m.color.r, m.color.g, m.color.b, m.color.a = 1.0, 0.6, 0.0, 0.4
    ellipsoid.publish(m)


if __name__ == "__main__":
    rospy.init_node("trajectory_visualizer")
    world = rospy.get_param("~frames/world", "world")  # the estimator's world frame
    truth = PathTrail("viz/truth_path", world)
    estimate = PathTrail("viz/estimate_path", world)
    setpoints = PathTrail("viz/setpoint_path", world)
    ellipsoid = rospy.Publisher("viz/uncertainty", Marker, queue_size=1)
    truth_in_world = TruthInWorld(truth)
    map_in_world = MapInWorld(world)
    rospy.Subscriber("odom", Odometry, map_in_world.on_odom, queue_size=200)
    rospy.Subscriber("vo/pose", PoseWithCovarianceStamped, map_in_world.on_vo_pose, queue_size=50)
    rospy.Subscriber("fusion/state", FusionState, map_in_world.on_fusion, queue_size=50)
    rospy.Subscriber("vo/points", PointCloud2, map_in_world.on_points, queue_size=5)
    rospy.Subscriber("ground_truth/odom", Odometry, truth_in_world.on_truth, queue_size=200)
    rospy.Subscriber("odom", Odometry, on_odom, (estimate, ellipsoid, truth_in_world), queue_size=200)
    rospy.Subscriber("setpoint", PositionTarget, lambda m: setpoints.add(m.header.stamp, m.position), queue_size=50)
    rospy.spin()
