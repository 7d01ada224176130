// Shared fixtures of the planning tests: the default fisheye, the URDF camera mount and
// synthetic floor maps.
#pragma once

#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "monoquad/planning/quality.h"

namespace monoquad {
namespace planning {
namespace test {

inline vo::CameraInfo cameraInfo(const std::string& model, const std::vector<double>& D) {
  vo::CameraInfo in;
  in.width = 640;
  in.height = 480;
  in.K = {365.0, 0.0, 320.8, 0.0, 365.0, 241.2, 0.0, 0.0, 1.0};
  in.distortion_model = model;
  in.D = D;
  return in;
}

// config/camera.yaml's lens.
inline vo::Camera defaultFisheye() {
  return vo::Camera::fromInfo(cameraInfo("equidistant", {-0.012, 0.018, -0.009, 0.0015}));
}

inline vo::Camera plainPinhole() { return vo::Camera::fromInfo(cameraInfo("plumb_bob", {0, 0, 0, 0, 0})); }

// config/airframe.urdf camera_joint: xyz 0 0 -0.03, rpy pi 0 -pi/2.
inline Eigen::Matrix3d mountR_SC() {
  return (Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}
inline Eigen::Vector3d mountP_SC() { return {0.0, 0.0, -0.03}; }

// Points on the floor (z = 0) on a jittered grid over [x0, x1] x [y0, y1]; first seen from
// `first_view_height` straight above (0: unknown).
inline std::vector<MapPoint> floorPatch(double x0, double x1, double y0, double y1, double cell, double sigma,
                                        unsigned seed = 1, double first_view_height = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3 * cell, 0.3 * cell);
  std::vector<MapPoint> map;
  for (double x = x0; x <= x1 + 1e-9; x += cell) {
    for (double y = y0; y <= y1 + 1e-9; y += cell) {
      MapPoint m;
      m.p_E = {x + jitter(rng), y + jitter(rng), 0.0};
      m.cov_E = sigma * sigma * Eigen::Matrix3d::Identity();
      if (first_view_height > 0) m.first_view_E = m.p_E + Eigen::Vector3d(0, 0, first_view_height);
      map.push_back(m);
    }
  }
  return map;
}

}  // namespace test
}  // namespace planning
}  // namespace monoquad
