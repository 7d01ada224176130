// How long a sensor stream has been silent, for the IMU watchdogs of the controller and the
// fuser. Silence counts on both clocks: wall time alone would fire on a paused or stalling bag
// replay (its /clock stops too), ROS time alone on a node whose /clock is late; a dead sensor is
// silent on both.
// The ROS-time reference is the later of the arrival's ROS time and the message's stamp. roscpp
// takes /clock on a thread of its own, so on a loaded machine a node can read a message before
// the /clock that preceded it: the arrival's ROS time then lags the stamp, and when the clock
// caught up, the lockstep simulator's next tick looked like that lag of silence. Measured that
// way, the controller's IMU failsafe (25 ms) switched the motors off in flight under a load of
// 20 to 29 (docs/architecture.md "Time and lockstep").
#pragma once

#include <algorithm>

#include <ros/ros.h>

#include "monoquad/common/stamp_guard.h"

namespace monoquad {
namespace ros_nodes {

class StreamSilence {
 public:
  // A message stamped `stamp` arrived now. A stamp further ahead of ROS time than a plausible
  // /clock lag is not taken (it would hide a silence that follows).
  // In seconds as doubles: ros::Time's difference throws beyond 2^31 s (a stamp from 1970 or far
  // in the future, as malformed input sends).
  void heard(const ros::Time& stamp) {
    wall_ = ros::WallTime::now();
    const ros::Time now = ros::Time::now();
    const double lead = stamp.toSec() - now.toSec();
    clock_ = lead > 0.0 && lead <= common::kMaxStampJump ? stamp : now;
  }
  bool heardYet() const { return !wall_.isZero(); }
  // [s] since the last arrival: the shorter of the two clocks' counts.
  double silence() const {
    return std::min((ros::WallTime::now() - wall_).toSec(), (ros::Time::now() - clock_).toSec());
  }

 private:
  ros::WallTime wall_;
  ros::Time clock_;
};

}  // namespace ros_nodes
}  // namespace monoquad
