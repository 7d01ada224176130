// What the position fuser is fed: IMU samples (from the attitude filter), unscaled VO poses and
// the VO's per-frame stage.
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace monoquad {
namespace fusion {

// Values of monoquad/VoStatus stage (the node asserts that they agree).
enum class VoStage : std::uint8_t { Paused = 0, Initializing = 1, Tracking = 2, Relocalizing = 3, Lost = 4 };
// The VoStatus constant's name (PAUSED, INITIALIZING, ...), for logs.
const char* stageName(VoStage stage);

struct ImuSample {
  double t = 0.0;                                       // stamp [s]
  Eigen::Quaterniond q_ES = Eigen::Quaterniond::Identity();  // orientation from the attitude filter
  Eigen::Vector3d gyro_S = Eigen::Vector3d::Zero();     // bias-corrected rate [rad/s]
  Eigen::Vector3d accel_S = Eigen::Vector3d::Zero();    // raw specific force [m/s^2]
};

struct VoSample {
  double t = 0.0;                                       // image stamp [s]
  Eigen::Vector3d pbar_VS = Eigen::Vector3d::Zero();    // [VO units]
  Eigen::Quaterniond q_VS = Eigen::Quaterniond::Identity();
  bool has_cov = false;                                 // use cov_VS instead of sigma_vs
  Eigen::Matrix3d cov_VS = Eigen::Matrix3d::Zero();     // position covariance [VO units^2]
};

// Optical-flow velocity (flow/twist, docs/flow.md): the body velocity across the downward
// optical axis, the mean over a flow-camera frame interval.
struct FlowSample {
  double t = 0.0;                                       // middle of the frame interval [s]
  Eigen::Vector2d v_S = Eigen::Vector2d::Zero();        // [m/s] S x and y
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();        // [m^2/s^2]
};

// Range to the floor along the range finder's beam (range, sensor_msgs/Range).
struct RangeSample {
  double t = 0.0;      // [s]
  double range = 0.0;  // [m]
};

}  // namespace fusion
}  // namespace monoquad
