// Closed-loop test plant for the controller tests: the rigid body of thesis (3.26), (3.27)
// with the full gyroscopic term, the simulator's motor model (sim::MotorModel: the lag on the
// rotor speed), IMU model (sim::ImuModel: white noise, a known accelerometer bias, the MPU's
// range and quantisation) and drag parameters (config/quad_sim.yaml), the airframe's mixer, a
// hand that can hold the vehicle, external forces, and an estimate with delay and noise. RK4
// at 0.5 ms (thrust held over a step, as the simulator does); the controller runs once per
// 2.5 ms IMU sample as in the node. The rigid body stays here rather than the simulator's
// Bullet body: the tests need a thrust weaker than modelled and a centre-of-mass moment,
// which sim::QuadDynamics does not model.
#pragma once

#include <deque>
#include <functional>
#include <limits>
#include <random>

#include <Eigen/Core>

#include "monoquad/common/airframe.h"
#include "monoquad/common/constants.h"
#include "monoquad/common/random.h"
#include "monoquad/common/rotation.h"
#include "monoquad/control/flight_controller.h"
#include "monoquad/sim/dynamics.h"
#include "monoquad/sim/imu_model.h"
#include "monoquad/sim/motor_model.h"
#include "monoquad/sim/powered_motors.h"
#include "../support/source_tree.h"

namespace monoquad {
namespace control {
namespace test {

using test_support::sourceFile;
inline common::Airframe testAirframe() { return test_support::airframe(); }
// The simulator's drag (and other dynamics) parameters.
inline sim::DynamicsParams simDynamics() {
  auto src = common::YamlParamSource::fromFile(sourceFile("config/quad_sim.yaml"));
  common::ParamReader reader(src, "dynamics");
  return sim::DynamicsParams::fromParams(reader);
}
inline ControllerParams defaultParams() {
  auto src = common::YamlParamSource::fromFile(sourceFile("config/controller.yaml"));
  common::ParamReader reader(src);
  return loadControllerParams(reader);
}

struct PlantState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  common::Quat q = common::quatIdentity();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  // body rates
  Eigen::Vector4d T = Eigen::Vector4d::Zero();  // rotor thrusts (lagged) over the current step
};

struct PlantConfig {
  double thrust_scale = 1.0;       // true thrust / modelled (battery, air density)
  Eigen::Vector3d moment_offset_S = Eigen::Vector3d::Zero();  // centre of mass offset [N m]
  Eigen::Vector3d wind_force_E = Eigen::Vector3d::Zero();     // constant [N]
  // Drag as the simulator models it: frame [N s/m] per body axis, rotor [1/(m/s)] in-plane
  // per newton of thrust.
  Eigen::Vector3d frame_drag = simDynamics().linear_drag;
  double rotor_drag = simDynamics().rotor_drag;
  double floor_z = -1.0;           // floor height in world (held at 1 m above it)
  // Estimate seen by the controller.
  double odom_delay = 0.0;         // [s] age of /odom when it arrives
  bool odom_stamped_true_time = true;  // stamp = time of validity (else the arrival time)
  double odom_period = 0.0025;     // [s]
  double pos_noise = 0.0, vel_noise = 0.0;  // [m], [m/s] white
  // IMU white noise per sample [rad/s], [m/s^2] and the attitude filter's error [rad].
  double gyro_noise = 0.0, accel_noise = 0.0, att_noise = 0.0;
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();        // [m/s^2], not estimated
  unsigned seed = 1;
  // The rotors on a battery or tether bus (sim::PoweredMotors) instead of the nominal one; the
  // controller reads the bus every power_period as from power/state.
  std::optional<power::PowerParams> power;
  double power_period = 0.02;  // [s]
};

class ClosedLoop {
 public:
  ClosedLoop(const ControllerParams& params, const PlantConfig& cfg)
      : airframe_(testAirframe()),
        ctrl_(params, airframe_),
        cfg_(cfg),
        rng_(cfg.seed),
        motors_(airframe_.propulsion),
        imu_(imuParams(cfg), cfg.seed) {
    A_ = airframe_.momentMatrix();
    if (cfg.power) powered_.emplace(*cfg.power, airframe_);
  }
  const power::PowerState* power() const { return powered_ ? &powered_->system().state() : nullptr; }
  power::PowerSystem* powerSystem() { return powered_ ? &powered_->system() : nullptr; }

  FlightController& controller() { return ctrl_; }
  PlantState& state() { return x_; }
  const common::Airframe& airframe() const { return airframe_; }
  double time() const { return t_; }
  const MotorOutput& lastCommand() const { return cmd_; }

