#include "monoquad/ros/lockstep.h"

#include <cmath>

#include <std_msgs/Header.h>

namespace monoquad {
namespace ros_nodes {

namespace {
constexpr std::uint32_t kQueue = 10;
}

LockstepAck::LockstepAck(ros::NodeHandle& nh, bool advertise_now) : nh_(nh) {
  if (advertise_now) pub_ = nh_.advertise<std_msgs::Header>("lockstep/ack", kQueue);
}

bool LockstepAck::accept(const ros::Time& stamp) {
  const double t = stamp.toSec();
  if (!std::isfinite(t) || (last_ && t <= *last_)) return false;
  last_ = t;
  return true;
}

void LockstepAck::ack(const ros::Time& stamp) {
  if (!pub_) pub_ = nh_.advertise<std_msgs::Header>("lockstep/ack", kQueue);
  std_msgs::Header msg;
  msg.stamp = stamp;
  msg.frame_id = ros::this_node::getName();
  pub_.publish(msg);
}

}  // namespace ros_nodes
}  // namespace monoquad
