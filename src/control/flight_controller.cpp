#include "monoquad/control/flight_controller.h"

#include <algorithm>
#include <cmath>

#include "monoquad/common/constants.h"
#include "monoquad/common/low_pass.h"

namespace monoquad {
namespace control {

using common::Range;

namespace {

Eigen::Vector3d vec3(const std::vector<double>& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

constexpr double kStampTolerance = 1e-6;  // [s] stamps are exact to 1 ns; sums of periods are not
// [s] longest IMU step integrated at once: after a gap in the stream the integrators and
// filters must not jump by what the gap would integrate.
constexpr double kMaxStep = 0.05;
constexpr int kRotorCount = 4;

}  // namespace

ControllerParams loadControllerParams(common::ParamReader& r) {
  ControllerParams p;
  const Range gain = Range::nonNegative();
  p.attitude.k_p = vec3(r.requireDoubleList("attitude/k_p", 3, gain));
  p.attitude.k_d = vec3(r.requireDoubleList("attitude/k_d", 3, gain));
  p.rate_filter_hz = r.getDouble("attitude/rate_filter_hz", p.rate_filter_hz, Range::closed(0.5, 200.0));
  p.max_rate_des = r.getDouble("attitude/max_rate", p.max_rate_des, Range::positive());
  p.position.k_i = vec3(r.requireDoubleList("position/k_i", 3, gain));
  p.position.k_p = vec3(r.requireDoubleList("position/k_p", 3, gain));
  p.position.k_a = vec3(r.requireDoubleList("position/k_a", 3, Range::closed(0.0, 5.0)));
  p.position.k_h = vec3(r.requireDoubleList("position/k_h", 3, gain));
  p.position.drag_ff = vec3(r.getDoubleList("position/drag_feedforward", {0.0, 0.0, 0.0}, 3, Range::closed(0.0, 5.0)));
  p.position.integral_limit = r.getDouble("position/integral_limit", p.position.integral_limit, Range::nonNegative());
  p.position.integral_band = r.getDouble("position/integral_band", p.position.integral_band, Range::positive());
  p.accel_filter_hz = r.getDouble("position/accel_filter_hz", p.accel_filter_hz, Range::closed(0.5, 200.0));
  p.thrust_limit_fraction = r.getDouble("limits/thrust_fraction", p.thrust_limit_fraction, Range::closed(0.3, 1.0));
  p.max_tilt = common::kDegToRad * r.getDouble("limits/max_tilt_deg", p.max_tilt * common::kRadToDeg, Range::closed(5.0, 70.0));
  p.min_accel_z = r.getDouble("limits/min_accel_z", p.min_accel_z, Range::closed(-9.0, 0.0));
  p.volume_min = vec3(r.getDoubleList("limits/volume_min", {-10.0, -10.0, -0.8}, 3));
  p.volume_max = vec3(r.getDoubleList("limits/volume_max", {10.0, 10.0, 3.0}, 3));
  if ((p.volume_max - p.volume_min).minCoeff() <= 0.0) {
    throw common::ParamError("parameter 'limits/volume_max' must exceed 'limits/volume_min' on every axis");
  }
  p.max_speed = r.getDouble("limits/max_speed", p.max_speed, Range::positive());
  p.max_accel = r.getDouble("limits/max_accel", p.max_accel, Range::positive());
  p.setpoint_timeout = r.getDouble("setpoint/timeout", p.setpoint_timeout, Range::positive());
  p.odom_timeout = r.getDouble("estimate/odom_timeout", p.odom_timeout, Range::positive());
  p.delay_compensation = r.getBool("estimate/delay_compensation", p.delay_compensation);
  p.max_prediction = r.getDouble("estimate/max_prediction", p.max_prediction, Range::closed(0.0, 0.5));
  p.fault_holdoff = r.getDouble("estimate/fault_holdoff", p.fault_holdoff, Range::nonNegative());
  p.imu_timeout = r.getDouble("imu/timeout", p.imu_timeout, Range::closed(0.005, 0.2));
  p.dead_reckoning_leak_time = r.getDouble("open_loop/leak_time", p.dead_reckoning_leak_time, Range::positive());
  p.open_loop_velocity_gain = r.getDouble("open_loop/velocity_gain", p.open_loop_velocity_gain, Range::closed(0.0, 10.0));
  p.open_loop_parallax_amplitude =
      r.getDouble("open_loop/parallax_amplitude", p.open_loop_parallax_amplitude, Range::closed(0.0, 0.2));
  p.open_loop_parallax_frequency =
      r.getDouble("open_loop/parallax_frequency", p.open_loop_parallax_frequency, Range::closed(0.05, 2.0));
  p.landing_speed = r.getDouble("landing/speed", p.landing_speed, Range::closed(0.05, 2.0));
  p.landing_leak_time = r.getDouble("landing/leak_time", p.landing_leak_time, Range::positive());
  p.landing_rate_integral = r.getDouble("landing/rate_integral", p.landing_rate_integral, Range::nonNegative());
  p.touchdown_accel_margin = r.getDouble("landing/touchdown_accel_margin", p.touchdown_accel_margin, Range::positive());
  p.touchdown_time = r.getDouble("landing/touchdown_time", p.touchdown_time, Range::positive());
  p.landing_min_time = r.getDouble("landing/min_time", p.landing_min_time, Range::nonNegative());
  auto& sm = p.state_machine;
  sm.landing_max_time = r.getDouble("landing/max_time", sm.landing_max_time, Range::positive());
  sm.resume_from_landing = r.getBool("landing/resume_on_healthy", sm.resume_from_landing);
  sm.button_hold_time = r.getDouble("state_machine/button_hold_time", sm.button_hold_time, Range::closed(0.3, 10.0));
  sm.launch_time = r.getDouble("state_machine/launch_time", sm.launch_time, Range::closed(0.05, 10.0));
  p.spin_up_time = r.getDouble("state_machine/spin_up_time", p.spin_up_time, Range::closed(0.0, sm.launch_time));
  sm.arm_timeout = r.getDouble("state_machine/arm_timeout", sm.arm_timeout, Range::positive());
  sm.open_loop_timeout = r.getDouble("state_machine/open_loop_timeout", sm.open_loop_timeout, Range::positive());
  p.power = loadPowerGuardParams(r);
  return p;
}

FlightController::FlightController(const ControllerParams& params, const common::Airframe& airframe)
    : params_(params),
      airframe_(airframe),
      mixer_(airframe),
      power_(params.power, airframe.propulsion.nominal_voltage),
      g_(common::kGravity),
      predictor_(params.delay_compensation, params.max_prediction) {
  accel_filter_.reset(Eigen::Vector3d::Zero());
  setGains(params.attitude, params.position);
  rate_filter_.configure(params.rate_filter_hz, params.max_rate_des);
  machine_.setParams(params.state_machine);
  accel_limits_.thrust_limit = params.thrust_limit_fraction * kRotorCount * mixer_.maxRotorThrust();
  accel_limits_.max_tilt = params.max_tilt;
  accel_limits_.min_accel_z = params.min_accel_z;
}

void FlightController::setGains(const AttitudeGains& attitude, const PositionGains& position) {
  params_.attitude = attitude;
  params_.position = position;
  position_.setGains(position);
}

void FlightController::reject(const std::string& kind) {
  if (rejects_.reject(kind)) new_reject_kind_ = kind;
}

void FlightController::refuseInput(const std::string& kind) {
  new_reject_kind_.clear();
  reject(kind);
  status_.rejected_inputs = static_cast<std::uint32_t>(rejects_.total());
}

bool FlightController::setOdometry(const Odometry& odom) {
  new_reject_kind_.clear();
  if (!odom.p_ES.allFinite() || !odom.v_S.allFinite() || !common::isUnitQuaternion(odom.q_ES) || !std::isfinite(odom.t)) {
    reject("odom_nonfinite");
    fault_t_ = t_imu_;
    return false;
  }
  if (have_odom_ && odom.t <= odom_.t) {
    reject(odom.t == odom_.t ? "odom_duplicate" : "odom_time_backwards");
    return false;
  }
  if (have_odom_ && !odom_jump_.accept(odom_.t, odom.t)) {
    reject("odom_time_jump");
    return false;
  }
  odom_ = odom;
  odom_.q_ES = common::quatNormalized(odom.q_ES);
  have_odom_ = true;
  predictor_.setEstimate(odom_.t, odom_.p_ES, common::quatRotate(odom_.q_ES, odom_.v_S));
  return true;
}

bool FlightController::setPower(const PowerInput& power) {
  new_reject_kind_.clear();
  if (const std::optional<std::string> kind = power_.set(power)) {
    reject(*kind);
    return false;
  }
  return true;
}

bool FlightController::setFusion(const FusionInput& fusion) {
  new_reject_kind_.clear();
  if (!fusion.accel_bias_S.allFinite()) {
    reject("fusion_nonfinite");
    fault_t_ = t_imu_;
    return false;
  }
  if (have_fusion_ && fusion.origin_reset_count != origin_count_) {
    // Thesis 5.2.2: the estimator moved its origin. While the loop is closed the position
    // error is kept across the reset (the setpoint moves with the origin); otherwise the
    // vehicle holds where it is when the estimate comes back.
    origin_continuous_ = positionLoopEngaged(machine_.state()) && t_imu_ && estimateHealthy(*t_imu_);
    origin_error_E_ = predictor_.p_E() - hold_.p_E;
    origin_pending_ = true;
  }
  origin_count_ = fusion.origin_reset_count;
  fusion_ = fusion;
  have_fusion_ = true;
  return true;
}

PositionSetpoint FlightController::setpointAt(double t) const {
  // A setpoint is a sample of the mission's trajectory: carried forward to now with its own
  // v* and a*, so a late or sparse /setpoint stream (a loaded CPU) does not make the reference
  // stall and jump (docs/control.md).
  PositionSetpoint s = setpoint_.setpoint;
  const double dt = std::clamp(t - setpoint_.t, 0.0, params_.setpoint_timeout);
  s.p_E += s.v_E * dt + 0.5 * s.a_E * dt * dt;
  s.v_E += s.a_E * dt;
  return s;
}

bool FlightController::setSetpoint(const SetpointInput& in) {
  new_reject_kind_.clear();
  const PositionSetpoint& s = in.setpoint;
  if (!s.p_E.allFinite() || !s.v_E.allFinite() || !s.a_E.allFinite() || !std::isfinite(s.heading) ||
      !std::isfinite(in.t)) {
    reject("setpoint_nonfinite");
    return false;
  }
  SetpointInput sp = in;
  if (origin_reset_t_ && in.t < *origin_reset_t_) {
    // Computed in the frame before the latest origin reset.
    if (!origin_continuous_) {
      reject("setpoint_before_origin_reset");
      return false;
    }
    sp.setpoint.p_E += origin_shift_E_;
  }
  bool clamped = false;
  const Eigen::Vector3d p = sp.setpoint.p_E.cwiseMax(params_.volume_min).cwiseMin(params_.volume_max);
  clamped |= (p - sp.setpoint.p_E).norm() > 0.0;
  sp.setpoint.p_E = p;
  if (sp.setpoint.v_E.norm() > params_.max_speed) {
    sp.setpoint.v_E *= params_.max_speed / sp.setpoint.v_E.norm();
    clamped = true;
  }
  if (sp.setpoint.a_E.norm() > params_.max_accel) {
    sp.setpoint.a_E *= params_.max_accel / sp.setpoint.a_E.norm();
    clamped = true;
  }
  sp.setpoint.heading = common::wrapAngle(sp.setpoint.heading);
  if (clamped) ++status_.clamped_setpoints;
  setpoint_ = sp;
  have_setpoint_ = true;
  setpoint_received_at_ = t_imu_;
  return true;
}

bool FlightController::estimateHealthy(double t) const {
  return have_fusion_ && fusion_.healthy && have_odom_ && !origin_pending_ &&
         t - odom_.t <= params_.odom_timeout && (!fault_t_ || t - *fault_t_ > params_.fault_holdoff);
}

void FlightController::followOriginReset(double t_new_frame) {
  origin_pending_ = false;
  origin_reset_t_ = t_new_frame;
  ++status_.origin_resets;
  if (origin_continuous_) {
    const Eigen::Vector3d hold_new = predictor_.p_E() - origin_error_E_;
    origin_shift_E_ = hold_new - hold_.p_E;
    hold_.p_E = hold_new;
    if (have_setpoint_) setpoint_.setpoint.p_E += origin_shift_E_;
  } else {
    reanchor_ = true;
    have_setpoint_ = false;  // a setpoint of the old frame means nothing now
  }
}

void FlightController::onTransition(double t, const Eigen::Matrix3d& R_ES) {
  const FlightState s = machine_.state();
  switch (s) {
    case FlightState::kLaunch:
      // Hold the launch point where the hand holds the vehicle.
      hold_ = PositionSetpoint{};
      hold_.p_E = predictor_.p_E();
      hold_.heading = common::yawOf(R_ES);
      position_.reset();
      rate_filter_.reset();
      reanchor_ = false;
      limited_prev_ = false;
      break;
    case FlightState::kPositionHold:
      hold_.v_E.setZero();
      hold_.a_E.setZero();
      if (reanchor_) {
        hold_.p_E = predictor_.p_E();
        reanchor_ = false;
      }
      break;
    case FlightState::kLanding:
      landing_integral_ = 0.0;
      touchdown_since_.reset();
      break;
    default:
      break;
  }
}

MotorOutput FlightController::idle(double t) {
  MotorOutput out;
  out.t = t;
  return out;
}

MotorOutput FlightController::withoutImu(double t) {
  status_.attitude_loop = status_.acceleration_loop = false;  // nothing ran on this sample
  if (!imu_failsafe_ && (!t_imu_ || t - *t_imu_ >= params_.imu_timeout - kStampTolerance)) {
    // No attitude feedback: the open-loop attitude diverges within a fraction of the time a
    // controlled descent needs, so motors off in every state (derivation: docs/control.md).
    // DISARMED and ARMED keep their state: the motors are off already.
    imu_failsafe_ = true;
    if (motorsOn(machine_.state())) {
      ++status_.imu_failsafes;
      machine_.disarm(t);
      status_.state = machine_.state();
      status_.led = ledPattern(status_.state, status_.estimate_healthy);
      status_.position_loop = false;
    }
    last_safe_ = idle(t);
    thrust_cmd_prev_ = 0.0;
  }
  status_.imu_failsafe = imu_failsafe_;
  status_.rejected_inputs = static_cast<std::uint32_t>(rejects_.total());
  MotorOutput out = imu_failsafe_ ? idle(t) : last_safe_;
  out.t = t;
  return out;
}

MotorOutput FlightController::imuSilent(double t) {
  new_reject_kind_.clear();
  return withoutImu(t);
}

std::optional<std::string> FlightController::imuValueFault(const ImuSample& imu) {
  if (!std::isfinite(imu.t) || !common::isUnitQuaternion(imu.q_ES) || !imu.omega_S.allFinite() ||
      !imu.accel_S.allFinite()) {
    return std::string("imu_nonfinite");
  }
  if (!imu.valid) return std::string("imu_marked_invalid");
  return std::nullopt;
}

Eigen::Vector3d FlightController::worldAcceleration(const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& accel_S,
                                                     double dt) {
  // a = R (f - b_S) + g_E from the specific force.
  const Eigen::Vector3d bias_S = have_fusion_ ? fusion_.accel_bias_S : Eigen::Vector3d::Zero();
  const Eigen::Vector3d a_E = R_ES * (accel_S - bias_S) - Eigen::Vector3d(0.0, 0.0, g_);
  accel_filter_.update(a_E, common::lowPassGainHz(dt, params_.accel_filter_hz));
  return a_E;
}

void FlightController::deadReckon(double dt, const Eigen::Vector3d& a_E, bool healthy) {
  if (healthy) {
    v_dr_E_ = predictor_.v_E();
    return;
  }
  // The leak bounds the drift of integrated accelerometer errors. While landing the vertical
  // leak is slower (the descent rate stays roughly measured) but still there: on the ground
  // the IMU often misses the impact, and only the leak then lets the descent loop see the
  // stop and lower the thrust below the weight, which touchdown detects.
  v_dr_E_ += a_E * dt;
  const double leak = std::exp(-dt / params_.dead_reckoning_leak_time);
  v_dr_E_.head<2>() *= leak;
  v_dr_E_.z() *= machine_.state() == FlightState::kLanding ? std::exp(-dt / params_.landing_leak_time) : leak;
}

bool FlightController::touchdown(double t) {
  if (machine_.state() != FlightState::kLanding || t - machine_.enteredAt() <= params_.landing_min_time) return false;
  // On the ground the measured acceleration stays above what the commanded thrust would give
  // (corrected by the learnt offset, which holds the thrust model's error) while the
  // descent-rate integral keeps lowering the thrust.
  const double predicted_z = thrust_cmd_prev_ / airframe_.mass * z_b_prev_.z() - g_ - position_.accelOffset().z();
  const bool supported = accel_filter_.value().z() - predicted_z > params_.touchdown_accel_margin;
  if (!supported) {
    touchdown_since_.reset();
    return false;
  }
  if (!touchdown_since_) touchdown_since_ = t;
  return t - *touchdown_since_ >= params_.touchdown_time;
}

void FlightController::updateStatus(FlightState state, bool healthy) {
  status_.state = state;
  status_.estimate_healthy = healthy;
  status_.led = ledPattern(state, healthy);
  status_.attitude_loop = status_.acceleration_loop = motorsOn(state);  // the spin-up clears the latter
  status_.position_loop = positionLoopEngaged(state);
  status_.rejected_inputs = static_cast<std::uint32_t>(rejects_.total());
}

MotorOutput FlightController::motorsOffOutput(double t) {
  rate_filter_.reset();
  hold_.p_E = predictor_.p_E();
  status_.position_error_E.setZero();
  status_.setpoint_E = hold_.p_E;
  last_safe_ = idle(t);
  thrust_cmd_prev_ = 0.0;
  return last_safe_;
}

Eigen::Vector3d FlightController::closedLoopAcceleration(double t, double dt, FlightState state) {
  if (state == FlightState::kTracking) hold_ = setpointAt(t);
  const bool hold_integral = state == FlightState::kLaunch || limited_prev_;
  // The open-loop hover's parallax sway on the reference, while the estimate is held on flow
  // and the VO waits for parallax to start a new map (a still, flow-held hover gives none).
  PositionSetpoint reference = hold_;
  const bool sway = fusion_.parallax_wanted && params_.open_loop_parallax_amplitude > 0.0 &&
                    (state == FlightState::kPositionHold || state == FlightState::kTracking);
  if (!sway) parallax_since_.reset();
  if (sway) {
    if (!parallax_since_) parallax_since_ = t;
    const double w = 2.0 * common::kPi * params_.open_loop_parallax_frequency, tau = t - *parallax_since_;
    const double A = params_.open_loop_parallax_amplitude;
    reference.p_E.x() += A * (1.0 - std::cos(w * tau));
    reference.v_E.x() += A * w * std::sin(w * tau);
    reference.a_E.x() += A * w * w * std::cos(w * tau);
  }
  const Eigen::Vector3d a_des =
      position_.update(dt, predictor_.p_E(), predictor_.v_E(), accel_filter_.value(), reference, hold_integral);
  status_.position_error_E = predictor_.p_E() - hold_.p_E;
  return a_des;
}

Eigen::Vector3d FlightController::openLoopAcceleration(double t, double dt, FlightState state) {
  // Thesis 5.2.3: no position: cancel the learnt acceleration offset and damp the
  // dead-reckoned velocity; LANDING descends at landing_speed. The k'_a feedback stays on,
  // as while the offset was learnt (it also holds k'_a times the accelerometer bias).
  const Eigen::Vector3d& a_filt_E = accel_filter_.value();
  Eigen::Vector3d v_ref_E = Eigen::Vector3d::Zero(), a_ref_E = Eigen::Vector3d::Zero();
  if (state == FlightState::kOpenLoopHover && params_.open_loop_parallax_amplitude > 0.0) {
    const double w = 2.0 * common::kPi * params_.open_loop_parallax_frequency;
    const double tau = t - machine_.enteredAt();
    v_ref_E.x() = params_.open_loop_parallax_amplitude * w * std::sin(w * tau);
    a_ref_E.x() = params_.open_loop_parallax_amplitude * w * w * std::cos(w * tau);
  }
  Eigen::Vector3d a_des = position_.accelOffset() + a_ref_E - params_.open_loop_velocity_gain * (v_dr_E_ - v_ref_E) -
                          params_.position.k_a.cwiseProduct(a_filt_E);
  if (state == FlightState::kLanding) {
    const double rate_error = v_dr_E_.z() + params_.landing_speed;
    landing_integral_ += rate_error * dt;
    a_des.z() = position_.accelOffset().z() - params_.open_loop_velocity_gain * rate_error -
                params_.landing_rate_integral * landing_integral_ - params_.position.k_a.z() * a_filt_E.z();
  }
  status_.position_error_E.setZero();
  return a_des;
}

MotorOutput FlightController::innerLoop(double t, const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& omega_S,
                                        const Eigen::Vector3d& a_des, FlightState state) {
  const AccelerationCommand cmd = accelerationToAttitude(a_des, hold_.heading, airframe_.mass, g_, accel_limits_);
  limited_prev_ = cmd.limited;
  double thrust = cmd.thrust_total;
  if (state == FlightState::kLaunch && params_.spin_up_time > 0.0) {
    const double ramp = (t - machine_.enteredAt()) / params_.spin_up_time;
    if (ramp < 1.0) {
      thrust *= ramp;
      status_.acceleration_loop = false;  // the thrust is the ramp's, not the acceleration loop's
    }
  }
  const Eigen::Vector3d omega_des = rate_filter_.update(t, cmd.R_ES_des);
  const Eigen::Vector3d e_R = attitudeError(R_ES, cmd.R_ES_des);
  const Eigen::Vector3d e_Omega = rateError(R_ES, cmd.R_ES_des, omega_S, omega_des);
  const Eigen::Vector3d M = desiredMoment(params_.attitude, airframe_.J_S, e_R, e_Omega, omega_S);
  const MixResult mix = mixer_.mix(M, thrust);

  MotorOutput out;
  out.t = t;
  out.armed = true;
  const double scale = power_.commandScale(t);  // the bus voltage: docs/power.md
  for (int i = 0; i < kRotorCount; ++i) out.delta[i] = static_cast<float>(std::min(1.0, mix.delta[i] * scale));
  last_safe_ = out;
  thrust_cmd_prev_ = mix.thrust_N.sum();
  z_b_prev_ = R_ES.col(2);

  debug_.accel_des_E = cmd.accel_E;
  debug_.thrust_des = thrust;
  debug_.R_ES_des = cmd.R_ES_des;
  debug_.e_R = e_R;
  debug_.e_Omega = e_Omega;
  debug_.moment_des = M;
  debug_.beta = cmd.beta;
  return out;
}

MotorOutput FlightController::step(const ImuSample& imu) {
  new_reject_kind_.clear();
  if (const auto kind = imuValueFault(imu)) {
    // A bad IMU sample is bridged, not a lost estimate: the fuser drops it too and says
    // itself whether its estimate still holds (fault_holdoff is for NaN from the estimator).
    reject(*kind);
    return withoutImu(imu.t);
  }
  if (t_imu_ && imu.t <= *t_imu_) {
    reject(imu.t == *t_imu_ ? "imu_duplicate" : "imu_time_backwards");
    return withoutImu(imu.t);
  }
  if (t_imu_ && !imu_jump_.accept(*t_imu_, imu.t)) {
    reject("imu_time_jump");
    return withoutImu(*t_imu_);  // the IMU clock stays where it was: no failsafe from the jump alone
  }
  const double t = imu.t;
  const double dt = t_imu_ ? std::min(t - *t_imu_, kMaxStep) : 0.0;
  t_imu_ = t;
  imu_failsafe_ = false;
  status_.imu_failsafe = false;

  const Eigen::Matrix3d R_ES = common::quatToRotation(common::quatNormalized(imu.q_ES));
  const Eigen::Vector3d a_E = worldAcceleration(R_ES, imu.accel_S, dt);
  if (predictor_.step(t, dt, a_E) && origin_pending_) followOriginReset(odom_.t);
  const bool healthy = estimateHealthy(t);
  deadReckon(dt, a_E, healthy);

  StateInputs in;
  in.t = t;
  in.button_pressed = button_pressed_;
  in.arm_request = arm_requested_;
  arm_requested_ = false;
  in.estimate_healthy = healthy;
  in.setpoint_fresh = have_setpoint_ && setpoint_received_at_ && t - *setpoint_received_at_ <= params_.setpoint_timeout;
  in.touchdown = touchdown(t);
  in.power_land = power_.landRequested();
  if (machine_.update(in)) onTransition(t, R_ES);
  const FlightState state = machine_.state();
  updateStatus(state, healthy);
  if (!motorsOn(state)) return motorsOffOutput(t);

  const Eigen::Vector3d a_des =
      positionLoopEngaged(state) ? closedLoopAcceleration(t, dt, state) : openLoopAcceleration(t, dt, state);
  status_.setpoint_E = hold_.p_E;
  return innerLoop(t, R_ES, imu.omega_S, a_des, state);
}

}  // namespace control
}  // namespace monoquad
