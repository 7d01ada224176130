#!/usr/bin/python3
"""Makes test/data/onboard_sensors.bag (onboard_bag.test) from a simulator recording: every
imu/data_raw sample, one camera frame (image + camera_info) in `keep`, bz2-compressed so the file
stays small. The recording (4.5 s of a hand-held motion, rendered camera; 2.2 MB kept: 10 frames):
  rosparam set /use_sim_time true
  roslaunch monoquad quad_sim.launch scenario_file:=$(rospack find monoquad)/config/sim_scenarios/estimation_handheld.yaml \\
      duration:=4.5 realtime:=true render:=true &
  rosbag record -O /tmp/onboard_raw.bag --duration=8 /imu/data_raw /camera/image_raw /camera/camera_info
  test/integration/make_onboard_bag.py /tmp/onboard_raw.bag test/data/onboard_sensors.bag 20"""
import sys

import rosbag

TOPICS = ("/imu/data_raw", "/camera/image_raw", "/camera/camera_info")


def main(src, dst, keep):
    with rosbag.Bag(src) as inp:
        images = sorted(m.header.stamp for _, m, _ in inp.read_messages(topics=["/camera/image_raw"]))
        kept = set(images[::keep])
        with rosbag.Bag(dst, "w", compression=rosbag.Compression.BZ2) as out:
            for topic, msg, t in inp.read_messages(topics=list(TOPICS)):
                if topic == "/imu/data_raw" or msg.header.stamp in kept:
                    out.write(topic, msg, t)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
