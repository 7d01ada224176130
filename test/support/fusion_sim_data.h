// The fuser's test streams, made by the simulator's own models (test/support/sim_sensors.h):
// a sim::Trajectory (the hand-held random walk, or the hand hold for a hover), the IMU through
// sim::ImuModel (MPU6050 defaults: noise, turn-on bias and its random walk, range,
// quantisation) and the VO through sim::VoEmulator (noise, latency, stages, the map life cycle,
// the scene depth), as the attitude filter and the VO emulator feed the fuser in the simulator.
// On top, what the simulator does not script: a slow tilt error of the attitude filter's q_ES,
// a hover after the excitation, a scale that drifts or changes with every new map. Used by
// test/fusion and test/bench/fusion_*; link monoquad_sim.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/common/constants.h"
#include "monoquad/common/rotation.h"
#include "monoquad/fusion/position_fuser.h"
#include "monoquad/sim/trajectory.h"
#include "sim_sensors.h"

namespace monoquad {
namespace fusion {
namespace testing {

struct Truth {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ES = Eigen::Matrix3d::Identity();
};

// Hand-held motion: the simulator's `handheld` random walk in a 1.8 x 1.8 x 1.2 m box, 1.5 m
// above the floor, moving from t = 0 (no ramp), +-17 deg roll/pitch and +-46 deg yaw.
inline sim::TrajectorySpec handheldSpec() {
  sim::TrajectorySpec s;
  s.type = "handheld";
  s.origin = Eigen::Vector3d(0.0, 0.0, 1.5);
  s.size = 1.8;
  s.height = 1.2;
  s.period = 6.0;
  s.ramp = 0.0;
  s.tilt_amplitude = 0.3;
  s.yaw_amplitude = 0.8;
  s.seed = 1;
  return s;
}

struct SimConfig {
  sim::TrajectorySpec trajectory = handheldSpec();
  double duration = 20.0;                    // [s]
  // From settle_from the translation fades over settle_time to settle_level of its offset
  // from trajectory.origin: a hover after the excitation (settle_from < 0: never).
  double settle_from = -1.0;                 // [s]
  double settle_time = 2.0;                  // [s]
  double settle_level = 0.003;
  sim::ImuParams imu = sim::ImuParams::defaults();  // 400 Hz, MPU6050 class
  double attitude_error = 0.0;               // [rad] amplitude of a slow tilt error of q_ES
  double scale = 1.26;                       // lambda [VO units/m] of the first map
  double scale_drift = 0.0;                  // relative lambda change per second
  double reinit_scale_factor = 1.0;          // each new map's scale = the previous one's x this
  bool scene_depth = true;                   // VoStatus carries the scene depth
  double vo_sigma = 0.005;                   // [VO units]
  double vo_latency = 0.02;                  // [s]
  double vo_rate = 40.0;                     // [Hz]
  double vo_start = 0.1;                     // [s] first VO pose
  // Camera blackouts [start, end): the VO relocalises; after 0.5 s it is lost and resets itself
  // at once, then re-initialises (new origin, reset_count + 1) 0.2 s after the camera returns.
  std::vector<std::pair<double, double>> dropouts;
  unsigned seed = 1;                         // IMU and VO noise
};

// A hand holding still: mm jitter, no excitation.
inline SimConfig hoverConfig() {
  SimConfig c;
  c.trajectory.type = "hand_hold";
  c.trajectory.hold_wiggle = 0.002;
  c.trajectory.hold_frequency = 0.4;
  c.trajectory.hold_tilt = 0.005;
  return c;
}

// The trajectory with its translation faded about the origin from settle_from on (a hover).
class SettledTrajectory : public sim::Trajectory {
 public:
  SettledTrajectory(std::unique_ptr<sim::Trajectory> motion, const SimConfig& c)
      : motion_(std::move(motion)), c_(c) {}

  sim::KinematicState at(double t) const override {
    sim::KinematicState s = motion_->at(t);
    if (c_.settle_from < 0.0 || t <= c_.settle_from) return s;
    // Envelope e(t) from 1 to settle_level (cosine blend) and its derivatives.
    const double u = std::min(1.0, (t - c_.settle_from) / c_.settle_time);
    const double k = common::kPi / c_.settle_time, span = 1.0 - c_.settle_level;
    const double e = c_.settle_level + span * 0.5 * (1.0 + std::cos(common::kPi * u));
    double de = 0.0, dde = 0.0;
    if (u < 1.0) {
      de = -span * 0.5 * k * std::sin(common::kPi * u);
      dde = -span * 0.5 * k * k * std::cos(common::kPi * u);
    }
    const Eigen::Vector3d d = s.p_ES - c_.trajectory.origin;
    s.a_ES = dde * d + 2.0 * de * s.v_ES + e * s.a_ES;
    s.v_ES = de * d + e * s.v_ES;
    s.p_ES = c_.trajectory.origin + e * d;
    return s;
  }

