// Camera models of the VO, built from the sensor_msgs/CameraInfo fields (a plain struct here:
// the core library has no ROS). Everything downstream works on unit bearing vectors in the
// camera optical frame (z out of the lens, x right, y down), so the fisheye is used whole,
// without an undistorted crop. Pixel convention as in OpenCV and the simulator: pixel (u, v)
// has its centre at integer (u, v).
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace monoquad {
namespace vo {

// The CameraInfo fields the VO needs.
struct CameraInfo {
  int width = 0;
  int height = 0;
  std::array<double, 9> K{};  // row-major [fx 0 cx; 0 fy cy; 0 0 1]
  std::string distortion_model;  // "equidistant" (k1..k4) or "plumb_bob" (k1 k2 p1 p2 k3)
  std::vector<double> D;
};

// A CameraInfo the VO cannot use; the message names the field.
class CameraError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class Camera {
 public:
  enum class Model { kPlumbBob, kEquidistant };

  // Validates the fields (sizes, finite values, K layout, a distortion one-to-one out to the
  // image corners); throws CameraError naming the bad field.
  static Camera fromInfo(const CameraInfo& info);

  // Pixel of the camera-frame point p_C; nullopt if it lies beyond the largest angle off axis
  // where the lens model is one-to-one (and, for plumb_bob, behind the camera). The pixel may
  // be outside the image: check with inImage().
  // With J, also d project / d p_C there (one evaluation of the lens model for both).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_C, Eigen::Matrix<double, 2, 3>* J = nullptr) const;
  // d project / d p_C (2 x 3) at p_C (valid wherever project() is).
  Eigen::Matrix<double, 2, 3> projectJacobian(const Eigen::Vector3d& p_C) const;
  // Unit bearing of the ray through px (camera frame).
  Eigen::Vector3d unproject(const Eigen::Vector2d& px) const;

  // Whether px lies at least `border` pixels inside the image.
  bool inImage(const Eigen::Vector2d& px, double border = 0.0) const;

  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  Model model() const { return model_; }
  // Largest angle off the optical axis [rad] within which project() answers.
  double maxAngle() const { return max_angle_; }
  // Angle [rad] one pixel spans at the image centre: turns pixel thresholds into angles.
  double pixelAngle() const { return 2.0 / (fx_ + fy_); }

 private:
  // Distorted normalised coordinates of p_C and their Jacobian d md / d p_C.
  Eigen::Vector2d distortPoint(const Eigen::Vector3d& p_C, Eigen::Matrix<double, 2, 3>* J) const;

  int width_ = 0, height_ = 0;
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  Model model_ = Model::kEquidistant;
  std::array<double, 5> d_{};  // equidistant k1..k4 (d_[4] = 0); plumb_bob k1 k2 p1 p2 k3
  double max_angle_ = 0;
  double tan_max_angle_ = 0;  // project()'s angle test without an atan2
};

}  // namespace vo
}  // namespace monoquad
