// The scenario's fault windows (sim/faults.h, docs/sim.md "Faults"): parsing and errors naming
// the entry, each kind's effect on the queries, the seeded random ones (dropped frames, IMU noise
// and jitter) independent of the query order, and their effect in the simulation loop.
#include <cmath>
#include <glob.h>
#include <string>

#include <opencv2/core.hpp>

#include <gtest/gtest.h>

#include "monoquad/sim/scenario.h"
#include "monoquad/sim/simulation.h"
#include "monoquad/sim/vo_emulator.h"
#include "render_test_util.h"
#include "sim_test_util.h"

namespace monoquad {
namespace sim {
namespace {

const char* kHeld = R"(
duration: 3.0
motion: {type: hand_hold, origin: [0.0, 0.0, 1.0]}
)";

Scenario withFaults(const std::string& faults, std::uint64_t seed = 1) {
  return Scenario::fromYaml(std::string(kHeld) + "faults:\n" + faults, seed);
}

std::string errorOf(const std::string& faults) {
  try {
    withFaults(faults);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Faults, EveryKindParses) {
  const Scenario s = withFaults(R"(
  - {kind: camera_blackout, start: 1.0, duration: 0.5}
  - {kind: camera_frozen, start: 1.0, duration: 0.5}
  - {kind: camera_drop, start: 1.0, duration: 0.5}
  - {kind: exposure_step, start: 1.0, duration: 0.5, gain: 0.5}
  - {kind: exposure_hunting, start: 1.0, duration: 0.5, amplitude: 2.0, period: 1.0}
  - {kind: motion_blur, start: 1.0, duration: 0.5, exposure: 0.02}
  - {kind: imu_nan, start: 1.0, duration: 0.5}
  - {kind: imu_stall, start: 1.0, duration: 0.5}
  - {kind: imu_bias, start: 1.0, duration: 0.5, gyro: [0.01, 0, 0], accel: [0, 0, 0.2]}
  - {kind: imu_noise, start: 1.0, duration: 0.5, gyro_sigma: 0.05, accel_sigma: 0.5}
  - {kind: imu_jitter, start: 1.0, duration: 0.5, max: 0.001}
  - {kind: imu_time_jump, start: 1.0, duration: 0.5, offset: 0.01}
  - {kind: vo_latency, start: 1.0, duration: 0.5, latency: 0.1}
  - {kind: push, start: 1.0, duration: 0.5, force: [1, 0, 0]}
  - {kind: wind, start: 1.0, duration: 0.5, velocity: [0, 2, 0]}
  - {kind: rotor_loss, start: 1.0, duration: 0.5, rotor: 2, loss: 0.15}
)");
  ASSERT_EQ(s.faults.windows().size(), 16u);
  for (std::size_t i = 0; i < s.faults.windows().size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(s.faults.windows()[i].kind), i) << faultKindName(s.faults.windows()[i].kind);
  }
  EXPECT_DOUBLE_EQ(s.faults.windows()[2].value, 0.3);  // camera_drop's default probability
  EXPECT_DOUBLE_EQ(s.faults.windows()[5].vo_quality, 0.5);
}

TEST(Faults, ErrorsNameTheEntry) {
  EXPECT_NE(errorOf("  - {kind: smoke, start: 1, duration: 1}\n").find("faults[0]: unknown 'kind' 'smoke'"), std::string::npos);
  EXPECT_NE(errorOf("  - {kind: exposure_step, start: 1, duration: 1}\n").find("faults[0]: needs 'gain'"), std::string::npos);
  EXPECT_NE(errorOf("  - {kind: camera_drop, start: 1, duration: 1, probability: 1.5}\n").find("'probability'"),
            std::string::npos);
  EXPECT_NE(errorOf("  - {kind: rotor_loss, start: 1, duration: 1, rotor: 4, loss: 0.1}\n").find("'rotor'"),
            std::string::npos);
  EXPECT_NE(errorOf("  - {kind: push, start: 1, duration: 1, force: [1, 2]}\n").find("faults[0]: 'force'"),
            std::string::npos);
  EXPECT_NE(errorOf("  - {kind: imu_nan, duration: 1}\n").find("faults[0]"), std::string::npos);
}

TEST(Faults, OlderKeysAreWindowsToo) {
  const Scenario s = Scenario::fromYaml(std::string(kHeld) + R"(
pushes: [{start: 1.0, duration: 1.0, force: [1, 0, 0]}]
wind: [{start: 1.0, duration: 1.0, velocity: [0, 1, 0]}]
camera_blackouts: [{start: 1.0, duration: 1.0}]
imu_faults: [{start: 1.0, duration: 1.0, kind: stall}]
faults: [{kind: push, start: 1.5, duration: 1.0, force: [0, 0, -1]}]
)",
                                        1);
  EXPECT_EQ(s.pushForce(1.6), Eigen::Vector3d(1.0, 0.0, -1.0));
  EXPECT_EQ(s.windVelocity(1.0), Eigen::Vector3d(0.0, 1.0, 0.0));
  EXPECT_TRUE(s.faults.camera(1.2, 3).skipped);
  EXPECT_TRUE(s.faults.imu(1.9, 3).stall);
  EXPECT_FALSE(s.faults.imu(2.0, 3).stall);
}

TEST(Faults, CameraQueries) {
  const Scenario s = withFaults(R"(
  - {kind: camera_frozen, start: 1.0, duration: 0.5}
  - {kind: exposure_step, start: 1.0, duration: 0.5, gain: 2.0}
  - {kind: exposure_hunting, start: 2.0, duration: 1.0, amplitude: 2.0, period: 1.0}
  - {kind: motion_blur, start: 1.2, duration: 0.1, exposure: 0.02, vo_quality: 0.4}
  - {kind: vo_latency, start: 2.0, duration: 0.1, latency: 0.1}
)");
  EXPECT_TRUE(s.faults.camera(1.0, 0).frozen);
  EXPECT_FALSE(s.faults.camera(1.5, 0).frozen);
  EXPECT_DOUBLE_EQ(s.faults.camera(1.1, 0).exposure_gain, 2.0);
  EXPECT_DOUBLE_EQ(s.faults.camera(1.1, 0).vo_quality, 0.8);  // exposure_step's default
  EXPECT_DOUBLE_EQ(s.faults.camera(1.25, 0).vo_quality, 0.8 * 0.4);
  EXPECT_DOUBLE_EQ(s.faults.camera(1.25, 0).blur_exposure, 0.02);
  EXPECT_NEAR(s.faults.camera(2.25, 0).exposure_gain, 2.0, 1e-12);  // sin = 1: x amplitude
  EXPECT_NEAR(s.faults.camera(2.75, 0).exposure_gain, 0.5, 1e-12);  // sin = -1: / amplitude
  EXPECT_DOUBLE_EQ(s.faults.camera(2.05, 0).extra_latency, 0.1);
  EXPECT_DOUBLE_EQ(s.faults.camera(2.15, 0).extra_latency, 0.0);
  EXPECT_FALSE(s.faults.camera(1.1, 0).skipped);
}

TEST(Faults, DroppedFramesSeededAtTheirRate) {
  const Scenario a = withFaults("  - {kind: camera_drop, start: 0.0, duration: 100.0, probability: 0.3}\n", 5);
  const Scenario b = withFaults("  - {kind: camera_drop, start: 0.0, duration: 100.0, probability: 0.3}\n", 6);
  int dropped = 0, differ = 0;
  constexpr int kFrames = 4000;
  for (int j = kFrames - 1; j >= 0; --j) {  // any query order
    const bool d = a.faults.camera(j / 40.0, j).skipped;
    dropped += d ? 1 : 0;
    differ += d != b.faults.camera(j / 40.0, j).skipped ? 1 : 0;
    EXPECT_EQ(d, a.faults.camera(j / 40.0, j).skipped);
  }
  EXPECT_NEAR(dropped / static_cast<double>(kFrames), 0.3, 0.03);
  EXPECT_GT(differ, 500);  // another seed, other frames
}

TEST(Faults, ImuQueries) {
  const Scenario s = withFaults(R"(
  - {kind: imu_bias, start: 1.0, duration: 1.0, gyro: [0.01, 0, 0], accel: [0, 0, 0.2]}
  - {kind: imu_noise, start: 2.0, duration: 10.0, gyro_sigma: 0.05, accel_sigma: 0.5}
  - {kind: imu_jitter, start: 1.0, duration: 1.0, max: 0.001}
  - {kind: imu_time_jump, start: 3.0, duration: 0.1, offset: 0.01}
)");
  EXPECT_EQ(s.faults.imu(1.5, 600).gyro_offset, Eigen::Vector3d(0.01, 0.0, 0.0));
  EXPECT_EQ(s.faults.imu(1.5, 600).accel_offset, Eigen::Vector3d(0.0, 0.0, 0.2));
  EXPECT_EQ(s.faults.imu(0.9, 360).gyro_offset, Eigen::Vector3d::Zero());
  double max_jitter = 0.0;
  for (int k = 400; k < 800; ++k) max_jitter = std::max(max_jitter, std::abs(s.faults.imu(k / 400.0, k).stamp_offset));
  EXPECT_LE(max_jitter, 0.001);
  EXPECT_GT(max_jitter, 0.0009);
  EXPECT_DOUBLE_EQ(s.faults.imu(3.05, 1220).stamp_offset, -0.01);
  EXPECT_DOUBLE_EQ(s.faults.imu(3.1, 1240).stamp_offset, 0.0);
  double sum2 = 0.0;
  constexpr int kSamples = 3200;
  for (int k = 0; k < kSamples; ++k) sum2 += s.faults.imu(2.0 + k / 400.0, 800 + k).accel_offset.squaredNorm();
  EXPECT_NEAR(std::sqrt(sum2 / (3 * kSamples)), 0.5, 0.03);
  EXPECT_EQ(s.faults.imu(2.5, 1000).accel_offset, s.faults.imu(2.5, 1000).accel_offset);
}

TEST(Faults, SimulationAppliesThem) {
  SimulationParams p;
  p.dynamics = testing::dynamicsParams();
  const Scenario clean = Scenario::fromYaml(kHeld, 1);
  const Scenario faulty = withFaults(R"(
  - {kind: imu_bias, start: 1.0, duration: 0.5, accel: [0, 0, 0.2]}
  - {kind: imu_jitter, start: 2.0, duration: 0.5, max: 0.001}
  - {kind: camera_drop, start: 0.0, duration: 3.0, probability: 0.3}
)");
  Simulation a(testing::airframe(), clean, p, 7), b(testing::airframe(), faulty, p, 7);
  int frames_a = 0, frames_b = 0, biased = 0, jittered = 0;
  while (!a.finished()) {
    const StepEvents& ea = a.step();
    const StepEvents& eb = b.step();
    frames_a += ea.camera_time ? 1 : 0;
    frames_b += eb.camera_time ? 1 : 0;
    if (!ea.imu) continue;
    EXPECT_EQ(ea.imu_stamp, ea.imu->t);
    const double t = ea.imu->t;
    if (t >= 1.0 && t < 1.5) {
      EXPECT_NEAR((eb.imu->accel - ea.imu->accel).z(), 0.2, 1e-12);
      ++biased;
    } else {
      EXPECT_EQ(eb.imu->accel, ea.imu->accel);  // the held body does not feel the fault
    }
    EXPECT_EQ(eb.imu->t, t);  // the truth's time; only the stamp moves
    if (eb.imu_stamp != t) {
      EXPECT_TRUE(t >= 2.0 && t < 2.5) << t;
      EXPECT_LE(std::abs(eb.imu_stamp - t), 0.001);
      ++jittered;
    }
  }
  EXPECT_EQ(biased, 200);
  EXPECT_GT(jittered, 190);
  EXPECT_NEAR(frames_a, 120, 1);
  EXPECT_NEAR(frames_b, 0.7 * frames_a, 15);
}

TEST(Faults, RotorLossTurnsTheFreeBody) {
  SimulationParams p;
  p.dynamics = testing::dynamicsParams();
  const std::string free = "duration: 0.3\nmotion: {type: hand_hold, origin: [0.0, 0.0, 1.0], held: false}\n";
  const Scenario clean = Scenario::fromYaml(free, 1);
  const Scenario faulty = Scenario::fromYaml(free + "faults: [{kind: rotor_loss, start: 0.0, duration: 1.0, rotor: 0, loss: 0.15}]\n", 1);
  Simulation a(testing::airframe(), clean, p, 7), b(testing::airframe(), faulty, p, 7);
  const double d = 0.6;
  while (!a.finished()) {
    a.submitCommand({d, d, d, d}, true);
    b.submitCommand({d, d, d, d}, true);
    a.step();
    b.step();
  }
  const double balanced = a.dynamics().state().omega_S.head<2>().norm();
  EXPECT_GT(b.dynamics().state().omega_S.head<2>().norm(), 0.1 + 10.0 * balanced);  // the weak rotor tips it
}

TEST(Faults, RendererExposureAndBlur) {
  const Scenario s = withFaults(R"(
  - {kind: exposure_step, start: 1.0, duration: 1.0, gain: 0.5}
  - {kind: motion_blur, start: 2.0, duration: 1.0, exposure: 0.03}
)");
  const cv::Mat grey(64, 64, CV_8UC1, cv::Scalar(100));
  CameraRenderer renderer(testing::pinhole(32, 24, 20.0), World::fromTexture(grey, 0.1, Eigen::Vector2d(-3.2, 3.2)),
                          testing::cleanSettings(), 1);
  renderer.setFaults(&s.faults);
  Eigen::Isometry3d T_E_C = Eigen::Isometry3d::Identity();
  T_E_C.linear() = Eigen::AngleAxisd(common::kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_E_C.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  cv::Mat image;
  renderer.render({T_E_C}, 0.5, image);
  const double nominal = cv::mean(image)[0];
  renderer.render({T_E_C}, 1.5, image);
  EXPECT_NEAR(cv::mean(image)[0], 0.5 * nominal, 1.0);
  EXPECT_EQ(renderer.subframeTimes(0.5).size(), 1u);
  const std::vector<double> blurred = renderer.subframeTimes(2.5);
  ASSERT_EQ(blurred.size(), static_cast<std::size_t>(CameraRenderer::kBlurSubframes));
  EXPECT_NEAR(blurred.back() - blurred.front(), 0.03 * 7.0 / 8.0, 1e-12);  // spread over the 30 ms
}

TEST(Faults, MatrixScenariosLoad) {
  glob_t g;
  ASSERT_EQ(glob((testing::sourceFile("config/sim_scenarios/faults/") + "*.yaml").c_str(), 0, nullptr, &g), 0);
  EXPECT_GE(g.gl_pathc, 30u);
  for (std::size_t i = 0; i < g.gl_pathc; ++i) {
    const Scenario sc = Scenario::load(g.gl_pathv[i], 1);
    EXPECT_FALSE(sc.faults.empty() && std::string(g.gl_pathv[i]).find("textureless") == std::string::npos) << g.gl_pathv[i];
  }
  globfree(&g);
}

TEST(Faults, EmulatedVoSeesAFrozenImageAsNoMotion) {
  VoEmulatorParams params;
  params.position_sigma = 0.0;
  params.orientation_sigma = 0.0;
  VoEmulator vo(params, Eigen::Isometry3d::Identity(), [](double, double) { return 1.0; }, Footprint{});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(common::kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();  // camera down
  std::optional<Eigen::Vector3d> frozen_at;
  for (int j = 0; j < 60; ++j) {
    T.translation() = Eigen::Vector3d(0.01 * j, 0.0, 1.0);
    VoFrameInput in;
    in.t = j / 40.0;
    in.T_E_S = T;
    in.frozen = j >= 40;
    const VoOutput out = vo.processFrame(in);
    if (j >= 30) {
      ASSERT_TRUE(out.has_pose) << j;
    }
    if (j == 40) frozen_at = out.T_V_B.translation();
    if (j > 40) {
      EXPECT_NEAR((out.T_V_B.translation() - *frozen_at).norm(), 0.0, 1e-9) << j;
    }
  }
  VoFrameInput in;
  in.t = 61 / 40.0;
  in.T_E_S = T;
  in.quality_factor = 0.1;  // e.g. motion blur, below quality_lost
  EXPECT_FALSE(vo.processFrame(in).has_pose);
}

}  // namespace
}  // namespace sim
}  // namespace monoquad
