#!/usr/bin/python3
"""A launch-file notice: prints its message once as a ROS warning and exits with the given code
(default 0). Launch files use it to say what an argument left out, e.g. onboard.launch without
the VO node:  <node pkg="monoquad" type="launch_notice.py" name="vo_notice" args="'message'"/>"""
import sys

import rospy

if __name__ == "__main__":
    argv = rospy.myargv(sys.argv)
    if len(argv) < 2:
        sys.exit("usage: launch_notice.py MESSAGE [EXIT_CODE]")
    rospy.init_node("launch_notice", anonymous=True, disable_signals=True)
    rospy.logwarn(argv[1])
    sys.exit(int(argv[2]) if len(argv) > 2 else 0)
