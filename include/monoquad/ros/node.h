// How an onboard node runs: as its own process (main()) or as a nodelet in a manager
// (docs/architecture.md "Nodelets"), one code path. The node class takes a NodeContext and does
// all its work from its constructor on; MONOQUAD_NODE at the end of its source makes the
// main() of its executable, or, compiled with MONOQUAD_AS_NODELET (library monoquad_nodelets,
// nodelet_plugins.xml), the nodelet class that holds it.
#pragma once

#include <memory>
#include <string>

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include "monoquad/ros/ros_params.h"

#ifdef MONOQUAD_AS_NODELET
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#endif

namespace monoquad {
namespace ros_nodes {

// What the node's CPU time covers: its own process, or the whole nodelet manager (the callback
// threads of a manager are shared by its nodelets: one nodelet's share cannot be told apart).
enum class CpuScope { kProcess, kManager };

struct NodeContext {
  ros::NodeHandle nh;   // topics, relative names
  ros::NodeHandle pnh;  // parameters (~)
  std::string name;     // the node's resolved name ("/vo"), in a manager the nodelet's, not the manager's
  CpuScope cpu_scope = CpuScope::kProcess;
};

// A callback queue served by a thread of its own, for the handle nh() makes: callbacks that
// take long (a VO frame, a planning cycle, a blocking service call) then hold up no other node
// (a nodelet manager's workers serve every nodelet's queue, and one that is busy with a long
// callback makes the next queue given to it wait: the IMU chain by up to a VO frame). The
// handle's callbacks still run one at a time, in the order they were queued. The owner calls
// start() once its callbacks may run and stop() first thing in its destructor.
class OwnThread {
 public:
  explicit OwnThread(const ros::NodeHandle& nh) : nh_(nh) { nh_.setCallbackQueue(&queue_); }
  ~OwnThread() { stop(); }
  OwnThread(const OwnThread&) = delete;
  OwnThread& operator=(const OwnThread&) = delete;
  ros::NodeHandle& nh() { return nh_; }
  void start() { spinner_.start(); }
  void stop() { spinner_.stop(); }

 private:
  ros::CallbackQueue queue_;  // before the handle and the spinner: destroyed after them
  ros::NodeHandle nh_;
  ros::AsyncSpinner spinner_{1, &queue_};
};

// main() of a plain node: ros::init, the node, ros::spin; a configuration error exits with 2.
template <class Node>
int runPlainNode(const std::string& name, int argc, char** argv) {
  return runNode(name, argc, argv, [] {
    Node node(NodeContext{ros::NodeHandle(), ros::NodeHandle("~"), ros::this_node::getName(), CpuScope::kProcess});
    ros::spin();
    return 0;
  });
}

#ifdef MONOQUAD_AS_NODELET
// The nodelet: the node on the nodelet's own single-threaded callback queue (its callbacks run
// one at a time, in order, as under ros::spin). A configuration error is printed as in a plain
// node and shuts the manager down (the plain node would exit).
template <class Node>
class NodeletOf : public nodelet::Nodelet {
 private:
  void onInit() override {
    const bool ok = runConfigured(getName(), [this] {
      node_ = std::make_unique<Node>(NodeContext{getNodeHandle(), getPrivateNodeHandle(), getName(), CpuScope::kManager});
    });
    if (!ok) ros::requestShutdown();
  }
  std::unique_ptr<Node> node_;
};
#endif

}  // namespace ros_nodes
}  // namespace monoquad

// MONOQUAD_NODE(fully::qualified::NodeClass, NodeletName, "node_name")
#ifdef MONOQUAD_AS_NODELET
#define MONOQUAD_NODE(NodeClass, NodeletName, node_name)          \
  namespace monoquad {                                             \
  namespace ros_nodes {                                            \
  using NodeletName = NodeletOf<NodeClass>;                        \
  }                                                                \
  }                                                                \
  PLUGINLIB_EXPORT_CLASS(monoquad::ros_nodes::NodeletName, nodelet::Nodelet)
#else
#define MONOQUAD_NODE(NodeClass, NodeletName, node_name) \
  int main(int argc, char** argv) { return monoquad::ros_nodes::runPlainNode<NodeClass>(node_name, argc, argv); }
#endif
