// Test helper (header only, shared by the gtests and bench_attitude_replay): analytic
// hand-held style trajectories with exact angular rate and specific force, an MPU6050-class
// IMU at 400 Hz (white noise + constant bias) and a VO orientation at 40 Hz with latency and
// noise, so the filter is tested without the simulator.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/attitude/attitude_filter.h"
#include "monoquad/common/constants.h"
#include "monoquad/common/rotation.h"

namespace monoquad {
namespace attitude {
namespace testing {

using common::kDegToRad;
using common::Quat;

// a sin(w t + phase) and its derivatives.
struct Sine {
  double a, w, phase;
  double f(double t) const { return a * std::sin(w * t + phase); }
  double d(double t) const { return a * w * std::cos(w * t + phase); }
  double dd(double t) const { return -a * w * w * std::sin(w * t + phase); }
};

struct Motion {
  Quat q_ES;
  Eigen::Vector3d omega_S;  // [rad/s]
  Eigen::Vector3d accel_S;  // specific force [m/s^2]
};

// Position and ZYX angles as sums of sines, faded in smoothly over ramp_time [s] after
// rest_time [s] of rest (as the simulator's trajectories start), so the IMU sees the motion
// exactly: no velocity step.
struct Trajectory {
  std::vector<Sine> pos[3];
  std::vector<Sine> rpy[3];
  Eigen::Vector3d rpy0 = Eigen::Vector3d::Zero();  // angles at rest [rad]
  double rest_time = 0.0;
  double ramp_time = 2.0;

  // Value, first and second derivative of envelope(t) * sum of sines.
  Eigen::Vector3d eval(const std::vector<Sine>& terms, double t) const {
    double g = 0.0, dg = 0.0, ddg = 0.0;
    for (const Sine& x : terms) {
      g += x.f(t);
      dg += x.d(t);
      ddg += x.dd(t);
    }
    double e = 1.0, de = 0.0, dde = 0.0;
    if (t < ramp_time) {  // smoothstep 3 s^2 - 2 s^3
      const double s = t / ramp_time;
      e = s * s * (3.0 - 2.0 * s);
      de = 6.0 * s * (1.0 - s) / ramp_time;
      dde = (6.0 - 12.0 * s) / (ramp_time * ramp_time);
    }
    return Eigen::Vector3d(e * g, de * g + e * dg, dde * g + 2.0 * de * dg + e * ddg);
  }

  Motion at(double t_abs) const {
    const double t = t_abs - rest_time;
    Eigen::Vector3d acc_E = Eigen::Vector3d::Zero(), ang = rpy0, rate = Eigen::Vector3d::Zero();
    if (t > 0.0) {
      for (int i = 0; i < 3; ++i) {
        acc_E[i] = eval(pos[i], t)[2];
        const Eigen::Vector3d a = eval(rpy[i], t);
        ang[i] += a[0];
        rate[i] = a[1];
      }
    }
    const double phi = ang[0], theta = ang[1];
    Motion m;
    const Eigen::Matrix3d R_ES = common::fromRollPitchYaw(ang[0], ang[1], ang[2]);
    m.q_ES = common::rotationToQuat(R_ES);
    // ZYX Euler rates to body rates.
    m.omega_S = Eigen::Vector3d(rate[0] - rate[2] * std::sin(theta),
                                rate[1] * std::cos(phi) + rate[2] * std::sin(phi) * std::cos(theta),
                                -rate[1] * std::sin(phi) + rate[2] * std::cos(phi) * std::cos(theta));
    m.accel_S = R_ES.transpose() * (acc_E + Eigen::Vector3d(0.0, 0.0, common::kGravity));
    return m;
  }
};

inline Trajectory rest(double roll = 0.0, double pitch = 0.0, double yaw = 0.0) {
  Trajectory tr;
  tr.rpy0 = Eigen::Vector3d(roll, pitch, yaw);
  return tr;
}

// Figure-8 in the horizontal plane (period 5 s, peak 1.3 and 1.9 m/s^2) with vertical bobbing,
// rolling and pitching up to ~30 deg and sweeping heading +-60 deg.
inline Trajectory figure8() {
  const double w = 2.0 * common::kPi / 5.0;
  Trajectory tr;
  tr.rest_time = 1.0;
  tr.pos[0] = {{0.8, w, 0.0}};
  tr.pos[1] = {{0.3, 2.0 * w, 0.0}};
  tr.pos[2] = {{0.1, 1.5 * w, 0.3}};
  tr.rpy[0] = {{20.0 * kDegToRad, 2.0 * w, 0.0}, {8.0 * kDegToRad, 0.7 * w, 1.0}};
  tr.rpy[1] = {{-18.0 * kDegToRad, w, 0.5}, {8.0 * kDegToRad, 1.7 * w, 2.0}};
  tr.rpy[2] = {{60.0 * kDegToRad, 0.5 * w, 0.0}, {10.0 * kDegToRad, 1.3 * w, 0.4}};
  return tr;
}

// Random hand-held motion: a few sines per axis with random frequencies and phases, scaled to
// about 1-2 m/s^2 and up to ~30 deg of tilt.
inline Trajectory handheld(unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.1, 0.8), phase(0.0, 2.0 * common::kPi);
  Trajectory tr;
  tr.rest_time = 1.0;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double w = 2.0 * common::kPi * freq(rng);
      // Acceleration amplitude ~0.6 m/s^2 per sine (0.3 vertically).
      tr.pos[i].push_back({(i == 2 ? 0.3 : 0.6) / (w * w), w, phase(rng)});
      const double amp = (i == 2 ? 40.0 : 9.0) * kDegToRad;
      tr.rpy[i].push_back({amp, 2.0 * common::kPi * freq(rng), phase(rng)});
    }
  }
  return tr;
}

