// Synthetic sensor data for the fusion tests: a hand-held-like Lissajous motion in a
// 2 x 2 x 2 m box with rotation, IMU at 400 Hz with MPU6050-class noise and a bias, VO at
// 40 Hz with scale, noise, latency and dropouts, as the VO emulator and attitude filter
// produce them (the VO re-initialises at the current position, aligned with the IMU).
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/constants.h"
#include "monoquad/common/rotation.h"
#include "monoquad/fusion/position_fuser.h"

namespace monoquad {
namespace fusion {
namespace testing {

struct Truth {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ES = Eigen::Matrix3d::Identity();
};

struct SimConfig {
  // Motion: p = amplitude .* sin(omega t + phase) (a 2 x 2 x 2 m box for amplitude 1 m).
  Eigen::Vector3d amplitude{0.9, 0.9, 0.6};  // [m]
  Eigen::Vector3d omega{1.3, 1.7, 1.1};      // [rad/s]
  Eigen::Vector3d phase{0.3, 1.1, 2.0};      // [rad]
  Eigen::Vector3d rot_amplitude{0.3, 0.3, 0.8};  // roll, pitch, yaw [rad]
  Eigen::Vector3d rot_omega{0.9, 1.2, 0.5};      // [rad/s]
  double duration = 20.0;                    // [s]
  // From settle_from the translation fades over settle_time to settle_level of the amplitude:
  // a hover after the excitation (settle_from < 0: never).
  double settle_from = -1.0;                 // [s]
  double settle_time = 2.0;                  // [s]
  double settle_level = 0.003;
  double imu_rate = 400.0;                   // [Hz]
  double vo_rate = 40.0;                     // [Hz]
  double accel_density = 400e-6 * common::kGravity;  // [m/s^2/sqrt(Hz)] MPU6050
  Eigen::Vector3d accel_bias{0.08, -0.06, 0.05};     // [m/s^2] in S
  double attitude_error = 0.0;               // [rad] amplitude of a slow tilt error of q_ES
  double scale = 1.26;                       // lambda [VO units/m]
  double scale_drift = 0.0;                  // relative lambda change per second
  double reinit_scale_factor = 1.0;          // each new map's scale = the previous one's x this
  double floor_z = -1.5;                     // [m] ground height (camera looks along -z of S)
  bool scene_depth = true;                   // VoStatus carries the scene depth
  double vo_sigma = 0.005;                   // [VO units]
  double vo_latency = 0.02;                  // [s]
  double vo_start = 0.1;                     // [s] VO tracking from here
  // Intervals without VO (status RELOCALIZING). After one longer than 0.5 s the VO comes
  // back re-initialised at the current position (reset_count + 1, 0.2 s INITIALIZING).
  std::vector<std::pair<double, double>> dropouts;
  unsigned seed = 1;
};

inline SimConfig hoverConfig() {
  SimConfig c;
  c.amplitude = Eigen::Vector3d(0.002, 0.002, 0.001);  // a hand holding still: mm jitter
  c.omega = Eigen::Vector3d(3.1, 2.3, 2.7);
  c.rot_amplitude = Eigen::Vector3d(0.005, 0.005, 0.005);
  return c;
}

inline Truth truthAt(const SimConfig& c, double t) {
  Truth s;
  // Envelope e(t) of the translation and its derivatives (cosine blend from 1 to settle_level).
  double e = 1.0, de = 0.0, dde = 0.0;
  if (c.settle_from >= 0.0 && t > c.settle_from) {
    const double u = std::min(1.0, (t - c.settle_from) / c.settle_time);
    const double k = common::kPi / c.settle_time, span = 1.0 - c.settle_level;
    e = c.settle_level + span * 0.5 * (1.0 + std::cos(common::kPi * u));
    if (u < 1.0) {
      de = -span * 0.5 * k * std::sin(common::kPi * u);
      dde = -span * 0.5 * k * k * std::cos(common::kPi * u);
    }
  }
  for (int i = 0; i < 3; ++i) {
    const double arg = c.omega[i] * t + c.phase[i];
    const double w = c.omega[i], A = c.amplitude[i];
    s.p[i] = e * A * std::sin(arg);
    s.v[i] = de * A * std::sin(arg) + e * A * w * std::cos(arg);
    s.a[i] = dde * A * std::sin(arg) + 2.0 * de * A * w * std::cos(arg) - e * A * w * w * std::sin(arg);
  }
  const Eigen::Vector3d rpy = c.rot_amplitude.cwiseProduct(
      Eigen::Vector3d(std::sin(c.rot_omega[0] * t), std::sin(c.rot_omega[1] * t + 0.5),
                      std::sin(c.rot_omega[2] * t + 1.0)));
  s.R_ES = common::fromRollPitchYaw(rpy[0], rpy[1], rpy[2]);
  return s;
}

struct Event {
  enum Kind { kImu, kVo, kStatus } kind;
  double arrival;
  ImuSample imu;
  VoSample vo;
  VoStage stage = VoStage::Tracking;
  std::uint32_t reset_count = 0;
  double scene_depth = 0.0;
};

// The generated stream, in arrival order, and the VO map origin over time.
struct SimData {
  SimConfig config;
  std::vector<Event> events;
  std::vector<std::pair<double, Eigen::Vector3d>> origins;  // (time of VO (re)init, origin)