  void setHand(bool holding) { hand_ = holding; }
  void setExternalForce(const Eigen::Vector3d& f_E) { f_ext_ = f_E; }
  void setEstimateHealthy(bool healthy) { healthy_ = healthy; }
  void setParallaxWanted(bool wanted) { parallax_wanted_ = wanted; }
  void setOdomEnabled(bool on) { odom_on_ = on; }
  // A dead IMU: NaN samples to the controller (the plant flies on with what it gets).
  void setImuNan(bool on) { imu_nan_ = on; }
  void setButton(bool pressed) { ctrl_.setButton(pressed); }
  void setOriginResetCount(std::uint32_t c) { origin_count_ = c; }
  // Frame offset of the estimate: odom position = true position - origin_E (re-origin).
  void setOrigin(const Eigen::Vector3d& origin_E) { origin_E_ = origin_E; }
  const Eigen::Vector3d& origin() const { return origin_E_; }

  // Runs `seconds`; `each` is called after every controller step.
  void run(double seconds, const std::function<void()>& each = {}) {
    const int steps = static_cast<int>(std::round(seconds / kImuPeriod));
    for (int k = 0; k < steps; ++k) {
      controlStep();
      for (int j = 0; j < kSub; ++j) physicsStep(kImuPeriod / kSub);
      t_ += kImuPeriod;
      if (each) each();
    }
  }

  static constexpr double kImuPeriod = 0.0025;

 private:
  static constexpr int kSub = 5;

  // The simulator's IMU with the plant's noise: sigma per sample = density sqrt(rate).
  static sim::ImuParams imuParams(const PlantConfig& cfg) {
    sim::ImuParams p = sim::ImuParams::defaults();
    p.rate = static_cast<int>(std::round(1.0 / kImuPeriod));
    for (sim::ImuAxisParams* a : {&p.gyro, &p.accel}) {
      a->bias_random_walk = 0.0;
      a->turn_on_bias_sigma = 0.0;
    }
    p.gyro.noise_density = cfg.gyro_noise / std::sqrt(static_cast<double>(p.rate));
    p.accel.noise_density = cfg.accel_noise / std::sqrt(static_cast<double>(p.rate));
    p.accel.turn_on_bias_mean = cfg.accel_bias;
    return p;
  }

  void controlStep() {
    std::normal_distribution<double> n(0.0, 1.0);
    auto noise3 = [&](double s) { return Eigen::Vector3d(s * common::randomVector3(n, rng_)); };
    // Estimate: history of true states, delivered `odom_delay` late.
    history_.push_back({t_, x_});
    while (history_.size() > 2 && history_[1].t <= t_ - cfg_.odom_delay - 1e-9) history_.pop_front();
    FusionInput fusion;
    fusion.healthy = healthy_;
    fusion.parallax_wanted = parallax_wanted_;
    fusion.origin_reset_count = origin_count_;
    ctrl_.setFusion(fusion);
    if (odom_on_ && t_ - last_odom_ >= cfg_.odom_period - 1e-9) {
      last_odom_ = t_;
      const auto& h = history_.front();
      Odometry o;
      o.t = cfg_.odom_stamped_true_time ? h.t : t_;
      if (o.t > last_odom_stamp_) {
        last_odom_stamp_ = o.t;
        o.p_ES = h.x.p - origin_E_ + noise3(cfg_.pos_noise);
        o.q_ES = h.x.q;
        o.v_S = common::quatToRotation(h.x.q).transpose() * (h.x.v + noise3(cfg_.vel_noise));
        ctrl_.setOdometry(o);
      }
    }
    if (powered_ && t_ - last_power_ >= cfg_.power_period - 1e-9) {
      last_power_ = t_;
      const power::PowerState& st = powered_->system().state();
      PowerInput in;
      in.t = t_;
      in.voltage = st.bus_voltage;
      in.tethered = powered_->system().params().source == power::Source::kTether;
      in.supply_feeding = st.converter == power::ConverterState::kOn;
      ctrl_.setPower(in);
    }
    ImuSample imu;
    imu.t = t_;
    imu.q_ES = common::quatNormalized(common::quatMultiply(x_.q, common::quatPure(0.5 * noise3(cfg_.att_noise)) + common::quatIdentity()));
    const Eigen::Matrix3d R = common::quatToRotation(x_.q);
    const sim::ImuSample m = imu_.measure(t_, x_.w, R.transpose() * (accel_ + Eigen::Vector3d(0, 0, common::kGravity)));
    imu.omega_S = m.gyro;  // the IMU at the centre of mass, axes as base_link
    imu.accel_S = m.accel;
    if (imu_nan_) imu.omega_S.setConstant(std::numeric_limits<double>::quiet_NaN());
    cmd_ = ctrl_.step(imu);
  }

  struct Deriv {
    Eigen::Vector3d dp, dv;
    common::Quat dq;
    Eigen::Vector3d dw;
  };

