#include "monoquad/fusion/position_fuser.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace monoquad {
namespace fusion {

namespace {
// The mean vision NIS a (re)started filter begins with: the expected value of a 3-dof
// chi-square, no verdict before the VO has spoken.
constexpr double kExpectedVisionNis = 3.0;
}  // namespace

const char* phaseName(Phase phase) {
  switch (phase) {
    case Phase::Waiting: return "WAITING";
    case Phase::Initialising: return "INITIALISING";
    case Phase::Healthy: return "HEALTHY";
    case Phase::Lost: return "LOST";
  }
  return "?";
}

const char* stageName(VoStage stage) {
  switch (stage) {
    case VoStage::Paused: return "PAUSED";
    case VoStage::Initializing: return "INITIALIZING";
    case VoStage::Tracking: return "TRACKING";
    case VoStage::Relocalizing: return "RELOCALIZING";
    case VoStage::Lost: return "LOST";
  }
  return "?";
}

PositionFuser::PositionFuser(const FuserParams& params)
    : params_(params),
      states_(params.noise, params.history),
      initialiser_(params.init_good_count, params.vo_max_speed),
      handover_(params.handover, params.history) {}

void PositionFuser::reject(const std::string& kind, const std::string& detail) {
  if (rejects_.reject(kind)) log_.push_back("dropped input (" + kind + "): " + detail + "; further ones are only counted");
}

void PositionFuser::setPhase(Phase phase, const std::string& reason) {
  if (phase == phase_) return;
  log_.push_back(std::string(phaseName(phase_)) + " -> " + phaseName(phase) + ": " + reason);
  phase_ = phase;
  phase_reason_ = reason;
}

void PositionFuser::stopFilter(bool keep_inertial) {
  // The velocity, acceleration and bias stay valid for a while on the IMU alone: they seed
  // the re-initialisation, so the new scale converges fast (the VO brings a new origin and
  // possibly a new scale, but the vehicle's velocity is the same).
  const bool inertial = (running_ || bridge_since_) && keep_inertial &&
                        states_.filter().isHealthy(params_.max_state_variance);
  if (!inertial) {
    bridge_since_.reset();
    states_.clearStates();
  } else if (running_) {
    bridge_since_ = states_.filterTime();
  }
  running_ = false;
  pending_vo_.clear();
  initialiser_.clear();
  consecutive_rejects_ = 0;
  flow_bridging_ = false;
  new_map_pending_ = false;
  scale_converged_ = false;
}

bool PositionFuser::voSilent(double t) const { return vo_ && t - vo_->last > params_.vo_loss_timeout; }

void PositionFuser::requestVoReset() {
  reset_requested_ = true;
  waiting_for_vo_reset_ = true;
  vo_reset_request_t_ = states_.hasImu() ? std::optional<double>(now()) : std::nullopt;
}

void PositionFuser::enterLost(const std::string& reason, bool request_vo_reset, bool keep_inertial) {
  stopFilter(keep_inertial);
  // The bridge after the loss propagates with the nominal bias noise: an adaptation that the VO
  // then refuted (a frozen camera, not a bias step) must not keep inflating it.
  states_.filter().setBiasNoiseShape(Eigen::Matrix3d::Identity());
  model_nis_E_.reset();
  if (request_vo_reset) requestVoReset();
  setPhase(Phase::Lost, reason);
}

void PositionFuser::reset() {
  stopFilter(false);
  requestVoReset();
  setPhase(Phase::Waiting, "reset requested");
}

void PositionFuser::reportImuTimeout(double silence) {
  if (!running_) {
    stopFilter(false);  // an IMU-only bridge cannot span the silence either
    return;
  }
  std::ostringstream why;
  why << "no IMU sample for " << silence << " s";
  enterLost(why.str(), false, false);
}

bool PositionFuser::takeVoResetRequest() {
  const bool r = reset_requested_;
  reset_requested_ = false;
  return r;
}

std::vector<std::string> PositionFuser::takeLogMessages() {
  std::vector<std::string> out;
  out.swap(log_);
  return out;
}

bool PositionFuser::addImu(const ImuSample& in) {
  if (!std::isfinite(in.t) || !in.q_ES.coeffs().allFinite() || !in.accel_S.allFinite() ||
      !in.gyro_S.allFinite()) {
    reject("imu_not_finite", "IMU sample with NaN/Inf");
    return false;
  }
  if (!common::isUnitQuaternion(in.q_ES)) {
    reject("imu_bad_quaternion", "IMU orientation is not a unit quaternion");
    return false;
  }
  if (states_.hasImu() && in.t <= now()) {
    reject(in.t == now() ? "imu_duplicate" : "imu_out_of_order", "IMU stamp not after the previous one");
    return false;
  }
  if (states_.hasImu() && !imu_jump_.accept(now(), in.t)) {
    reject("imu_time_jump", "IMU stamp far ahead of the previous one, not confirmed by the next");
    return false;
  }
  ImuSample imu = in;
  imu.q_ES.normalize();
  if (states_.hasImu() && imu.t - now() > params_.max_imu_gap) {
    reject("imu_gap", "IMU stream interrupted");
    if (running_) {
      std::ostringstream why;
      why << "IMU gap of " << imu.t - now() << " s";
      enterLost(why.str(), false, false);
    } else {
      stopFilter(false);
    }
  }
  if (!first_imu_t_) first_imu_t_ = imu.t;
  states_.addImu(imu);
  if (running_ || bridge_since_) states_.step(imu);
  processPendingVo();
  processPendingAiding();
  checkHealth();
  return true;
}

// An aiding stream's stamp must follow its last one and not run ahead of the IMU clock (kinds
// <stream>_duplicate, _out_of_order, _future); an accepted one becomes the stream's last.
bool PositionFuser::acceptStamp(const std::string& stream, const std::string& name, double t,
                                std::optional<double>& last_t) {
  if (last_t && t <= *last_t) {
    reject(stream + (t == *last_t ? "_duplicate" : "_out_of_order"), name + " stamp not after the previous one");
    return false;
  }
  if (states_.hasImu() && t > now() + params_.history) {
    reject(stream + "_future", name + " stamp far ahead of the IMU clock");
    return false;
  }
  last_t = t;
  return true;
}

bool PositionFuser::addVo(const VoSample& in) {
  if (!std::isfinite(in.t) || !in.pbar_VS.allFinite() || !in.q_VS.coeffs().allFinite() ||
      (in.has_cov && !in.cov_VS.allFinite())) {
    reject("vo_not_finite", "VO pose with NaN/Inf");
    return false;
  }
  if (!common::isUnitQuaternion(in.q_VS)) {
    reject("vo_bad_quaternion", "VO orientation is not a unit quaternion");
    return false;
  }
  if (in.has_cov && !(in.cov_VS.diagonal().minCoeff() > 0.0)) {
    reject("vo_bad_covariance", "VO position covariance not positive");
    return false;
  }
  if (!acceptStamp("vo", "VO", in.t, last_vo_t_)) return false;
  VoSample vo = in;
  vo.q_VS.normalize();
  if (states_.hasImu()) {
    // Latency from the stamps: the IMU clock at arrival minus the image stamp.
    vo_latency_.update(std::max(0.0, now() - vo.t), params_.latency_filter_gain);
  }
  pending_vo_.push_back(vo);
  processPendingVo();
  return true;
}

bool PositionFuser::addFlow(const FlowSample& in) {
  if (!std::isfinite(in.t) || !in.v_S.allFinite() || !in.cov.allFinite()) {
    reject("flow_not_finite", "flow velocity with NaN/Inf");
    return false;
  }
  if (!(in.cov.diagonal().minCoeff() > 0.0) || !(in.cov.determinant() > 0.0)) {
    reject("flow_bad_covariance", "flow velocity covariance not positive definite");
    return false;
  }
  if (!acceptStamp("flow", "flow", in.t, last_flow_t_)) return false;
  pending_flow_.push_back(in);
  processPendingAiding();
  return true;
}

bool PositionFuser::addRange(const RangeSample& in) {
  if (!std::isfinite(in.t) || !std::isfinite(in.range) || !(in.range > 0.0)) {
    reject("range_bad_value", "range not finite and positive");
    return false;
  }
  if (!acceptStamp("range", "range", in.t, last_range_t_)) return false;
  pending_range_.push_back(in);
  processPendingAiding();
  return true;
}

bool PositionFuser::flowHealthy(double t) const {
  return last_applied_flow_t_ && t - *last_applied_flow_t_ <= params_.flow.timeout;
}

void PositionFuser::processPendingAiding() {
  if (!states_.hasImu()) return;
  while (!pending_flow_.empty() && pending_flow_.front().t <= now()) {
    processFlow(pending_flow_.front());
    pending_flow_.pop_front();
  }
  while (!pending_range_.empty() && pending_range_.front().t <= now()) {
    processRange(pending_range_.front());
    pending_range_.pop_front();
  }
}

// Applied at its stamp like the VO (roll back, update, re-propagate): the flow is the mean
// velocity of a 10 ms frame interval, stamped at its middle.
void PositionFuser::processFlow(const FlowSample& flow) {
  // Not running: a (re)start on the flow when that is allowed, else the IMU-only bridge's update.
  if (!running_ && startOnFlow(flow)) {
    last_applied_flow_t_ = flow.t;  // the start took its velocity
    return;
  }
  if (!running_ && !bridge_since_) return;
  const std::optional<Eigen::Quaterniond> q_ES = states_.orientationAt(flow.t);
  if (!q_ES || !states_.rollBackTo(flow.t)) {
    reject("flow_too_old", "flow stamp older than the buffered filter states");
    return;
  }
  const Eigen::Matrix3d R_ES = q_ES->toRotationMatrix();
  const double gate = params_.flow.gate_nis;
  const UpdateResult r = states_.filter().updateFlowVelocity(flow.v_S, flow.cov, R_ES, gate);
  if (r.applied) {
    states_.keep(flow.t, [flow, R_ES, gate](ScaleKf& kf) { kf.updateFlowVelocity(flow.v_S, flow.cov, R_ES, gate); });
  }
  states_.repropagate();
  last_flow_nis_ = r.nis;
  if (r.applied) {
    ++flow_applied_count_;
    last_applied_flow_t_ = flow.t;
  } else {
    ++flow_rejected_count_;
  }
}

// Close-to-ground take-off (docs/flow.md): below the height where the VO works the filter starts
// from the flow and the range alone, the floor at z = 0 of E, position (0, 0, height), the
// velocity from this flow sample; the scale stays at its prior until the first VO map, which
// then starts on the flow bridge (new_map_pending_) with the hand-over from the camera height.
bool PositionFuser::startOnFlow(const FlowSample& flow) {
  if (!params_.flow.start_without_vo || !last_range_ || std::abs(flow.t - last_range_->t) > params_.flow.start_range_age) {
    return false;
  }
  const std::optional<Eigen::Quaterniond> q_ES = states_.orientationAt(flow.t);
  if (!q_ES) return false;
  const Eigen::Matrix3d R_ES = q_ES->toRotationMatrix();
  const double c = -(R_ES * params_.flow.range_axis_S).z();  // cosine of the beam's tilt
  if (!(c > 0.5)) return false;
  const ImuSample imu = states_.imuAtOrBefore(flow.t);
  const double height = last_range_->range * c;
  const double sigma_h = params_.flow.range_std + params_.flow.range_rel_std * last_range_->range;
  const double mu0 = 1.0 / params_.initial_scale;
  StateVec x0 = StateVec::Zero();
  x0[kP + 2] = height;
  x0.segment<3>(kV) = R_ES * Eigen::Vector3d(flow.v_S.x(), flow.v_S.y(), 0.0);
  x0.segment<3>(kA) = dynamicAccelerationE(imu.q_ES, imu.accel_S);
  x0[kS] = mu0;
  StateCov P0 = StateCov::Zero();
  for (int i = 0; i < 3; ++i) {
    P0(kP + i, kP + i) = params_.initial_position_std * params_.initial_position_std;
    P0(kV + i, kV + i) = params_.initial_velocity_std * params_.initial_velocity_std;
    P0(kA + i, kA + i) = params_.initial_accel_std * params_.initial_accel_std;
    P0(kB + i, kB + i) = params_.initial_bias_std * params_.initial_bias_std;
  }
  P0(kP + 2, kP + 2) = sigma_h * sigma_h;
  P0(kS, kS) = params_.initial_inverse_scale_std * params_.initial_inverse_scale_std;
  states_.start(x0, P0, flow.t);
  bridge_since_.reset();
  floor_z_.reset(0.0);
  handover_.restartFloor(0.0);
  running_ = true;
  new_map_pending_ = true;
  flow_bridging_ = true;
  scale_converged_ = false;
  handed_over_ = false;
  last_good_vo_t_.reset();
  flow_start_t_ = flow.t;
  initialiser_.clear();
  ++origin_reset_count_;
  converging_.reset();
  std::ostringstream why;
  why << "started on the optical flow and range (height " << height << " m), no VO map yet";
  setPhase(Phase::Healthy, why.str());
  states_.repropagate();
  return true;
}

// While the VO holds the height (HEALTHY with a converged scale, not bridging) the range
// teaches the floor height in E; while the VO is lost it measures the height above that floor.
void PositionFuser::processRange(const RangeSample& range) {
  last_range_ = range;
  if (!running_ && !bridge_since_) return;
  const std::optional<Eigen::Quaterniond> q_ES = states_.orientationAt(range.t);
  if (!q_ES) return;
  const bool vo_holds_height = running_ && phase_ == Phase::Healthy && scale_converged_ && !flow_bridging_ &&
                               !new_map_pending_;
  const bool aid = (flow_bridging_ || new_map_pending_ || bridge_since_) && floor_z_.hasValue();
  if (!vo_holds_height && !aid) return;
  if (!states_.rollBackTo(range.t)) return;
  ScaleKf& kf = states_.filter();
  const Eigen::Matrix3d R_ES = q_ES->toRotationMatrix();
  const Eigen::Vector3d& axis = params_.flow.range_axis_S;
  if (vo_holds_height) {
    const double c = -(R_ES * axis).z();  // cosine of the beam's tilt
    if (ScaleKf::rangeModel(kf.x(), 0.0, R_ES, axis)) {
      floor_z_.update(kf.x()[kP + 2] - range.range * c, params_.flow.floor_gain);
    }
  } else {
    const double sigma = params_.flow.range_std + params_.flow.range_rel_std * range.range;
    const double floor = floor_z_.value(), gate = params_.flow.range_gate_nis, z = range.range;
    if (kf.updateRange(z, sigma * sigma, floor, R_ES, axis, gate).applied) {
      ++range_applied_count_;
      states_.keep(range.t, [z, sigma, floor, R_ES, axis, gate](ScaleKf& k) {
        k.updateRange(z, sigma * sigma, floor, R_ES, axis, gate);
      });
    }
  }
  states_.repropagate();
}

void PositionFuser::addVoStatus(double t, VoStage stage, std::uint32_t reset_count, double scene_depth) {
  if (!std::isfinite(t)) {
    reject("vo_status_not_finite", "VO status with a non-finite stamp");
    return;
  }
  if (!std::isfinite(scene_depth) || scene_depth < 0.0) {
    reject("vo_status_bad_depth", "VO status with a negative or non-finite scene depth");
    scene_depth = 0.0;
  }
  const bool vo_reinitialised = vo_ && reset_count != vo_->reset_count;
  if (vo_reinitialised) handover_.newMap();
  if (scene_depth > 0.0) handover_.addSceneDepth(t, scene_depth);
  const double since = vo_ && stage == vo_->stage ? vo_->since : t;
  const bool gave_up = stage == VoStage::Lost && since == t;
  vo_ = VoState{stage, since, reset_count, t};
  // The VO's relocalisation failed (thesis 5.2.3): a new map now rather than at the next retry.
  if (gave_up && (phase_ == Phase::Lost || flow_bridging_) && !waiting_for_vo_reset_) {
    log_.push_back("VO reports LOST: vo/reset");
    requestVoReset();
  }
  if (stage != VoStage::Tracking) initialiser_.clear();
  if (vo_reinitialised) {
    waiting_for_vo_reset_ = false;
    initialiser_.clear();
    // The VO has a new origin: the running filter's origin is no longer the VO's. With the flow
    // healthy the filter goes on, held on flow and range, until the new map has given
    // init_good_count good poses; then it restarts at the new origin from its own state.
    if (running_ && phase_ == Phase::Healthy && flowHealthy(now())) {
      if (!new_map_pending_) log_.push_back("VO re-initialised (new map origin): held on the optical flow until the new map starts");
      new_map_pending_ = true;
    } else if (running_) {
      enterLost("VO re-initialised (new map origin)", false, true);
    }
  }
}

void PositionFuser::processPendingVo() {
  if (!states_.hasImu()) return;
  while (!pending_vo_.empty() && pending_vo_.front().t <= now()) {
    const VoSample vo = pending_vo_.front();
    pending_vo_.pop_front();
    processVo(vo);
  }
}

void PositionFuser::processVo(const VoSample& vo) {
  if (waiting_for_vo_reset_) {
    if (vo_reset_request_t_ && now() - *vo_reset_request_t_ < params_.vo_reset_wait) return;
    waiting_for_vo_reset_ = false;  // no reset seen: the VO may not support it; go on
  }
  if (vo_ && vo_->stage != VoStage::Tracking) {
    initialiser_.clear();
    return;
  }
  const std::optional<Eigen::Quaterniond> q_ES = states_.orientationAt(vo.t);
  if (!q_ES) {
    reject("vo_too_old", "VO stamp older than the IMU history (latency above 'history')");
    return;
  }

  if (!running_ || new_map_pending_) {
    // Before initialisation: count consecutive measurements without jumps (5.2.2).
    if (!initialiser_.add(vo.t, visionPositionE(*q_ES, vo.q_VS, vo.pbar_VS))) ++vo_rejected_count_;
    if (initialiser_.ready()) {
      // On the flow bridge the running filter is the bridge since the old map's last pose.
      if (running_) bridge_since_ = last_good_vo_t_ ? last_good_vo_t_ : flow_start_t_;
      initialiseAt(vo, *q_ES);
    }
    return;
  }

  if (!states_.rollBackTo(vo.t)) {
    reject("vo_too_old", "VO stamp older than the buffered filter states");
    return;
  }
  ScaleKf& kf = states_.filter();
  const Eigen::Vector3d z = visionPositionE(*q_ES, vo.q_VS, vo.pbar_VS);  // thesis (4.26)
  const bool converged = phase_ == Phase::Healthy && scale_converged_;
  const double gate = converged ? params_.gate_nis : params_.init_gate_nis;
  Eigen::Matrix3d R_vs = params_.noise.sigma_vs * params_.noise.sigma_vs * Eigen::Matrix3d::Identity();
  if (vo.has_cov) {
    const Eigen::Matrix3d R_EV = visionToEarth(*q_ES, vo.q_VS);
    R_vs = R_EV * vo.cov_VS * R_EV.transpose();
  }
  UpdateResult result = kf.updateVision(z, R_vs, gate);
  if (result.applied || result.nis <= params_.init_gate_nis) {
    adaptBiasNoise(kf, result.component_nis, q_ES->toRotationMatrix());
  }
  if (!result.applied && converged && result.nis <= params_.init_gate_nis) {
    // Soft gate: a VO that disagrees moderately (not a giant jump) is applied with its noise
    // inflated by NIS / gate instead of being dropped: with hard rejection an overconfident
    // filter drifts away from a VO that is still tracking until it declares itself lost
    // (docs/fusion.md); jumps are still rejected.
    result = kf.updateVision(z, (result.nis / gate) * R_vs, 0.0);
    ++vo_softened_count_;
  }
  last_nis_ = result.nis;
  mean_nis_.update(result.nis, params_.nis_filter_gain);
  if (result.applied) {
    consecutive_rejects_ = 0;
    last_good_vo_t_ = vo.t;
    if (converged) handover_.updateFloor(vo.t, *q_ES, kf.x()[kP + 2], kf.x()[kS]);
  } else {
    ++vo_rejected_count_;
    ++consecutive_rejects_;
  }
  states_.repropagate();
  if (consecutive_rejects_ >= params_.max_consecutive_rejects) {
    enterLost("VO measurements inconsistent with the filter (innovation gate)", true, true);
  }
}

void PositionFuser::adaptBiasNoise(ScaleKf& kf, const Eigen::Vector3d& component_nis_E,
                                  const Eigen::Matrix3d& R_ES) {
  if (!component_nis_E.allFinite()) return;  // a degenerate innovation covariance: no evidence
  model_nis_E_.update(component_nis_E, params_.bias_adapt.gain);
  // Per axis the threshold is a third of the 3-dof one (1 expected of 3): a mismatch along one
  // axis (a frozen camera while flying along x) inflates the bias there only, so the vertical
  // the scale hand-over needs keeps its certainty.
  const Eigen::Vector3d mean_E = model_nis_E_.valueOr(Eigen::Vector3d::Constant(kExpectedVisionNis / 3.0));
  Eigen::Vector3d factor_E;
  for (int i = 0; i < 3; ++i) {
    const double ratio = mean_E[i] / (params_.bias_adapt.nis / 3.0);
    factor_E[i] = std::clamp(ratio * ratio, 1.0, params_.bias_adapt.max_factor);
  }
  // sigma_b grows by factor_E along E's axes: density sigma_b^2 R_ES^T diag(factor^2) R_ES in S.
  kf.setBiasNoiseShape(R_ES.transpose() * factor_E.array().square().matrix().asDiagonal() * R_ES);
}

void PositionFuser::initialiseAt(const VoSample& vo, const Eigen::Quaterniond& q_ES) {
  const Eigen::Vector3d pbar_E = visionPositionE(q_ES, vo.q_VS, vo.pbar_VS);
  const Eigen::Vector3d vbar_E = initialiser_.velocity();
  // Nearest IMU sample at or before the image for the initial acceleration.
  const ImuSample imu = states_.imuAtOrBefore(vo.t);

  // Re-initialisation after a loss: velocity, acceleration and bias from the IMU-only
  // propagation at the image time (metric, independent of the VO's new scale).
  const bool from_flow_bridge = new_map_pending_;
  const bool bridged = bridge_since_ && states_.rollBackTo(vo.t);
  // The flow bridge is no dead reckoning: velocity and height stayed observed, so its state and
  // height are as good as at the loss, however long it lasted (up to flow/max_bridge).
  const double bridge_age = bridged && !from_flow_bridge ? vo.t - *bridge_since_ : 0.0;
  const bool inertial = bridged && bridge_age <= params_.inertial_bridge;
  bridge_since_.reset();
  const StateVec x_dr = states_.filter().x();
  const StateCov P_dr = states_.filter().P();

  // Initial scale: hand-over from the camera height, else the last healthy scale, else lambda0.
  double mu0 = 1.0 / params_.initial_scale;
  double sigma_mu0 = params_.initial_inverse_scale_std;
  std::string scale_source = "initial_scale";
  const std::optional<ScaleHandover::Start> handover =
      bridged ? handover_.handOver(vo.t, q_ES, x_dr[kP + 2], P_dr(kP + 2, kP + 2), bridge_age) : std::nullopt;
  handed_over_ = handover.has_value();
  if (handover) {
    mu0 = handover->mu0;
    sigma_mu0 = handover->sigma_mu0;
    std::ostringstream src;
    src << "hand-over from the camera height " << handover->height << " +- " << std::sqrt(P_dr(kP + 2, kP + 2))
        << " m";
    scale_source = src.str();
  } else if (params_.reinit_from_last_scale && last_healthy_scale_) {
    mu0 = 1.0 / *last_healthy_scale_;
    sigma_mu0 = params_.reinit_inverse_scale_rel_std * mu0;
    scale_source = "last healthy scale";
  }
  const double lambda0 = 1.0 / mu0;
  const double var_mu = sigma_mu0 * sigma_mu0;

  StateVec x0 = StateVec::Zero();
  x0.segment<3>(kP) = mu0 * pbar_E;
  x0.segment<3>(kV) = mu0 * vbar_E;
  x0.segment<3>(kA) = dynamicAccelerationE(imu.q_ES, imu.accel_S);
  x0[kS] = mu0;

  // Positive definite, and correlated as [p, v] = mu [pbar, vbar] implies: without this the
  // filter would not know that the VO-derived position and velocity scale with mu.
  Eigen::Matrix<double, 6, 1> u;
  u << pbar_E, vbar_E;
  if (inertial) u.tail<3>().setZero();
  StateCov P0 = StateCov::Zero();
  P0.block<6, 6>(kP, kP) = var_mu * u * u.transpose();
  P0.block<6, 1>(kP, kS) = var_mu * u;
  P0.block<1, 6>(kS, kP) = var_mu * u.transpose();
  P0(kS, kS) = var_mu;
  const double sp = std::max(params_.initial_position_std, params_.noise.sigma_vs * mu0);
  for (int i = 0; i < 3; ++i) {
    P0(kP + i, kP + i) += sp * sp;
    P0(kV + i, kV + i) += params_.initial_velocity_std * params_.initial_velocity_std;
    P0(kA + i, kA + i) = params_.initial_accel_std * params_.initial_accel_std;
    P0(kB + i, kB + i) = params_.initial_bias_std * params_.initial_bias_std;
  }
  if (inertial) {
    x0.segment<9>(kV) = x_dr.segment<9>(kV);
    P0.block<9, 9>(kV, kV) = P_dr.block<9, 9>(kV, kV);
  } else if (bridged) {
    // Too old for the velocity, but the accelerometer bias changes slowly (its random walk
    // grew the covariance over the bridge): restarting it from zero would let it trade
    // against the new, weakly observed scale.
    x0.segment<3>(kB) = x_dr.segment<3>(kB);
    P0.block<3, 3>(kB, kB) = P_dr.block<3, 3>(kB, kB);
  }
  states_.start(x0, P0, vo.t);
  // The range's floor moves with the origin (bridged: by the jump of p_z; else it is unknown).
  if (bridged && floor_z_.hasValue()) {
    floor_z_.reset(floor_z_.value() + x0[kP + 2] - x_dr[kP + 2]);
  } else {
    floor_z_.reset();
  }
  // The floor in the new origin frame, so that a second loss before HEALTHY hands over too.
  handover_.restartFloor(handover ? std::optional<double>(x0[kP + 2] - handover->height) : std::nullopt);
  running_ = true;
  new_map_pending_ = false;
  flow_bridging_ = false;
  scale_converged_ = false;
  consecutive_rejects_ = 0;
  last_good_vo_t_ = vo.t;
  flow_start_t_.reset();
  ++origin_reset_count_;
  converging_.reset();
  mean_nis_.reset(kExpectedVisionNis);
  model_nis_E_.reset();
  states_.filter().setBiasNoiseShape(Eigen::Matrix3d::Identity());
  std::ostringstream why;
  why << initialiser_.count() << " consecutive good VO measurements, lambda0 = " << lambda0 << " ("
      << scale_source << ", std " << sigma_mu0 / mu0 * 100.0 << " %)";
  // Started from the flow bridge's metric state with the flow healthy: position, velocity and
  // height stay observed while the new map's scale converges, so the estimate stays valid for
  // control (HEALTHY); the scale-dependent parts wait for scale_converged_.
  if (from_flow_bridge && inertial && flowHealthy(vo.t)) {
    log_.push_back("new VO map started on the flow bridge: " + why.str() + "; scale converging, HEALTHY on flow");
  } else {
    setPhase(Phase::Initialising, why.str());
  }
  states_.repropagate();
}

double PositionFuser::scaleRelStdNeeded() const {
  return handed_over_ ? params_.handover.converged_rel_std : params_.converged_scale_rel_std;
}

void PositionFuser::checkConvergence(double t, bool certain) {
  // INITIALISING -> HEALTHY once the scale is certain and steady for converged_hold.
  const double lambda = states_.filter().scale();
  if (!certain || (converging_ && std::abs(lambda / converging_->scale - 1.0) > params_.converged_scale_rel_std)) {
    converging_.reset();
  }
  if (certain && !converging_) converging_ = Convergence{t, lambda};
  if (converging_ && t - converging_->t >= params_.converged_hold) {
    std::ostringstream why;
    why << "scale converged to " << lambda << " (mean vision NIS " << mean_nis_.valueOr(0.0) << ")";
    if (phase_ == Phase::Healthy) log_.push_back(why.str());
    setPhase(Phase::Healthy, why.str());
    scale_converged_ = true;
  }
}

void PositionFuser::checkHealth() {
  if (!states_.hasImu()) return;
  const double t = now();
  const ScaleKf& kf = states_.filter();
  if (running_) {
    if (!kf.isHealthy(params_.max_state_variance)) {
      enterLost("filter diverged (non-finite state or covariance blow-up)", true, false);
      return;
    }
    // Started on flow: no VO in this filter yet, lost from the start.
    const double since_vo = t - (last_good_vo_t_ ? *last_good_vo_t_ : *flow_start_t_);
    if (since_vo > params_.vo_loss_timeout || !last_good_vo_t_) {
      std::ostringstream why;
      why << "no good VO for " << since_vo << " s";
      // A VO that may still relocalise into its map keeps it: vo/reset once it reports LOST.
      const bool may_relocalise = voSilent(t) || (vo_ && vo_->stage == VoStage::Relocalizing);
      if (may_relocalise) why << " (the VO keeps its map: it may relocalise)";
      // The flow keeps velocity and height observed: position drifts only by the integrated
      // velocity error, so the estimate stays HEALTHY for up to flow/max_bridge.
      if (phase_ == Phase::Healthy && flowHealthy(t) && since_vo <= params_.flow.max_bridge) {
        if (!flow_bridging_) {
          log_.push_back(why.str() + ": held on the optical flow and range");
          if (!may_relocalise && !new_map_pending_) requestVoReset();
        }
        flow_bridging_ = true;
        return;
      }
      if (flow_bridging_) why << (flowHealthy(t) ? "; flow bridge too long" : "; the flow is no longer healthy");
      enterLost(why.str(), !may_relocalise && !new_map_pending_, true);
      return;
    }
    flow_bridging_ = false;
    const double lambda = kf.scale();
    const bool in_range = lambda >= params_.scale_min && lambda <= params_.scale_max;
    if (phase_ == Phase::Healthy && !in_range) {
      std::ostringstream why;
      why << "scale " << lambda << " outside [" << params_.scale_min << ", " << params_.scale_max << "]";
      enterLost(why.str(), true, false);
      return;
    }
    const bool certain = in_range && std::sqrt(kf.P()(kS, kS)) < scaleRelStdNeeded() * kf.x()[kS] &&
                         mean_nis_.valueOr(0.0) < params_.max_mean_nis;
    if (phase_ == Phase::Initialising || !scale_converged_) checkConvergence(t, certain);
    if (phase_ == Phase::Healthy && scale_converged_) last_healthy_scale_ = lambda;
    return;
  }
  const double bridge = std::max(params_.inertial_bridge, params_.handover.enabled ? params_.handover.max_bridge : 0.0);
  if (bridge_since_ && (t - *bridge_since_ > bridge || !kf.isHealthy(params_.max_state_variance))) {
    bridge_since_.reset();
    states_.clearStates();
  }
  // Not running: keep asking the VO to re-initialise while nothing good arrives (5.2.3), but
  // not while it is initialising: a reset would throw away the parallax it has gathered (in
  // hover the VO waits for the drift to give it enough), and not before it has been in its
  // present stage for vo_reset_retry: a VO that has just started tracking has sent no pose yet.
  const bool retry_due = !vo_reset_request_t_ || t - *vo_reset_request_t_ > params_.vo_reset_retry;
  const bool vo_settled =
      !vo_ || (vo_->stage != VoStage::Initializing && t - vo_->since > params_.vo_reset_retry && !voSilent(t));
  if (phase_ == Phase::Lost && retry_due && vo_settled && initialiser_.count() == 0) {
    std::ostringstream why;
    why << "no good VO";
    if (vo_reset_request_t_) why << " for " << t - *vo_reset_request_t_ << " s";
    if (vo_) why << " (VoStatus.stage " << stageName(vo_->stage) << " since " << t - vo_->since << " s)";
    why << ": vo/reset again";
    log_.push_back(why.str());
    requestVoReset();
  }
}

FuserOutput PositionFuser::output() const {
  FuserOutput out;
  if (!states_.hasImu()) return out;
  const ImuSample& imu = states_.newestImu();
  out.t = imu.t;
  out.q_ES = imu.q_ES;
  out.gyro_S = imu.gyro_S;
  if (!running_) return out;
  const StateVec& x = states_.filter().x();
  const StateCov& P = states_.filter().P();
  out.valid = true;
  out.p_ES = x.segment<3>(kP);
  out.v_ES = x.segment<3>(kV);
  out.a_ES = x.segment<3>(kA);
  out.cov_p = P.block<3, 3>(kP, kP);
  out.cov_v = P.block<3, 3>(kV, kV);
  return out;
}

FuserStatus PositionFuser::status() const {
  FuserStatus s;
  s.phase = phase_;
  s.phase_reason = phase_reason_;
  const ScaleKf& kf = states_.filter();
  if (running_) {
    s.scale = kf.scale();
    s.scale_variance = kf.scaleVariance();
    s.scale_rel_std = std::sqrt(kf.P()(kS, kS)) / kf.x()[kS];
    s.accel_bias = kf.x().segment<3>(kB);
    s.position_std = std::sqrt(kf.P().block<3, 3>(kP, kP).trace());
    if (converging_) s.converged_for = now() - converging_->t;
  }
  s.scale_rel_std_needed = scaleRelStdNeeded();
  if (states_.hasImu()) s.time_since_vo = now() - last_good_vo_t_.value_or(*first_imu_t_);
  s.vo_latency = vo_latency_.valueOr(0.0);
  s.origin_reset_count = origin_reset_count_;
  s.vo_rejected_count = vo_rejected_count_;
  s.vo_softened_count = vo_softened_count_;
  s.bad_input_count = static_cast<std::uint32_t>(rejects_.total());
  s.last_vision_nis = last_nis_;
  s.mean_vision_nis = mean_nis_.valueOr(0.0);
  s.max_mean_nis = params_.max_mean_nis;
  s.consecutive_good_vo = initialiser_.count();
  s.init_good_count = params_.init_good_count;
  s.vo_stage = vo_ ? vo_->stage : VoStage::Paused;
  s.scale_handed_over = running_ && handed_over_;
  s.handover_count = handover_.count();
  s.flow_healthy = states_.hasImu() && flowHealthy(now());
  s.flow_bridging = running_ && (flow_bridging_ || new_map_pending_);
  s.scale_converged = running_ && scale_converged_;
  s.flow_applied_count = flow_applied_count_;
  s.flow_rejected_count = flow_rejected_count_;
  s.range_applied_count = range_applied_count_;
  s.last_flow_nis = last_flow_nis_;
  if (floor_z_.hasValue()) s.floor_height = floor_z_.value();
  return s;
}

}  // namespace fusion
}  // namespace monoquad
