#include "monoquad/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace sim {

namespace {
std::uint64_t streamSeed(std::uint64_t seed, std::uint64_t stream) {
  std::seed_seq seq{seed, stream};
  std::uint32_t words[2];
  seq.generate(words, words + 2);
  return (static_cast<std::uint64_t>(words[0]) << 32) | words[1];
}
}  // namespace

Simulation::Simulation(const common::Airframe& airframe, const Scenario& scenario,
                       const SimulationParams& params, std::uint64_t seed)
    : airframe_(airframe),
      scenario_(scenario),
      params_(params),
      dynamics_(airframe, params.dynamics),
      imu_(params.imu, streamSeed(seed, 1)),
      hand_(makeTrajectory(scenario.motion)),
      gate_(params.command_timeout),
      duration_(params.duration > 0.0 ? params.duration : scenario.duration),
      release_time_(scenario.releaseTime()),
      held_(scenario.held && release_time_ > 0.0) {
  if (params.imu.rate > params.dynamics.rate || params.camera_rate > params.dynamics.rate ||
      params.button_rate > params.dynamics.rate) {
    throw ScenarioError("IMU, camera and button rates must not exceed the physics rate");
  }
  KinematicState start = hand_->at(0.0);
  if (!scenario.held) {  // free start at rest at the motion's origin
    start = KinematicState{};
    start.p_ES = scenario.motion.origin;
    start.q_ES = Eigen::AngleAxisd(scenario.motion.yaw0, Eigen::Vector3d::UnitZ());
  }
  dynamics_.reset(start);
  history_.push_back(currentTruth());
  if (params.power && params.power->source != power::Source::kIdeal) {
    power_.emplace(*params.power, airframe);
    if (params.power->source == power::Source::kTether) tether_ = params.power->tether.mechanics();
  }
}

RotorArray Simulation::poweredCommand(const RotorArray& delta, double t0, double dt) {
  power::PowerSystem& system = power_->system();
  system.setSupplyPresent(!scenario_.supplyLost(t0));
  const auto& resets = scenario_.converter_resets;
  for (; next_converter_reset_ < resets.size() && resets[next_converter_reset_].start <= t0 + 1e-12; ++next_converter_reset_) {
    system.tripConverter();
  }
  return power_->command(delta, dynamics_.motors().effectiveDelta(), dt);
}

MotorCommandGate::Result Simulation::submitCommand(const RotorArray& delta, bool armed) {
  return gate_.submit(time(), delta, armed);
}

TruthSample Simulation::currentTruth() const {
  const BodyState& s = dynamics_.state();
  TruthSample out;
  out.t = time();
  out.p_ES = s.p_ES;
  out.v_ES = s.v_ES;
  out.q_ES = s.q_ES;
  out.omega_S = s.omega_S;
  out.f_S = s.f_S;
  return out;
}

TruthSample Simulation::handTruth(double t) const {
  const KinematicState k = hand_->at(t);
  TruthSample out;
  out.t = t;
  out.p_ES = k.p_ES;
  out.v_ES = k.v_ES;
  out.q_ES = k.q_ES;
  out.omega_S = k.omega_S;
  out.f_S = k.q_ES.conjugate() * (k.a_ES + Eigen::Vector3d(0.0, 0.0, common::kGravity));
  return out;
}

TruthSample Simulation::interpolate(const TruthSample& a, const TruthSample& b, double t) const {
  const double s = b.t > a.t ? std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0) : 1.0;
  TruthSample out;
  out.t = t;
  out.p_ES = a.p_ES + s * (b.p_ES - a.p_ES);
  out.v_ES = a.v_ES + s * (b.v_ES - a.v_ES);
  out.q_ES = a.q_ES.slerp(s, b.q_ES);
  out.omega_S = a.omega_S + s * (b.omega_S - a.omega_S);
  out.f_S = b.f_S;  // force held constant over the step ending at b
  return out;
}

TruthSample Simulation::truthAt(double t) const {
  if (t <= history_.front().t) return history_.front();
  for (std::size_t i = 1; i < history_.size(); ++i) {
    if (t <= history_[i].t) return interpolate(history_[i - 1], history_[i], t);
  }
  return history_.back();
}

