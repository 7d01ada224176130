#!/usr/bin/python3
"""Makes test/data/vo_handheld_half.bag (vo_bag.test) from a simulator recording: every
imu/data_raw sample, the ground truth at 100 Hz, and the camera frames from t0 to t1 halved to
320 x 240 (2 x 2 box average; camera_info scaled to match), bz2-compressed so the bag stays a
few MB. Bag times are the header stamps (sim time; a camera_info just before its image), so
`rosbag play --clock` replays the simulator's clock. The recording (hand-held motion, default world and camera, lockstep):
  roscore &
  rosrun monoquad lockstep_recorder.py /tmp/raw_vo.bag /imu/data_raw /camera/image_raw \\
      /camera/camera_info /ground_truth/odom &
  roslaunch monoquad sim_estimation.launch trajectory:=handheld vo:=real duration:=10
  test/vo/make_vo_bag.py /tmp/raw_vo.bag test/data/vo_handheld_half.bag 3.0 6.9 2
(keep = 2: every other frame, 20 Hz)."""
import sys

import numpy as np
import rosbag
import rospy

TRUTH_PERIOD = 0.01  # [s]


def halve(msg):
    """mono8 image message halved by a 2 x 2 box average (in place)."""
    img = np.frombuffer(msg.data, dtype=np.uint8).reshape(msg.height, msg.step)[:, :msg.width].astype(np.uint16)
    h, w = msg.height // 2 * 2, msg.width // 2 * 2
    img = img[:h, :w]
    half = ((img[0::2, 0::2] + img[1::2, 0::2] + img[0::2, 1::2] + img[1::2, 1::2] + 2) // 4).astype(np.uint8)
    msg.height, msg.width = half.shape
    msg.step = msg.width
    msg.data = half.tobytes()
    return msg


def halve_info(msg):
    """CameraInfo of the halved image: pixel centres at integers, so c' = (c + 0.5) / 2 - 0.5."""
    K = list(msg.K)
    K[0], K[4] = K[0] / 2, K[4] / 2
    K[2], K[5] = (K[2] + 0.5) / 2 - 0.5, (K[5] + 0.5) / 2 - 0.5
    msg.K = K
    msg.width, msg.height = msg.width // 2, msg.height // 2
    if len(msg.P) == 12:
        P = list(msg.P)
        P[0], P[5], P[2], P[6] = K[0], K[4], K[2], K[5]
        msg.P = P
    return msg


def main(src, dst, t0, t1, keep):
    with rosbag.Bag(src) as inp:
        images = sorted(m.header.stamp for _, m, _ in inp.read_messages(topics=["/camera/image_raw"])
                        if t0 <= m.header.stamp.to_sec() <= t1)
        kept = set(images[::keep])
        last_truth = -1.0
        with rosbag.Bag(dst, "w", compression=rosbag.Compression.BZ2) as out:
            for topic, msg, t in inp.read_messages():
                stamp = msg.header.stamp.to_sec()
                if stamp > t1 + 0.5:
                    continue
                t = max(msg.header.stamp, rospy.Time(0, 1000))  # a bag has no time 0
                if topic == "/imu/data_raw":
                    out.write(topic, msg, t)
                elif topic == "/ground_truth/odom":
                    if stamp >= last_truth + TRUTH_PERIOD - 1e-6:
                        last_truth = stamp
                        out.write(topic, msg, t)
                elif msg.header.stamp in kept:
                    if topic == "/camera/image_raw":
                        out.write(topic, halve(msg), t)
                    else:
                        out.write(topic, halve_info(msg), t - rospy.Duration(0, 1000))


if __name__ == "__main__":
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]))
