// Closed-loop behaviour in the test plant (closed_loop.h): the numbers of issue 6 that do not
// need the simulator, with a plant that differs from the controller's model (thrust 5 % weak,
// centre-of-mass moment, wind), 25 ms motor lag and 25 ms estimate delay.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "closed_loop.h"
#include "monoquad/control/setpoint_script.h"

using namespace monoquad;
using namespace monoquad::control;
using namespace monoquad::control::test;

namespace {

PlantConfig realisticPlant() {
  PlantConfig c;
  c.thrust_scale = 0.95;
  c.moment_offset_S = Eigen::Vector3d(0.004, -0.003, 0.0);  // ~7 mm centre-of-mass offset
  c.wind_force_E = Eigen::Vector3d(0.1, -0.05, 0.0);
  c.odom_delay = 0.025;
  c.gyro_noise = 0.005;
  c.accel_noise = 0.05;
  c.att_noise = 0.002;
  c.accel_bias = Eigen::Vector3d(0.03, -0.03, 0.04);  // about the simulator's turn-on bias
  return c;
}

PlantConfig estimatorChainPlant() {
  PlantConfig c = realisticPlant();
  c.pos_noise = 0.005;
  c.vel_noise = 0.02;
  return c;
}

// RMS of |p - p*| over `seconds` of hover after settling.
double hoverRms(ClosedLoop& loop, double seconds) {
  const Eigen::Vector3d sp = loop.controller().status().setpoint_E + loop.origin();
  double sum = 0.0;
  int n = 0;
  loop.run(seconds, [&] {
    sum += (loop.state().p - sp).squaredNorm();
    ++n;
  });
  return std::sqrt(sum / n);
}

// Flies a mission script from the current hold point, /setpoint at 50 Hz; returns the max
// tracking error |p - p*(t)| (true position, setpoint at the same time).
double flyScript(ClosedLoop& loop, const SetpointScript& script, double* rms = nullptr) {
  const Eigen::Vector3d hold = loop.controller().status().setpoint_E;
  double max_err = 0.0, sum = 0.0, t0 = loop.time();
  int n = 0, k = 0;
  PositionSetpoint current;
  loop.run(script.duration(), [&] {
    const double ts = loop.time() - t0;
    if (k++ % 8 == 0) {  // 50 Hz
      current = script.at(ts);
      current.p_E += hold;
      SetpointInput in;
      in.t = loop.time();
      in.setpoint = current;
      loop.controller().setSetpoint(in);
    }
    const PositionSetpoint now = script.at(ts);
    const double e = (loop.state().p - (hold + now.p_E)).norm();
    max_err = std::max(max_err, e);
    sum += e * e;
    ++n;
  });
  if (rms) *rms = std::sqrt(sum / n);
  return max_err;
}

SetpointScript squareScript() {
  SetpointScript s;
  s.setWaypoints({{2, 0, 0, 0}, {2, 2, 0, 0}, {0, 2, 0, 0}, {0, 0, 0, 0.5}}, 0.5, 1.0, true);
  return s;
}

// Pull 0.7 m along -x (and 0.3 m down, figure 5.21) with a force that overpowers the
// controller, hold 2 s, release; returns the time from release until the vehicle stays
// within 5 cm of the setpoint, and the overshoot past it as a fraction of the pull.
void pullAndRelease(ClosedLoop& loop, double& recovery, double& overshoot) {
  const Eigen::Vector3d sp = loop.controller().status().setpoint_E + loop.origin();
  const Eigen::Vector3d target = sp + Eigen::Vector3d(-0.7, 0.0, -0.3);
  loop.run(3.0, [&] {
    loop.setExternalForce(40.0 * (target - loop.state().p) - 8.0 * loop.state().v);
  });
  loop.setExternalForce(Eigen::Vector3d::Zero());
  const double t0 = loop.time();
  double last_outside = t0;
  overshoot = 0.0;
  loop.run(6.0, [&] {
    const Eigen::Vector3d e = loop.state().p - sp;
    if (e.norm() > 0.05) last_outside = loop.time();
    overshoot = std::max(overshoot, e.x() / 0.7);
  });
  recovery = last_outside - t0;
}

}  // namespace

