#include "monoquad/fusion/position_fuser.h"

#include <cmath>
#include <sstream>

namespace monoquad {
namespace fusion {

const char* phaseName(Phase phase) {
  switch (phase) {
    case Phase::Waiting: return "WAITING";
    case Phase::Initialising: return "INITIALISING";
    case Phase::Healthy: return "HEALTHY";
    case Phase::Lost: return "LOST";
  }
  return "?";
}

FuserParams loadFuserParams(common::ParamReader& r) {
  using common::Range;
  FuserParams p;
  p.noise.sigma_a = r.getDouble("sigma_a", p.noise.sigma_a, Range::positive());
  p.noise.sigma_b = r.getDouble("sigma_b", p.noise.sigma_b, Range::nonNegative());
  p.noise.sigma_s = r.getDouble("sigma_scale", p.noise.sigma_s, Range::nonNegative());
  p.noise.sigma_as = r.getDouble("sigma_as", p.noise.sigma_as, Range::positive());
  p.noise.sigma_vs = r.getDouble("sigma_vs", p.noise.sigma_vs, Range::positive());
  p.initial_scale = r.getDouble("initial_scale", p.initial_scale, Range::positive());
  p.initial_inverse_scale_std =
      r.getDouble("initial_inverse_scale_std", p.initial_inverse_scale_std, Range::closed(1e-3, 10.0));
  p.initial_position_std = r.getDouble("initial_position_std", p.initial_position_std, Range::positive());
  p.initial_velocity_std = r.getDouble("initial_velocity_std", p.initial_velocity_std, Range::positive());
  p.initial_accel_std = r.getDouble("initial_accel_std", p.initial_accel_std, Range::positive());
  p.initial_bias_std = r.getDouble("initial_bias_std", p.initial_bias_std, Range::positive());
  p.reinit_from_last_scale = r.getBool("reinit_from_last_scale", p.reinit_from_last_scale);
  p.reinit_inverse_scale_rel_std =
      r.getDouble("reinit_inverse_scale_rel_std", p.reinit_inverse_scale_rel_std, Range::closed(1e-3, 10.0));
  FuserParams::ScaleHandover& h = p.handover;
  h.enabled = r.getBool("scale_handover/enabled", h.enabled);
  h.rel_std = r.getDouble("scale_handover/rel_std", h.rel_std, Range::closed(1e-4, 1.0));
  h.max_bridge = r.getDouble("scale_handover/max_bridge", h.max_bridge, Range::closed(0.0, 30.0));
  h.min_height = r.getDouble("scale_handover/min_height", h.min_height, Range::positive());
  h.floor_gain = r.getDouble("scale_handover/floor_gain", h.floor_gain, Range::closed(1e-3, 1.0));
  h.converged_rel_std =
      r.getDouble("scale_handover/converged_rel_std", h.converged_rel_std, Range::closed(1e-4, 1.0));
  const std::vector<double> axis = r.getDoubleList("scale_handover/camera_axis_S", {0.0, 0.0, -1.0}, 3);
  h.camera_axis_S = Eigen::Vector3d(axis[0], axis[1], axis[2]);
  if (!(h.camera_axis_S.norm() > 0.5)) {
    throw common::ParamError("parameter 'scale_handover/camera_axis_S' must be a direction (non-zero)");
  }
  h.camera_axis_S.normalize();
  p.init_good_count = r.getInt("init_good_count", p.init_good_count, Range::closed(1, 1000));
  p.vo_max_speed = r.getDouble("vo_max_speed", p.vo_max_speed, Range::positive());
  p.vo_loss_timeout = r.getDouble("vo_loss_timeout", p.vo_loss_timeout, Range::closed(0.05, 10.0));
  p.vo_reset_wait = r.getDouble("vo_reset_wait", p.vo_reset_wait, Range::closed(0.0, 10.0));
  p.vo_reset_retry = r.getDouble("vo_reset_retry", p.vo_reset_retry, Range::closed(0.1, 60.0));
  p.scale_min = r.getDouble("scale_min", p.scale_min, Range::positive());
  p.scale_max = r.getDouble("scale_max", p.scale_max, Range::positive());
  if (!(p.scale_max > p.scale_min)) throw common::ParamError("parameter 'scale_max' must exceed 'scale_min'");
  p.converged_scale_rel_std =
      r.getDouble("converged_scale_rel_std", p.converged_scale_rel_std, Range::closed(1e-4, 1.0));
  p.converged_hold = r.getDouble("converged_hold", p.converged_hold, Range::closed(0.0, 10.0));
  p.max_mean_nis = r.getDouble("max_mean_nis", p.max_mean_nis, Range::positive());
  p.nis_filter_gain = r.getDouble("nis_filter_gain", p.nis_filter_gain, Range::closed(0.001, 1.0));
  p.gate_nis = r.getDouble("gate_nis", p.gate_nis, Range::nonNegative());
  p.init_gate_nis = r.getDouble("init_gate_nis", p.init_gate_nis, Range::nonNegative());
  p.max_consecutive_rejects =
      r.getInt("max_consecutive_rejects", p.max_consecutive_rejects, Range::closed(1, 1000));
  p.max_state_variance = r.getDouble("max_state_variance", p.max_state_variance, Range::positive());
  p.history = r.getDouble("history", p.history, Range::closed(0.05, 5.0));
  p.inertial_bridge = r.getDouble("inertial_bridge", p.inertial_bridge, Range::closed(0.0, 30.0));
  p.max_imu_gap = r.getDouble("max_imu_gap", p.max_imu_gap, Range::closed(0.005, 5.0));
  p.latency_filter_gain = r.getDouble("latency_filter_gain", p.latency_filter_gain, Range::closed(0.001, 1.0));
  return p;
}

PositionFuser::PositionFuser(const FuserParams& params) : params_(params), kf_(params.noise) {}

void PositionFuser::reject(const std::string& kind, const std::string& detail) {
  if (rejects_.reject(kind)) log_.push_back("dropped input (" + kind + "): " + detail + "; further ones are only counted");
}

void PositionFuser::setPhase(Phase phase, const std::string& reason) {
  if (phase == phase_) return;
  log_.push_back(std::string(phaseName(phase_)) + " -> " + phaseName(phase) + ": " + reason);
  phase_ = phase;
}

void PositionFuser::stopFilter(bool keep_inertial) {
  // The velocity, acceleration and bias stay valid for a while on the IMU alone: they seed
  // the re-initialisation, so the new scale converges fast (the VO brings a new origin and
  // possibly a new scale, but the vehicle's velocity is the same).
  inertial_ = (running_ || inertial_) && keep_inertial && kf_.isHealthy(params_.max_state_variance);
  if (running_) inertial_since_ = filter_t_;
  running_ = false;
  if (!inertial_) snapshots_.clear();
  pending_vo_.clear();
  consecutive_good_ = 0;
  consecutive_rejects_ = 0;
  init_track_.clear();
}

void PositionFuser::requestVoReset() {
  reset_requested_ = true;
  waiting_for_vo_reset_ = true;
  reset_request_t_ = have_imu_ ? imu_.back().t : 0.0;
}

void PositionFuser::enterLost(const std::string& reason, bool request_vo_reset, bool keep_inertial) {
  stopFilter(keep_inertial);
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
  if (!std::isfinite(in.t) || !in.q_ES.allFinite() || !in.accel_S.allFinite() ||
      !in.gyro_S.allFinite()) {
    reject("imu_not_finite", "IMU sample with NaN/Inf");
    return false;
  }
  const double qn = in.q_ES.norm();
  if (std::abs(qn - 1.0) > 0.1) {
    reject("imu_bad_quaternion", "IMU orientation is not a unit quaternion");
    return false;
  }
  if (have_imu_ && in.t <= imu_.back().t) {
    reject(in.t == imu_.back().t ? "imu_duplicate" : "imu_out_of_order",
           "IMU stamp not after the previous one");
    return false;
  }
  ImuSample imu = in;
  imu.q_ES /= qn;
  if (have_imu_ && imu.t - imu_.back().t > params_.max_imu_gap) {
    reject("imu_gap", "IMU stream interrupted");
    if (running_) {
      std::ostringstream why;
      why << "IMU gap of " << imu.t - imu_.back().t << " s";
      enterLost(why.str(), false, false);
    } else {
      stopFilter(false);
    }
  }
  if (!have_imu_) first_imu_t_ = imu.t;
  have_imu_ = true;
  imu_.push_back(imu);
  while (imu_.front().t < imu.t - params_.history) imu_.pop_front();

  if (running_ || inertial_) {
    stepImu(imu);
    while (!snapshots_.empty() && snapshots_.front().t < imu.t - params_.history) snapshots_.pop_front();
  }
  processPendingVo();
  checkHealth();
  return true;
}

void PositionFuser::stepImu(const ImuSample& imu) {
  kf_.predict(imu.t - filter_t_);
  filter_t_ = imu.t;
  kf_.updateAccel(dynamicAccelerationE(imu.q_ES, imu.accel_S), common::quatToRotation(imu.q_ES));
  snapshots_.push_back(Snapshot{filter_t_, kf_.x(), kf_.P()});
}

bool PositionFuser::addVo(const VoSample& in) {
  if (!std::isfinite(in.t) || !in.pbar_VS.allFinite() || !in.q_VS.allFinite() ||
      (in.has_cov && !in.cov_VS.allFinite())) {
    reject("vo_not_finite", "VO pose with NaN/Inf");
    return false;
  }
  const double qn = in.q_VS.norm();
  if (std::abs(qn - 1.0) > 0.1) {
    reject("vo_bad_quaternion", "VO orientation is not a unit quaternion");
    return false;
  }
  if (in.has_cov && !(in.cov_VS.diagonal().minCoeff() > 0.0)) {
    reject("vo_bad_covariance", "VO position covariance not positive");
    return false;
  }
  if (have_vo_ && in.t <= last_vo_t_) {
    reject(in.t == last_vo_t_ ? "vo_duplicate" : "vo_out_of_order", "VO stamp not after the previous one");
    return false;
  }
  if (have_imu_ && in.t > imu_.back().t + params_.history) {
    reject("vo_future", "VO stamp far ahead of the IMU clock");
    return false;
  }
  VoSample vo = in;
  vo.q_VS /= qn;
  have_vo_ = true;
  last_vo_t_ = vo.t;
  if (have_imu_) {
    // Latency from the stamps: the IMU clock at arrival minus the image stamp.
    const double latency = std::max(0.0, imu_.back().t - vo.t);
    vo_latency_ = have_latency_ ? vo_latency_ + params_.latency_filter_gain * (latency - vo_latency_) : latency;
    have_latency_ = true;
  }
  pending_vo_.push_back(vo);
  processPendingVo();
  return true;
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
  const bool vo_reinitialised = have_status_ && reset_count != vo_reset_count_;
  if (vo_reinitialised) scene_depths_.clear();  // depths of the old map are in its units
  if (scene_depth > 0.0 && (scene_depths_.empty() || t > scene_depths_.back().first)) {
    scene_depths_.emplace_back(t, scene_depth);
    while (scene_depths_.front().first < t - params_.history) scene_depths_.pop_front();
  }
  if (!have_status_ || stage != vo_stage_) vo_stage_since_ = t;
  have_status_ = true;
  vo_stage_ = stage;
  vo_reset_count_ = reset_count;
  if (stage != VoStage::Tracking) {
    consecutive_good_ = 0;
    init_track_.clear();
  }
  if (vo_reinitialised) {
    waiting_for_vo_reset_ = false;
    consecutive_good_ = 0;
    init_track_.clear();
    // The VO has a new origin: the running filter's origin is no longer the VO's.
    if (running_) enterLost("VO re-initialised (new map origin)", false, true);
  }
}

void PositionFuser::processPendingVo() {
  if (!have_imu_) return;
  while (!pending_vo_.empty() && pending_vo_.front().t <= imu_.back().t) {
    const VoSample vo = pending_vo_.front();
    pending_vo_.pop_front();
    processVo(vo);
  }
}

bool PositionFuser::sceneDepthAt(double t, double& depth) const {
  // The nearest status within a few frames: status and pose of one frame travel on separate
  // topics, in either order, and the depth changes slowly.
  constexpr double kMaxStampDistance = 0.1;  // [s]
  double best = kMaxStampDistance;
  bool found = false;
  for (auto it = scene_depths_.rbegin(); it != scene_depths_.rend() && it->first >= t - kMaxStampDistance; ++it) {
    if (std::abs(it->first - t) <= best) {
      best = std::abs(it->first - t);
      depth = it->second;
      found = true;
    }
  }
  return found;
}

double PositionFuser::cameraHeight(double depth, const common::Quat& q_ES, double mu) const {
  // The depth is along the optical axis: a camera tilted by theta over a plane sees the floor
  // at depth h / cos(theta) in the image centre.
  const double cos_tilt = -(common::quatToRotation(q_ES) * params_.handover.camera_axis_S).z();
  return depth * mu * cos_tilt;
}

void PositionFuser::updateFloor(const VoSample& vo, const common::Quat& q_ES) {
  double depth = 0.0;
  if (!params_.handover.enabled || phase_ != Phase::Healthy || !sceneDepthAt(vo.t, depth)) return;
  const double h = cameraHeight(depth, q_ES, kf_.x()[kS]);
  if (!(h > params_.handover.min_height)) return;
  const double z_floor = kf_.x()[kP + 2] - h;
  floor_z_E_ = have_floor_ ? floor_z_E_ + params_.handover.floor_gain * (z_floor - floor_z_E_) : z_floor;
  have_floor_ = true;
}

bool PositionFuser::orientationAt(double t, common::Quat& q_ES) const {
  if (imu_.empty() || t < imu_.front().t || t > imu_.back().t) return false;
  for (std::size_t i = imu_.size(); i-- > 0;) {
    if (imu_[i].t <= t) {
      if (imu_[i].t == t || i + 1 == imu_.size()) {
        q_ES = imu_[i].q_ES;
      } else {
        const double s = (t - imu_[i].t) / (imu_[i + 1].t - imu_[i].t);
        q_ES = common::quatSlerp(imu_[i].q_ES, imu_[i + 1].q_ES, s);
      }
      return true;
    }
  }
  return false;
}

void PositionFuser::processVo(const VoSample& vo) {
  const double now = imu_.back().t;
  if (waiting_for_vo_reset_) {
    if (now - reset_request_t_ < params_.vo_reset_wait) return;
    waiting_for_vo_reset_ = false;  // no reset seen: the VO may not support it; go on
  }
  if (have_status_ && vo_stage_ != VoStage::Tracking) {
    consecutive_good_ = 0;
    init_track_.clear();
    return;
  }
  common::Quat q_ES;
  if (!orientationAt(vo.t, q_ES)) {
    reject("vo_too_old", "VO stamp older than the IMU history (latency above 'history')");
    return;
  }

  if (!running_) {
    // Before initialisation: count consecutive measurements without jumps (5.2.2).
    const Eigen::Vector3d pbar_E = visionPositionE(q_ES, vo.q_VS, vo.pbar_VS);
    const bool jump = !init_track_.empty() && (pbar_E - init_track_.back().pbar_E).norm() >
                                                  params_.vo_max_speed * (vo.t - init_track_.back().t);
    if (jump) {
      ++vo_rejected_count_;
      consecutive_good_ = 0;
      init_track_.clear();
    }
    ++consecutive_good_;
    init_track_.push_back(TrackPoint{vo.t, pbar_E});
    while (static_cast<int>(init_track_.size()) > params_.init_good_count) init_track_.pop_front();
    if (consecutive_good_ >= params_.init_good_count) initialiseAt(vo, q_ES);
    return;
  }

  if (!rollBackTo(vo.t)) {
    reject("vo_too_old", "VO stamp older than the buffered filter states");
    return;
  }
  const Eigen::Vector3d z = visionPositionE(q_ES, vo.q_VS, vo.pbar_VS);  // thesis (4.26)
  const double gate = phase_ == Phase::Healthy ? params_.gate_nis : params_.init_gate_nis;
  Eigen::Matrix3d R_vs = params_.noise.sigma_vs * params_.noise.sigma_vs * Eigen::Matrix3d::Identity();
  if (vo.has_cov) {
    const Eigen::Matrix3d R_EV = visionToEarth(q_ES, vo.q_VS);
    R_vs = R_EV * vo.cov_VS * R_EV.transpose();
  }
  UpdateResult result = kf_.updateVision(z, R_vs, gate);
  if (!result.applied && phase_ == Phase::Healthy && result.nis <= params_.init_gate_nis) {
    // Soft gate: a VO that disagrees moderately (not a giant jump) is applied with its noise
    // inflated by NIS / gate instead of being dropped. Hard rejection let an overconfident
    // filter drift away from a VO that was still tracking (rejections piled up over 4 s at a
    // square corner until the fuser declared itself lost); jumps are still rejected.
    result = kf_.updateVision(z, (result.nis / gate) * R_vs, 0.0);
    ++vo_softened_count_;
  }
  last_nis_ = result.nis;
  mean_nis_ += params_.nis_filter_gain * (result.nis - mean_nis_);
  if (result.applied) {
    consecutive_rejects_ = 0;
    have_good_vo_ = true;
    last_good_vo_t_ = vo.t;
    updateFloor(vo, q_ES);
  } else {
    ++vo_rejected_count_;
    ++consecutive_rejects_;
  }
  repropagate();
  if (consecutive_rejects_ >= params_.max_consecutive_rejects) {
    enterLost("VO measurements inconsistent with the filter (innovation gate)", true, true);
  }
}

void PositionFuser::initialiseAt(const VoSample& vo, const common::Quat& q_ES) {
  const Eigen::Vector3d pbar_E = visionPositionE(q_ES, vo.q_VS, vo.pbar_VS);
  const Eigen::Vector3d vbar_E = trackVelocity();

  // Nearest IMU sample at or before the image for the initial acceleration.
  const ImuSample* imu = &imu_.front();
  for (const auto& s : imu_) {
    if (s.t > vo.t) break;
    imu = &s;
  }
  // Re-initialisation after a loss: velocity, acceleration and bias from the IMU-only
  // propagation at the image time (metric, independent of the VO's new scale).
  const bool bridged = inertial_ && rollBackTo(vo.t);
  const double bridge_age = vo.t - inertial_since_;
  const bool inertial = bridged && bridge_age <= params_.inertial_bridge;
  inertial_ = false;
  const StateVec x_dr = kf_.x();
  const StateCov P_dr = kf_.P();

  // Initial scale: hand-over from the camera height, else the last healthy scale, else lambda0.
  double mu0 = 1.0 / params_.initial_scale;
  double sigma_mu0 = params_.initial_inverse_scale_std;
  std::string scale_source = "initial_scale";
  double depth = 0.0;
  const double height = bridged && have_floor_ ? x_dr[kP + 2] - floor_z_E_ : 0.0;
  handed_over_ = params_.handover.enabled && bridged && bridge_age <= params_.handover.max_bridge &&
                 height > params_.handover.min_height && sceneDepthAt(vo.t, depth);
  if (handed_over_) {
    // cameraHeight(depth, q, mu) = height gives mu; the height's variance comes from the bridge.
    mu0 = height / cameraHeight(depth, q_ES, 1.0);
    const double rel = params_.handover.rel_std;
    sigma_mu0 = mu0 * std::sqrt(rel * rel + P_dr(kP + 2, kP + 2) / (height * height));
    std::ostringstream src;
    src << "hand-over from the camera height " << height << " +- " << std::sqrt(P_dr(kP + 2, kP + 2)) << " m";
    scale_source = src.str();
    ++handover_count_;
  } else if (params_.reinit_from_last_scale && have_last_scale_) {
    mu0 = 1.0 / last_healthy_scale_;
    sigma_mu0 = params_.reinit_inverse_scale_rel_std * mu0;
    scale_source = "last healthy scale";
  }
  const double lambda0 = 1.0 / mu0;
  const double var_mu = sigma_mu0 * sigma_mu0;

  StateVec x0 = StateVec::Zero();
  x0.segment<3>(kP) = mu0 * pbar_E;
  x0.segment<3>(kV) = mu0 * vbar_E;
  x0.segment<3>(kA) = dynamicAccelerationE(imu->q_ES, imu->accel_S);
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
  kf_.reset(x0, P0);
  // The floor in the new origin frame, so that a second loss before HEALTHY hands over too.
  have_floor_ = handed_over_;
  if (handed_over_) floor_z_E_ = x0[kP + 2] - height;
  filter_t_ = vo.t;
  running_ = true;
  snapshots_.clear();
  consecutive_rejects_ = 0;
  have_good_vo_ = true;
  last_good_vo_t_ = vo.t;
  ++origin_reset_count_;
  converging_ = false;
  mean_nis_ = 3.0;  // the expected value: no verdict before the VO has spoken
  std::ostringstream why;
  why << consecutive_good_ << " consecutive good VO measurements, lambda0 = " << lambda0 << " ("
      << scale_source << ", std " << sigma_mu0 / mu0 * 100.0 << " %)";
  setPhase(Phase::Initialising, why.str());
  repropagate();
}

// Least-squares slope of the last 8 points (0.2 s at 40 Hz). It is the velocity of the
// window's middle; under hand-held acceleration that lag (~0.1 m/s) stays inside
// initial_velocity_std, and it is less noisy than a quadratic fit evaluated at the end.
Eigen::Vector3d PositionFuser::trackVelocity() const {
  const std::size_t n = std::min<std::size_t>(init_track_.size(), 8);
  if (n < 2) return Eigen::Vector3d::Zero();
  const std::size_t first = init_track_.size() - n;
  double t_mean = 0.0;
  Eigen::Vector3d p_mean = Eigen::Vector3d::Zero();
  for (std::size_t i = first; i < init_track_.size(); ++i) {
    t_mean += init_track_[i].t / n;
    p_mean += init_track_[i].pbar_E / n;
  }
  double stt = 0.0;
  Eigen::Vector3d stp = Eigen::Vector3d::Zero();
  for (std::size_t i = first; i < init_track_.size(); ++i) {
    const double dt = init_track_[i].t - t_mean;
    stt += dt * dt;
    stp += dt * (init_track_[i].pbar_E - p_mean);
  }
  return stt > 0.0 ? Eigen::Vector3d(stp / stt) : Eigen::Vector3d::Zero();
}

bool PositionFuser::rollBackTo(double t) {
  if (snapshots_.empty() || t < snapshots_.front().t) {
    // Between the initialisation stamp and the first IMU sample the filter is still at t0.
    if (!(snapshots_.empty() && t >= filter_t_)) return false;
    kf_.predict(t - filter_t_);
    filter_t_ = t;
    return true;
  }
  std::size_t i = snapshots_.size() - 1;
  while (snapshots_[i].t > t) --i;  // stops: snapshots_.front().t <= t
  const Snapshot& s = snapshots_[i];
  kf_.setState(s.x, s.P);
  filter_t_ = s.t;
  snapshots_.resize(i + 1);
  kf_.predict(t - filter_t_);
  filter_t_ = t;
  return true;
}

void PositionFuser::repropagate() {
  for (const auto& imu : imu_) {
    if (imu.t > filter_t_) stepImu(imu);
  }
}

void PositionFuser::checkHealth() {
  if (!have_imu_) return;
  const double now = imu_.back().t;
  if (running_) {
    if (!kf_.isHealthy(params_.max_state_variance)) {
      enterLost("filter diverged (non-finite state or covariance blow-up)", true, false);
      return;
    }
    const double since_vo = now - last_good_vo_t_;
    if (since_vo > params_.vo_loss_timeout) {
      std::ostringstream why;
      why << "no good VO for " << since_vo << " s";
      enterLost(why.str(), true, true);
      return;
    }
    const double lambda = kf_.scale();
    const bool in_range = lambda >= params_.scale_min && lambda <= params_.scale_max;
    if (phase_ == Phase::Healthy && !in_range) {
      std::ostringstream why;
      why << "scale " << lambda << " outside [" << params_.scale_min << ", " << params_.scale_max << "]";
      enterLost(why.str(), true, false);
      return;
    }
    // INITIALISING -> HEALTHY once the scale is certain and steady for converged_hold.
    const double rel_std_needed =
        handed_over_ ? params_.handover.converged_rel_std : params_.converged_scale_rel_std;
    const bool certain = in_range && std::sqrt(kf_.P()(kS, kS)) < rel_std_needed * kf_.x()[kS] &&
                         mean_nis_ < params_.max_mean_nis;
    if (phase_ == Phase::Initialising) {
      if (!certain || (converging_ && std::abs(lambda / converging_scale_ - 1.0) > params_.converged_scale_rel_std)) {
        converging_ = false;
      }
      if (certain && !converging_) {
        converging_ = true;
        converging_t_ = now;
        converging_scale_ = lambda;
      }
      if (converging_ && now - converging_t_ >= params_.converged_hold) {
        std::ostringstream why;
        why << "scale converged to " << lambda << " (mean vision NIS " << mean_nis_ << ")";
        setPhase(Phase::Healthy, why.str());
      }
    }
    if (phase_ == Phase::Healthy) {
      have_last_scale_ = true;
      last_healthy_scale_ = lambda;
    }
    return;
  }
  const double bridge = std::max(params_.inertial_bridge, params_.handover.enabled ? params_.handover.max_bridge : 0.0);
  if (inertial_ && (now - inertial_since_ > bridge || !kf_.isHealthy(params_.max_state_variance))) {
    inertial_ = false;
    snapshots_.clear();
  }
  // Not running: keep asking the VO to re-initialise while nothing good arrives (5.2.3), but
  // not while it is initialising: a reset would throw away the parallax it has gathered (in
  // hover the VO waits for the drift to give it enough), and not before it has been in its
  // present stage for vo_reset_retry: a VO that has just started tracking has sent no pose yet.
  if (phase_ == Phase::Lost && now - reset_request_t_ > params_.vo_reset_retry && consecutive_good_ == 0 &&
      vo_stage_ != VoStage::Initializing && now - vo_stage_since_ > params_.vo_reset_retry) {
    std::ostringstream why;
    why << "no good VO for " << now - reset_request_t_ << " s (VoStatus.stage " << static_cast<int>(vo_stage_)
        << " since " << now - vo_stage_since_ << " s): /vo/reset again";
    log_.push_back(why.str());
    requestVoReset();
  }
}

FuserOutput PositionFuser::output() const {
  FuserOutput out;
  if (!have_imu_) return out;
  out.t = imu_.back().t;
  out.q_ES = imu_.back().q_ES;
  out.gyro_S = imu_.back().gyro_S;
  if (!running_) return out;
  const StateVec& x = kf_.x();
  const StateCov& P = kf_.P();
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
  if (running_) {
    s.scale = kf_.scale();
    s.scale_variance = kf_.scaleVariance();
    s.accel_bias = kf_.x().segment<3>(kB);
    s.position_std = std::sqrt(kf_.P().block<3, 3>(kP, kP).trace());
  }
  if (have_imu_) s.time_since_vo = imu_.back().t - (have_good_vo_ ? last_good_vo_t_ : first_imu_t_);
  s.vo_latency = vo_latency_;
  s.origin_reset_count = origin_reset_count_;
  s.vo_rejected_count = vo_rejected_count_;
  s.vo_softened_count = vo_softened_count_;
  s.bad_input_count = static_cast<std::uint32_t>(rejects_.total());
  s.last_vision_nis = last_nis_;
  s.mean_vision_nis = mean_nis_;
  s.consecutive_good_vo = consecutive_good_;
  s.scale_handed_over = running_ && handed_over_;
  s.handover_count = handover_count_;
  return s;
}

}  // namespace fusion
}  // namespace monoquad
