// Test helper (header only, shared by the gtests and the attitude benchmarks): the attitude
// filter fed by the simulator's own models (test/support/sim_sensors.h): its scripted
// trajectories (figure8, handheld) with analytic rates, its MPU6050-class IMU at 400 Hz with a
// known constant gyro bias, and its VO emulator's orientation (noise, latency, alignment of
// `vision` at initialisation) at 40 Hz. What is attitude-only stays here: the filter's sample
// types in common::Quat, the run loop and its error statistics.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "../support/sim_sensors.h"
#include "monoquad/attitude/attitude_filter.h"
#include "monoquad/common/constants.h"
#include "monoquad/common/rotation.h"
#include "monoquad/sim/trajectory.h"

namespace monoquad {
namespace attitude {
namespace testing {

using common::kDegToRad;
using common::Quat;
using TrajectoryPtr = std::unique_ptr<sim::Trajectory>;
// The VO as the simulator's emulator makes it (sim::VoEmulatorParams defaults: orientation
// noise 0.2 deg per axis on the body side, 20 ms latency, first pose after 10 frames), over a
// texture-rich floor; `vision` is aligned at initialisation to the orientation handed to it, the
// truth (turned by given_heading_offset), and offset_rpy tilts it.
using VoModel = test_support::VoStreamConfig;

// The motions of the accuracy tests, as the simulator scripts them (thesis 4.6), sized like the
// hand-held runs the filter was specified for: 1-2 m/s^2 RMS of linear acceleration and up to
// ~28 deg of tilt (roll and pitch wiggles of 21 deg each at 0.14-0.52 Hz), on a 5 s time scale
// after 1 s at rest and a 2 s ramp.
inline sim::TrajectorySpec handMotion(const std::string& type, double size, double height, double yaw_amplitude) {
  sim::TrajectorySpec s;
  s.type = type;
  s.size = size;
  s.height = height;
  s.period = 5.0;
  s.rest = 1.0;
  s.ramp = 2.0;
  s.tilt_amplitude = 21.0 * kDegToRad;
  s.yaw_amplitude = yaw_amplitude;
  return s;
}
// Figure-8 in the horizontal plane, one loop per period (acceleration RMS 1.6 m/s^2, peak
// 2.2), vertical bobbing, heading +-40 deg (up to 74 deg/s).
inline sim::TrajectorySpec figure8Spec() { return handMotion("figure8", 0.65, 0.2, 40.0 * kDegToRad); }
// Seeded hand-held random walk in a 0.8 m box, 0.3 m vertically (acceleration RMS 1.1 m/s^2,
// peak 2.1 horizontally and 0.9 vertically), heading +-60 deg (up to 121 deg/s).
inline sim::TrajectorySpec handheldSpec(std::uint64_t seed = 7) {
  sim::TrajectorySpec s = handMotion("handheld", 0.8, 0.3, 60.0 * kDegToRad);
  s.seed = seed;
  return s;
}

// The trajectory of `spec`, turned so that it starts at heading 0. The filter starts at heading
// 0 (nothing observes heading before the VO), so the tests' E is the truth's E, as in a run
// whose power-on heading is known; the simulator's heading wiggle starts at its phases' value,
// which yaw0 takes back.
inline TrajectoryPtr trajectoryFrom(sim::TrajectorySpec spec) {
  spec.yaw0 -= common::yawOf(sim::makeTrajectory(spec)->at(0.0).q_ES.toRotationMatrix());
  return sim::makeTrajectory(spec);
}
inline TrajectoryPtr figure8() { return trajectoryFrom(figure8Spec()); }
inline TrajectoryPtr handheld(std::uint64_t seed = 7) { return trajectoryFrom(handheldSpec(seed)); }
inline TrajectoryPtr rest(double roll = 0.0, double pitch = 0.0, double yaw = 0.0) {
  return std::make_unique<test_support::StaticPose>(Eigen::Quaterniond(common::fromRollPitchYaw(roll, pitch, yaw)));
}

// The tests' default gyro bias [rad/s]: about twice the simulator's turn-on sigma.
inline const Eigen::Vector3d kGyroBias = Eigen::Vector3d(0.4, -0.6, 0.5) * kDegToRad;
// The simulator's default IMU with a constant gyro bias of exactly `gyro_bias_S` [rad/s]
// (turn-on sigma and random walk zero) and no accelerometer bias: a tilt reference the filter
// can reach (an accelerometer bias b tilts any gravity-referenced filter by b/g).
inline sim::ImuParams imuWithGyroBias(const Eigen::Vector3d& gyro_bias_S = kGyroBias) {
  sim::ImuParams p = test_support::unbiasedImu();
  p.gyro.turn_on_bias_mean = gyro_bias_S;
  return p;
}

struct ImuSample {
  double t = 0.0;
  Eigen::Vector3d gyro_S = Eigen::Vector3d::Zero(), accel_S = Eigen::Vector3d::Zero();
  Quat q_ES_true = common::quatIdentity();
  Eigen::Vector3d gyro_bias_S = Eigen::Vector3d::Zero();  // the model's true bias in it [rad/s]
};

inline std::vector<ImuSample> simulateImu(const sim::Trajectory& tr, double duration,
                                          const sim::ImuParams& params = imuWithGyroBias(),
                                          std::uint64_t seed = 1) {
  std::vector<ImuSample> out;
  for (const test_support::ImuRecord& r : test_support::imuRecords(tr, duration, params, seed)) {
    out.push_back({r.imu.t, r.imu.gyro, r.imu.accel, common::fromEigen(r.truth.q_ES), r.gyro_bias_S});
  }
  return out;
}

struct VoSample {
  double t_stamp = 0.0, t_arrival = 0.0;
  Quat q_VS = common::quatIdentity();
};

// The VO orientations of the frames in [model.start, duration) that carry a pose.
inline std::vector<VoSample> simulateVo(const sim::Trajectory& tr, double duration, const VoModel& model = {}) {
  std::vector<VoSample> out;
  for (const sim::VoOutput& o : test_support::voFrames(tr, duration, model)) {
    if (!o.has_pose) continue;
    out.push_back({o.stamp, o.publish_time, common::rotationToQuat(o.T_V_B.linear())});
  }
  return out;
}

struct RunResult {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> err;  // roll, pitch, yaw errors (estimate - truth) [rad]
  std::vector<Quat> q_est;
  std::vector<Eigen::Vector3d> gyro_bias;  // the filter's estimate [rad/s]
  Eigen::Vector3d final_bias = Eigen::Vector3d::Zero();

