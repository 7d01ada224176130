// Optical-flow velocity from a downward camera (thesis 3.5.4, PX4Flow; future work 8.4.2):
// pyramidal Lucas-Kanade on a fixed grid in a small centred window, the rotation between the
// frames from the gyro taken out before the flow is scaled, and the range to the floor turning
// the translational flow into a metric velocity of the body S. A quality figure in [0, 1] says
// how much of the window tracked consistently; below `min_quality` no velocity is reported
// (a texture-less floor gives no velocity, never a wrong one). docs/flow.md.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "monoquad/common/params.h"

namespace monoquad {
namespace flow {

// Pinhole intrinsics of the flow camera [px] (a narrow lens: distortion neglected).
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
};

struct FlowParams {
  Intrinsics camera;  // from the flow camera's camera_info (not a parameter)
  // Rotation of the camera optical frame into the body frame S (URDF base_link -> camera).
  Eigen::Matrix3d R_SC = (Eigen::Matrix3d() << 0, -1, 0, -1, 0, 0, 0, 0, -1).finished();
  // Position of the camera in S (URDF): the flow sees the camera's velocity, v_S + w x p_SC.
  Eigen::Vector3d p_SC = Eigen::Vector3d::Zero();
  int window = 48;            // [px] side of the centred window the flow is computed on
  int grid = 6;               // grid x grid tracked points in the window
  int patch = 9;              // [px] side of the Lucas-Kanade patch
  int pyramid_levels = 2;     // levels above the full resolution
  int max_iterations = 10;    // Lucas-Kanade iterations per level
  // Lucas-Kanade's smallest eigenvalue of the patch's gradient matrix (OpenCV's normalisation):
  // points on a flat patch (sensor noise only) fail it.
  double min_eigen = 2e-3;
  double min_contrast = 4.0;  // [DN] standard deviation of the window below this: no texture
  double inlier_px = 0.5;     // [px] a point's derotated flow within this of the median counts
  double min_quality = 0.5;   // below: no velocity
  double min_range = 0.3;     // [m] the range finder's valid span
  double max_range = 5.0;
  double max_dt = 0.1;        // [s] a longer gap between frames restarts the flow
  double pixel_noise = 0.15;  // [px] std of one point's flow (for the covariance)
  // Errors that scale with the motion (covariance): of the range (relative: scales the
  // velocity) and of the rotation compensation (a fraction of the rotation's flow).
  double range_rel_std = 0.02;
  double rotation_rel_std = 0.03;

  // Reads the names of config/flow.yaml (all but `camera`); throws common::ParamError
  // naming the parameter.
  static FlowParams fromParams(common::ParamReader& reader);
};

enum class FlowStatus : std::uint8_t {
  Ok = 0,          // velocity reported
  FirstFrame = 1,  // no previous frame (start, or after a gap)
  LowQuality = 2,  // too few consistent points: no velocity
  NoRange = 3,     // no valid range: the flow is measured, not scaled
  BadInput = 4,    // wrong image type/size, non-finite gyro, stamp not after the previous one
};
const char* statusName(FlowStatus status);

struct FlowResult {
  FlowStatus status = FlowStatus::FirstFrame;
  double t = 0.0;
  double dt = 0.0;                                    // [s] since the previous frame
  double quality = 0.0;                               // [0, 1]
  int tracked = 0;                                    // grid points Lucas-Kanade tracked
  int inliers = 0;                                    // ... consistent with the median
  Eigen::Vector2d flow_px = Eigen::Vector2d::Zero();  // [px] mean raw flow of the inliers
  Eigen::Vector2d rotation_px = Eigen::Vector2d::Zero();  // [px] part of it due to rotation
  // Translational flow of the inliers, rotation removed, in normalised image units per second.
  Eigen::Vector2d flow_rate = Eigen::Vector2d::Zero();
  // Metric velocity of S in S and its covariance (only with status Ok). Flow over a floor
  // observes the two components across the optical axis; the one along it is set to zero and
  // carries `kUnobservedVariance`.
  std::optional<Eigen::Vector3d> v_S;
  Eigen::Matrix3d cov_v_S = Eigen::Matrix3d::Zero();
};

// Variance [m^2/s^2] of the velocity component along the optical axis, which flow does not see.
constexpr double kUnobservedVariance = 1e6;

// Rotation of camera frame C2 (new) into C1 (previous) over dt from the body rate gyro_S [rad/s]
// held constant over the interval: R_C1C2 = R_SC^T exp(gyro_S dt) R_SC.
Eigen::Matrix3d cameraRotation(const Eigen::Matrix3d& R_SC, const Eigen::Vector3d& gyro_S, double dt);

// Camera velocity across the optical axis [m/s] from the derotated flow rate d(m)/dt of a floor
// point at depth `depth` [m]: m = X_xy / Z moves by -v_xy / Z for a camera translating by v
// (the term m v_z / Z neglected: below 0.2 v_z over a 21 deg window).
Eigen::Vector2d cameraVelocityFromFlow(const Eigen::Vector2d& flow_rate, double depth);

class OpticalFlow {
 public:
  // Throws std::invalid_argument when the window does not fit params.camera's image.
  explicit OpticalFlow(const FlowParams& params);

  // One frame: mono8 image (the centred `window` is used), its stamp t [s], the mean body rate
  // since the previous frame gyro_S [rad/s] (bias-corrected), and the range along the optical
  // axis to the floor [m] if one is valid.
  FlowResult update(const cv::Mat& image, double t, const Eigen::Vector3d& gyro_S, std::optional<double> range);
  void reset();

  const FlowParams& params() const { return params_; }

 private:
  bool windowHasContrast(const cv::Mat& window) const;

  FlowParams params_;
  cv::Rect roi_;
  std::vector<cv::Point2f> grid_;   // grid points in window coordinates
  std::vector<cv::Mat> pyramids_[2];  // of the last two frames' windows
  int next_ = 0;                      // the one the next frame overwrites
  std::optional<double> prev_t_;
  bool prev_textured_ = false;
  std::vector<cv::Point2f> predicted_;
  std::vector<unsigned char> status_;
  std::vector<float> err_;
};

}  // namespace flow
}  // namespace monoquad
