#!/usr/bin/python3
"""Runs scripts/allan_deviation.py on a 1 h log from bench_sim_imu_log; passes when it does."""
import os
import subprocess
import unittest

import roslib.packages
import rospkg
import rostest


class ImuAllan(unittest.TestCase):
    def test_recovers_noise_density_and_random_walk(self):
        root = rospkg.RosPack().get_path("monoquad")
        tool = roslib.packages.find_node("monoquad", "bench_sim_imu_log")
        self.assertTrue(tool, "bench_sim_imu_log not built")
        run = subprocess.run(["/usr/bin/python3", os.path.join(root, "scripts", "allan_deviation.py"),
                              "--tool", tool[0], "--seconds", "3600", "--seed", "1"],
                             capture_output=True, text=True)
        print(run.stdout)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)


if __name__ == "__main__":
    rostest.rosrun("monoquad", "imu_allan", ImuAllan)