TEST(ClosedLoop, HandLaunchHoverOnGroundTruth) {
  PlantConfig c = realisticPlant();
  ClosedLoop loop(defaultParams(), c);
  loop.setHand(true);
  int commands = 0;
  loop.run(1.0, [&] {
    ++commands;
    EXPECT_FALSE(loop.lastCommand().armed);
    EXPECT_EQ(loop.lastCommand().delta[0], 0.0f);
  });
  EXPECT_EQ(commands, 400);  // one command per IMU sample, also disarmed
  handLaunch(loop);
  ASSERT_EQ(loop.controller().state(), FlightState::kPositionHold);
  EXPECT_LT(loop.state().p.norm(), 0.1);  // the launch point is held
  loop.run(10.0);                         // integrators learn thrust, CoM and wind
  const double rms = hoverRms(loop, 30.0);
  std::printf("[ figure ] hover RMS (ground truth, 25 ms delay): %.4f m\n", rms);
  EXPECT_LT(rms, 0.01);
  EXPECT_EQ(loop.controller().rejects().total(), 0u);
}

TEST(ClosedLoop, HoverThroughNoisyDelayedEstimate) {
  ClosedLoop loop(defaultParams(), estimatorChainPlant());
  handLaunch(loop);
  loop.run(10.0);
  const double rms = hoverRms(loop, 30.0);
  std::printf("[ figure ] hover RMS (5 mm / 2 cm/s estimate noise, 25 ms delay): %.4f m\n", rms);
  EXPECT_LT(rms, 0.03);
}

TEST(ClosedLoop, SquareTracking) {
  ClosedLoop loop(defaultParams(), realisticPlant());
  handLaunch(loop);
  loop.run(10.0);
  double rms = 0.0;
  const double max_err = flyScript(loop, squareScript(), &rms);
  std::printf("[ figure ] square 2x2 m at 0.5 m/s: max %.4f m, RMS %.4f m\n", max_err, rms);
  EXPECT_LT(max_err, 0.04);
  EXPECT_EQ(loop.controller().state(), FlightState::kTracking);
  loop.run(1.0);
  EXPECT_EQ(loop.controller().state(), FlightState::kPositionHold);
}

TEST(ClosedLoop, SquareTrackingThroughNoisyEstimate) {
  ClosedLoop loop(defaultParams(), estimatorChainPlant());
  handLaunch(loop);
  loop.run(10.0);
  const double max_err = flyScript(loop, squareScript());
  std::printf("[ figure ] square through noisy estimate: max %.4f m\n", max_err);
  EXPECT_LT(max_err, 0.08);
}

TEST(ClosedLoop, DisturbanceRecovery) {
  ClosedLoop loop(defaultParams(), realisticPlant());
  handLaunch(loop);
  loop.run(8.0);
  const Eigen::Vector3d offset_before = loop.controller().positionController().accelOffset();
  double recovery = 0.0, overshoot = 0.0;
  pullAndRelease(loop, recovery, overshoot);
  std::printf("[ figure ] 0.7 m pull: recovery to 5 cm in %.3f s, overshoot %.1f %%\n", recovery,
              100.0 * overshoot);
  EXPECT_LE(recovery, 2.5);
  EXPECT_LE(overshoot, 0.10);
  // Anti-windup: the pull did not wind the integral up.
  EXPECT_LT((loop.controller().positionController().accelOffset() - offset_before).norm(), 0.3);

  // The push of config/sim_scenarios/disturbance.yaml: 1.2 N along -x and 0.6 N down for 1.5 s.
  loop.run(4.0);
  const Eigen::Vector3d sp = loop.controller().status().setpoint_E;
  double max_dev = 0.0;
  loop.setExternalForce(Eigen::Vector3d(-1.2, 0.0, -0.6));
  loop.run(1.5, [&] { max_dev = std::max(max_dev, (loop.state().p - sp).norm()); });
  loop.setExternalForce(Eigen::Vector3d::Zero());
  const double t0 = loop.time();
  double last_outside = t0;
  loop.run(5.0, [&] {
    if ((loop.state().p - sp).norm() > 0.05) last_outside = loop.time();
  });
  std::printf("[ figure ] 1.2 N push for 1.5 s: deviation %.3f m, back within 5 cm %.3f s after it\n", max_dev,
              last_outside - t0);
  EXPECT_LE(last_outside - t0, 2.5);
}

