#!/usr/bin/python3
"""onboard.launch's start-up check of the ROS network (docs/security.md). ROS 1 has no
authentication: whoever reaches the master and the nodes' ports can command the vehicle. Once the
vehicle's nodes are up, this warns when the graph is reachable from off the vehicle without the
user asking for it (ip:= a loopback address, the default):
- ROS_MASTER_URI names another host (the master, and with it the graph, is not the vehicle's);
- a local node's process (master included) listens on a non-loopback address: its ports are
  open to the network (the master was started without ROS_IP; roscpp's XML-RPC server listens
  on every interface whatever ROS_IP: only a firewall closes it).
With ip:= a network address it prints which ports are open on it, for the firewall rules.
It also refuses ground_address with a loopback ip (the ground laptop could not reach the nodes).

  network_check.py IP GROUND_ADDRESS [SETTLE_S]     (GROUND_ADDRESS '' for none)
Exits 0 (a warning is no failure: the user may know better)."""
import ipaddress
import os
import socket
import sys
import time
from urllib.parse import urlparse

import rosgraph
import rospy
from monoquad_eval.ros_graph import node_process

LISTEN = "0A"  # TCP state in /proc/net/tcp


def is_loopback(host):
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return all(ipaddress.ip_address(a[4][0]).is_loopback for a in socket.getaddrinfo(host, None))


def is_this_host(host):
    """True when host resolves to an address of this machine (binding to it works)."""
    try:
        infos = socket.getaddrinfo(host, None)
    except socket.gaierror:
        return False
    for family, _, _, _, addr in infos:
        try:
            with socket.socket(family, socket.SOCK_STREAM) as s:
                s.bind((addr[0], 0))
            return True
        except OSError:
            continue
    return False


def listening_sockets():
    """inode -> (address, port) of every listening TCP socket of this machine."""
    out = {}
    for path, v6 in (("/proc/net/tcp", False), ("/proc/net/tcp6", True)):
        try:
            lines = open(path).read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            if f[3] != LISTEN:
                continue
            hex_addr, hex_port = f[1].split(":")
            raw = bytes.fromhex(hex_addr)
            # The kernel prints each 32-bit word in host (little-endian) order.
            raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            out[f[9]] = (str(ipaddress.ip_address(raw)), int(hex_port, 16))
    return out


def ports_of(pid, listening):
    """The listening (address, port)s of process pid."""
    found = []
    try:
        fds = os.listdir(f"/proc/{pid}/fd")
    except OSError:
        return found
    for fd in fds:
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inode = target[len("socket:["):-1]
            if inode in listening:
                found.append(listening[inode])
    return sorted(set(found))


def local_processes(master):
    """name -> (pid, XML-RPC port) of the master and of every node on this machine."""
    procs = {"master": (master.getPid(), urlparse(rosgraph.get_master_uri()).port)}
    publishers, subscribers, services = master.getSystemState()
    names = {n for group in (publishers, subscribers, services) for _, nodes in group for n in nodes}
    for name in sorted(names):
        # None: a node that went away meanwhile, or one on another host: nothing to check
        process = node_process(name, rospy.get_name(), ask=lambda uri: is_this_host(urlparse(uri).hostname))
        if process is not None:
            procs[name] = (process[0], urlparse(process[1]).port)
    return procs


def exposed(processes, listening):
    """'name address:port' (with ' xmlrpc' for the node's XML-RPC server) of every listening socket
    of the given processes that is not on loopback."""
    out = []
    for name, (pid, xmlrpc_port) in processes.items():
        for addr, port in ports_of(pid, listening):
            if not ipaddress.ip_address(addr).is_loopback:
                out.append(f"{name} {addr}:{port}" + (" xmlrpc" if port == xmlrpc_port else ""))
    return out


def main():
    argv = rospy.myargv(sys.argv)
    if len(argv) < 3:
        sys.exit(__doc__)
    ip, ground = argv[1], argv[2]
    settle = float(argv[3]) if len(argv) > 3 else 5.0
    rospy.init_node("network_check", disable_signals=True)
    loopback = is_loopback(ip)
    if ground and loopback:
        rospy.logerr(f"network_check: ground_address {ground} with ip {ip}: the vehicle's nodes listen on loopback only, "
                     "the ground laptop cannot reach them; give ip:= the vehicle's address on the private network (docs/security.md)")
    master_uri = rosgraph.get_master_uri()
    master_host = urlparse(master_uri).hostname
    if not is_this_host(master_host):
        rospy.logwarn(f"network_check: ROS_MASTER_URI {master_uri} is not this vehicle: every node registers with another "
                      "host's master, which anyone on that network can use (docs/security.md)")
    time.sleep(settle)  # the nodes of the launch open their ports
    master = rosgraph.Master(rospy.get_name())
    listening = listening_sockets()
    open_ports = exposed(local_processes(master), listening)
    if loopback and open_ports:
        rospy.logwarn(f"network_check: ip is {ip} (loopback only) but these listen on the network: {', '.join(open_ports)}. "
                      "The master and rospy nodes bind to loopback with ROS_IP=127.0.0.1 in roslaunch's environment; "
                      "roscpp's XML-RPC servers (xmlrpc) listen on every interface whatever ROS_IP: a firewall must "
                      "drop them (docs/security.md)")
    elif open_ports:
        rospy.loginfo(f"network_check: reachable on the network (ip {ip}): {', '.join(open_ports)}; keep that network "
                      "private and firewalled (docs/security.md)")
    else:
        rospy.loginfo(f"network_check: every local node and the master listen on loopback only (ip {ip})")


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:  # the launch ended before the check (disable_signals: SIGINT lands here)
        pass
