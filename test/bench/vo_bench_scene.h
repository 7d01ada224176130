// What the VO benchmarks share: a simulator scenario's trajectory rendered with the
// simulator's camera (seed 1; motion blur over the camera file's sub-frames), the VO's camera
// from the CameraInfo quad_sim publishes (with the file's calibration error), the IMU
// orientation at the published stamp (the file's time offset), and vo.yaml's settings with the
// URDF's camera extrinsics.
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
  // frame_rate: overrides camera.yaml's render/frame_rate [Hz]; world_path: the scenario's world.
  BenchScene(const std::string& scenario_path, const std::string& camera_path, const std::string& vo_path,
             std::optional<double> frame_rate = std::nullopt, const std::string& world_path = "")
      : root(sourceRoot()),
        scenario(sim::Scenario::load(scenario_path, 1)),
        airframe(common::loadAirframe(root + "/config/airframe.urdf", root + "/config/propulsion.yaml")),
        trajectory(sim::makeTrajectory(scenario.motion)) {
    const std::string world_file = world_path.empty() ? scenario.world : world_path;
    world_name = world_file;
    const auto world = sim::World::load(world_file.front() == '/' ? world_file : root + "/" + world_file);
    const auto cam_src = common::YamlParamSource::fromFile(camera_path);
    common::ParamReader cam_reader(cam_src);
    sim_camera = sim::CameraModel::fromParams(cam_reader);
    render_settings = sim::RenderSettings::fromParams(cam_reader);
    if (frame_rate) render_settings.frame_rate = *frame_rate;
    renderer = std::make_unique<sim::CameraRenderer>(sim_camera, world, render_settings, 1);

    published = sim::PublishedCamera::fromParams(cam_reader, sim_camera);
    camera = std::make_unique<Camera>(Camera::fromInfo(test::toInfo(published.info)));
    const auto vo_src = common::YamlParamSource::fromFile(vo_path);
    common::ParamReader vo_reader(vo_src);
    settings = OdometrySettings::fromParams(vo_reader);
    settings.T_SC = airframe.T_S_camera;
  }

  // The true state at t (the middle of the exposure) and the image rendered from it (not
  // timed by the callers).
  sim::KinematicState render(double t, cv::Mat& image, Eigen::Isometry3d& T_ES) {
    const sim::KinematicState s = trajectory->at(t);
    T_ES = sim::bodyPose(s);
    const auto T_EC = renderer->subframePoses(
        t, [this](double ts) { return sim::bodyPose(trajectory->at(ts)); }, airframe.T_S_camera);
    renderer->render(T_EC, t, image);
    return s;
  }
  // The image's stamp and the IMU orientation there (what the node gives the VO).
  double stamp(double t) const { return published.stamp(t); }
  Eigen::Quaterniond imuOrientation(double t) const { return trajectory->at(published.stamp(t)).q_ES; }


  std::string root;
  std::string world_name;
  sim::Scenario scenario;
  common::Airframe airframe;
  std::unique_ptr<sim::Trajectory> trajectory;
  sim::CameraModel sim_camera;
  sim::RenderSettings render_settings;
  sim::PublishedCamera published;
  std::unique_ptr<sim::CameraRenderer> renderer;
  std::unique_ptr<Camera> camera;
  OdometrySettings settings;
};

}  // namespace bench
}  // namespace vo
}  // namespace monoquad
