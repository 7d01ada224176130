// A node's part of the simulator's lockstep (docs/architecture.md "Time and lockstep"): it
// ticks on one topic (the answer its output must follow), takes only ticks newer than the last
// one, and acknowledges each on lockstep/ack (std_msgs/Header: stamp = the tick, frame_id = the
// node's name) once it has published what the tick released.
// A node whose outputs are due at stamps (the VO emulator, the flow node) queues its ticks with
// take() and lets releaseTicks() release them in order: a tick waits while an input due by its
// stamp has not come, so what it releases never depends on the order topics arrive in.
// The simulator counts one acknowledger per publishing process. Nodelets in one manager share
// that publisher: the process acknowledges a tick once all of its acknowledging nodes have.
#pragma once

#include <deque>
#include <memory>
#include <optional>
#include <string>

#include <ros/ros.h>

namespace monoquad {
namespace ros_nodes {

class LockstepAck {
 public:
  // advertise_now false: lockstep/ack is advertised, and the node counted, at its first tick
  // (a node that may start after the simulator must not be waited for before it has ticked).
  // node: this node's name (frame_id of its acks; in a manager the nodelet's).
  explicit LockstepAck(ros::NodeHandle& nh, bool advertise_now = true,
                       const std::string& node = ros::this_node::getName());
  ~LockstepAck();
  LockstepAck(const LockstepAck&) = delete;
  LockstepAck& operator=(const LockstepAck&) = delete;

  // True for a tick newer than the last one; false for a repeated, older or non-finite stamp.
  bool accept(const ros::Time& stamp);
  void ack(const ros::Time& stamp);
  // Forgets the last tick and the queued ones (the clock went back: a restarted simulation or a
  // replay).
  void restart();

  // Queues a tick accept() takes; false for one it refuses.
  bool take(const ros::Time& stamp);
  // Releases the queued ticks in order: release(t) publishes what is due by t [s] and returns
  // true, or returns false while an input due by t is still missing (the tick, and every later
  // one, waits for the next call); each released tick is acknowledged.
  template <class Release>
  void releaseTicks(Release&& release) {
    while (!ticks_.empty()) {
      if (!release(ticks_.front().toSec())) return;
      ack(ticks_.front());
      ticks_.pop_front();
    }
  }

  struct Group;  // the process's acknowledging nodes on one lockstep/ack topic

 private:
  void join();

  ros::NodeHandle nh_;
  std::string node_;
  std::shared_ptr<Group> group_;  // empty until joined
  std::optional<double> last_;
  std::deque<ros::Time> ticks_;  // taken, not yet released
};

}  // namespace ros_nodes
}  // namespace monoquad
