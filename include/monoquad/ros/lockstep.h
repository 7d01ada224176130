// A node's part of the simulator's lockstep (docs/architecture.md "Time and lockstep"): it
// ticks on one topic (the answer its output must follow), takes only ticks newer than the last
// one, and acknowledges each on lockstep/ack (std_msgs/Header: stamp = the tick, frame_id = the
// node's name) once it has published what the tick released.
#pragma once

#include <optional>

#include <ros/ros.h>

namespace monoquad {
namespace ros_nodes {

class LockstepAck {
 public:
  // advertise_now false: lockstep/ack is advertised at the first tick (a node that may start
  // after the simulator must not be waited for before it has ticked).
  explicit LockstepAck(ros::NodeHandle& nh, bool advertise_now = true);

  // True for a tick newer than the last one; false for a repeated, older or non-finite stamp.
  bool accept(const ros::Time& stamp);
  void ack(const ros::Time& stamp);
  // Forgets the last tick (the clock went back: a restarted simulation or a replay).
  void restart() { last_.reset(); }

 private:
  ros::NodeHandle nh_;
  ros::Publisher pub_;
  std::optional<double> last_;
};

}  // namespace ros_nodes
}  // namespace monoquad