  Deriv derivative(const PlantState& s) const {
    Deriv d;
    const Eigen::Matrix3d R = common::quatToRotation(s.q);
    const Eigen::Vector3d v_S = R.transpose() * s.v;
    const Eigen::Vector3d drag_S =
        -cfg_.frame_drag.cwiseProduct(v_S) - cfg_.rotor_drag * s.T.sum() * Eigen::Vector3d(v_S.x(), v_S.y(), 0.0);
    const Eigen::Vector3d F = R.col(2) * s.T.sum() + Eigen::Vector3d(0, 0, -airframe_.mass * common::kGravity) +
                              f_ext_ + cfg_.wind_force_E + R * drag_S;
    d.dp = s.v;
    d.dv = F / airframe_.mass;  // (3.26)
    d.dq = 0.5 * common::quatMultiply(s.q, common::quatPure(s.w));
    const Eigen::Vector3d M = A_ * s.T + cfg_.moment_offset_S;
    d.dw = airframe_.J_S.ldlt().solve(M - s.w.cross(airframe_.J_S * s.w));  // (3.27) in full
    return d;
  }

  static PlantState add(const PlantState& s, const Deriv& d, double h) {
    PlantState o;
    o.p = s.p + h * d.dp;
    o.v = s.v + h * d.dv;
    o.q = s.q + h * d.dq;
    o.w = s.w + h * d.dw;
    o.T = s.T;
    return o;
  }

  void physicsStep(double h) {
    sim::RotorArray delta{};
    if (cmd_.armed) {
      for (int i = 0; i < 4; ++i) delta[i] = cmd_.delta[i];
    }
    if (powered_) delta = powered_->command(delta, motors_.effectiveDelta(), h);
    motors_.step(delta, h);
    const sim::RotorArray thrust = motors_.thrusts();
    for (int i = 0; i < 4; ++i) x_.T[i] = cfg_.thrust_scale * thrust[i];
    const Deriv k1 = derivative(x_);
    const Deriv k2 = derivative(add(x_, k1, h / 2));
    const Deriv k3 = derivative(add(x_, k2, h / 2));
    const Deriv k4 = derivative(add(x_, k3, h));
    PlantState n = x_;
    n.p += h / 6 * (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp);
    n.v += h / 6 * (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv);
    n.q += h / 6 * (k1.dq + 2 * k2.dq + 2 * k3.dq + k4.dq);
    n.w += h / 6 * (k1.dw + 2 * k2.dw + 2 * k3.dw + k4.dw);
    n.q = common::quatNormalized(n.q);
    Eigen::Vector3d a = (n.v - x_.v) / h;
    if (hand_) {  // the hand holds the pose: kinematic, no motion
      n.p = x_.p;
      n.v.setZero();
      n.q = x_.q;
      n.w.setZero();
      a.setZero();
    } else if (n.p.z() <= cfg_.floor_z) {  // inelastic floor with friction
      n.p.z() = cfg_.floor_z;
      if (n.v.z() < 0.0) n.v.setZero();
      n.v.head<2>() *= 0.9;
      n.w *= 0.9;
      a = (n.v - x_.v) / h;
    }
    x_ = n;
    accel_ = a;
  }

  common::Airframe airframe_;
  FlightController ctrl_;
  PlantConfig cfg_;
  std::mt19937 rng_;
  Eigen::Matrix<double, 3, 4> A_;
  sim::MotorModel motors_;
  sim::ImuModel imu_;
  PlantState x_;
  Eigen::Vector3d accel_ = Eigen::Vector3d::Zero();
  double t_ = 0.0;
  MotorOutput cmd_;
  bool hand_ = false;
  bool healthy_ = true;
  bool parallax_wanted_ = false;
  bool odom_on_ = true;
  bool imu_nan_ = false;
  std::uint32_t origin_count_ = 0;
  Eigen::Vector3d origin_E_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_ext_ = Eigen::Vector3d::Zero();
  double last_odom_ = -1e9, last_odom_stamp_ = -1e9, last_power_ = -1e9;
  std::optional<sim::PoweredMotors> powered_;
  struct Hist {
    double t;
    PlantState x;
  };
  std::deque<Hist> history_;
};

// Launches the vehicle as the thesis does: held by hand at the origin, button pressed and
// released, the hand lets go `release_after` s after the press; returns once in position hold.
inline void handLaunch(ClosedLoop& loop, double release_after = 0.5) {
  loop.setHand(true);
  loop.run(0.5);
  loop.setButton(true);
  loop.run(0.2);
  loop.setButton(false);
  loop.run(release_after - 0.2);
  loop.setHand(false);
  loop.run(2.0);
}

}  // namespace test
}  // namespace control
}  // namespace monoquad
