// Sensor streams for the core tests and benchmarks, made by the simulator's own models (no ROS,
// no physics): a scripted sim::Trajectory sampled on the IMU clock through sim::ImuModel, and
// camera frames through sim::VoEmulator over a texture-rich floor. One set of models serves
// every test folder, as PX4-ECL's one sensor_simulator does, so a test never checks an
// estimator against a private copy of the sensor model. Header only; link monoquad_sim.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/common/constants.h"
#include "monoquad/common/rotation.h"
#include "monoquad/sim/imu_model.h"
#include "monoquad/sim/trajectory.h"
#include "monoquad/sim/vo_emulator.h"

namespace monoquad {
namespace test_support {

// A body held still at one pose (power-on rest, static tests): sim::makeTrajectory has no
// motionless type, every one of them wiggles.
class StaticPose : public sim::Trajectory {
 public:
  explicit StaticPose(const Eigen::Quaterniond& q_ES,
                      const Eigen::Vector3d& p_ES = sim::TrajectorySpec().origin) {
    state_.p_ES = p_ES;
    state_.q_ES = q_ES.normalized();
  }
  sim::KinematicState at(double) const override { return state_; }

 private:
  sim::KinematicState state_;
};

// What an ideal accelerometer in S reads: f_S = R_ES^T (a_ES + g e_z), as the simulator's hand.
inline Eigen::Vector3d specificForce_S(const sim::KinematicState& k) {
  return k.q_ES.conjugate() * (k.a_ES + Eigen::Vector3d(0.0, 0.0, common::kGravity));
}

// sim::ImuParams::defaults() without any bias (turn-on sigma and random walk zero): white noise,
// range and quantisation only. Tests add the bias they mean through turn_on_bias_mean.
inline sim::ImuParams unbiasedImu() {
  sim::ImuParams p = sim::ImuParams::defaults();
  for (sim::ImuAxisParams* a : {&p.gyro, &p.accel}) {
    a->turn_on_bias_sigma = 0.0;
    a->bias_random_walk = 0.0;
  }
  return p;
}

// One IMU sample with the truth it was made from. The IMU axes are S (no mounting rotation or
// lever arm: the estimators' tests are about S).
struct ImuRecord {
  sim::ImuSample imu;                                    // the measurement
  sim::KinematicState truth;                             // at imu.t
  Eigen::Vector3d gyro_bias_S = Eigen::Vector3d::Zero();   // the model's bias in it [rad/s]
  Eigen::Vector3d accel_bias_S = Eigen::Vector3d::Zero();  // [m/s^2]
};

// Samples at t = k / rate, k = 0 .. duration * rate - 1 (the simulator's IMU clock).
inline std::vector<ImuRecord> imuRecords(const sim::Trajectory& trajectory, double duration,
                                         const sim::ImuParams& params, std::uint64_t seed) {
  sim::ImuModel model(params, seed);
  const int n = static_cast<int>(std::lround(duration * params.rate));
  std::vector<ImuRecord> out;
  out.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / params.rate;
    ImuRecord r;
    r.truth = trajectory.at(t);
    r.gyro_bias_S = model.gyroBias();  // measure() walks the bias after using it
    r.accel_bias_S = model.accelBias();
    r.imu = model.measure(t, r.truth.omega_S, specificForce_S(r.truth));
    out.push_back(r);
  }
  return out;
}

// A camera looking straight down (optical z along -z_S), at the body origin.
inline Eigen::Isometry3d downwardCamera() {
  Eigen::Isometry3d T_S_C = Eigen::Isometry3d::Identity();
  T_S_C.linear() << 1.0, 0.0, 0.0,  //
      0.0, -1.0, 0.0,               //
      0.0, 0.0, -1.0;
  return T_S_C;
}

// One VO map's stream of frames.
struct VoStreamConfig {
  sim::VoEmulatorParams emulator;  // noise, latency, offset of `vision`, initialisation, seed
  double rate = 40.0;              // camera frames [Hz], at j / rate as the simulator's clock
  double start = 0.0;              // first frame no earlier than this [s]
  // The orientation the VO is handed at initialisation (thesis 5.2.2: the attitude filter's) is
  // the truth turned by this heading about E's z axis [rad]: `vision` is E turned by it.
  double given_heading_offset = 0.0;
  Eigen::Isometry3d T_S_C = downwardCamera();
};

// The emulator's output for every frame in [start, end), frame order (publish_time is the
// arrival). The floor is texture-rich everywhere: the stream is about noise, latency and the
// map's life cycle, not about the world. Frames with has_pose carry T_V_B.
inline std::vector<sim::VoOutput> voFrames(const sim::Trajectory& trajectory, double end,
                                           const VoStreamConfig& config) {
  sim::VoEmulator vo(config.emulator, config.T_S_C, [](double, double) { return 1.0; }, sim::Footprint());
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(config.given_heading_offset, Eigen::Vector3d::UnitZ()));
  std::vector<sim::VoOutput> out;
  for (auto j = static_cast<long>(std::ceil(config.start * config.rate - 1e-9));; ++j) {
    const double t = static_cast<double>(j) / config.rate;
    if (t >= end) break;
    const sim::KinematicState k = trajectory.at(t);
    sim::VoFrameInput in;
    in.t = t;
    in.T_E_S.linear() = k.q_ES.toRotationMatrix();
    in.T_E_S.translation() = k.p_ES;
    in.q_ES_given = common::fromEigen(turn * k.q_ES);
    out.push_back(vo.processFrame(in));
  }
  return out;
}

}  // namespace test_support
}  // namespace monoquad
