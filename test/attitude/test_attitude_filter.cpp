// The attitude filter on the simulator's trajectories, IMU and VO models (imu_simulation.h):
// accuracy targets of issue 4, the vision heading field, delayed VO, VO resets and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "imu_simulation.h"
#include "monoquad/attitude/attitude_filter.h"
#include "monoquad/attitude/field_objectives.h"
#include "monoquad/common/params.h"

using namespace monoquad;
using namespace monoquad::attitude;
using namespace monoquad::attitude::testing;
using common::kDegToRad;
using common::kRadToDeg;

namespace {

// Tilt error: angle between the estimated and the true up axis in S [rad].
double tiltError(const Quat& q_est, const Quat& q_true) {
  const Eigen::Vector3d up_est = common::quatRotate(common::quatConjugate(q_est), Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d up_true = common::quatRotate(common::quatConjugate(q_true), Eigen::Vector3d::UnitZ());
  return std::acos(std::min(1.0, up_est.dot(up_true)));
}

double yaw(const Quat& q) { return common::yawOf(common::quatToRotation(q)); }

// Params with the power-on bias measurement off: the bias must be found in motion.
AttitudeParams noRestParams() {
  AttitudeParams p;
  p.rest_time = 1e6;
  return p;
}

}  // namespace

TEST(AttitudeFilter, LevelAtRestConvergesToIdentity) {
  // The sign of (4.5)-(4.7) decided: from 20 deg off, a level vehicle at rest ends level.
  AttitudeFilter f(AttitudeParams{});
  f.reset(common::rotationToQuat(common::fromRollPitchYaw(20 * kDegToRad, -15 * kDegToRad, 0.0)));
  const auto imu = simulateImu(*rest(), 5.0);
  run(f, imu);
  EXPECT_LT(tiltError(f.q_ES(), common::quatIdentity()), 0.2 * kDegToRad);
  EXPECT_TRUE(f.converged());
}

TEST(AttitudeFilter, ConvergesFrom90DegreesWithin3SecondsAtRest) {
  const Eigen::Vector3d truth_rpy(10 * kDegToRad, -5 * kDegToRad, 0.0);
  const auto imu = simulateImu(*rest(truth_rpy[0], truth_rpy[1], truth_rpy[2]), 3.0);
  const Quat q_true = imu.back().q_ES_true;
  const Eigen::Vector3d diag = Eigen::Vector3d(1, 1, 0).normalized(), anti = Eigen::Vector3d(1, -1, 0).normalized();
  for (const Eigen::Vector3d& err : {Eigen::Vector3d(90, 0, 0), Eigen::Vector3d(0, -90, 0), Eigen::Vector3d(90 * diag),
                                     Eigen::Vector3d(-90 * anti), Eigen::Vector3d(150, 0, 0)}) {
    AttitudeFilter f(AttitudeParams{});
    const Quat q0 = common::quatMultiply(common::rotationToQuat(common::expSO3(err * kDegToRad)), q_true);
    ASSERT_GT(tiltError(q0, q_true), 89.9 * kDegToRad);
    f.reset(q0);
    run(f, imu);
    EXPECT_LT(tiltError(f.q_ES(), q_true), 2 * kDegToRad) << err.transpose();
    EXPECT_TRUE(f.converged()) << err.transpose();
  }
}

TEST(AttitudeFilter, StartUpRampsTheGainAndReportsConvergence) {
  AttitudeParams p;
  p.rest_time = 1e6;  // no early end: the ramp runs its full startup_time
  AttitudeFilter f(p);
  const auto imu = simulateImu(*rest(), 3.0);
  f.addImu(imu[0].t, imu[0].gyro_S, imu[0].accel_S);
  EXPECT_TRUE(f.startingUp());
  EXPECT_FALSE(f.converged());
  EXPECT_NEAR(f.currentBeta(), p.startup_beta, 1e-9);
  for (std::size_t k = 1; k < 200; ++k) f.addImu(imu[k].t, imu[k].gyro_S, imu[k].accel_S);
  EXPECT_LT(f.currentBeta(), p.startup_beta);
  EXPECT_GT(f.currentBeta(), p.acquire_beta);
  for (std::size_t k = 200; k < imu.size(); ++k) f.addImu(imu[k].t, imu[k].gyro_S, imu[k].accel_S);
  EXPECT_FALSE(f.startingUp());
  EXPECT_TRUE(f.converged());
  EXPECT_LT(f.orientationCovariance()(0, 0), std::pow(1 * kDegToRad, 2));
}

class Trajectories : public ::testing::TestWithParam<std::string> {
 protected:
  TrajectoryPtr trajectory() const { return GetParam() == "figure8" ? figure8() : handheld(7); }
};

TEST_P(Trajectories, RollPitchWithin05DegAndHeadingHeldByVision) {
  // Issue 4: 120 s, default noise, constant gyro bias; roll/pitch RMS <= 0.5 deg, heading with
  // the vision field within 1 deg at the end.
  const TrajectoryPtr tr = trajectory();
  const auto imu = simulateImu(*tr, 120.0);
  const auto vo = simulateVo(*tr, 120.0);
  AttitudeFilter f(AttitudeParams{});
  const RunResult r = run(f, imu, vo);
  EXPECT_LE(r.rms(0) * kRadToDeg, 0.5);
  EXPECT_LE(r.rms(1) * kRadToDeg, 0.5);
  EXPECT_LE(std::abs(r.err.back()[2]) * kRadToDeg, 1.0);
  EXPECT_GT(f.visionUpdates(), 4000u);
  EXPECT_EQ(f.visionAlignments(), 1u);
}

TEST_P(Trajectories, HeadingDriftsWithGyroBiasWithoutVision) {
  // Without the power-on bias measurement nothing observes the heading-axis bias: without
  // vision the heading error grows with it; with vision it stays where the VO was aligned.
  const TrajectoryPtr tr = trajectory();
  const auto imu = simulateImu(*tr, 120.0, imuWithGyroBias(Eigen::Vector3d(0.3, -0.3, 0.5) * kDegToRad));
  const auto vo = simulateVo(*tr, 120.0);
  AttitudeFilter blind(noRestParams()), seeing(noRestParams());
  const RunResult r_blind = run(blind, imu);
  const RunResult r_seeing = run(seeing, imu, vo);
  // ~0.5 deg/s about the (mostly vertical) body z for 120 s.
  EXPECT_GT(std::abs(r_blind.err.back()[2]) * kRadToDeg, 20.0);
  EXPECT_GT(std::abs(r_blind.err.back()[2]), std::abs(r_blind.errAt(60.0)[2]));
  EXPECT_LE(std::abs(r_seeing.err.back()[2] - r_seeing.errAt(10.0)[2]) * kRadToDeg, 1.0);
}

TEST_P(Trajectories, GyroBiasWithin0005RadPerSecondAfter60s) {
  // Bias found in motion (no power-on rest measurement), 0.8 deg/s on every axis.
  const TrajectoryPtr tr = trajectory();
  const Eigen::Vector3d bias = Eigen::Vector3d::Constant(0.8 * kDegToRad);
  const auto imu = simulateImu(*tr, 60.0, imuWithGyroBias(bias));
  const auto vo = simulateVo(*tr, 60.0);
  AttitudeFilter f(noRestParams());
  run(f, imu, vo);
  EXPECT_LT((f.gyroBias_S() - bias).norm(), 0.005) << f.gyroBias_S().transpose();
}

INSTANTIATE_TEST_SUITE_P(Issue4, Trajectories, ::testing::Values("figure8", "handheld"));

TEST(AttitudeFilter, PowerOnRestMeasuresTheBias) {
  const Eigen::Vector3d bias = Eigen::Vector3d(0.8, -0.8, 0.8) * kDegToRad;
  AttitudeFilter f(AttitudeParams{});
  run(f, simulateImu(*rest(0.1, 0.2, 0.0), 2.0, imuWithGyroBias(bias)));
  EXPECT_TRUE(f.restingSinceInit());
  EXPECT_LT((f.gyroBias_S() - bias).norm(), 0.2 * kDegToRad);
}

TEST(AttitudeFilter, RestMeanIsUsedFromTheFirstSamples) {
  // Integrating the raw gyro until rest_time (0.25 s) would turn the heading by 0.2 deg at
  // 0.8 deg/s, and the VO alignment would keep that offset.
  AttitudeFilter f(AttitudeParams{});
  const RunResult r = run(f, simulateImu(*rest(), 2.0, imuWithGyroBias(Eigen::Vector3d(0.0, 0.0, 0.8) * kDegToRad)));
  EXPECT_LT(std::abs(r.err.back()[2]) * kRadToDeg, 0.05);
}

TEST(AttitudeFilter, RestShorterThanRestTimeIsNoBiasMeasurement) {
  // Motion 0.1 s after power-on: the running mean of those samples, used while resting, is
  // dropped once the motion is detected; the in-flight acquisition starts from zero.
  sim::TrajectorySpec spec = figure8Spec();
  spec.rest = 0.1;
  AttitudeFilter f(AttitudeParams{});
  bool was_resting = false;
  for (const ImuSample& s : simulateImu(*trajectoryFrom(spec), 1.0,
                                        imuWithGyroBias(Eigen::Vector3d::Constant(0.8 * kDegToRad)))) {
    f.addImu(s.t, s.gyro_S, s.accel_S);
    if (s.t < 0.05 && f.restingSinceInit() && f.gyroBias_S().norm() > 0.0) was_resting = true;
    if (!f.restingSinceInit()) break;
  }
  EXPECT_TRUE(was_resting);  // the running mean was in use
  EXPECT_FALSE(f.restingSinceInit());
  EXPECT_EQ(f.gyroBias_S().norm(), 0.0);
}

TEST(AttitudeFilter, TiltedVisionNeverMovesRollOrPitch) {
  // One vision update with a VO orientation 15 deg tilted and 0.1 rad off in heading: two
  // filters fed the same IMU, one with the VO samples, differ in heading only right after it.
  const TrajectoryPtr tr = figure8();
  const auto imu = simulateImu(*tr, 12.0);
  AttitudeParams p;
  p.vision_settle = 0;
  p.vision_align = 1;
  AttitudeFilter a(p), b(p);
  const double t_vo = 10.0;
  const Quat tilt = common::rotationToQuat(common::fromRollPitchYaw(12 * kDegToRad, -9 * kDegToRad, 5 * kDegToRad));
  // The first sample aligns V; the second, 25 ms later, corrects heading.
  bool sent = false;
  for (const ImuSample& s : imu) {
    if (!sent && s.t >= t_vo - 0.01) {
      a.addVision(t_vo - 0.025, common::quatMultiply(tilt, common::fromEigen(tr->at(t_vo - 0.025).q_ES)));
      a.addVision(t_vo, common::quatMultiply(tilt, common::quatMultiply(headingRotation(0.1),
                                                                       common::fromEigen(tr->at(t_vo).q_ES))));
      sent = true;
    }
    a.addImu(s.t, s.gyro_S, s.accel_S);
    b.addImu(s.t, s.gyro_S, s.accel_S);
    if (a.visionUpdates() == 1) break;
  }
  ASSERT_EQ(a.visionUpdates(), 1u);
  const Eigen::Vector3d rpy_a = common::rollPitchYaw(common::quatToRotation(a.q_ES()));
  const Eigen::Vector3d rpy_b = common::rollPitchYaw(common::quatToRotation(b.q_ES()));
  EXPECT_NEAR(rpy_a[0], rpy_b[0], 1e-12);
  EXPECT_NEAR(rpy_a[1], rpy_b[1], 1e-12);
  EXPECT_GT(std::abs(rpy_a[2] - rpy_b[2]), 1e-4);
  // The bias moved along the S-frame up axis only.
  const Eigen::Vector3d up_S = common::quatRotate(common::quatConjugate(a.q_ES()), Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d dbias = a.gyroBias_S() - b.gyroBias_S();
  EXPECT_LT((dbias - dbias.dot(up_S) * up_S).norm(), 1e-6 * std::max(1e-12, dbias.norm()) + 1e-15);
}

TEST(AttitudeFilter, TiltedVisionFrameLeavesTiltAccuracyUnchanged) {
  // A VO frame tilted 10 deg from E for the whole run: roll/pitch exactly as good as with a
  // level VO frame (the VO's tilt never enters; only its relative rotations calibrate the gyro).
  const TrajectoryPtr tr = handheld(7);
  const auto imu = simulateImu(*tr, 60.0);
  VoModel tilted;
  tilted.emulator.offset_rpy = Eigen::Vector3d(10, 4, 30) * kDegToRad;
  AttitudeFilter with_tilted(AttitudeParams{}), with_level(AttitudeParams{});
  const RunResult r_tilted = run(with_tilted, imu, simulateVo(*tr, 60.0, tilted));
  const RunResult r_level = run(with_level, imu, simulateVo(*tr, 60.0));
  EXPECT_NEAR(r_tilted.rms(0), r_level.rms(0), 0.01 * kDegToRad);
  EXPECT_NEAR(r_tilted.rms(1), r_level.rms(1), 0.01 * kDegToRad);
  EXPECT_LE(r_tilted.rms(0) * kRadToDeg, 0.5);
}

TEST_P(Trajectories, VoRotationFollowsADriftingGyroBias) {
  // The gyro bias follows the simulator's random walk at 2.5 times its default density: over
  // the 120 s it moves by 0.06 deg/s per axis at one sigma, as far as 0.03 deg/s per minute
  // (the default walk at 2.4 sigma). The gravity integral alone follows it with a lag that
  // the slow gravity step turns into tilt (lag x knee / (2 beta)); the VO's relative rotation
  // finds it on all axes.
  const TrajectoryPtr tr = trajectory();
  sim::ImuParams m = imuWithGyroBias();
  m.gyro.bias_random_walk = 1e-4;  // [rad/s^2/sqrt(Hz)]
  const auto imu = simulateImu(*tr, 120.0, m);
  // A walk that hardly moved would test nothing (seed 1: -0.05, 0.06, 0.02 deg/s).
  ASSERT_GT((imu.back().gyro_bias_S - imu.front().gyro_bias_S).norm(), 0.05 * kDegToRad);
  const auto vo = simulateVo(*tr, 120.0);
  AttitudeParams no_rate;
  no_rate.vision_rate_gain = 0.0;
  AttitudeFilter with_rate(AttitudeParams{}), gravity_only(no_rate);
  const RunResult r_rate = run(with_rate, imu, vo);
  const RunResult r_gravity = run(gravity_only, imu, vo);
  // Averaged over 80 s: the VO noise jitters the estimate by about 1e-3 rad/s (time constant
  // 1 / gain), the mean is the lag.
  const double lag_rate = r_rate.meanBiasError(imu, 40.0).norm();
  const double lag_gravity = r_gravity.meanBiasError(imu, 40.0).norm();
  EXPECT_LT(lag_rate, 0.5 * lag_gravity) << lag_rate << " " << lag_gravity;
  EXPECT_GT(with_rate.visionRateUpdates(), 4000u);
  for (int axis : {0, 1}) {
    EXPECT_LE(r_rate.rms(axis, 20.0) * kRadToDeg, 0.25) << axis;
    EXPECT_LT(r_rate.rms(axis, 20.0), 0.7 * r_gravity.rms(axis, 20.0)) << axis;
  }
}

TEST(AttitudeFilter, VoRotationGlitchIsCountedAndLeavesTheBias) {
  // One VO orientation 5 deg off (a bad frame): beyond vision/rate_outlier_deg, counted, the
  // gyro bias untouched by it; across a VO gap longer than rate_baseline nothing is compared.
  const TrajectoryPtr tr = handheld(7);
  const auto imu = simulateImu(*tr, 6.0);
  auto vo = simulateVo(*tr, 6.0);
  std::vector<VoSample> glitched, gapped;
  for (VoSample s : vo) {
    gapped.push_back(s);
    if (std::abs(s.t_stamp - 4.0) < 1e-9) {
      s.q_VS = common::quatMultiply(s.q_VS, common::rotationToQuat(common::expSO3(Eigen::Vector3d(5 * kDegToRad, 0, 0))));
    }
    glitched.push_back(s);
  }
  auto in_gap = [](const VoSample& s) { return s.t_stamp > 3.01 && s.t_stamp < 3.99; };
  const auto removed = static_cast<std::uint64_t>(std::count_if(gapped.begin(), gapped.end(), in_gap));
  gapped.erase(std::remove_if(gapped.begin(), gapped.end(), in_gap), gapped.end());
  AttitudeFilter clean(noRestParams()), bad(noRestParams()), gap(noRestParams());
  run(clean, imu, vo);
  run(bad, imu, glitched);
  run(gap, imu, gapped);
  EXPECT_EQ(bad.rejects().count("vision_rate_outlier"), 2u);  // into and out of the bad frame
  EXPECT_EQ(clean.rejects().count("vision_rate_outlier"), 0u);
  EXPECT_LT((bad.gyroBias_S() - clean.gyroBias_S()).norm(), 0.01 * kDegToRad);
  EXPECT_LE(gap.visionRateUpdates() + removed + 1, clean.visionRateUpdates());
  EXPECT_LT((gap.gyroBias_S() - clean.gyroBias_S()).norm(), 0.15 * kDegToRad);  // VO noise jitter
}

TEST(AttitudeFilter, DelayedVisionIsComparedAtItsOwnStamp) {
  // Fast heading sweep (up to ~105 deg/s): VO 60 ms late. Compared at its stamp the heading
  // error stays small; taken as current it would lag by rate x latency.
  sim::TrajectorySpec spec = figure8Spec();
  spec.yaw_amplitude = 60.0 * kDegToRad;
  const TrajectoryPtr tr = trajectoryFrom(spec);
  const auto imu = simulateImu(*tr, 40.0);
  VoModel vm;
  vm.emulator.latency = 0.06;
  const auto vo = simulateVo(*tr, 40.0, vm);
  std::vector<VoSample> as_current = vo;
  for (VoSample& s : as_current) s.t_stamp = s.t_arrival;
  AttitudeFilter good(AttitudeParams{}), naive(AttitudeParams{});
  const RunResult r_good = run(good, imu, vo);
  const RunResult r_naive = run(naive, imu, as_current);
  EXPECT_LT(r_good.rms(2, 10.0) * kRadToDeg, 0.5);
  EXPECT_GT(r_naive.rms(2, 10.0), 2.0 * r_good.rms(2, 10.0));
}

TEST(AttitudeFilter, VoResetRelearnsHeadingWithoutJump) {
  // At 30 s the VO re-initialises in a frame turned by 40 deg: announced by a reset, the
  // heading relation is re-learnt and the estimate does not move.
  const TrajectoryPtr tr = handheld(7);
  const auto imu = simulateImu(*tr, 60.0);
  VoModel before, after;
  after.given_heading_offset = 40 * kDegToRad;  // the new map's `vision`
  auto vo = simulateVo(*tr, 30.0, before);
  after.start = 30.0;
  const auto vo_after = simulateVo(*tr, 60.0, after);
  AttitudeFilter f(AttitudeParams{});
  std::size_t j = 0;
  bool reset_sent = false;
  double max_step = 0.0, yaw_prev = 0.0;
  for (std::size_t k = 0; k < imu.size(); ++k) {
    const ImuSample& s = imu[k];
    const auto& source = s.t < 30.0 + after.emulator.latency ? vo : vo_after;
    if (s.t >= 30.0 + after.emulator.latency && !reset_sent) {
      f.notifyVisionReset();
      reset_sent = true;
      j = 0;
    }
    while (j < source.size() && source[j].t_arrival <= s.t) {
      f.addVision(source[j].t_stamp, source[j].q_VS);
      ++j;
    }
    f.addImu(s.t, s.gyro_S, s.accel_S);
    const double y = yaw(f.q_ES()) - yaw(s.q_ES_true);
    if (k > 0 && s.t > 25.0 && s.t < 35.0) max_step = std::max(max_step, std::abs(common::wrapAngle(y - yaw_prev)));
    yaw_prev = y;
  }
  EXPECT_EQ(f.visionAlignments(), 2u);
  EXPECT_LT(max_step * kRadToDeg, 0.05);
  EXPECT_LT(std::abs(common::wrapAngle(yaw(f.q_ES()) - yaw(imu.back().q_ES_true))) * kRadToDeg, 1.0);
}

TEST(AttitudeFilter, VisionAlignmentAveragesTheVoNoise) {
  // At rest with a true heading of 0 the filter's heading is exact, so its heading error after
  // the VO pulled it is the error of the learnt V -> E: one VO orientation's noise (0.5 deg
  // per axis here) with a single sample, about 1/sqrt(20) of it with the mean of 20.
  const TrajectoryPtr still = rest(0.1, -0.05, 0.0);
  const auto imu = simulateImu(*still, 10.0);
  VoModel vm;
  vm.emulator.orientation_sigma = 0.5 * kDegToRad;
  vm.emulator.init_translation = 0.0;  // at rest: the VO is told it has parallax
  auto rmsHeadingError = [&](int align_samples) {
    double sum = 0.0;
    for (unsigned seed = 1; seed <= 10; ++seed) {
      AttitudeParams p;
      p.vision_align = align_samples;
      AttitudeFilter f(p);
      vm.emulator.seed = seed;
      const RunResult r = run(f, imu, simulateVo(*still, 10.0, vm));
      EXPECT_TRUE(f.visionAligned());
      sum += std::pow(r.rms(2, 8.0), 2);
    }
    return std::sqrt(sum / 10.0) * kRadToDeg;
  };
  const double one = rmsHeadingError(1), twenty = rmsHeadingError(20);
  EXPECT_LT(twenty, 0.25);
  EXPECT_GT(one, 2.0 * twenty);
}

TEST(AttitudeFilter, VisionUsedOnlyWhenNewer) {
  AttitudeFilter f(AttitudeParams{});
  const auto imu = simulateImu(*rest(), 2.0);
  run(f, imu);
  ASSERT_TRUE(f.converged());
  EXPECT_TRUE(f.addVision(1.9, common::quatIdentity()));  // accepted (settling, then aligning)
  EXPECT_FALSE(f.addVision(1.9, common::quatIdentity()));
  EXPECT_FALSE(f.addVision(1.8, common::quatIdentity()));
  EXPECT_EQ(f.rejects().count("vision_not_newer"), 2u);
  AttitudeFilter g(AttitudeParams{});
  run(g, imu);
  EXPECT_FALSE(g.addVision(0.5, common::quatIdentity()));  // 1.5 s old, history is 0.5 s
  EXPECT_EQ(g.rejects().count("vision_too_old"), 1u);
  EXPECT_FALSE(g.addVision(1.95, Quat(std::nan(""), 0, 0, 0)));
  EXPECT_EQ(g.rejects().count("bad_vision"), 1u);
}

TEST(AttitudeFilter, BadImuSamplesAreDroppedAndCounted) {
  AttitudeFilter f(AttitudeParams{});
  const auto imu = simulateImu(*rest(0.2, 0.1, 0.0), 1.0);
  run(f, imu);
  const Quat q = f.q_ES();
  const Eigen::Vector3d bias = f.gyroBias_S();
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  const Eigen::Vector3d g(0.01, 0.0, 0.0), a = imu.back().accel_S;
  using R = AttitudeFilter::ImuResult;
  EXPECT_EQ(f.addImu(1.0, Eigen::Vector3d(nan, 0, 0), a), R::kRejected);
  EXPECT_EQ(f.addImu(1.0, g, Eigen::Vector3d(0, inf, 9.8)), R::kRejected);
  EXPECT_EQ(f.addImu(1.0, g, Eigen::Vector3d::Zero()), R::kRejected);
  EXPECT_EQ(f.addImu(nan, g, a), R::kRejected);
  EXPECT_EQ(f.addImu(imu.back().t, g, a), R::kRejected);  // duplicate stamp
  EXPECT_EQ(f.addImu(1.0, Eigen::Vector3d(0, 0, 1e300), a), R::kRejected);  // no IMU measures this
  EXPECT_EQ(f.addImu(1.0, g, Eigen::Vector3d(0, 0, 1e5)), R::kRejected);
  EXPECT_EQ(f.rejects().count("imu_out_of_range"), 2u);
  EXPECT_EQ(f.rejects().count("nonfinite_imu"), 3u);
  EXPECT_EQ(f.rejects().count("zero_accel"), 1u);
  EXPECT_EQ(f.rejects().count("duplicate_stamp"), 1u);
  EXPECT_EQ(f.q_ES(), q);
  EXPECT_EQ(f.gyroBias_S(), bias);
  EXPECT_TRUE(f.q_ES().allFinite());
}

TEST(AttitudeFilter, GapsAndSmallBackwardJumpsRestartTheStep) {
  AttitudeFilter f(AttitudeParams{});
  const auto imu = simulateImu(*rest(), 1.0);
  run(f, imu);
  const Quat q = f.q_ES();
  const Eigen::Vector3d spin(2.0, 0.0, 0.0);  // 2 rad/s: 10 rad if integrated over the gap
  using R = AttitudeFilter::ImuResult;
  EXPECT_EQ(f.addImu(6.0, spin, imu.back().accel_S), R::kRestarted);
  EXPECT_EQ(f.gapsRestarted(), 1u);
  EXPECT_EQ(f.q_ES(), q);
  EXPECT_EQ(f.addImu(5.9, spin, imu.back().accel_S), R::kRestarted);  // 0.1 s back
  EXPECT_EQ(f.rejects().count("time_backwards"), 1u);
  EXPECT_EQ(f.reinitialisations(), 0u);
  EXPECT_EQ(f.q_ES(), q);
  // The next sample integrates one normal period from the new time base.
  EXPECT_EQ(f.addImu(5.9025, spin, imu.back().accel_S), R::kUpdated);
  EXPECT_NEAR(common::quatAngleBetween(f.q_ES(), q), 2.0 * 0.0025, 2e-4);
}

TEST(AttitudeFilter, BagLoopReinitialisesCleanly) {
  const auto imu = simulateImu(*rest(0.3, 0.0, 0.0), 3.0, imuWithGyroBias(Eigen::Vector3d::Constant(0.5 * kDegToRad)));
  AttitudeFilter f(AttitudeParams{});
  run(f, imu);
  ASSERT_TRUE(f.converged());
  // Loop: the stamps start again at 0.
  EXPECT_EQ(f.addImu(0.0, imu[0].gyro_S, imu[0].accel_S), AttitudeFilter::ImuResult::kRestarted);
  EXPECT_EQ(f.reinitialisations(), 1u);
  EXPECT_TRUE(f.startingUp());
  EXPECT_FALSE(f.converged());
  EXPECT_FALSE(f.visionAligned());
  for (std::size_t k = 1; k < imu.size(); ++k) f.addImu(imu[k].t, imu[k].gyro_S, imu[k].accel_S);
  EXPECT_TRUE(f.converged());
  EXPECT_LT(tiltError(f.q_ES(), imu.back().q_ES_true), 0.5 * kDegToRad);
}

TEST(AttitudeFilter, AccelerationFarFromOneGIsNotUsed) {
  // Hard manoeuvre: 2 g along a tilted axis for 0.5 s at rest attitude. The estimate holds.
  AttitudeFilter f(AttitudeParams{});
  const auto imu = simulateImu(*rest(), 3.0);
  run(f, imu);
  const Quat q = f.q_ES();
  const std::uint64_t before = f.accelRejected();
  for (int k = 1; k <= 200; ++k) {
    f.addImu(3.0 + k * 0.0025, f.gyroBias_S(), Eigen::Vector3d(10.0, 0.0, 16.0));
  }
  EXPECT_EQ(f.accelRejected() - before, 200u);
  EXPECT_LT(tiltError(f.q_ES(), q), 1e-6);
}

TEST(AttitudeFilter, HeadingCovarianceGrowsWithoutVision) {
  AttitudeFilter f(AttitudeParams{});
  const auto imu = simulateImu(*rest(), 20.0);
  AttitudeFilter g(AttitudeParams{});
  EXPECT_GT(g.orientationCovariance()(0, 0), std::pow(10 * kDegToRad, 2));  // not converged
  run(f, std::vector<ImuSample>(imu.begin(), imu.begin() + 2000));
  const double early = f.orientationCovariance()(2, 2);
  run(f, std::vector<ImuSample>(imu.begin() + 2000, imu.end()));
  EXPECT_GT(f.orientationCovariance()(2, 2), early);
  EXPECT_NEAR(f.orientationCovariance()(0, 0), std::pow(f.params().tilt_sigma, 2), 1e-12);
}

TEST(SaturatedDirection, ProportionalBelowTheKneeNormalisedAbove) {
  const double knee = 10 * kDegToRad;
  for (double angle_deg : {1.0, 5.0, 30.0, 90.0}) {
    const double angle = angle_deg * kDegToRad;
    const Quat q = common::rotationToQuat(common::fromRollPitchYaw(angle, 0.0, 0.0));
    const Quat grad = errorDirection(gravityJacobian(q), gravityObjective(q, Eigen::Vector3d::UnitZ()));
    const double n = saturatedDirection(grad, knee).norm();
    if (angle < knee) {
      EXPECT_NEAR(n, std::sin(0.5 * angle) / std::sin(0.5 * knee), 0.02);
    } else {
      EXPECT_NEAR(n, 1.0, 1e-12);  // thesis (4.16)
    }
  }
}

TEST(AttitudeParamsFile, LoadsTheShippedConfigAndRejectsBadValues) {
  const auto src = common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/attitude_filter.yaml");
  common::ParamReader reader(src);
  const AttitudeParams p = loadAttitudeParams(reader);
  EXPECT_DOUBLE_EQ(p.beta, 0.003);
  EXPECT_NEAR(p.knee, 10 * kDegToRad, 1e-12);
  EXPECT_TRUE(p.vision_enabled);
  EXPECT_DOUBLE_EQ(p.vision_rate_gain, AttitudeParams{}.vision_rate_gain);
  for (const char* bad_text : {"beta: -1.0", "zeta: .nan", "startup: {beta: 0.001}", "time: {max_gap: 0}",
                                 "vision: {enabled: 3.5}", "vision: {rate_baseline: 0}", "knee_deg: 400"}) {
    const std::string bad = bad_text;
    const auto s = common::YamlParamSource::fromString(bad);
    common::ParamReader r(s);
    try {
      loadAttitudeParams(r);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const common::ParamError& e) {
      const std::string key = bad.substr(0, bad.find(':'));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}
