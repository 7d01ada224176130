// Real-time factor of the simulator alone (no ROS): 1 kHz physics, 400 Hz IMU and the 40 Hz
// camera rendered with the default camera and world, in free flight (the hover scenario with
// a minimal attitude hold standing in for the controller) and carried along the
// estimation_figure8 path. Prints the factor with and without rendering (same-run baseline)
// and the cost per frame.
//   bench_sim_realtime [sim_seconds=20] [source_root]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "monoquad/common/params.h"
#include "monoquad/sim/camera_renderer.h"
#include "monoquad/sim/simulation.h"

using namespace monoquad;

namespace {

std::string sourceRoot(int argc, char** argv) {
  if (argc > 2) return argv[2];
  const std::string here = __FILE__;  // <root>/test/bench/sim_realtime.cpp
  return here.substr(0, here.rfind("/test/bench/"));
}

struct Result {
  double wall = 0.0, sim = 0.0, render = 0.0, z = 0.0;
  int frames = 0;
};

// Hover thrust plus a PD attitude hold (M = -J (k_R e_R + k_w omega), mixed with the airframe's
// mixer): keeps the free-flying body level so the run is a realistic flight.
sim::RotorArray attitudeHold(const common::Airframe& a, const sim::TruthSample& s) {
  const Eigen::Matrix3d R = s.q_ES.toRotationMatrix();
  const Eigen::Matrix3d R_des = Eigen::AngleAxisd(std::atan2(R(1, 0), R(0, 0)), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d E = R_des.transpose() * R - R.transpose() * R_des;
  const Eigen::Vector3d e_R(0.5 * E(2, 1), 0.5 * E(0, 2), 0.5 * E(1, 0));
  const Eigen::Vector3d M = -a.J_S * (100.0 * e_R + 20.0 * s.omega_S);
  Eigen::Vector4d wrench;
  wrench << M, a.mass * 9.80665 / R(2, 2);
  const Eigen::Vector4d T = a.mixer().inverse() * wrench;
  sim::RotorArray d;
  for (int i = 0; i < 4; ++i) d[i] = std::clamp(a.propulsion.deltaForThrust(T(i)), 0.0, 1.0);
  return d;
}

Result run(const std::string& root, const std::string& scenario_name, double seconds, bool render) {
  const common::Airframe airframe =
      common::loadAirframe(root + "/config/airframe.urdf", root + "/config/propulsion.yaml");
  const sim::Scenario scenario = sim::Scenario::load(root + "/config/sim_scenarios/" + scenario_name + ".yaml", 1);
  const auto camera_yaml = common::YamlParamSource::fromFile(root + "/config/camera.yaml");
  common::ParamReader cam_reader(camera_yaml);
  const sim::CameraModel camera = sim::CameraModel::fromParams(cam_reader);
  const sim::RenderSettings settings = sim::RenderSettings::fromParams(cam_reader);
  sim::SimulationParams params;
  params.dynamics.collision_box = sim::collisionBoxFromUrdf(root + "/config/airframe.urdf");
  params.camera_rate = settings.frame_rate;
  params.duration = seconds;
  sim::Simulation simulation(airframe, scenario, params, 1);
  std::unique_ptr<sim::CameraRenderer> renderer;
  if (render) renderer = std::make_unique<sim::CameraRenderer>(camera, sim::World::load(root + "/" + scenario.world), settings, 1);

  using Clock = std::chrono::steady_clock;
  Result r;
  cv::Mat image;
  double pending = -1.0;
  const auto start = Clock::now();
  while (!simulation.finished()) {
    const sim::StepEvents& e = simulation.step();
    if (e.imu) {  // the controller answers every IMU sample
      const auto d = attitudeHold(airframe, e.imu_truth);
      simulation.submitCommand(d, true);
    }
    if (e.camera_time) pending = *e.camera_time;
    if (renderer && pending >= 0.0 && simulation.time() >= renderer->subframeTimes(pending).back() - 1e-9) {
      const auto t0 = Clock::now();
      const auto T_E_C = renderer->subframePoses(
          pending, [&](double ts) { return sim::bodyPose(simulation.truthAt(ts)); }, airframe.T_S_camera);
      renderer->render(T_E_C, pending, image);
      r.render += std::chrono::duration<double>(Clock::now() - t0).count();
      ++r.frames;
      pending = -1.0;
    }
  }
  r.wall = std::chrono::duration<double>(Clock::now() - start).count();
  r.sim = simulation.time();
  r.z = simulation.truthAt(r.sim).p_ES.z();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::stod(argv[1]) : 20.0;
  const std::string root = sourceRoot(argc, argv);
  std::printf("bench_sim_realtime: %.0f s simulated per run, 1 kHz physics, 400 Hz IMU, 40 Hz camera\n", seconds);
  for (const char* scenario : {"hover", "estimation_figure8"}) {
    const Result base = run(root, scenario, seconds, false);
    const Result full = run(root, scenario, seconds, true);
    std::printf("%s (%s, final height %.2f m):\n", scenario,
                std::string(scenario) == "hover" ? "released at 6 s, free flight" : "kinematic", full.z);
    std::printf("  physics + IMU only (baseline):  %7.2f s wall, real-time factor %7.1fx, %.2f us per physics step\n",
                base.wall, base.sim / base.wall, 1e6 * base.wall / (base.sim * 1000.0));
    std::printf("  with camera rendering:          %7.2f s wall, real-time factor %7.1fx (target >= 5x)\n",
                full.wall, full.sim / full.wall);
    std::printf("  rendering: %d frames, %.2f ms per frame (sub-frames, noise, exposure), %.0f%% of the time\n",
                full.frames, 1e3 * full.render / std::max(full.frames, 1), 100.0 * full.render / full.wall);
  }
  return 0;
}
