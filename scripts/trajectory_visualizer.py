#!/usr/bin/python3
"""Turns odometry streams into what rviz shows for a flight: the true and estimated
trajectories (nav_msgs/Path), the setpoint trail, and the estimate's 3-sigma position
ellipsoid. Used by playback.launch and sim_flight.launch gui:=true."""
import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from monoquad.msg import PositionTarget
from nav_msgs.msg import Odometry, Path
from visualization_msgs.msg import Marker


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


def on_odom(msg, args):
    trail, ellipsoid = args
    trail.add(msg.header.stamp, msg.pose.pose.position, msg.pose.pose.orientation)
    if ellipsoid is None:
        return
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
    truth = PathTrail("/viz/truth_path", "world")
    estimate = PathTrail("/viz/estimate_path", "world")
    setpoints = PathTrail("/viz/setpoint_path", "world")
    ellipsoid = rospy.Publisher("/viz/uncertainty", Marker, queue_size=1)
    rospy.Subscriber("/ground_truth/odom", Odometry, on_odom, (truth, None), queue_size=50)
    rospy.Subscriber("/odom", Odometry, on_odom, (estimate, ellipsoid), queue_size=50)
    rospy.Subscriber("/setpoint", PositionTarget, lambda m: setpoints.add(m.header.stamp, m.position), queue_size=50)
    rospy.spin()
