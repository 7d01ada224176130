// The thesis' reference processing of PX4Flow measurements (chapter 3.5.4, equations
// 3.55-3.58), kept to compare against OpticalFlow and the fuser on the same data:
//   - PX4Flow's own scaling: mean pixel flow minus the gyro rate times the focal length,
//     times range / (f dt) (a first-order rotation compensation, exact only for small angles
//     and points near the image centre);
//   - (3.55) v'_w = proj[x_b] (.) v_c, the body velocity in the heading frame;
//   - (3.56)-(3.57) the multi-rate complementary filter with the accelerometer;
//   - (3.58) the position by integrating [v_wx, v_wy, dh/dt].
#pragma once

#include <optional>

#include <Eigen/Core>

namespace monoquad {
namespace flow {

// PX4Flow-style velocity of the camera across its axis [m/s] from the mean pixel flow [px] over
// dt [s], the camera-frame gyro rate omega_C [rad/s], focal length f [px] and range [m]:
// the rotation's flow over dt is (-omega_y, omega_x) f dt at the image centre.
Eigen::Vector2d px4flowCameraVelocity(const Eigen::Vector2d& flow_px, const Eigen::Vector3d& omega_C, double dt,
                                      double focal_px, double range);

// thesis (3.55): v'_w = proj[x_b] (.) v_c, with v_c = [v_cx, v_cy, 0] the body velocity along the
// body axes x_b, y_b and proj[.] the lengths of their projections on the horizontal plane
// (R_ES columns 1 and 2 without their z), the element-wise product putting v_c into the heading
// frame (x along the heading, z up).
Eigen::Vector3d headingVelocity(const Eigen::Matrix3d& R_ES, const Eigen::Vector2d& v_c);

// thesis (3.56)-(3.58): complementary velocity filter at the IMU rate and position integration
// in the heading frame.
class ComplementaryVelocityFilter {
 public:
  // tau [s]: the time constant of (3.57).
  explicit ComplementaryVelocityFilter(double tau) : tau_(tau) {}

  // The latest flow velocity v'_w (3.55) stands until the next one (thesis).
  void setFlowVelocity(const Eigen::Vector3d& v_w) { v_meas_ = v_w; }
  // Height from the range finder (its rate gives the vertical velocity of 3.58).
  void setHeight(double h, double t);
  // One IMU step dt [s] with the dynamic acceleration in the heading frame R a [m/s^2]:
  // (3.56)-(3.57) on x and y, (3.58) on the position.
  void step(double dt, const Eigen::Vector3d& a_w);

  const Eigen::Vector3d& velocity() const { return v_; }
  const Eigen::Vector3d& position() const { return p_; }

 private:
  double tau_;
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> v_meas_;
  std::optional<double> h_, h_t_;
  double h_rate_ = 0.0;
};

}  // namespace flow
}  // namespace monoquad
