#!/usr/bin/python3
"""Records topics to a bag without dropping messages (record.launch, recorded simulator runs).
rosbag record keeps at most 100 messages per topic while its threads wait for the CPU: under a
busy loop on both cores it lost up to 114 consecutive imu/data_raw samples of a 1x-paced run.
Here every subscription queue is unbounded and messages are written as received, without
deserialising them: a starved recorder falls behind and catches up.

As rosbag record, it writes BAG.active and renames it to BAG once closed. A recorder that is
killed (or a vehicle that loses power) leaves BAG.active without its index: `rosbag reindex
BAG.active` makes it playable (docs/user_guide.md "A bag cut short"). The open chunk is closed
and handed to the kernel every FLUSH_PERIOD, so a kill loses at most that much of the end.

usage: lockstep_recorder.py BAG TOPIC...   (absolute topic names: a bag keeps names as given)"""
import os
import sys
import threading

import rosbag
import rospy

# rosbag play skips index entries stamped before ros::TIME_MIN (1 ns): what arrives before the
# simulator's first /clock (ROS time 0) gets that time instead of being lost on replay.
BAG_TIME_MIN = rospy.Time(0, 1)
FLUSH_PERIOD = 1.0  # [s wall] (a paused sim clock must not stop it); rosbag record's chunks are 768 KB


class Recorder:
    def __init__(self, path, topics):
        self.lock = threading.Lock()
        self.path, self.active = path, path + ".active"
        # The file is ours, not the Bag's, so that a flush reaches the kernel (survives a kill).
        self.file = open(self.active, "w+b")
        self.bag = rosbag.Bag(self.file, "w", compression=rosbag.Compression.LZ4)
        self.types = {}  # topic -> the pytype rosbag needs for a raw message
        self.closed = threading.Event()
        threading.Thread(target=self.flush_loop, daemon=True).start()
        self.subs = [rospy.Subscriber(t, rospy.AnyMsg, self.write, callback_args=t, queue_size=None, tcp_nodelay=True)
                     for t in topics]

    def write(self, msg, topic):
        header = msg._connection_header
        with self.lock:
            if self.bag is None:
                return
            pytype = self.types.get(topic)
            if pytype is None:
                pytype = type("Raw", (), {"_type": header["type"], "_md5sum": header["md5sum"],
                                          "_full_text": header.get("message_definition", "")})
                self.types[topic] = pytype
            self.bag.write(topic, (header["type"], msg._buff, header["md5sum"], pytype),
                           max(rospy.Time.now(), BAG_TIME_MIN), raw=True, connection_header=header)

    def flush_loop(self):
        while not self.closed.wait(FLUSH_PERIOD):
            with self.lock:
                if self.bag is not None:
                    self.bag.flush()  # ends the open chunk
                    self.file.flush()

    def close(self):
        self.closed.set()
        with self.lock:
            if self.bag is not None:
                self.bag.close()  # closes the file too
                self.bag = None
                os.replace(self.active, self.path)


if __name__ == "__main__":
    argv = rospy.myargv(sys.argv)
    if len(argv) < 3:
        sys.exit(__doc__)
    rospy.init_node("lockstep_recorder")
    recorder = Recorder(argv[1], argv[2:])
    rospy.on_shutdown(recorder.close)
    rospy.spin()
    recorder.close()
