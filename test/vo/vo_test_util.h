// Shared test fixtures of the VO tests: the default camera (config/camera.yaml), and the
// simulator's renderer over a generated feature-rich floor, so the tests see the images the
// simulator gives the VO (lens, pyramid sampling, vignetting, sensor noise).
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "monoquad/common/params.h"
#include "monoquad/sim/camera_renderer.h"
#include "monoquad/sim/world.h"
#include "monoquad/vo/camera.h"
#include "../support/rich_floor.h"
#include "sim_camera_info.h"

namespace monoquad {
namespace vo {
namespace test {

inline sim::CameraModel defaultSimCamera() {
  const auto src = common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/camera.yaml");
  common::ParamReader reader(src);
  return sim::CameraModel::fromParams(reader);
}

inline Camera defaultCamera() { return Camera::fromInfo(toInfo(defaultSimCamera())); }

// T_WC of a camera at p_WC looking straight down (image x = world -y, image y = world -x, the
// airframe's mounting), then rotated by roll/pitch/yaw of the body [rad].
inline Eigen::Isometry3d downwardPose(const Eigen::Vector3d& p_WC, double roll = 0, double pitch = 0,
                                      double yaw = 0) {
  Eigen::Matrix3d R_SC;
  R_SC << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  const Eigen::Matrix3d R_ES = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_ES * R_SC;
  T.translation() = p_WC;
  return T;
}

using test_support::richFloor;

// Renders the floor with the default camera and render settings (sensor noise included).
class Scene {
 public:
  explicit Scene(std::uint64_t seed = 1, sim::RenderSettings settings = defaultSettings())
      : sim_camera_(defaultSimCamera()), renderer_(sim_camera_, richFloor(), settings, seed) {}

  static sim::RenderSettings defaultSettings() {
    const auto src = common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/camera.yaml");
    common::ParamReader reader(src);
    return sim::RenderSettings::fromParams(reader);
  }

  cv::Mat render(const Eigen::Isometry3d& T_WC, double t = 0.0) {
    cv::Mat image;
    renderer_.render({T_WC}, t, image);
    return image;
  }
  sim::CameraRenderer& renderer() { return renderer_; }

  // Ground point (z = 0) seen along camera bearing f from T_WC.
  static Eigen::Vector3d groundPoint(const Eigen::Isometry3d& T_WC, const Eigen::Vector3d& f_C) {
    const Eigen::Vector3d d = T_WC.linear() * f_C;
    return T_WC.translation() - T_WC.translation().z() / d.z() * d;
  }

 private:
  sim::CameraModel sim_camera_;
  sim::CameraRenderer renderer_;
};

}  // namespace test
}  // namespace vo
}  // namespace monoquad
