#include "monoquad/ros/node_diagnostics.h"

#include <sys/resource.h>
#include <unistd.h>

namespace monoquad {
namespace ros_nodes {

namespace {
constexpr double kPeriod = 1.0;  // [s] wall time between statuses
double seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }
}  // namespace

double processCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

NodeDiagnostics::NodeDiagnostics(const NodeContext& context)
    : updater_(context.nh, context.pnh, context.name), scope_(context.cpu_scope) {
  updater_.setHardwareID(context.name.substr(context.name.rfind('/') + 1));
  updater_.add("cpu", this, &NodeDiagnostics::cpu);
  // Wall time: CPU use is a matter of the machine's time, also when a lockstep runs the ROS
  // clock faster or a paused bag stops it.
  ros::NodeHandle nh = context.nh;
  timer_ = nh.createWallTimer(ros::WallDuration(kPeriod), [this](const ros::WallTimerEvent&) { updater_.force_update(); });
}

void NodeDiagnostics::cpu(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const ros::WallTime now = ros::WallTime::now();
  const double cpu = processCpuSeconds();
  stat.summary(diagnostic_msgs::DiagnosticStatus::OK, scope_ == CpuScope::kProcess ? "own process" : "nodelet manager");
  stat.add("cpu_time [s]", cpu);
  if (last_ && now > last_->first) stat.add("cpu [%]", 100.0 * (cpu - last_->second) / (now - last_->first).toSec());
  stat.add("cpu_scope", scope_ == CpuScope::kProcess ? "process" : "manager");
  stat.add("pid", static_cast<int>(getpid()));
  last_ = std::make_pair(now, cpu);
}

}  // namespace ros_nodes
}  // namespace monoquad