 private:
  std::unique_ptr<sim::Trajectory> motion_;
  SimConfig c_;
};

struct Event {
  enum Kind { kImu, kVo, kStatus } kind;
  double arrival;
  ImuSample imu;
  VoSample vo;                               // kStatus: vo.t is the status' image stamp
  VoStage stage = VoStage::Tracking;
  std::uint32_t reset_count = 0;
  double scene_depth = 0.0;
};

// The generated stream, in arrival order, and the VO map origins over time.
struct SimData {
  SimConfig config;
  std::shared_ptr<const sim::Trajectory> trajectory;
  std::vector<Event> events;
  std::vector<std::pair<double, Eigen::Vector3d>> origins;  // (first pose of a map, origin)
  Eigen::Vector3d accel_bias_end = Eigen::Vector3d::Zero();  // the IMU model's bias at the end [m/s^2]

  Truth truthAt(double t) const {
    const sim::KinematicState k = trajectory->at(t);
    return Truth{k.p_ES, k.v_ES, k.a_ES, k.q_ES.toRotationMatrix()};
  }
  // The VO map origin active at t (the fuser's world frame is the VO's, aligned with E).
  Eigen::Vector3d originAt(double t) const {
    Eigen::Vector3d o = origins.front().second;
    for (const auto& e : origins) {
      if (e.first <= t) o = e.second;
    }
    return o;
  }
  // Number of maps started at or before t, minus one.
  int mapAt(double t) const {
    int k = -1;
    for (const auto& e : origins) k += e.first <= t ? 1 : 0;
    return std::max(k, 0);
  }
  double scaleAt(double t) const {
    return std::pow(config.reinit_scale_factor, mapAt(t)) * config.scale * (1.0 + config.scale_drift * t);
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
  data.trajectory = std::make_shared<SettledTrajectory>(sim::makeTrajectory(c.trajectory), c);
  const sim::Trajectory& motion = *data.trajectory;

  // IMU: the simulator's model; q_ES as the attitude filter gives it (with its slow tilt
  // error), the gyro bias-corrected.
  const std::vector<test_support::ImuRecord> imu = test_support::imuRecords(motion, c.duration, c.imu, c.seed);
  for (const auto& r : imu) {
    if (r.imu.t <= 0.0) continue;  // the fuser's clock starts with the first sample after 0
    Event e{Event::kImu, r.imu.t, {}, {}};
    e.imu.t = r.imu.t;
    Eigen::Matrix3d R_err = Eigen::Matrix3d::Identity();
    if (c.attitude_error > 0.0) {
      const double t = r.imu.t;
      R_err = common::expSO3(c.attitude_error *
                             Eigen::Vector3d(std::sin(0.7 * t), std::cos(0.5 * t), 0.3 * std::sin(0.3 * t)));
    }
    e.imu.q_ES = Eigen::Quaterniond(r.truth.q_ES.toRotationMatrix() * R_err);
    e.imu.gyro_S = r.imu.gyro - r.gyro_bias_S;
    e.imu.accel_S = r.imu.accel;
    data.events.push_back(e);
    data.accel_bias_end = r.accel_bias_S;
  }

  // VO: the emulator with the fuser's noise, latency and map life cycle. It needs init_frames
  // textured frames to start a map: the camera starts that many frames before vo_start.
  test_support::VoStreamConfig vc;
  sim::VoEmulatorParams& p = vc.emulator;
  p.scale = c.scale;
  p.position_sigma = c.vo_sigma;
  p.orientation_sigma = 0.0;      // the fuser rotates with the attitude filter's q_ES, not the VO's
  p.scene_depth_rel_sigma = 0.0;  // the hand-over's allowance (rel_std) covers the depth's error
  p.latency = c.vo_latency;
  p.init_frames = static_cast<int>(std::lround(0.2 * c.vo_rate)) + 1;  // TRACKING 0.2 s after the camera returns
  p.init_translation = 0.0;       // a hovering VO initialises too (the hand-over's case)
  p.lost_auto_reset = 1.0 / c.vo_rate;
  p.dropout_windows = c.dropouts;
  p.seed = c.seed;
  vc.rate = c.vo_rate;
  vc.start = c.vo_start - (p.init_frames - 1) / c.vo_rate;
  std::uint32_t map_reset_count = 0;
  for (const sim::VoOutput& out : test_support::voFrames(motion, c.duration, vc)) {
    const double t = out.stamp;
    if (out.has_pose && (data.origins.empty() || out.reset_count != map_reset_count)) {
      // The emulator's new map starts at the body's position, aligned with the given q_ES.
      data.origins.emplace_back(t, motion.at(t).p_ES);
      map_reset_count = out.reset_count;
    }
    if (t < c.vo_start - 1e-9) continue;
    // The scale of this frame's map: the emulator's fixed one, times the drift and the factor
    // of every new map (SVO gives each new map its own scale).
    const double g = data.origins.empty() ? 1.0 : data.scaleAt(t) / c.scale;
    Event st{Event::kStatus, out.publish_time, {}, {}};
    st.vo.t = t;
    st.stage = static_cast<VoStage>(out.stage);
    st.reset_count = out.reset_count;
    st.scene_depth = c.scene_depth ? g * out.scene_depth : 0.0;
    data.events.push_back(st);
    if (!out.has_pose) continue;
    Event e{Event::kVo, out.publish_time, {}, {}};
    e.vo.t = t;
    e.vo.pbar_VS = g * out.T_V_B.translation();
    e.vo.q_VS = Eigen::Quaterniond(out.T_V_B.linear());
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
    const Truth s = data.truthAt(t);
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