TEST(ClosedLoop, RobustToUncompensatedDelay) {
  // 30 ms delay stamped with the arrival time (nothing to compensate): still stable.
  PlantConfig c = realisticPlant();
  c.odom_delay = 0.030;
  c.odom_stamped_true_time = false;
  ClosedLoop loop(defaultParams(), c);
  handLaunch(loop);
  loop.run(10.0);
  EXPECT_LT(hoverRms(loop, 10.0), 0.015);
  double recovery = 0.0, overshoot = 0.0;
  pullAndRelease(loop, recovery, overshoot);
  std::printf("[ figure ] uncompensated 30 ms delay: recovery %.3f s, overshoot %.1f %%\n", recovery,
              100.0 * overshoot);
  EXPECT_LE(recovery, 3.0);
  EXPECT_LE(overshoot, 0.15);
}

TEST(ClosedLoop, BlackoutOpenLoopHoverThenReanchor) {
  ClosedLoop loop(defaultParams(), realisticPlant());
  handLaunch(loop);
  loop.run(15.0);
  // The estimate goes while moving at 0.25 m/s, and the wind changes during the blackout:
  // the dead-reckoned velocity is damped out and the learnt offset holds the rest.
  SetpointScript line;
  line.setWaypoints({{2, 0, 0, 0}}, 0.25, 1.0, false);
  const Eigen::Vector3d hold = loop.controller().status().setpoint_E;
  double t0 = loop.time();
  int k = 0;
  loop.run(4.0, [&] {
    if (k++ % 8) return;
    SetpointInput in;
    in.t = loop.time();
    in.setpoint = line.at(loop.time() - t0);
    in.setpoint.p_E += hold;
    loop.controller().setSetpoint(in);
  });
  ASSERT_GT(loop.state().v.x(), 0.2);
  const Eigen::Vector3d start = loop.state().p;
  loop.setEstimateHealthy(false);
  loop.setOdomEnabled(false);
  loop.setExternalForce(Eigen::Vector3d(0.0, 0.05, 0.0));
  double drift = 0.0;
  loop.run(3.0, [&] {
    drift = std::max(drift, (loop.state().p - start).norm());
    ASSERT_EQ(loop.controller().state(), FlightState::kOpenLoopHover);
  });
  std::printf("[ figure ] 3 s blackout at 0.25 m/s, 0.05 N wind change: open-loop drift %.3f m\n", drift);
  EXPECT_LT(drift, 0.5);
  // Re-initialisation: the origin moves to where the vehicle is now.
  const Eigen::Vector3d here = loop.state().p;
  loop.setOrigin(here);
  loop.setOriginResetCount(1);
  loop.setOdomEnabled(true);
  loop.run(0.5);
  EXPECT_EQ(loop.controller().state(), FlightState::kOpenLoopHover);  // odom back, not healthy yet
  loop.setEstimateHealthy(true);
  loop.run(1.0);
  EXPECT_EQ(loop.controller().state(), FlightState::kPositionHold);
  EXPECT_EQ(loop.controller().status().origin_resets, 1u);
  loop.run(3.0);
  EXPECT_LT((loop.state().p - here).norm(), 0.15);  // holds where it re-anchored
  EXPECT_LT(loop.controller().status().setpoint_E.norm(), 0.15);
}

// In OPEN_LOOP_HOVER the vehicle sways by open_loop/parallax_amplitude so that the VO gets the
// camera motion it needs for a new map; with amplitude 0 it holds still. The plant's own open-loop
// drift (wind, biases) is the same in both runs, so the sway is their difference.
TEST(ClosedLoop, OpenLoopHoverSwaysForTheVoParallax) {
  auto openLoopPath = [](double amplitude) {
    ControllerParams p = defaultParams();
    p.open_loop_parallax_amplitude = amplitude;
    ClosedLoop loop(p, realisticPlant());
    handLaunch(loop);
    loop.run(10.0);
    loop.setEstimateHealthy(false);
    loop.setOdomEnabled(false);
    std::vector<Eigen::Vector3d> path;
    loop.run(4.0, [&] {
      path.push_back(loop.state().p);
      ASSERT_EQ(loop.controller().state(), FlightState::kOpenLoopHover);
    });
    return path;
  };
  const auto swaying = openLoopPath(0.03), still = openLoopPath(0.0);
  ASSERT_EQ(swaying.size(), still.size());
  double x_min = 0.0, x_max = 0.0, other = 0.0;
  for (std::size_t k = 0; k < still.size(); ++k) {
    const Eigen::Vector3d d = swaying[k] - still[k];
    x_min = std::min(x_min, d.x());
    x_max = std::max(x_max, d.x());
    other = std::max(other, Eigen::Vector2d(d.y(), d.z()).norm());
  }
  std::printf("[ figure ] open-loop hover, parallax amplitude 0.03 m: x sway %.3f m, other axes %.4f m\n",
              x_max - x_min, other);
  EXPECT_GT(x_max - x_min, 0.04);  // the VO emulator wants 3 cm
  EXPECT_LT(x_max - x_min, 0.08);
  EXPECT_LT(other, 0.005);
}

