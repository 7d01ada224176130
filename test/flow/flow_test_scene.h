// Test fixture of the flow tests and benchmark: the simulator's renderer as the narrow
// downward flow camera (64 x 64 px, 21 deg field of view, pinhole; sensor noise on) over a
// generated feature-rich floor or a uniform one, flown along a scripted body motion.
#pragma once

#include <cmath>
#include <memory>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "monoquad/common/rotation.h"
#include "monoquad/flow/optical_flow.h"
#include "monoquad/sim/camera_renderer.h"
#include "monoquad/sim/world.h"
#include "../support/rich_floor.h"

namespace monoquad {
namespace flow {
namespace test {

constexpr int kFlowImageSize = 64;
constexpr double kFlowFovDeg = 21.0;

inline sim::CameraModel flowCamera() {
  sim::CameraModel c;
  c.width = c.height = kFlowImageSize;
  c.fx = c.fy = 0.5 * kFlowImageSize / std::tan(0.5 * kFlowFovDeg * M_PI / 180.0);
  c.cx = c.cy = 0.5 * (kFlowImageSize - 1);
  c.distortion_model = "plumb_bob";
  c.D = {0, 0, 0, 0, 0};
  c.validate();
  return c;
}

inline FlowParams flowParams() {
  const sim::CameraModel c = flowCamera();
  FlowParams p;
  p.camera = Intrinsics{c.fx, c.fy, c.cx, c.cy, c.width, c.height};
  return p;
}

using test_support::richFloor;

// A texture-less floor: uniform mid grey (only the sensor noise moves).
inline std::shared_ptr<const sim::World> blankFloor() {
  static const std::shared_ptr<const sim::World> world = sim::World::fromTexture(
      cv::Mat(800, 800, CV_8UC1, cv::Scalar(128)), 0.01, Eigen::Vector2d(-4.0, 4.0));
  return world;
}

// Body pose at time t: p_ES(t) = p0 + v_E t, R_ES(t) = R0 exp(omega_S t) (constant body rate).
struct Motion {
  Eigen::Vector3d p0 = Eigen::Vector3d(0.0, 0.0, 1.5);
  Eigen::Vector3d v_E = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega_S = Eigen::Vector3d::Zero();

  Eigen::Matrix3d R_ES(double t) const { return R0 * common::expSO3(omega_S * t); }
  Eigen::Vector3d p_ES(double t) const { return p0 + v_E * t; }
  Eigen::Vector3d v_S(double t) const { return R_ES(t).transpose() * v_E; }
};

class FlowScene {
 public:
  explicit FlowScene(std::shared_ptr<const sim::World> world = richFloor(), std::uint64_t seed = 1)
      : R_SC_(flowParams().R_SC), renderer_(flowCamera(), std::move(world), sim::RenderSettings(), seed) {}

  // The camera (at the body origin) of the body pose at t.
  Eigen::Isometry3d cameraPose(const Motion& m, double t) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = m.R_ES(t) * R_SC_;
    T.translation() = m.p_ES(t);
    return T;
  }
  // Range along the optical axis to the floor z = 0.
  double range(const Motion& m, double t) const {
    const Eigen::Isometry3d T = cameraPose(m, t);
    return -T.translation().z() / T.linear().col(2).z();
  }
  cv::Mat render(const Motion& m, double t) {
    cv::Mat image;
    renderer_.render({cameraPose(m, t)}, t, image);
    return image;
  }

 private:
  Eigen::Matrix3d R_SC_;
  sim::CameraRenderer renderer_;
};

}  // namespace test
}  // namespace flow
}  // namespace monoquad
