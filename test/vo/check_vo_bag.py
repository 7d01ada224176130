#!/usr/bin/python3
"""rostest node of vo_bag.test: replays a recorded simulator image bag (~bag: imu/data_raw, camera
frames, ground truth) through the attitude filter and the VO node once they listen, and scores
vo/pose against the bag's ground truth after a Sim(3) alignment. The replay is paced like the
simulator's lockstep: messages in bag order with their /clock, each camera frame only once the
VO answered the previous one (its vo/status), so a loaded machine slows the replay instead of
making the VO drop frames (at 1x, under a load average of 7 to 15, it tracked 39 to 98 %):
- tracking: frames with a pose / frames after the first TRACKING status (>= ~min_tracked);
- accuracy: position RMSE as a % of the path travelled (<= ~max_ate_pct), rotation RMSE
  (<= ~max_rotation_deg), and the largest error of the motion between consecutive frames
  (<= ~max_step_error_m, issue 13's "honest quality");
- one map (no reset) and rejected_inputs 0.
Truth is read from the bag file, so this node only subscribes to the VO's outputs."""
import math
import sys
import threading
import time
import unittest

import numpy as np
import rosbag
import roslib.message
import rospy
import rostest
from geometry_msgs.msg import PoseWithCovarianceStamped
from monoquad.msg import VoStatus
from rosgraph_msgs.msg import Clock

from monoquad_eval import interpolate_positions, quat_to_matrix, rotation_offset, sim3_align


