#include "monoquad/ros/vo_reset.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace monoquad {
namespace ros_nodes {

VoResetRequests::VoResetRequests(ros::NodeHandle& nh, const std::string& node) : node_(node) {
  sub_ = nh.subscribe("vo/reset_request", 10, &VoResetRequests::onRequest, this, ros::TransportHints().tcpNoDelay());
  srv_ = nh.advertiseService("vo/reset", &VoResetRequests::onService, this);
}

bool VoResetRequests::dueAt(double frame_stamp) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!after_ || !(frame_stamp > *after_)) return false;
  after_.reset();
  return true;
}

void VoResetRequests::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  after_.reset();
}

void VoResetRequests::request(double after, const std::string& source) {
  std::lock_guard<std::mutex> lock(mutex_);
  after_ = std::min(after_.value_or(after), after);  // two pending requests: one new map, at the earlier
  ROS_INFO_STREAM(node_ << ": " << source << ": new map from the next frame"
                        << (std::isfinite(after) ? " after " + std::to_string(after) + " s" : std::string()));
}

bool VoResetRequests::onService(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  request(-std::numeric_limits<double>::infinity(), "vo/reset called");
  res.success = true;
  res.message = "new map from the next frame";
  return true;
}

void VoResetRequests::onRequest(const std_msgs::Header::ConstPtr& msg) {
  request(msg->stamp.toSec(), "vo/reset_request from " + (msg->frame_id.empty() ? std::string("?") : msg->frame_id));
}

}  // namespace ros_nodes
}  // namespace monoquad
