// How a VO node (the VO and the simulator's VO emulator) takes a request for a new map
// (DESIGN.md): the service vo/reset (std_srvs/Trigger: users, tools, a fuser that has no topic)
// applies to the next frame; vo/reset_request (std_msgs/Header: stamp, frame_id the sender's
// name; the fuser's) to the first frame stamped after the request's stamp. The stamp makes the reset land on the same frame whatever the
// load, so a lockstep run with a re-initialisation stays a function of its seed
// (docs/architecture.md "Time and lockstep").
#pragma once

#include <mutex>
#include <optional>
#include <string>

#include <ros/ros.h>
#include <std_msgs/Header.h>
#include <std_srvs/Trigger.h>

namespace monoquad {
namespace ros_nodes {

class VoResetRequests {
 public:
  // node: the name the log lines start with.
  VoResetRequests(ros::NodeHandle& nh, const std::string& node);

  // True, once, for the first frame a pending request applies to: reset before processing it.
  bool dueAt(double frame_stamp);
  // Forgets pending requests (the clock went back: a restarted simulation or a replay).
  void clear();

 private:
  bool onService(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  void onRequest(const std_msgs::Header::ConstPtr& msg);
  void request(double after, const std::string& source);

  std::string node_;
  std::mutex mutex_;
  std::optional<double> after_;  // frames stamped later reset; -inf: the next frame
  ros::Subscriber sub_;
  ros::ServiceServer srv_;
};

}  // namespace ros_nodes
}  // namespace monoquad