// While the estimate is held on optical flow and the VO waits for parallax (docs/flow.md), the
// position loop sways as the open-loop hover does, and comes back to its hold point after.
TEST(ClosedLoop, FlowBridgeSwaysInPositionControl) {
  ControllerParams p = defaultParams();
  p.open_loop_parallax_amplitude = 0.03;
  ClosedLoop loop(p, realisticPlant());
  handLaunch(loop);
  loop.run(10.0);
  const Eigen::Vector3d before = loop.state().p;
  loop.setParallaxWanted(true);
  double x_min = 0.0, x_max = 0.0, other = 0.0;
  loop.run(4.0, [&] {
    const Eigen::Vector3d d = loop.state().p - before;
    x_min = std::min(x_min, d.x());
    x_max = std::max(x_max, d.x());
    other = std::max(other, Eigen::Vector2d(d.y(), d.z()).norm());
    ASSERT_TRUE(loop.controller().status().position_loop);
  });
  loop.setParallaxWanted(false);
  loop.run(3.0);
  const double back = (loop.state().p - before).norm();
  std::printf("[ figure ] flow bridge, parallax amplitude 0.03 m: x sway %.3f m, other axes %.4f m, %.4f m from the "
              "hold point 3 s after\n", x_max - x_min, other, back);
  EXPECT_GT(x_max - x_min, 0.04);  // the VO emulator wants 3 cm
  EXPECT_LT(x_max - x_min, 0.08);
  EXPECT_LT(other, 0.01);
  EXPECT_LT(back, 0.01);
}

TEST(ClosedLoop, ReOriginWhileHealthyKeepsTheVehicleStill) {
  ClosedLoop loop(defaultParams(), realisticPlant());
  handLaunch(loop);
  loop.run(10.0);
  const Eigen::Vector3d before = loop.state().p;
  const Eigen::Vector3d sp_before = loop.controller().status().setpoint_E;
  loop.setOrigin(Eigen::Vector3d(1.0, -0.5, 0.2));
  loop.setOriginResetCount(1);
  double dev = 0.0;
  loop.run(3.0, [&] { dev = std::max(dev, (loop.state().p - before).norm()); });
  EXPECT_LT(dev, 0.03);
  EXPECT_LT((loop.controller().status().setpoint_E - (sp_before - Eigen::Vector3d(1.0, -0.5, 0.2))).norm(), 0.03);
  // A setpoint computed in the old frame (stamped before the reset) is moved with the origin.
  SetpointInput old;
  old.t = loop.time() - 3.5;
  old.setpoint.p_E = sp_before;
  ASSERT_TRUE(loop.controller().setSetpoint(old));
  loop.run(2.0);
  EXPECT_LT((loop.state().p - before).norm(), 0.03);
}

