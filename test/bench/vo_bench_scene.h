// What the VO benchmarks share: a simulator scenario's trajectory rendered with the
// simulator's camera (seed 1), the VO's camera from the same CameraInfo, and vo.yaml's
// settings with the URDF's camera extrinsics.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "monoquad/common/airframe.h"
#include "monoquad/common/params.h"
#include "monoquad/sim/camera_renderer.h"
#include "monoquad/sim/scenario.h"
#include "monoquad/sim/trajectory.h"
#include "monoquad/vo/odometry.h"
#include "../vo/sim_camera_info.h"

namespace monoquad {
namespace vo {
namespace bench {

// The repository root (this file is in test/bench/).
inline std::string sourceRoot() {
  const std::string file = __FILE__;
  return file.substr(0, file.rfind("/test/bench/"));
}

struct BenchScene {
  // frame_rate: overrides camera.yaml's render/frame_rate [Hz].
  BenchScene(const std::string& scenario_path, const std::string& camera_path, const std::string& vo_path,
             std::optional<double> frame_rate = std::nullopt)
      : root(sourceRoot()),
        scenario(sim::Scenario::load(scenario_path, 1)),
        airframe(common::loadAirframe(root + "/config/airframe.urdf", root + "/config/propulsion.yaml")),
        trajectory(sim::makeTrajectory(scenario.motion)) {
    const auto world = sim::World::load(scenario.world.front() == '/' ? scenario.world : root + "/" + scenario.world);
    const auto cam_src = common::YamlParamSource::fromFile(camera_path);
    common::ParamReader cam_reader(cam_src);
    sim_camera = sim::CameraModel::fromParams(cam_reader);
    render_settings = sim::RenderSettings::fromParams(cam_reader);
    if (frame_rate) render_settings.frame_rate = *frame_rate;
    renderer = std::make_unique<sim::CameraRenderer>(sim_camera, world, render_settings, 1);

    camera = std::make_unique<Camera>(Camera::fromInfo(test::toInfo(sim_camera)));
    const auto vo_src = common::YamlParamSource::fromFile(vo_path);
    common::ParamReader vo_reader(vo_src);
    settings = OdometrySettings::fromParams(vo_reader);
    settings.T_SC = airframe.T_S_camera;
  }

  // The true state at t and the image rendered from it (not timed by the callers).
  sim::KinematicState render(double t, cv::Mat& image, Eigen::Isometry3d& T_ES) {
    const sim::KinematicState s = trajectory->at(t);
    T_ES = Eigen::Isometry3d::Identity();
    T_ES.linear() = s.q_ES.toRotationMatrix();
    T_ES.translation() = s.p_ES;
    renderer->render({Eigen::Isometry3d(T_ES * airframe.T_S_camera)}, t, image);
    return s;
  }

  std::string root;
  sim::Scenario scenario;
  common::Airframe airframe;
  std::unique_ptr<sim::Trajectory> trajectory;
  sim::CameraModel sim_camera;
  sim::RenderSettings render_settings;
  std::unique_ptr<sim::CameraRenderer> renderer;
  std::unique_ptr<Camera> camera;
  OdometrySettings settings;
};

}  // namespace bench
}  // namespace vo
}  // namespace monoquad
