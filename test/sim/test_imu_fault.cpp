// Scenario imu_faults, the older key of the imu_nan and imu_stall faults (a dead IMU for the controller's failsafe tests): parsing, errors naming
// the field, NaN and stalled samples in the simulation, the noise streams unchanged by them.
#include <cmath>

#include <gtest/gtest.h>

#include "monoquad/sim/scenario.h"
#include "monoquad/sim/simulation.h"
#include "sim_test_util.h"

namespace monoquad {
namespace sim {
namespace {

const char* kHeld = R"(
duration: 2.0
motion: {type: hand_hold, origin: [0.0, 0.0, 1.0]}
)";

std::string withFaults(const std::string& faults) { return std::string(kHeld) + "imu_faults:\n" + faults; }

TEST(ImuFault, ParsedAndQueried) {
  const Scenario s = Scenario::fromYaml(
      withFaults("  - {start: 0.5, duration: 0.25, kind: nan}\n  - {start: 1.0, duration: 0.5, kind: stall}\n"), 1);
  ASSERT_EQ(s.faults.windows().size(), 2u);
  EXPECT_FALSE(s.faults.imu(0.49, 0).nan);
  EXPECT_TRUE(s.faults.imu(0.5, 0).nan);
  EXPECT_FALSE(s.faults.imu(0.5, 0).stall);
  EXPECT_FALSE(s.faults.imu(0.75, 0).nan);  // [start, start + duration)
  EXPECT_TRUE(s.faults.imu(1.2, 0).stall);
  EXPECT_FALSE(s.faults.imu(1.2, 0).nan);
  EXPECT_TRUE(Scenario::fromYaml(kHeld, 1).faults.empty());
}

TEST(ImuFault, BadEntriesNameTheField) {
  auto message = [](const std::string& faults) {
    try {
      Scenario::fromYaml(withFaults(faults), 1, "bad.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("  - {start: 1, duration: 1, kind: frozen}\n").find("imu_faults[0]: 'kind'"), std::string::npos);
  EXPECT_NE(message("  - {start: 1, duration: 1}\n").find("imu_faults[0]"), std::string::npos);
  EXPECT_NE(message("  - {duration: 1, kind: nan}\n").find("imu_faults[0]"), std::string::npos);
}

TEST(ImuFault, NanAndStalledSamplesLeaveTheNoiseStreamsAlone) {
  SimulationParams p;
  p.dynamics = testing::dynamicsParams();
  const Scenario clean = Scenario::fromYaml(kHeld, 1);
  const Scenario faulty = Scenario::fromYaml(
      withFaults("  - {start: 0.5, duration: 0.25, kind: nan}\n  - {start: 1.0, duration: 0.5, kind: stall}\n"), 1);
  Simulation a(testing::airframe(), clean, p, 7), b(testing::airframe(), faulty, p, 7);
  int nan = 0, stalled = 0, compared = 0;
  while (!a.finished()) {
    const StepEvents& ea = a.step();
    const StepEvents& eb = b.step();
    ASSERT_EQ(ea.imu.has_value(), eb.imu.has_value());
    if (!ea.imu) continue;
    EXPECT_FALSE(ea.imu_stalled);
    const double t = eb.imu->t;
    const bool in_nan = t >= 0.5 && t < 0.75, in_stall = t >= 1.0 && t < 1.5;
    EXPECT_EQ(eb.imu_stalled, in_stall) << t;
    if (in_nan) {
      EXPECT_TRUE(std::isnan(eb.imu->gyro.x()) && std::isnan(eb.imu->accel.z())) << t;
      ++nan;
    } else {
      EXPECT_EQ(eb.imu->gyro, ea.imu->gyro) << t;  // the held body does not feel the fault
      EXPECT_EQ(eb.imu->accel, ea.imu->accel) << t;
      ++compared;
    }
    stalled += eb.imu_stalled ? 1 : 0;
  }
  EXPECT_EQ(nan, 100);      // 0.25 s at 400 Hz
  EXPECT_EQ(stalled, 200);  // 0.5 s
  EXPECT_GT(compared, 500);
}

}  // namespace
}  // namespace sim
}  // namespace monoquad
