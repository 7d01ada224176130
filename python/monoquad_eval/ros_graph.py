"""ROS graph look-ups shared by the tools in scripts/ and the rostest checkers."""
import xmlrpc.client

import rosgraph


def node_process(name, caller, master_uri=None, ask=None):
    """(pid, XML-RPC URI) of the ROS node `name`, asked from the node itself (as rosnode info
    does); None when the master does not know it or it does not answer (not up yet, going down).
    caller: the asking node's name; master_uri: another master than ROS_MASTER_URI's; ask: a
    predicate on the node's URI, a node it rejects is not asked (e.g. one on another host)."""
    try:
        uri = rosgraph.Master(caller, master_uri=master_uri).lookupNode(name)
        if ask is not None and not ask(uri):
            return None
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(caller)
    except Exception:  # rosgraph.MasterError, a refused or dropped connection
        return None
    return (pid, uri) if code == 1 else None