TEST(ClosedLoop, LandsAndDisarmsWhenEstimateStaysLost) {
  ClosedLoop loop(defaultParams(), realisticPlant());
  handLaunch(loop);
  loop.run(8.0);
  loop.setEstimateHealthy(false);
  loop.setOdomEnabled(false);
  double max_tilt = 0.0, impact_speed = 0.0, speed_above = 0.0, landed_at = 0.0, disarmed_at = -1.0;
  bool landed = false;
  loop.run(25.0, [&] {
    if (disarmed_at < 0.0 && loop.controller().state() == FlightState::kDisarmed) {
      disarmed_at = loop.time();
      EXPECT_LE(loop.state().p.z(), -1.0 + 0.01);  // never disarmed in the air
    }
    const Eigen::Matrix3d R = common::quatToRotation(loop.state().q);
    if (loop.state().p.z() > -1.0 + 1e-9) {
      max_tilt = std::max(max_tilt, std::acos(std::min(1.0, R(2, 2))));
      speed_above = loop.state().v.norm();
    } else if (!landed) {
      landed = true;
      landed_at = loop.time();
      impact_speed = speed_above;
    }
  });
  std::printf("[ figure ] landing: descent speed at touchdown %.3f m/s, max tilt %.1f deg, disarmed %.2f s after touchdown\n",
              impact_speed, max_tilt * common::kRadToDeg, disarmed_at - landed_at);
  EXPECT_LT(disarmed_at - landed_at, 5.0);
  EXPECT_TRUE(landed);
  EXPECT_EQ(loop.controller().state(), FlightState::kDisarmed);
  EXPECT_LT(impact_speed, 0.8);
  EXPECT_LT(max_tilt, 0.2);
}

TEST(ClosedLoop, NanInputsNeverReachTheMotors) {
  ClosedLoop loop(defaultParams(), realisticPlant());
  handLaunch(loop);
  loop.run(3.0);
  FlightController& c = loop.controller();
  const double nan = std::nan("");
  Odometry bad;
  bad.t = loop.time();
  bad.p_ES = Eigen::Vector3d(nan, 0, 0);
  EXPECT_FALSE(c.setOdometry(bad));
  EXPECT_EQ(c.newRejectKind(), "odom_nonfinite");  // first of its kind: to be logged
  EXPECT_FALSE(c.setOdometry(bad));
  EXPECT_EQ(c.newRejectKind(), "");
  ImuSample imu;
  imu.t = loop.time() + 0.001;
  imu.accel_S = Eigen::Vector3d(0, nan, 9.8);
  const MotorOutput held = c.step(imu);
  EXPECT_EQ(held.t, imu.t);
  EXPECT_TRUE(held.armed);
  EXPECT_EQ(held.delta, loop.lastCommand().delta);  // last safe command repeated
  SetpointInput sp;
  sp.t = loop.time();
  sp.setpoint.p_E = Eigen::Vector3d(0, 0, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(c.setSetpoint(sp));
  bool open_loop = false;
  loop.run(3.0, [&] {
    for (float d : loop.lastCommand().delta) ASSERT_TRUE(std::isfinite(d) && d >= 0.f && d <= 1.f);
    open_loop |= c.state() == FlightState::kOpenLoopHover;
  });
  EXPECT_TRUE(open_loop);
  EXPECT_EQ(c.state(), FlightState::kPositionHold);
  EXPECT_EQ(c.rejects().count("odom_nonfinite"), 2u);
  EXPECT_EQ(c.rejects().count("imu_nonfinite"), 1u);
  EXPECT_EQ(c.rejects().count("setpoint_nonfinite"), 1u);
  EXPECT_LT(loop.state().p.norm(), 0.2);
}

TEST(ClosedLoop, StaleOdometryCountsAsLostAndTimeGoingBackIsDropped) {
  ClosedLoop loop(defaultParams(), realisticPlant());
  handLaunch(loop);
  loop.run(2.0);
  loop.setOdomEnabled(false);  // fusion still says healthy, /odom stops
  loop.run(0.2);
  EXPECT_EQ(loop.controller().state(), FlightState::kOpenLoopHover);
  loop.setOdomEnabled(true);
  loop.run(0.2);
  EXPECT_EQ(loop.controller().state(), FlightState::kPositionHold);
  ImuSample old;
  old.t = loop.time() - 1.0;
  const MotorOutput out = loop.controller().step(old);
  EXPECT_EQ(out.t, old.t);
  EXPECT_EQ(loop.controller().rejects().count("imu_time_backwards"), 1u);
  EXPECT_EQ(loop.controller().newRejectKind(), "imu_time_backwards");
}

TEST(ClosedLoop, SetpointsClampedToVolumeAndSpeed) {
  ClosedLoop loop(defaultParams(), realisticPlant());
  handLaunch(loop);
  SetpointInput sp;
  sp.t = loop.time();
  sp.setpoint.p_E = Eigen::Vector3d(0.0, 0.0, -5.0);  // below the floor limit
  sp.setpoint.v_E = Eigen::Vector3d(10.0, 0.0, 0.0);
  ASSERT_TRUE(loop.controller().setSetpoint(sp));
  EXPECT_EQ(loop.controller().status().clamped_setpoints, 1u);
  loop.run(0.01);
  EXPECT_EQ(loop.controller().state(), FlightState::kTracking);
  EXPECT_NEAR(loop.controller().status().setpoint_E.z(), defaultParams().volume_min.z(), 1e-12);
}

TEST(ClosedLoop, ParamsFromYamlAndBadValueNamed) {
  const ControllerParams p = defaultParams();
  EXPECT_EQ(p.attitude.k_p.size(), 3);
  auto src = common::YamlParamSource::fromString(
      "attitude: {k_p: [1, 1, -1], k_d: [1, 1, 1]}\nposition: {k_i: [1,1,1], k_p: [1,1,1], k_a: [0,0,0], k_h: [0,0,0]}");
  common::ParamReader r(src);
  try {
    loadControllerParams(r);
    FAIL();
  } catch (const common::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("attitude/k_p"), std::string::npos);
  }
}

