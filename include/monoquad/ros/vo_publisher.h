// The VO's outputs of DESIGN.md (vo/pose, vo/status, vo/map, vo/points), published the same
// way by the VO node and the simulator's VO emulator, so the consumers cannot tell them apart.
// Names are relative (a launch can push the stack into a namespace).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <monoquad/VoStatus.h>
#include <ros/ros.h>

namespace monoquad {
namespace ros_nodes {

// One map point as vo/map carries it.
struct MapPointOut {
  std::uint64_t id = 0;
  Eigen::Vector3d p_V = Eigen::Vector3d::Zero();     // [VO units]
  Eigen::Matrix3d cov_V = Eigen::Matrix3d::Zero();   // [VO units^2]
  std::uint32_t n_observations = 0;
};

class VoPublisher {
 public:
  // vision_frame: frame id of every output (parameter frames/vision).
  VoPublisher(ros::NodeHandle& nh, const std::string& vision_frame);

  // T_VS: base_link in `vision`; covariance of [p_VS; theta] (rotation error in `vision` axes).
  void publishPose(double stamp, const Eigen::Isometry3d& T_VS, const Eigen::Matrix<double, 6, 6>& covariance);
  // vo/map and vo/points (a keyframe's map).
  void publishMap(double stamp, const std::vector<MapPointOut>& points);
  // Publish last for a frame: a lockstep simulator waiting for it has the pose already.
  // Fills header (stamp, vision frame) and sends the rest as given.
  void publishStatus(double stamp, monoquad::VoStatus status);

 private:
  std::string vision_frame_;
  ros::Publisher pose_pub_, status_pub_, map_pub_, points_pub_;
};

}  // namespace ros_nodes
}  // namespace monoquad
