// Camera projection for the localisation-quality prediction (thesis 6.9): the planner needs
// the pixel of a map point AND its Jacobian d px / d p_C (the H and V of thesis 6.14). An
// interface, so the VO's camera models (include/monoquad/vo/camera.h) can stand in for
// LensCamera once the vo module lands; LensCamera reads the fields of config/camera.yaml
// (the simulator's model, sim/include/monoquad/sim/camera_model.h, which lives in a library
// that links Bullet). Camera optical frame: z out of the lens, x right, y down; pixel (u, v)
// has its centre at integer (u, v), the image spans [-0.5, width - 0.5].
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/params.h"

namespace monoquad {
namespace planning {

class CameraProjection {
 public:
  virtual ~CameraProjection() = default;
  // Pixel of the camera-frame point p_C and d px / d p_C; false when the point is behind the
  // camera, beyond the lens model's one-to-one angle, or more than `border` pixels short of
  // the image edge. px and J are written only when true.
  virtual bool project(const Eigen::Vector3d& p_C, double border, Eigen::Vector2d& px,
                       Eigen::Matrix<double, 2, 3>& J) const = 0;
  // Largest angle off the optical axis [rad] at which any pixel can be seen (image corners).
  virtual double maxViewAngle() const = 0;
};

// Pinhole with "equidistant" (OpenCV fisheye k1..k4) or "plumb_bob" (k1 k2 p1 p2 k3)
// distortion, as sensor_msgs/CameraInfo.
class LensCamera : public CameraProjection {
 public:
  struct Intrinsics {
    int width = 640;
    int height = 480;
    double fx = 365.0, fy = 365.0, cx = 320.8, cy = 241.2;  // [px]
    std::string distortion_model = "equidistant";
    std::vector<double> D{0.0, 0.0, 0.0, 0.0};
  };

  // Validates (positive focal lengths, D of the model's size, a distortion one-to-one out to
  // the image corners); throws common::ParamError naming the field.
  explicit LensCamera(const Intrinsics& intrinsics);
  // width, height, K (row-major 3x3), distortion_model, D, as config/camera.yaml.
  static LensCamera fromParams(common::ParamReader& reader);

  bool project(const Eigen::Vector3d& p_C, double border, Eigen::Vector2d& px,
               Eigen::Matrix<double, 2, 3>& J) const override;
  double maxViewAngle() const override { return max_view_angle_; }
  const Intrinsics& intrinsics() const { return in_; }

 private:
  // Distorted normalised coordinates of m = (x/z, y/z) and d md / d m.
  Eigen::Vector2d distort(const Eigen::Vector2d& m, Eigen::Matrix2d& J) const;

  Intrinsics in_;
  bool equidistant_ = true;
  double max_angle_ = 0;       // [rad] where the distortion stops being one-to-one
  double max_tan2_ = 0;        // tan^2(max_angle_)
  double max_view_angle_ = 0;  // [rad] of the farthest image corner
};

}  // namespace planning
}  // namespace monoquad