  // RMS of error component i over t >= t0 [rad].
  double rms(int i, double t0 = 0.0) const {
    double s = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < t0) continue;
      s += err[k][i] * err[k][i];
      ++n;
    }
    return n ? std::sqrt(s / n) : 0.0;
  }
  double maxAbs(int i, double t0 = 0.0) const {
    double m = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] >= t0) m = std::max(m, std::abs(err[k][i]));
    }
    return m;
  }
  // Mean of (estimated - true) gyro bias over t >= t0 [rad/s] (imu: the samples run).
  Eigen::Vector3d meanBiasError(const std::vector<ImuSample>& imu, double t0) const {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < t0) continue;
      s += gyro_bias[k] - imu[k].gyro_bias_S;
      ++n;
    }
    return n ? Eigen::Vector3d(s / n) : s;
  }
  Eigen::Vector3d errAt(double time) const {
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] >= time) return err[k];
    }
    return err.back();
  }
};

inline Eigen::Vector3d eulerError(const Quat& q_est, const Quat& q_true) {
  const Eigen::Vector3d a = common::rollPitchYaw(common::quatToRotation(q_est));
  const Eigen::Vector3d b = common::rollPitchYaw(common::quatToRotation(q_true));
  return Eigen::Vector3d(common::wrapAngle(a[0] - b[0]), common::wrapAngle(a[1] - b[1]),
                         common::wrapAngle(a[2] - b[2]));
}

// Feeds IMU samples in order and each VO sample once the IMU clock reaches its arrival time.
inline RunResult run(AttitudeFilter& filter, const std::vector<ImuSample>& imu,
                     const std::vector<VoSample>& vo = {}) {
  RunResult r;
  std::size_t j = 0;
  for (const ImuSample& s : imu) {
    while (j < vo.size() && vo[j].t_arrival <= s.t) {
      filter.addVision(vo[j].t_stamp, vo[j].q_VS);
      ++j;
    }
    filter.addImu(s.t, s.gyro_S, s.accel_S);
    r.t.push_back(s.t);
    r.err.push_back(eulerError(filter.q_ES(), s.q_ES_true));
    r.q_est.push_back(filter.q_ES());
    r.gyro_bias.push_back(filter.gyroBias_S());
  }
  r.final_bias = filter.gyroBias_S();
  return r;
}

}  // namespace testing
}  // namespace attitude
}  // namespace monoquad