// The trajectories of scripts/compare_rotorpy.py, flown with perfect state feedback and the
// 25 ms motor lag (rotorpy's conditions); the script parses the "[ compare ]" lines.
TEST(ClosedLoop, CompareTrajectoriesWithRotorpy) {
  PlantConfig c;  // rotorpy runs without drag here
  c.frame_drag.setZero();
  c.rotor_drag = 0.0;
  ControllerParams params = defaultParams();
  params.position.drag_ff.setZero();
  {
    ClosedLoop loop(params, c);
    handLaunch(loop);
    loop.run(3.0);
    double rms = 0.0;
    const double max_err = flyScript(loop, squareScript(), &rms);
    std::printf("[ compare ] square max %.4f rms %.4f\n", max_err, rms);
    EXPECT_LT(max_err, 0.04);
  }
  {
    // Circle of radius 1 m at 0.5 m/s, two laps, starting and ending at rest at the hold point.
    SetpointScript circle;
    circle.setPattern(SetpointScript::Pattern::kCircle, 1.0, 1.0, 2.0 * common::kPi * 1.0 / 0.5, 2.0, 2.0);
    ClosedLoop loop(params, c);
    handLaunch(loop);
    loop.run(3.0);
    double rms = 0.0;
    const double max_err = flyScript(loop, circle, &rms);
    std::printf("[ compare ] circle max %.4f rms %.4f\n", max_err, rms);
    EXPECT_LT(max_err, 0.04);
  }
}

// docs/control.md "Gains": Table 3.4 cannot be used as it stands on this airframe.
TEST(ClosedLoop, Table34GainsRescaledByFroudeAreTooSlowAndLiteralAttitudeGainsUnstable) {
  // Froude scaling 180 mm -> 125 mm arm: k'_i x1.44, k'_p x1.2, k'_a x1.
  ControllerParams froude = defaultParams();
  froude.position.k_i = Eigen::Vector3d(0.7, 0.7, 1.4) * 1.44;
  froude.position.k_p = Eigen::Vector3d(3.2, 3.2, 2.3) * 1.2;
  ClosedLoop slow(froude, realisticPlant());
  handLaunch(slow);
  slow.run(15.0);
  double recovery = 0.0, overshoot = 0.0;
  pullAndRelease(slow, recovery, overshoot);
  std::printf("[ figure ] Froude-scaled Table 3.4 position gains: 0.7 m pull recovery %.2f s (6 s window)\n",
              recovery);
  EXPECT_GT(recovery, 5.0);
  // k_p = 2200, k_d = 460 as angular accelerations: the 25 ms motor lag makes them unstable.
  ControllerParams literal = defaultParams();
  literal.attitude.k_p = Eigen::Vector3d(2200, 2200, 15);
  literal.attitude.k_d = Eigen::Vector3d(460, 460, 10);
  ClosedLoop unstable(literal, realisticPlant());
  handLaunch(unstable);
  unstable.run(3.0);
  EXPECT_GT(unstable.state().p.norm(), 1.0);
}
