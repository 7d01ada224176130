#!/usr/bin/python3
"""rostest node for recording_kill.test: a recorded sim_flight hover (vo emulated, the full
estimator, record_speed 1) whose recorder gets SIGKILL at sim time ~kill_at. Then:
- the launch still ends by itself, and the bag is BAG.active (never closed);
- `rosbag reindex BAG.active` succeeds, then `rosbag info` reads it;
- no topic has a hole in its publishers' header.seq (run_util.sequence_report) and imu/data_raw
  reaches to within MAX_LOST_S of the kill (the recorder flushes every second);
- flight_report.py makes its report from it.

~duration [s sim], ~kill_at [s sim], ~timeout [s wall]."""
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospkg
import rospy
import rostest
from monoquad_eval.ros_graph import node_process
from rosgraph_msgs.msg import Clock

from run_util import SEQUENCE_EXEMPT, gaps, read_stamped, sequence_report

MAX_LOST_S = 2.5  # [s sim] at 1x pacing: the flush period (1 s) and the recorder's lag


class RecordingKill(unittest.TestCase):
    def test_killed_recording_reindexes_and_reads(self):
        duration = float(rospy.get_param("~duration", 30.0))
        kill_at = float(rospy.get_param("~kill_at", 18.0))
        timeout = float(rospy.get_param("~timeout", 240.0))
        clock = [0.0]
        rospy.Subscriber("/clock", Clock, lambda m: clock.__setitem__(0, m.clock.to_sec()), queue_size=1)
        with tempfile.TemporaryDirectory() as tmp:
            bag = os.path.join(tmp, "run.bag")
            launch = subprocess.Popen(["roslaunch", "monoquad", "sim_flight.launch", "scenario:=hover", "vo:=emulated",
                                       f"duration:={duration}", f"bag:={bag}", "record_speed:=1.0"],
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
            out = []
            threading.Thread(target=lambda: out.extend(launch.stdout), daemon=True).start()
            deadline = time.time() + timeout
            try:
                while clock[0] < kill_at:
                    self.assertLess(time.time(), deadline, f"sim time did not reach {kill_at} s:\n{''.join(out)[-3000:]}")
                    self.assertIsNone(launch.poll(), f"the launch ended early:\n{''.join(out)[-3000:]}")
                    time.sleep(0.05)
                recorder = node_process("/recorder", rospy.get_name())
                self.assertIsNotNone(recorder, "no /recorder node")
                pid = recorder[0]
                killed_at = clock[0]
                os.kill(pid, signal.SIGKILL)
                rospy.loginfo(f"recording_kill: SIGKILL to the recorder (pid {pid}) at sim {killed_at:.2f} s")
                code = launch.wait(timeout=max(1.0, deadline - time.time()))
            except subprocess.TimeoutExpired:
                code = None
            finally:
                if launch.poll() is None:
                    os.killpg(launch.pid, signal.SIGINT)
                    launch.wait(timeout=20)
            self.assertEqual(code, 0, f"the launch did not end cleanly after the kill:\n{''.join(out)[-3000:]}")
            active = bag + ".active"
            self.assertFalse(os.path.exists(bag), "the killed recorder closed its bag")
            self.assertTrue(os.path.exists(active), f"no {active}: {os.listdir(tmp)}")

            reindex = subprocess.run(["rosbag", "reindex", active], capture_output=True, text=True, timeout=120)
            self.assertEqual(reindex.returncode, 0, reindex.stdout + reindex.stderr)
            info = subprocess.run(["rosbag", "info", active], capture_output=True, text=True, timeout=60)
            self.assertEqual(info.returncode, 0, info.stdout + info.stderr)
            rospy.loginfo("recording_kill: rosbag info after the reindex:\n" + info.stdout)

            report = sequence_report(active)
            for topic, (count, holes, counted) in sorted(report.items()):
                rospy.loginfo(f"{topic}: {count} messages" + (f", holes {holes[:5]}" if counted else " (no sequence number)"))
            lost = {t: holes[:5] for t, (_, holes, _) in report.items() if holes and t not in SEQUENCE_EXEMPT}
            self.assertFalse(lost, f"messages missing before the kill (publisher, after seq, count): {lost}")
            imu = read_stamped(active, "/imu/data_raw")
            self.assertTrue(imu, "no /imu/data_raw")
            self.assertFalse(gaps(imu), f"/imu/data_raw samples missing: {gaps(imu)[:5]}")
            last = max(imu) * 1e-9
            rospy.loginfo(f"recording_kill: {len(imu)} /imu/data_raw samples, the last at {last:.2f} s, killed at {killed_at:.2f} s")
            self.assertGreater(last, killed_at - MAX_LOST_S, f"the bag ends at {last:.2f} s, killed at {killed_at:.2f} s")

            flight = subprocess.run([sys.executable, os.path.join(rospkg.RosPack().get_path("monoquad"), "scripts", "flight_report.py"), active,
                                     os.path.join(tmp, "report"), "--quiet"], capture_output=True, text=True, timeout=180)
            self.assertEqual(flight.returncode, 0, flight.stdout[-2000:] + flight.stderr[-2000:])
            self.assertTrue(os.path.exists(os.path.join(tmp, "report", "metrics.json")), flight.stdout[-2000:])


if __name__ == "__main__":
    rospy.init_node("check_recording_kill")
    rostest.rosrun("monoquad", "recording_kill", RecordingKill, sys.argv)