bool Simulation::handCanLetGo() const {
  const RotorArray thrust = dynamics_.thrusts();
  double total = 0.0;
  for (double f : thrust) total += f;
  return total >= scenario_.release_min_thrust * airframe_.weight(common::kGravity);
}

const StepEvents& Simulation::step() {
  events_ = StepEvents{};
  const double t0 = time();
  const double dt = dynamics_.dt();
  if (held_ && t0 >= release_time_ - 1e-12 && handCanLetGo()) {
    held_ = false;
    events_.released = true;
  }
  const RotorArray command = gate_.at(t0);
  dynamics_.setCommand(power_ ? poweredCommand(command, t0, dt) : command);
  Eigen::Vector3d force_E = scenario_.pushForce(t0);
  if (tether_ && !held_) {
    const BodyState& b = dynamics_.state();
    force_E += power::tetherForce(*tether_, b.p_ES, b.v_ES, common::kGravity);
  }
  dynamics_.setExternalForce(force_E);
  dynamics_.setWind(scenario_.windVelocity(t0));
  dynamics_.setThrustGain(scenario_.faults.rotorGain(t0));
  const TruthSample before = history_.back();
  if (held_) {
    const KinematicState hand = hand_->at(t0 + dt);
    dynamics_.step(&hand);
  } else {
    dynamics_.step();
  }
  events_.contact = dynamics_.contactEvent();
  const TruthSample after = currentTruth();
  history_.push_back(after);
  while (history_.size() > 2 && history_[1].t < after.t - kHistorySpan) history_.pop_front();

  // Samples in (t0, t1], by integer arithmetic on the step count so times never drift.
  const std::uint64_t n1 = dynamics_.steps();
  const int rate = params_.dynamics.rate;
  if (next_imu_ * static_cast<std::uint64_t>(rate) <= n1 * static_cast<std::uint64_t>(params_.imu.rate)) {
    const double t = static_cast<double>(next_imu_) / params_.imu.rate;
    ++next_imu_;
    const TruthSample truth = held_ ? handTruth(t) : interpolate(before, after, t);
    // The IMU's rate and specific force (lever arm: omega x (omega x r) + alpha x r).
    const Eigen::Matrix3d R_IB = airframe_.T_S_imu.linear().transpose();
    const Eigen::Vector3d r_S = airframe_.T_S_imu.translation();
    const Eigen::Vector3d& w = truth.omega_S;
    const Eigen::Vector3d alpha = held_ ? Eigen::Vector3d::Zero() : dynamics_.state().alpha_S;
    const Eigen::Vector3d f_imu_S = truth.f_S + w.cross(w.cross(r_S)) + alpha.cross(r_S);
    events_.imu = imu_.measure(t, R_IB * w, R_IB * f_imu_S);
    events_.imu_truth = truth;
    // Measured anyway: the noise streams stay as they are without the fault.
    const ImuFaults faults = scenario_.faults.imu(t, next_imu_ - 1);
    events_.imu->gyro += faults.gyro_offset;
    events_.imu->accel += faults.accel_offset;
    if (faults.nan) {
      events_.imu->gyro.setConstant(std::numeric_limits<double>::quiet_NaN());
      events_.imu->accel.setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    events_.imu_stalled = faults.stall;
    events_.imu_stamp = t + faults.stamp_offset;
  }
  if (static_cast<double>(next_camera_) * rate <= static_cast<double>(n1) * params_.camera_rate) {
    const double t = static_cast<double>(next_camera_) / params_.camera_rate;
    events_.camera_faults = scenario_.faults.camera(t, next_camera_);
    ++next_camera_;
    if (!events_.camera_faults.skipped) events_.camera_time = t;
  }
  if (next_button_ * static_cast<std::uint64_t>(rate) <= n1 * static_cast<std::uint64_t>(params_.button_rate)) {
    const double t = static_cast<double>(next_button_) / params_.button_rate;
    ++next_button_;
    events_.button = scenario_.buttonPressed(t);
  }
  return events_;
}

}  // namespace sim
}  // namespace monoquad
