// Intrinsic model of the simulated downward camera, in the ROS CameraInfo convention so the
// published camera_info matches the rendered images exactly: K = [fx 0 cx; 0 fy cy; 0 0 1],
// D and distortion_model as in sensor_msgs/CameraInfo. Pixel coordinates are OpenCV's
// (pixel (u, v) has its centre at integer u, v; the image spans [-0.5, width - 0.5]).
// Camera optical frame: z out of the lens, x right, y down.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/params.h"

namespace monoquad {
namespace sim {

struct CameraModel {
  int width = 640;
  int height = 480;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // [px]
  // "plumb_bob": k1 k2 p1 p2 k3 (ROS/OpenCV radial-tangential on the pinhole x/z, y/z);
  // "equidistant": k1..k4 (OpenCV fisheye: theta_d = theta (1 + k1 theta^2 + ... k4 theta^8)).
  std::string distortion_model = "equidistant";
  std::vector<double> D;
  // Largest angle from the optical axis [rad] at which the distortion is still one-to-one
  // (set by validate()); project() refuses points beyond it, where a polynomial lens model
  // folds back and would put far-away points into the image.
  double max_angle = 0;

  // Reads width, height, K (9 values, row-major), distortion_model, D from the reader
  // (config/camera.yaml under quad_sim's "camera/" namespace) and validates them.
  static CameraModel fromParams(common::ParamReader& reader);

  // Checks sizes and values and sets max_angle; throws common::ParamError naming the field
  // (a distortion that is not one-to-one over the whole image names D).
  void validate();

  // Pixel of the camera-frame point p_C; false if it is behind the camera, beyond max_angle or
  // outside the image.
  bool project(const Eigen::Vector3d& p_C, Eigen::Vector2d& px) const;
  // Unit bearing (camera frame) of the ray through pixel px (any px within max_angle).
  Eigen::Vector3d unproject(const Eigen::Vector2d& px) const;

  bool inImage(const Eigen::Vector2d& px) const;
  // Distortion on the ideal pinhole coordinates m = (x/z, y/z) and its inverse (Newton).
  Eigen::Vector2d distort(const Eigen::Vector2d& m) const;
  Eigen::Vector2d undistort(const Eigen::Vector2d& m_distorted) const;
  // Full horizontal field of view [rad] through the image centre row.
  double horizontalFov() const;
};

// What quad_sim publishes about a camera that renders with `truth`: a calibration as a real one
// is, off from the lens (config/camera.yaml calibration_error/..., time_offset; the defaults
// are the ideal camera). The VO then meets the errors a calibrated real camera leaves.
struct PublishedCamera {
  // Intrinsics of camera_info: the truth with fx, fy times calibration_error/focal_scale and
  // calibration_error/D_offset added to D (validated: a fold inside the image names D_offset).
  CameraModel info;
  // [s] image stamp minus the true middle of the exposure (the IMU's clock): positive = the
  // image is stamped late, as a driver that stamps on arrival does. Kalibr's timeshift_cam_imu
  // (t_imu = t_cam + shift) is -time_offset.
  double time_offset = 0.0;
  // [s] from the stamp (or the end of the exposure, if later) until the image is published:
  // the readout and transfer of a real camera. quad_sim renders the frame meanwhile, in parallel
  // with the physics and the other nodes' work on those IMU samples.
  double transfer_latency = 0.0;

  // Reads calibration_error/focal_scale, calibration_error/D_offset, time_offset and
  // transfer_latency from the
  // reader (quad_sim's "camera/" namespace); throws common::ParamError naming the parameter.
  static PublishedCamera fromParams(common::ParamReader& reader, const CameraModel& truth);

  // Stamp of the frame whose exposure is centred on t_true [s].
  double stamp(double t_true) const { return t_true + time_offset; }
};

}  // namespace sim
}  // namespace monoquad
