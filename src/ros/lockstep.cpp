#include "monoquad/ros/lockstep.h"

#include <cmath>
#include <map>
#include <mutex>

#include <std_msgs/Header.h>

namespace monoquad {
namespace ros_nodes {

namespace {
constexpr std::uint32_t kQueue = 10;
}

struct LockstepAck::Group {
  std::mutex mutex;
  ros::Publisher pub;
  std::map<const LockstepAck*, std::optional<ros::Time>> acked;  // member -> its newest ack
  std::optional<ros::Time> published;

  // Sends the oldest of the members' newest acks once it moved on (every member has answered it).
  void send(const std::string& node) {
    std::optional<ros::Time> oldest;
    for (const auto& [member, stamp] : acked) {
      if (!stamp) return;
      if (!oldest || *stamp < *oldest) oldest = stamp;
    }
    if (!oldest || (published && *oldest <= *published)) return;
    published = oldest;
    std_msgs::HeaderPtr msg(new std_msgs::Header);
    msg->stamp = *oldest;
    msg->frame_id = node;
    pub.publish(msg);
  }
};

namespace {
// Per resolved lockstep/ack topic of this process.
std::mutex groups_mutex;
std::map<std::string, std::weak_ptr<LockstepAck::Group>> groups;
}  // namespace

LockstepAck::LockstepAck(ros::NodeHandle& nh, bool advertise_now, const std::string& node) : nh_(nh), node_(node) {
  if (advertise_now) join();
}

LockstepAck::~LockstepAck() {
  if (!group_) return;
  std::lock_guard<std::mutex> lock(group_->mutex);
  group_->acked.erase(this);
}

void LockstepAck::join() {
  const std::string topic = nh_.resolveName("lockstep/ack");
  std::lock_guard<std::mutex> lock(groups_mutex);
  group_ = groups[topic].lock();
  if (!group_) {
    group_ = std::make_shared<Group>();
    group_->pub = nh_.advertise<std_msgs::Header>(topic, kQueue);
    groups[topic] = group_;
  }
  std::lock_guard<std::mutex> group_lock(group_->mutex);
  group_->acked.emplace(this, std::nullopt);
}

bool LockstepAck::accept(const ros::Time& stamp) {
  const double t = stamp.toSec();
  if (!std::isfinite(t) || (last_ && t <= *last_)) return false;
  last_ = t;
  return true;
}

void LockstepAck::ack(const ros::Time& stamp) {
  if (!group_) join();
  std::lock_guard<std::mutex> lock(group_->mutex);
  group_->acked[this] = stamp;
  group_->send(node_);
}

bool LockstepAck::take(const ros::Time& stamp) {
  if (!accept(stamp)) return false;
  ticks_.push_back(stamp);
  return true;
}

void LockstepAck::restart() {
  last_.reset();
  ticks_.clear();
  if (!group_) return;
  std::lock_guard<std::mutex> lock(group_->mutex);
  group_->published.reset();
  for (auto& member : group_->acked) member.second.reset();
}

}  // namespace ros_nodes
}  // namespace monoquad
