// Scenario files: parsing, event queries, errors naming the field, the shipped scenarios,
// and the simulation loop built on them (hand-over, event timing, determinism).
#include <cmath>
#include <cstring>
#include <glob.h>

#include <gtest/gtest.h>

#include "monoquad/common/constants.h"
#include "monoquad/sim/scenario.h"
#include "monoquad/sim/simulation.h"
#include "sim_test_util.h"

namespace monoquad {
namespace sim {
namespace {

const char* kFull = R"(
duration: 20.0
world: config/worlds/low_contrast.yaml
motion: {type: hand_hold, origin: [1.0, 2.0, 1.1], yaw0_deg: 90.0, hold_wiggle: 0.02}
release: {on_button: true, delay: 0.5, time: 9.0}
buttons:
  - {time: 6.0, duration: 2.0}
  - {time: 3.0, duration: 0.2}
pushes:
  - {start: 10.0, duration: 1.0, force: [-1.0, 0.0, 0.0]}
  - {start: 10.5, duration: 1.0, force: [0.0, 0.0, -0.5]}
wind:
  - {start: 12.0, duration: 2.0, velocity: [0.0, 1.0, 0.0]}
camera_blackouts:
  - {start: 14.0, duration: 1.0}
)";

TEST(Scenario, ParsesEveryField) {
  const Scenario s = Scenario::fromYaml(kFull, 1);
  EXPECT_DOUBLE_EQ(s.duration, 20.0);
  EXPECT_EQ(s.world, "config/worlds/low_contrast.yaml");
  EXPECT_EQ(s.motion.type, "hand_hold");
  EXPECT_NEAR(s.motion.yaw0, common::kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s.motion.origin.y(), 2.0);
  EXPECT_DOUBLE_EQ(s.releaseTime(), 3.5);  // first press (sorted) + delay, before 9 s
  EXPECT_TRUE(s.buttonPressed(3.1));
  EXPECT_FALSE(s.buttonPressed(3.2));
  EXPECT_TRUE(s.buttonPressed(7.9));
  EXPECT_EQ(s.pushForce(10.7), Eigen::Vector3d(-1.0, 0.0, -0.5));
  EXPECT_EQ(s.pushForce(11.2), Eigen::Vector3d(0.0, 0.0, -0.5));
  EXPECT_EQ(s.pushForce(9.9), Eigen::Vector3d::Zero());
  EXPECT_EQ(s.windVelocity(13.0), Eigen::Vector3d(0.0, 1.0, 0.0));
  EXPECT_TRUE(s.faults.camera(14.5, 0).skipped);
  EXPECT_FALSE(s.faults.camera(15.0, 0).skipped);
}

TEST(Scenario, ErrorsNameTheField) {
  auto message = [](const std::string& yaml) {
    try {
      Scenario::fromYaml(yaml, 1, "bad.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("duration: -1").find("duration"), std::string::npos);
  EXPECT_NE(message("motion: {type: zigzag}").find("motion/type"), std::string::npos);
  EXPECT_NE(message("pushes:\n  - {start: 1, duration: 1, force: [1, 2]}").find("pushes[0]"), std::string::npos);
  EXPECT_NE(message("buttons:\n  - {duration: 1}").find("buttons[0]"), std::string::npos);
  EXPECT_NE(message("duration: [1, 2").find("bad.yaml"), std::string::npos);
  EXPECT_THROW(Scenario::load("/nonexistent.yaml", 1), ScenarioError);
}

TEST(Scenario, ShippedScenariosLoad) {
  glob_t g;
  ASSERT_EQ(glob((testing::sourceFile("config/sim_scenarios/") + "*.yaml").c_str(), 0, nullptr, &g), 0);
  int flights = 0, estimations = 0;
  for (std::size_t i = 0; i < g.gl_pathc; ++i) {
    const std::string path = g.gl_pathv[i];
    const Scenario s = Scenario::load(path, 1);
    if (path.find("estimation_") != std::string::npos) {
      ++estimations;
      EXPECT_TRUE(std::isinf(s.releaseTime())) << path;  // kinematic for the whole run
      // The thesis 4.6 trajectories run 120 s; the planner's quality-trend runs
      // (estimation_edge_spiral, estimation_carpet_helix, docs/planning.md) 60 s.
      const bool trend = path.find("edge_spiral") != std::string::npos || path.find("carpet_helix") != std::string::npos;
      EXPECT_DOUBLE_EQ(s.duration, trend ? 60.0 : 120.0) << path;
    } else {
      ++flights;
      EXPECT_EQ(s.motion.type, "hand_hold") << path;
      EXPECT_LT(s.releaseTime(), s.duration) << path;
      // Held at about 1 m; low_takeoff launches from 0.3 m on flow and range (docs/flow.md).
      const bool low = path.find("low_takeoff") != std::string::npos;
      EXPECT_NEAR(s.motion.origin.z(), low ? 0.3 : 1.0, 0.2) << path;
    }
  }
  globfree(&g);
  // hover, square, circle, figure8, disturbance, vo_dropout, low_contrast, dead_imu_nan, dead_imu_stall,
  // tether_hover, tether_square, tether_supply_loss, battery_hover (docs/power.md), low_takeoff
  // (docs/flow.md), soak (docs/reliability.md)
  EXPECT_EQ(flights, 15);
  EXPECT_EQ(estimations, 7);  // figure8, cube, handheld, spiral, helix, edge_spiral, carpet_helix
}

SimulationParams simParams() {
  SimulationParams p;
  p.dynamics = testing::dynamicsParams();
  return p;
}

TEST(Simulation, EventRatesAndHandOver) {
  const Scenario s = Scenario::fromYaml(kFull, 1);
  Simulation sim(testing::airframe(), s, simParams(), 1);
  int imu = 0, camera = 0, button = 0;
  double last_imu = -1;
  bool released = false;
  Eigen::Vector3d v_release = Eigen::Vector3d::Constant(1e9);
  while (sim.time() < 5.0) {
    const double hover = hoverDelta(sim.dynamics().airframe());
    sim.submitCommand({hover, hover, hover, hover}, true);
    const StepEvents& e = sim.step();
    if (e.imu) {
      if (last_imu >= 0) {
        EXPECT_NEAR(e.imu->t - last_imu, 1.0 / 400, 1e-12);
      }
      last_imu = e.imu->t;
      EXPECT_EQ(e.imu_truth.t, e.imu->t);
      ++imu;
    }
    camera += e.camera_time ? 1 : 0;
    button += e.button ? 1 : 0;
    if (e.released) {
      released = true;
      EXPECT_NEAR(sim.time(), 3.501, 1e-9);  // released at the start of the step from 3.5 s
      v_release = sim.dynamics().state().v_ES;
    }
    EXPECT_EQ(sim.held(), sim.time() <= 3.5 + 1e-9);
  }
  EXPECT_TRUE(released);
  EXPECT_EQ(imu, 2001);  // 0 to 5 s inclusive
  EXPECT_EQ(camera, 201);
  EXPECT_EQ(button, 251);
  EXPECT_LT(v_release.norm(), 0.5);
}

TEST(Simulation, HandKeepsHoldingWhileTheRotorsAreIdle) {
  // A launch the controller refused (motors off) must not drop the vehicle; once the rotors
  // carry half the weight the hand lets go.
  const Scenario s = Scenario::fromYaml(kFull, 1);
  Simulation sim(testing::airframe(), s, simParams(), 1);
  while (sim.time() < 4.5) {
    sim.submitCommand({0.0, 0.0, 0.0, 0.0}, false);
    EXPECT_FALSE(sim.step().released);
  }
  EXPECT_TRUE(sim.held());
  const double hover = hoverDelta(sim.dynamics().airframe());
  bool released = false;
  while (sim.time() < 5.0 && !released) {
    sim.submitCommand({hover, hover, hover, hover}, true);
    released = sim.step().released;
  }
  EXPECT_TRUE(released);
  EXPECT_GT(sim.time(), 4.5);
}

TEST(Simulation, CameraBlackoutSkipsFrames) {
  const Scenario s = Scenario::fromYaml(kFull, 1);  // blackout 14 to 15 s
  SimulationParams params = simParams();
  params.duration = 16.0;
  Simulation sim(testing::airframe(), s, params, 1);
  int in_blackout = 0, after = 0;
  while (!sim.finished()) {
    const StepEvents& e = sim.step();
    if (!e.camera_time) continue;
    in_blackout += *e.camera_time >= 14.0 && *e.camera_time < 15.0 ? 1 : 0;
    after += *e.camera_time >= 15.0 ? 1 : 0;
  }
  EXPECT_EQ(in_blackout, 0);
  EXPECT_EQ(after, 41);  // 15 to 16 s inclusive
}

TEST(Simulation, BitIdenticalForTheSameSeed) {
  const Scenario s = Scenario::fromYaml(kFull, 4);
  auto run = [&](std::uint64_t seed) {
    Simulation sim(testing::airframe(), s, simParams(), seed);
    std::vector<double> log;
    const double hover = hoverDelta(sim.dynamics().airframe());
    for (int k = 0; sim.time() < 6.0; ++k) {
      const double d = hover + 0.01 * std::sin(0.01 * k);
      sim.submitCommand({d, hover, d, hover}, true);
      const StepEvents& e = sim.step();
      if (!e.imu) continue;
      const TruthSample& t = e.imu_truth;
      for (const Eigen::Vector3d* v : {&e.imu->gyro, &e.imu->accel, &t.p_ES, &t.v_ES, &t.omega_S}) {
        log.insert(log.end(), v->data(), v->data() + 3);
      }
      log.insert(log.end(), t.q_ES.coeffs().data(), t.q_ES.coeffs().data() + 4);
    }
    return log;
  };
  const auto a = run(9), b = run(9), c = run(10);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
  EXPECT_NE(a, c);
}

}  // namespace
}  // namespace sim
}  // namespace monoquad
