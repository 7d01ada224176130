// A node's /diagnostics (diagnostic_msgs/DiagnosticArray): the status "<node>: cpu" once a
// second of wall time, whatever the ROS clock does, with
//   cpu_time [s]  CPU time (user + system) of the process since it started: in a plain node the
//                 node's own, inside a nodelet manager the manager's (all its nodelets together)
//   cpu [%]       of one core, over the last period
//   cpu_scope     "process" or "manager": which of the two the figures are
//   pid           the process (statuses of one manager carry the same figures: count them once)
// plus the node's own tasks (add them to updater()).
#pragma once

#include <optional>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include "monoquad/ros/node.h"

namespace monoquad {
namespace ros_nodes {

// CPU time (user + system) this process has used [s].
double processCpuSeconds();

class NodeDiagnostics {
 public:
  explicit NodeDiagnostics(const NodeContext& context);
  diagnostic_updater::Updater& updater() { return updater_; }

 private:
  void cpu(diagnostic_updater::DiagnosticStatusWrapper& stat);

  diagnostic_updater::Updater updater_;
  CpuScope scope_;
  ros::WallTimer timer_;
  std::optional<std::pair<ros::WallTime, double>> last_;  // wall time and CPU time of the last status
};

}  // namespace ros_nodes
}  // namespace monoquad