struct ImuModel {
  double rate = 400.0;                          // [Hz]
  double gyro_density = 0.005 * kDegToRad;      // [rad/s/sqrt(Hz)]
  double accel_density = 400e-6 * common::kGravity;  // [m/s^2/sqrt(Hz)]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d(0.4, -0.6, 0.5) * kDegToRad;  // [rad/s]
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();                       // [m/s^2]
  // Gyro bias drift [rad/s^2]: bias(t) = gyro_bias + gyro_bias_rate t, a stand-in for the
  // random walk (the simulator's K = 4e-5 rad/s^2/sqrt(Hz) moves a bias by ~3e-4 rad/s in 60 s).
  Eigen::Vector3d gyro_bias_rate = Eigen::Vector3d::Zero();
};

struct ImuSample {
  double t;
  Eigen::Vector3d gyro_S, accel_S;
  Quat q_ES_true;
};

inline std::vector<ImuSample> simulateImu(const Trajectory& tr, double duration, const ImuModel& m,
                                          unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double gs = m.gyro_density * std::sqrt(m.rate), as = m.accel_density * std::sqrt(m.rate);
  std::vector<ImuSample> out;
  const int n = static_cast<int>(duration * m.rate);
  out.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double t = k / m.rate;
    const Motion mo = tr.at(t);
    ImuSample s{t, mo.omega_S + m.gyro_bias + m.gyro_bias_rate * t, mo.accel_S + m.accel_bias, mo.q_ES};
    for (int i = 0; i < 3; ++i) {
      s.gyro_S[i] += gs * n01(rng);
      s.accel_S[i] += as * n01(rng);
    }
    out.push_back(s);
  }
  return out;
}

struct VoModel {
  double rate = 40.0;                   // [Hz]
  double latency = 0.02;                // arrival after the image stamp [s]
  double noise = 0.2 * kDegToRad;       // per axis [rad]
  double start = 0.0;                   // first image [s]
  Quat q_VE = common::quatIdentity();   // the VO frame's offset from E
};

struct VoSample {
  double t_stamp, t_arrival;
  Quat q_VS;
};

inline std::vector<VoSample> simulateVo(const Trajectory& tr, double duration, const VoModel& m,
                                        unsigned seed = 2) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<VoSample> out;
  for (double t = m.start; t < duration; t += 1.0 / m.rate) {
    const Eigen::Vector3d e(m.noise * n01(rng), m.noise * n01(rng), m.noise * n01(rng));
    const Quat noise = common::rotationToQuat(common::expSO3(e));
    out.push_back({t, t + m.latency,
                   common::quatMultiply(common::quatMultiply(m.q_VE, tr.at(t).q_ES), noise)});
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
  // Mean of (estimated - simulated) gyro bias over t >= t0 [rad/s] (imu: the samples run).
  Eigen::Vector3d meanBiasError(const std::vector<ImuSample>& imu, const ImuModel& m, double t0) const {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < t0) continue;
      s += gyro_bias[k] - (m.gyro_bias + m.gyro_bias_rate * imu[k].t);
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
