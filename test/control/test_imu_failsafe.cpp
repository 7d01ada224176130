// The IMU failsafe (docs/control.md "IMU failsafe"): bad, marked or missing IMU samples are
// bridged with the last command for less than imu/timeout, then the motors go off and the
// controller disarms, in every state; the IMU coming back does not re-arm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "closed_loop.h"

using namespace monoquad;
using namespace monoquad::control;
using namespace monoquad::control::test;

namespace {

constexpr double kPeriod = ClosedLoop::kImuPeriod;

PlantConfig plant() {
  PlantConfig c;
  c.gyro_noise = 0.005;
  c.accel_noise = 0.05;
  return c;
}

ImuSample nanSample(double t) {
  ImuSample s;
  s.t = t;
  s.omega_S.x() = std::nan("");
  return s;
}

bool motorsOff(const MotorOutput& out) {
  for (float d : out.delta) {
    if (d != 0.f) return false;
  }
  return !out.armed;
}

// Feeds samples made by `make` every IMU period from the loop's time on; returns the index of
// the first motors-off command (-1: none within n).
template <typename Make>
int firstOff(ClosedLoop& loop, int n, Make make, const MotorOutput& held) {
  for (int k = 0; k < n; ++k) {
    const ImuSample s = make(loop.time() + k * kPeriod);
    const MotorOutput out = loop.controller().step(s);
    EXPECT_EQ(out.t, s.t);
    if (motorsOff(out)) return k;
    EXPECT_TRUE(out.armed);
    EXPECT_EQ(out.delta, held.delta) << "sample " << k;  // the last command, bridged
  }
  return -1;
}

}  // namespace

TEST(ImuFailsafe, NanSamplesSwitchTheMotorsOffAfterTheTimeout) {
  ClosedLoop loop(defaultParams(), plant());
  handLaunch(loop);
  loop.run(1.0);
  ASSERT_EQ(loop.controller().state(), FlightState::kPositionHold);
  const MotorOutput held = loop.lastCommand();
  const double t_good = loop.time() - kPeriod;  // the sample of that command
  const int k = firstOff(loop, 40, nanSample, held);
  const double timeout = loop.controller().params().imu_timeout;
  // The first sample at least imu_timeout after the last good one: the 10th at 400 Hz.
  EXPECT_EQ(k, static_cast<int>(std::ceil(timeout / kPeriod - 1e-6)) - 1);
  std::printf("[ figure ] NaN IMU: motors off %.1f ms after the last good sample (timeout %.0f ms)\n",
              1e3 * (loop.time() + k * kPeriod - t_good), 1e3 * timeout);
  const ControllerStatusInfo& st = loop.controller().status();
  EXPECT_EQ(loop.controller().state(), FlightState::kDisarmed);
  EXPECT_TRUE(st.imu_failsafe);
  EXPECT_EQ(st.imu_failsafes, 1u);
  EXPECT_FALSE(st.attitude_loop || st.acceleration_loop || st.position_loop);
  EXPECT_EQ(loop.controller().rejects().count("imu_nonfinite"), static_cast<std::uint64_t>(k + 1));
}

TEST(ImuFailsafe, MarkedSamplesCountAsBad) {
  ClosedLoop loop(defaultParams(), plant());
  handLaunch(loop);
  const MotorOutput held = loop.lastCommand();
  const int k = firstOff(loop, 40, [&](double t) {
    ImuSample s;  // finite values, but the attitude filter had no new measurement
    s.t = t;
    s.valid = false;
    return s;
  }, held);
  EXPECT_EQ(k, 9);
  EXPECT_EQ(loop.controller().state(), FlightState::kDisarmed);
  EXPECT_EQ(loop.controller().rejects().count("imu_marked_invalid"), 10u);
}

TEST(ImuFailsafe, ShortGlitchIsBridged) {
  ClosedLoop loop(defaultParams(), plant());
  handLaunch(loop);
  const MotorOutput held = loop.lastCommand();
  EXPECT_EQ(firstOff(loop, 8, nanSample, held), -1);  // 20 ms of NaN
  // Good samples again (the plant's clock moved on meanwhile): the hold is kept throughout,
  // the estimate did not count as lost.
  bool left_hold = false;
  loop.run(2.0, [&] { left_hold |= loop.controller().state() != FlightState::kPositionHold; });
  EXPECT_FALSE(left_hold);
  EXPECT_EQ(loop.controller().state(), FlightState::kPositionHold);
  EXPECT_EQ(loop.controller().status().imu_failsafes, 0u);
  EXPECT_LT(loop.state().p.norm(), 0.1);
}

