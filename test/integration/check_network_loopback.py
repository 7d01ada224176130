#!/usr/bin/python3
"""rostest node for network_loopback.test (docs/security.md): the nodes of onboard.launch with
ip 127.0.0.1 advertise 127.0.0.1 and listen on loopback only (roscpp's XML-RPC servers excepted,
they bind to every interface whatever ROS_IP); the master as well when this test's environment
has a loopback ROS_IP (rostest starts the master from it).

~nodes: names of the launch's nodes to check; ~timeout [s wall] for them to come up."""
import os
import sys
import time
import unittest
from urllib.parse import urlparse

import rosgraph
import rospkg
import rospy
import rostest
from monoquad_eval.ros_graph import node_process

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("monoquad"), "scripts"))
from network_check import exposed, is_loopback, listening_sockets  # noqa: E402


class NetworkLoopback(unittest.TestCase):
    def test_nodes_listen_on_loopback(self):
        names = [rosgraph.names.resolve_name(n, "/") for n in rospy.get_param("~nodes")]
        timeout = rospy.get_param("~timeout", 60.0)
        master = rosgraph.Master(rospy.get_name())
        deadline = time.time() + timeout
        uris = {}
        while time.time() < deadline and len(uris) < len(names):
            for n in names:
                try:
                    uris.setdefault(n, master.lookupNode(n))
                except rosgraph.MasterError:
                    pass
            time.sleep(0.2)
        self.assertEqual(sorted(uris), sorted(names), "nodes that did not come up")
        time.sleep(2.0)  # every node past its constructor: publishers and subscribers open
        procs = {}
        for n, uri in uris.items():
            self.assertTrue(is_loopback(urlparse(uri).hostname), f"{n} advertises {uri}")
            if n.endswith("network_check"):
                continue  # it may have exited by now
            process = node_process(n, rospy.get_name())
            self.assertIsNotNone(process, f"{n}: getPid")
            procs[n] = (process[0], urlparse(process[1]).port)
        open_ports = exposed(procs, listening_sockets())
        rospy.loginfo(f"network_loopback: on the network: {open_ports or 'nothing'}")
        self.assertEqual([p for p in open_ports if not p.endswith(" xmlrpc")], [],
                         "sockets of the launch's nodes open to the network (other than roscpp's XML-RPC)")
        env_ip = os.environ.get("ROS_HOSTNAME") or os.environ.get("ROS_IP")
        master_open = exposed({"master": (master.getPid(), urlparse(rosgraph.get_master_uri()).port)}, listening_sockets())
        rospy.loginfo(f"network_loopback: ROS_IP/ROS_HOSTNAME of the test {env_ip!r}; master on the network: {master_open or 'no'}")
        if env_ip and is_loopback(env_ip):
            self.assertEqual(master_open, [], "the master listens on the network with a loopback ROS_IP")


if __name__ == "__main__":
    rospy.init_node("check_network_loopback")
    rostest.rosrun("monoquad", "network_loopback", NetworkLoopback, sys.argv)