  // True position relative to the VO map origin active at t (the fuser's world frame).
  Eigen::Vector3d originAt(double t) const {
    Eigen::Vector3d o = origins.front().second;
    for (const auto& e : origins) {
      if (e.first <= t) o = e.second;
    }
    return o;
  }
  double scaleAt(double t) const {
    double map_factor = 1.0;
    for (std::size_t i = 1; i < origins.size(); ++i) {
      if (origins[i].first <= t) map_factor *= config.reinit_scale_factor;
    }
    return map_factor * config.scale * (1.0 + config.scale_drift * t);
  }
};

inline bool inDropout(const SimConfig& c, double t) {
  for (const auto& d : c.dropouts) {
    if (t >= d.first && t < d.second) return true;
  }
  return false;
}

inline SimData generate(const SimConfig& c) {
  SimData data;
  data.config = c;
  std::mt19937 rng(c.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double sigma_acc = c.accel_density * std::sqrt(c.imu_rate);
  const Eigen::Vector3d g_E(0.0, 0.0, -common::kGravity);

  const int n_imu = static_cast<int>(c.duration * c.imu_rate);
  for (int k = 1; k <= n_imu; ++k) {
    const double t = k / c.imu_rate;
    const Truth s = truthAt(c, t);
    Event e{Event::kImu, t, {}, {}};
    e.imu.t = t;
    Eigen::Matrix3d R_err = Eigen::Matrix3d::Identity();
    if (c.attitude_error > 0.0) {
      R_err = common::expSO3(c.attitude_error *
                             Eigen::Vector3d(std::sin(0.7 * t), std::cos(0.5 * t), 0.3 * std::sin(0.3 * t)));
    }
    e.imu.q_ES = Eigen::Quaterniond(s.R_ES * R_err);
    const Truth s2 = truthAt(c, t + 1e-5);
    e.imu.gyro_S = common::logSO3(s.R_ES.transpose() * s2.R_ES) / 1e-5;
    e.imu.accel_S = s.R_ES.transpose() * (s.a - g_E) + c.accel_bias +
                    sigma_acc * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    data.events.push_back(e);
  }

  // VO frames with the map life cycle of the emulator.
  std::uint32_t reset_count = 0;
  Eigen::Vector3d origin = truthAt(c, c.vo_start).p;
  data.origins.emplace_back(c.vo_start, origin);
  double tracking_from = c.vo_start;
  bool was_out = false;
  double out_since = 0.0;
  const int n_vo = static_cast<int>(c.duration * c.vo_rate);
  for (int j = 0; j < n_vo; ++j) {
    const double t = j / c.vo_rate;
    if (t < c.vo_start) continue;
    Event st{Event::kStatus, t + c.vo_latency, {}, {}};
    st.vo.t = t;
    if (inDropout(c, t)) {
      if (!was_out) out_since = t;
      was_out = true;
      st.stage = VoStage::Relocalizing;
      st.reset_count = reset_count;
      data.events.push_back(st);
      continue;
    }
    if (was_out && t - out_since > 0.5) {
      ++reset_count;
      origin = truthAt(c, t).p;
      data.origins.emplace_back(t, origin);
      tracking_from = t + 0.2;
    }
    was_out = false;
    st.reset_count = reset_count;
    st.stage = t < tracking_from ? VoStage::Initializing : VoStage::Tracking;
    const Truth s = truthAt(c, t);
    const double lambda = data.scaleAt(t);
    if (c.scene_depth && st.stage == VoStage::Tracking) {
      // Depth along the optical axis (-z of S) of the floor straight ahead.
      const double cos_tilt = s.R_ES(2, 2);
      st.scene_depth = lambda * (s.p.z() - c.floor_z) / cos_tilt;
    }
    data.events.push_back(st);
    if (st.stage != VoStage::Tracking) continue;

    Event e{Event::kVo, t + c.vo_latency, {}, {}};
    e.vo.t = t;
    e.vo.pbar_VS = lambda * (s.p - origin) + c.vo_sigma * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    e.vo.q_VS = Eigen::Quaterniond(s.R_ES);
    data.events.push_back(e);
  }
  // Arrival order; at equal arrival the IMU sample first (it carries the clock).
  std::stable_sort(data.events.begin(), data.events.end(), [](const Event& a, const Event& b) {
    if (a.arrival != b.arrival) return a.arrival < b.arrival;
    return a.kind == Event::kImu && b.kind != Event::kImu;
  });
  return data;
}

inline void feed(PositionFuser& fuser, const Event& e) {
  switch (e.kind) {
    case Event::kImu: fuser.addImu(e.imu); break;
    case Event::kVo: fuser.addVo(e.vo); break;
    case Event::kStatus: fuser.addVoStatus(e.vo.t, e.stage, e.reset_count, e.scene_depth); break;
  }
}

// Per-IMU-sample record of a run.
struct Record {
  double t;
  Phase phase;
  bool valid;
  Eigen::Vector3d p_err, v_err;  // estimate - truth [m], [m/s]
  double scale, scale_true;
  StateVec x;
  StateCov P;
  Eigen::Vector3d p_true, v_true;
};

// Runs the fuser over the stream; `on_record` sees every IMU step.
template <typename F>
void run(PositionFuser& fuser, const SimData& data, F on_record) {
  for (const auto& e : data.events) {
    feed(fuser, e);
    if (e.kind != Event::kImu) continue;
    const double t = e.imu.t;
    const Truth s = truthAt(data.config, t);
    const FuserOutput out = fuser.output();
    Record r;
    r.t = t;
    r.phase = fuser.phase();
    r.valid = out.valid;
    r.p_true = s.p - data.originAt(t);
    r.v_true = s.v;
    r.p_err = out.p_ES - r.p_true;
    r.v_err = out.v_ES - s.v;
    r.scale = fuser.running() ? fuser.filter().scale() : 0.0;
    r.scale_true = data.scaleAt(t);
    r.x = fuser.filter().x();
    r.P = fuser.filter().P();
    on_record(r);
  }
}

}  // namespace testing
}  // namespace fusion
}  // namespace monoquad