class VoBagTest(unittest.TestCase):
    def setUp(self):
        self.bag = rospy.get_param("~bag")
        self.poses, self.statuses = {}, {}
        self.truth_t, self.truth_p, self.truth_R = [], [], []
        self.images = []
        with rosbag.Bag(self.bag) as bag:
            for topic, m, _ in bag.read_messages(topics=["/ground_truth/odom", "/camera/image_raw"]):
                if topic == "/camera/image_raw":
                    self.images.append(m.header.stamp.to_nsec())
                    continue
                p = m.pose.pose.position
                self.truth_t.append(m.header.stamp.to_sec())
                self.truth_p.append((p.x, p.y, p.z))
                self.truth_R.append(quat_to_matrix(m.pose.pose.orientation))
        self.truth_t, self.truth_p = np.array(self.truth_t), np.array(self.truth_p)
        self.answered = threading.Condition()
        self.pose_sub = rospy.Subscriber("/vo/pose", PoseWithCovarianceStamped, self.on_pose, queue_size=None)
        self.status_sub = rospy.Subscriber("/vo/status", VoStatus, self.on_status, queue_size=None)

    def on_pose(self, m):
        p = m.pose.pose.position
        self.poses[m.header.stamp.to_nsec()] = ((p.x, p.y, p.z), quat_to_matrix(m.pose.pose.orientation))

    def on_status(self, m):
        with self.answered:
            self.statuses[m.header.stamp.to_nsec()] = m
            self.answered.notify_all()

    def wait_for_status(self, stamp_ns, timeout):
        with self.answered:
            return self.answered.wait_for(lambda: stamp_ns in self.statuses, timeout=timeout)

    def play(self):
        deadline = time.time() + rospy.get_param("~timeout", 60.0)
        with rosbag.Bag(self.bag) as bag:
            types = {t: info.msg_type for t, info in bag.get_type_and_topic_info().topics.items()}
            listened = ["/imu/data_raw", "/camera/image_raw", "/camera/camera_info"]
            clock = rospy.Publisher("/clock", Clock, queue_size=None, tcp_nodelay=True)
            pubs = {t: rospy.Publisher(t, roslib.message.get_message_class(types[t]), queue_size=None, tcp_nodelay=True)
                    for t in listened if t in types}
            while (any(p.get_num_connections() == 0 for p in pubs.values()) or self.status_sub.get_num_connections() == 0
                   or clock.get_num_connections() == 0) and time.time() < deadline:
                time.sleep(0.2)
            self.assertTrue(len(pubs) == len(listened) and all(p.get_num_connections() > 0 for p in pubs.values()),
                            f"nobody listens on some of {sorted(pubs)} ({sorted(types)} in the bag)")
            time.sleep(1.0)  # the connections' other ends
            previous_frame = None
            for topic, m, t in bag.read_messages(topics=listened):
                if topic == "/camera/image_raw":
                    if previous_frame is not None:
                        self.assertTrue(self.wait_for_status(previous_frame, max(0.0, deadline - time.time())),
                                        f"no vo/status for the frame at {previous_frame * 1e-9:.3f} s")
                    previous_frame = m.header.stamp.to_nsec()
                clock.publish(Clock(clock=t))
                pubs[topic].publish(m)
            if previous_frame is not None:  # the bag's last frame, if its IMU sample after it is in
                self.wait_for_status(previous_frame, 3.0)

    def test_tracking_and_accuracy(self):
        self.play()
        tracking = sorted(k for k, s in self.statuses.items() if s.stage == VoStatus.STAGE_TRACKING)
        self.assertTrue(tracking, f"never TRACKING ({len(self.statuses)} statuses)")
        t_init = tracking[0]
        frames = [k for k in self.images if k >= t_init]
        stamps = sorted(k for k in self.poses if k >= t_init)
        tracked = len(stamps) / len(frames)
        t = np.array(stamps) * 1e-9
        p_vo = np.array([self.poses[k][0] for k in stamps])
        p_true = interpolate_positions(t, self.truth_t, self.truth_p)
        fit = sim3_align(p_true, p_vo)
        self.assertIsNotNone(fit, "too little motion to align")
        scale, R_VE, t_VE = fit
        p_est = (p_vo - t_VE) @ R_VE / scale  # the VO's positions in world [m]
        err = np.linalg.norm(p_est - p_true, axis=1)
        path = float(np.sum(np.linalg.norm(np.diff(p_true, axis=0), axis=1)))
        ate_pct = 100.0 * math.sqrt(np.mean(err ** 2)) / path
        step_err = np.linalg.norm(np.diff(p_est, axis=0) - np.diff(p_true, axis=0), axis=1)
        pairs = [(self.poses[k][1], self.truth_R[int(np.argmin(np.abs(self.truth_t - tk)))]) for k, tk in zip(stamps, t)]
        R_VE_rot = rotation_offset([p[0] for p in pairs], [p[1] for p in pairs])
        rot = [math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(R_VS.T @ R_VE_rot @ R_ES) - 1) / 2))))
               for R_VS, R_ES in pairs]
        rot_rms = math.sqrt(np.mean(np.square(rot)))
        last = self.statuses[max(self.statuses)]
        resets = {s.reset_count for k, s in self.statuses.items() if k >= t_init}
        print(f"vo bag: initialised {(t_init - self.images[0]) * 1e-9:.2f} s after the first frame, "
                      f"tracked {len(stamps)}/{len(frames)} ({100 * tracked:.1f} %), path {path:.2f} m, "
                      f"scale {scale:.4f} VO units/m, ATE {1000 * math.sqrt(np.mean(err ** 2)):.2f} mm "
                      f"({ate_pct:.3f} % of the path), rotation RMS {rot_rms:.3f} deg, largest step error "
                      f"{1000 * step_err.max():.2f} mm, median processing {1000 * np.median([s.processing_time for s in self.statuses.values()]):.2f} ms, "
                      f"rejected {last.rejected_inputs}, maps {sorted(resets)}", file=sys.stderr)
        self.assertGreaterEqual(tracked, rospy.get_param("~min_tracked", 0.99))
        self.assertLessEqual(ate_pct, rospy.get_param("~max_ate_pct", 0.3))
        self.assertLessEqual(rot_rms, rospy.get_param("~max_rotation_deg", 0.3))
        self.assertLessEqual(step_err.max(), rospy.get_param("~max_step_error_m", 0.02))
        self.assertEqual(len(resets), 1, f"new maps after the first: {sorted(resets)}")
        self.assertEqual(last.rejected_inputs, 0)


if __name__ == "__main__":
    rospy.init_node("check_vo_bag")
    rostest.rosrun("monoquad", "vo_bag", VoBagTest, sys.argv)