TEST(ImuFailsafe, SilenceFromTheWatchdog) {
  ClosedLoop loop(defaultParams(), plant());
  handLaunch(loop);
  FlightController& c = loop.controller();
  const double t_good = loop.time() - kPeriod;
  const double timeout = c.params().imu_timeout;
  const MotorOutput bridged = c.imuSilent(t_good + 0.8 * timeout);
  EXPECT_TRUE(bridged.armed);
  EXPECT_EQ(bridged.delta, loop.lastCommand().delta);
  EXPECT_FALSE(c.status().imu_failsafe);
  const MotorOutput off = c.imuSilent(t_good + timeout);
  EXPECT_EQ(off.t, t_good + timeout);
  EXPECT_TRUE(motorsOff(off));
  EXPECT_TRUE(c.status().imu_failsafe);
  EXPECT_EQ(c.state(), FlightState::kDisarmed);
  EXPECT_TRUE(motorsOff(c.imuSilent(t_good + 2.0 * timeout)));  // and stays off
  EXPECT_EQ(c.status().imu_failsafes, 1u);
}

TEST(ImuFailsafe, EveryMotorsOnStateGoesOffAndTheGroundStaysOff) {
  // DISARMED on the ground: the motors stay off, nothing to bridge.
  {
    ClosedLoop loop(defaultParams(), plant());
    loop.setHand(true);
    loop.run(0.5);
    EXPECT_EQ(firstOff(loop, 1, nanSample, loop.lastCommand()), 0);
    EXPECT_EQ(loop.controller().state(), FlightState::kDisarmed);
  }
  // LAUNCH (spinning up in the hand), OPEN_LOOP_HOVER and LANDING.
  for (const FlightState target : {FlightState::kLaunch, FlightState::kOpenLoopHover, FlightState::kLanding}) {
    ClosedLoop loop(defaultParams(), plant());
    if (target == FlightState::kLaunch) {
      loop.setHand(true);
      loop.run(0.5);
      loop.setButton(true);
      loop.run(0.2);
      loop.setButton(false);
      loop.run(0.1);
    } else {
      handLaunch(loop);
      loop.setEstimateHealthy(false);
      loop.run(target == FlightState::kLanding ? loop.controller().params().state_machine.open_loop_timeout + 0.5 : 0.5);
    }
    ASSERT_EQ(loop.controller().state(), target) << stateName(target);
    EXPECT_EQ(firstOff(loop, 40, nanSample, loop.lastCommand()), 9) << stateName(target);
    EXPECT_EQ(loop.controller().state(), FlightState::kDisarmed) << stateName(target);
  }
}

TEST(ImuFailsafe, ClosedLoopTheVehicleFallsAndStaysDisarmed) {
  ClosedLoop loop(defaultParams(), plant());
  handLaunch(loop);
  loop.run(1.0);
  const double t_fault = loop.time();
  loop.setImuNan(true);
  double t_off = -1.0;
  bool rearmed = false;
  loop.run(1.0, [&] {
    if (t_off < 0.0 && !loop.lastCommand().armed) t_off = loop.time() - kPeriod;
    rearmed |= t_off >= 0.0 && loop.lastCommand().armed;
  });
  loop.setImuNan(false);  // the IMU comes back: still no motors without a new launch
  loop.run(1.0, [&] { rearmed |= loop.lastCommand().armed; });
  EXPECT_GE(t_off, t_fault);
  EXPECT_LE(t_off - t_fault, loop.controller().params().imu_timeout + 1e-6);
  EXPECT_FALSE(rearmed);
  EXPECT_NEAR(loop.state().p.z(), -1.0, 1e-6);  // on the floor
  EXPECT_EQ(loop.controller().state(), FlightState::kDisarmed);
  EXPECT_FALSE(loop.controller().status().imu_failsafe);
  EXPECT_EQ(loop.controller().status().imu_failsafes, 1u);
}

// One IMU sample and one odometry stamped a day ahead (a corrupted stamp): dropped and counted;
// taken, every later sample would be out of order and the failsafe would stop the motors.
TEST(ImuFailsafe, OneFarFutureStampIsDroppedAndTheFlightGoesOn) {
  ClosedLoop loop(defaultParams(), plant());
  handLaunch(loop);
  loop.run(1.0);
  ASSERT_EQ(loop.controller().state(), FlightState::kPositionHold);
  ImuSample future;
  future.t = loop.time() + 86400.0;
  future.accel_S.z() = 9.81;
  const MotorOutput out = loop.controller().step(future);
  EXPECT_TRUE(out.armed);
  Odometry odom;
  odom.t = future.t;
  odom.p_ES.z() = 1.0;
  EXPECT_FALSE(loop.controller().setOdometry(odom));
  loop.run(2.0);
  EXPECT_EQ(loop.controller().state(), FlightState::kPositionHold);
  EXPECT_EQ(loop.controller().status().imu_failsafes, 0u);
  EXPECT_EQ(loop.controller().rejects().count("imu_time_jump"), 1u);
  EXPECT_EQ(loop.controller().rejects().count("odom_time_jump"), 1u);
}
