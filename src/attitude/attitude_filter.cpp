#include "monoquad/attitude/attitude_filter.h"

#include <algorithm>
#include <cmath>

#include "monoquad/attitude/field_objectives.h"
#include "monoquad/common/constants.h"
#include "monoquad/common/low_pass.h"

namespace monoquad {
namespace attitude {

using common::kDegToRad;
using common::quatMultiply;
using common::quatNormalized;
using common::Range;

namespace {
// Power-on rest: the first samples only build the gyro/accelerometer mean (one noisy sample is
// no reference for the motion test, nor a bias estimate).
constexpr int kMinRestSamples = 10;
// No MEMS IMU measures beyond 2000 deg/s or 16 g: ten times that is a corrupt sample, whose
// integration step alone would overflow the quaternion (found by fuzz_attitude_imu).
constexpr double kMaxGyro = 10.0 * 2000.0 * common::kDegToRad;  // [rad/s] per axis
constexpr double kMaxAccel = 10.0 * 16.0 * common::kGravity;     // [m/s^2] per axis
}  // namespace

AttitudeParams loadAttitudeParams(common::ParamReader& r) {
  AttitudeParams p;
  p.beta = r.getDouble("beta", p.beta, Range::closed(0.0, 10.0));
  p.knee = kDegToRad * r.getDouble("knee_deg", p.knee / kDegToRad, Range::closed(0.0, 180.0));
  p.zeta = r.getDouble("zeta", p.zeta, Range::closed(0.0, 1.0));
  p.startup_beta = r.getDouble("startup/beta", p.startup_beta, Range::closed(0.0, 50.0));
  p.startup_time = r.getDouble("startup/time", p.startup_time, Range::closed(0.0, 60.0));
  p.acquire_beta = r.getDouble("acquire/beta", p.acquire_beta, Range::closed(0.0, 10.0));
  p.acquire_zeta = r.getDouble("acquire/zeta", p.acquire_zeta, Range::closed(0.0, 1.0));
  p.acquire_time = r.getDouble("acquire/time", p.acquire_time, Range{0.0, 600.0, true, false});
  if (p.startup_beta < p.beta) {
    throw common::ParamError("parameter '" + r.prefix() + "startup/beta' must be >= beta");
  }
  p.vision_enabled = r.getBool("vision/enabled", p.vision_enabled);
  p.vision_settle = r.getInt("vision/settle_samples", p.vision_settle, Range::closed(0, 1000));
  p.vision_align = r.getInt("vision/align_samples", p.vision_align, Range::closed(1, 1000));
  p.beta_vision = r.getDouble("vision/beta", p.beta_vision, Range::closed(0.0, 10.0));
  p.knee_vision = kDegToRad * r.getDouble("vision/knee_deg", p.knee_vision / kDegToRad,
                                          Range::closed(0.0, 180.0));
  p.zeta_vision = r.getDouble("vision/zeta", p.zeta_vision, Range::closed(0.0, 1.0));
  p.vision_max_dt = r.getDouble("vision/max_dt", p.vision_max_dt, Range{0.0, 1.0, true, false});
  p.vision_rate_gain = r.getDouble("vision/rate_gain", p.vision_rate_gain, Range::closed(0.0, 10.0));
  p.vision_rate_baseline =
      r.getDouble("vision/rate_baseline", p.vision_rate_baseline, Range{0.0, 10.0, true, false});
  p.vision_rate_outlier = kDegToRad * r.getDouble("vision/rate_outlier_deg", p.vision_rate_outlier / kDegToRad,
                                                  Range{0.0, 180.0, true, false});
  p.accel_norm_tolerance =
      r.getDouble("accel/norm_tolerance", p.accel_norm_tolerance, Range{0.0, 1.0, true, false});
  p.max_gap = r.getDouble("time/max_gap", p.max_gap, Range{0.0, 10.0, true, false});
  p.reinit_jump = r.getDouble("time/reinit_jump", p.reinit_jump, Range{0.0, 1e6, true, false});
  p.history = r.getDouble("history", p.history, Range::closed(0.01, 10.0));
  p.bias_limit = r.getDouble("bias_limit", p.bias_limit, Range{0.0, 2.0, true, false});
  p.init_from_accel = r.getBool("init_from_accel", p.init_from_accel);
  p.rest_gyro = kDegToRad * r.getDouble("rest/gyro_deg_s", p.rest_gyro / kDegToRad, Range::closed(0.0, 90.0));
  p.rest_accel = r.getDouble("rest/accel_tolerance", p.rest_accel, Range::closed(0.0, 10.0));
  p.rest_time = r.getDouble("rest/time", p.rest_time, Range{0.0, 60.0, true, false});
  p.converge_angle = kDegToRad * r.getDouble("converge/angle_deg", p.converge_angle / kDegToRad,
                                             Range{0.0, 90.0, true, false});
  p.converge_tau = r.getDouble("converge/tau", p.converge_tau, Range{0.0, 60.0, true, false});
  p.tilt_sigma = kDegToRad * r.getDouble("covariance/tilt_sigma_deg", p.tilt_sigma / kDegToRad,
                                         Range{0.0, 180.0, true, false});
  p.heading_sigma = kDegToRad * r.getDouble("covariance/heading_sigma_deg",
                                            p.heading_sigma / kDegToRad, Range{0.0, 180.0, true, false});
  p.heading_drift = kDegToRad * r.getDouble("covariance/heading_drift_deg_s",
                                            p.heading_drift / kDegToRad, Range::closed(0.0, 90.0));
  p.unconverged_sigma =
      kDegToRad * r.getDouble("covariance/unconverged_sigma_deg", p.unconverged_sigma / kDegToRad,
                              Range{0.0, 180.0, true, false});
  return p;
}

AttitudeFilter::PastAttitude AttitudeFilter::PastInterpolation::interpolate(const PastAttitude& a,
                                                                            const PastAttitude& b,
                                                                            double s) {
  return PastAttitude{common::quatSlerp(a.q_ES, b.q_ES, s),
                      a.heading_correction + (b.heading_correction - a.heading_correction) * s,
                      common::quatSlerp(a.q_gyro, b.q_gyro, s)};
}

AttitudeFilter::AttitudeFilter(const AttitudeParams& params)
    : params_(params), q_init_(common::quatIdentity()), q_ES_(common::quatIdentity()),
      history_(params.history), q_gyro_(common::quatIdentity()) {}

void AttitudeFilter::reset() {
  have_q_init_ = false;
  initialised_ = false;
  q_ES_ = common::quatIdentity();
  bias_S_.setZero();
  omega_c_S_.setZero();
  startup_elapsed_ = 0.0;
  resting_since_init_ = true;
  rest_elapsed_ = 0.0;
  rest_gyro_sum_.setZero();
  rest_accel_sum_.setZero();
  rest_samples_ = 0;
  gravity_error_lp_.setZero();
  tilt_settled_ = false;
  converged_ = false;
  history_.clear();
  heading_correction_ = 0.0;
  pending_vision_.clear();
  vision_aligned_ = false;
  vision_seen_ = 0;
  align_sum_.setZero();
  align_count_ = 0;
  heading_EV_ = 0.0;
  t_last_vision_ = -1e300;
  t_last_vision_update_ = -1e300;
  q_gyro_ = common::quatIdentity();
  rate_refs_.clear();
}

void AttitudeFilter::reset(const Quat& q_ES) {
  reset();
  q_init_ = quatNormalized(q_ES);
  have_q_init_ = true;
}

void AttitudeFilter::initialiseAt(double t, const Eigen::Vector3d& accel_S) {
  if (have_q_init_) {
    q_ES_ = q_init_;
  } else if (params_.init_from_accel) {
    // Tilt with R_ES^T e_z along the measured specific force, heading 0.
    const Eigen::Vector3d a = accel_S.normalized();
    const double roll = std::atan2(a.y(), a.z());
    const double pitch = std::atan2(-a.x(), std::hypot(a.y(), a.z()));
    q_ES_ = common::rotationToQuat(common::fromRollPitchYaw(roll, pitch, 0.0));
  } else {
    q_ES_ = common::quatIdentity();
  }
  initialised_ = true;
  gravity_error_lp_ = gravityObjective(q_ES_, accel_S.normalized());
  tilt_settled_ = gravity_error_lp_.norm() < 2.0 * std::sin(0.5 * params_.converge_angle);
  t_last_ = t;
  t_last_heading_fix_ = t;
  startup_elapsed_ = 0.0;
  startup_done_ = false;
  acquire_left_ = 0.0;
}

double AttitudeFilter::currentBeta() const {
  if (!startingUp()) {
    if (acquire_left_ <= 0.0) return params_.beta;
    return params_.beta + (params_.acquire_beta - params_.beta) * acquire_left_ / params_.acquire_time;
  }
  const double s = params_.startup_time > 0.0 ? startup_elapsed_ / params_.startup_time : 1.0;
  return params_.beta + (params_.startup_beta - params_.beta) * (1.0 - s);
}

double AttitudeFilter::currentZeta() const {
  if (startingUp() || acquire_left_ <= 0.0) return params_.zeta;
  return params_.zeta + (params_.acquire_zeta - params_.zeta) * acquire_left_ / params_.acquire_time;
}

AttitudeFilter::ImuResult AttitudeFilter::addImu(double t, const Eigen::Vector3d& gyro_S,
                                                 const Eigen::Vector3d& accel_S) {
  if (!std::isfinite(t) || !gyro_S.allFinite() || !accel_S.allFinite()) {
    rejects_.reject("nonfinite_imu");
    return ImuResult::kRejected;
  }
  if (gyro_S.lpNorm<Eigen::Infinity>() > kMaxGyro || accel_S.lpNorm<Eigen::Infinity>() > kMaxAccel) {
    rejects_.reject("imu_out_of_range");
    return ImuResult::kRejected;
  }
  const double accel_norm = accel_S.norm();
  if (!(accel_norm > 1e-6 * common::kGravity)) {
    rejects_.reject("zero_accel");
    return ImuResult::kRejected;
  }
  if (!initialised_) {
    initialiseAt(t, accel_S);
  } else {
    const double dt = t - t_last_;
    if (dt == 0.0) {
      rejects_.reject("duplicate_stamp");
      return ImuResult::kRejected;
    }
    if (dt < 0.0) {
      rejects_.reject("time_backwards");
      if (-dt > params_.reinit_jump) {
        // A bag loop or a restarted source: start again as from power-on.
        ++reinitialisations_;
        reset();
        initialiseAt(t, accel_S);
      } else {
        // Restart the integration step on the new time base; the past no longer matches it.
        t_last_ = t;
        history_.clear();
        pending_vision_.clear();
        t_last_vision_ = -1e300;
        rate_refs_.clear();
      }
    } else if (dt > params_.max_gap) {
      ++gaps_restarted_;
      t_last_ = t;
      rate_refs_.clear();  // the gyro rotation over the gap is unknown
    } else {
      step(dt, gyro_S, accel_S, accel_norm);
      t_last_ = t;
      history_.insert(t, PastAttitude{q_ES_, heading_correction_, q_gyro_});
      processPendingVision();
      return ImuResult::kUpdated;
    }
  }
  omega_c_S_ = gyro_S - bias_S_;
  history_.insert(t, PastAttitude{q_ES_, heading_correction_, q_gyro_});
  return ImuResult::kRestarted;
}

void AttitudeFilter::updateRestBias(double dt, const Eigen::Vector3d& gyro_S,
                                    const Eigen::Vector3d& accel_S) {
  if (!resting_since_init_) return;
  if (rest_samples_ >= kMinRestSamples) {
    const double n = static_cast<double>(rest_samples_);
    if ((gyro_S - rest_gyro_sum_ / n).norm() > params_.rest_gyro ||
        (accel_S - rest_accel_sum_ / n).norm() > params_.rest_accel) {
      resting_since_init_ = false;  // moved: from now on only the in-flight estimate (4.22)
      // A rest shorter than rest_time is no measurement: the acquisition starts from zero.
      if (rest_elapsed_ < params_.rest_time) bias_S_.setZero();
      return;
    }
  }
  rest_gyro_sum_ += gyro_S;
  rest_accel_sum_ += accel_S;
  ++rest_samples_;
  rest_elapsed_ += dt;
  // The mean so far is the best estimate of a constant bias. It is used from the first samples
  // on, not only after rest_time: integrating the raw gyro until then would carry bias x
  // rest_time into the heading, which the VO alignment then keeps.
  if (rest_samples_ >= kMinRestSamples) bias_S_ = rest_gyro_sum_ / static_cast<double>(rest_samples_);
}

void AttitudeFilter::step(double dt, const Eigen::Vector3d& gyro_S, const Eigen::Vector3d& accel_S,
                          double accel_norm) {
  updateRestBias(dt, gyro_S, accel_S);
  const Eigen::Vector3d a_S = accel_S / accel_norm;
  omega_c_S_ = gyro_S - bias_S_;                  // thesis (4.23)
  Quat qdot = gyroDerivative(q_ES_, omega_c_S_);  // thesis (4.1)
  if (std::abs(accel_norm / common::kGravity - 1.0) <= params_.accel_norm_tolerance) {
    const Eigen::Vector3d f = gravityObjective(q_ES_, a_S);
    const Quat grad = tangentialPart(q_ES_, errorDirection(gravityJacobian(q_ES_), f));  // (4.4)
    const Quat qdot_eps = saturatedDirection(grad, params_.knee);  // thesis (4.16)
    qdot -= currentBeta() * qdot_eps;                              // thesis (4.15)
    // The bias integral starts after start-up (its large errors are not bias) and after the
    // power-on rest, whose mean is the better estimate.
    if (!startingUp() && !resting_since_init_) {
      bias_S_ += currentZeta() * angularError_S(q_ES_, qdot_eps) * dt;  // thesis (4.21), (4.22)
    }
    gravity_error_lp_ += common::lowPassGain(dt, params_.converge_tau) * (f - gravity_error_lp_);
  } else {
    ++accel_rejected_;
  }
  q_ES_ = quatNormalized(q_ES_ + qdot * dt);  // thesis (4.14)
  q_gyro_ = quatNormalized(q_gyro_ + gyroDerivative(q_gyro_, omega_c_S_) * dt);
  const double bias_norm = bias_S_.norm();
  if (bias_norm > params_.bias_limit) bias_S_ *= params_.bias_limit / bias_norm;
  startup_elapsed_ += dt;
  acquire_left_ -= startup_done_ ? dt : 0.0;
  // |f| = 2 sin(angle / 2) for unit vectors.
  const bool small_error = gravity_error_lp_.norm() < 2.0 * std::sin(0.5 * params_.converge_angle);
  const bool bias_measured = rest_elapsed_ >= params_.rest_time;
  if (!startup_done_ && (startup_elapsed_ >= params_.startup_time ||
                         (small_error && resting_since_init_ && bias_measured))) {
    startup_done_ = true;
    acquire_left_ = bias_measured ? 0.0 : params_.acquire_time;
  }
  if (!converged_ && startup_done_ && small_error) converged_ = true;
  tilt_settled_ = small_error;
}

bool AttitudeFilter::addVision(double t, const Quat& q_VS) {
  if (!std::isfinite(t) || !common::isUnitQuaternion(q_VS)) {
    rejects_.reject("bad_vision");
    return false;
  }
  if (!params_.vision_enabled) return false;
  if (t <= t_last_vision_) {
    rejects_.reject("vision_not_newer");
    return false;
  }
  // The heading relation may be learnt as soon as the tilt has settled (early, so little gyro
  // drift is baked into it); heading corrections wait for convergence.
  if (!converged_ && !tilt_settled_) {
    rejects_.reject("vision_before_converged");
    return false;
  }
  if (t < t_last_ - params_.history) {
    rejects_.reject("vision_too_old");
    return false;
  }
  t_last_vision_ = t;
  pending_vision_.push_back(VisionSample{t, quatNormalized(q_VS)});
  processPendingVision();
  return true;
}

void AttitudeFilter::notifyVisionReset() {
  vision_aligned_ = false;
  vision_seen_ = 0;
  align_sum_.setZero();
  align_count_ = 0;
  rate_refs_.clear();
}

void AttitudeFilter::processPendingVision() {
  while (!pending_vision_.empty() && pending_vision_.front().t <= t_last_) {
    applyVision(pending_vision_.front().t, pending_vision_.front().q_VS);
    pending_vision_.pop_front();
  }
}

void AttitudeFilter::applyVision(double t, const Quat& q_VS) {
  const auto past = history_.interpolate(t);
  if (!past) {
    rejects_.reject("vision_too_old");
    return;
  }
  applyVisionRate(t, q_VS, past->q_gyro);
  // The filter's orientation at the image stamp, with the heading corrections made since.
  const Quat q_past = quatMultiply(headingRotation(heading_correction_ - past->heading_correction),
                                   past->q_ES);
  if (!vision_aligned_) {
    if (vision_seen_++ < params_.vision_settle) return;
    // Thesis 5.2.2: the VO's orientations after a (re)initialisation define V -> E, here as the
    // mean offset over vision_align of them (circular mean: offsets near +-180 deg).
    const double offset = common::yawOf(common::quatToRotation(q_past)) -
                          common::yawOf(common::quatToRotation(q_VS));
    align_sum_ += Eigen::Vector2d(std::cos(offset), std::sin(offset));
    if (++align_count_ < params_.vision_align) return;
    heading_EV_ = std::atan2(align_sum_.y(), align_sum_.x());
    vision_aligned_ = true;
    ++vision_alignments_;
    t_last_vision_update_ = t;
    t_last_heading_fix_ = t;
    return;
  }
  if (!converged_) {
    rejects_.reject("vision_before_converged");
    t_last_vision_update_ = t;
    return;
  }
  const Quat q_ES_vision = quatMultiply(headingRotation(heading_EV_), q_VS);
  Eigen::Vector3d proj_E;
  if (!projectToHorizontal(visionAxis_E(q_past, q_ES_vision), proj_E)) return;  // (4.9), (4.10)
  const Eigen::Vector3d x_VS = visionField_S(q_past, proj_E);                    // (4.11)
  const Quat grad =
      tangentialPart(q_past, errorDirection(visionJacobian(q_past), visionObjective(q_past, x_VS)));  // (4.4)
  const double dt = std::min(t - t_last_vision_update_, params_.vision_max_dt);
  t_last_vision_update_ = t;
  t_last_heading_fix_ = t;
  ++vision_updates_;
  const Eigen::Vector3d omega_eps =
      angularError_S(q_past, saturatedDirection(grad, params_.knee_vision));  // (4.16), (4.21)
  // Keep only the rotation about gravity: vision never tilts the estimate.
  const Eigen::Vector3d up_S = common::quatRotate(common::quatConjugate(q_past), Eigen::Vector3d::UnitZ());
  const double heading_error_rate = omega_eps.dot(up_S);
  // A rotation about up_S in S is the same rotation about z in E, applied on the left so that
  // roll and pitch are untouched.
  const double angle = -params_.beta_vision * heading_error_rate * dt;  // (4.15)
  q_ES_ = quatNormalized(quatMultiply(headingRotation(angle), q_ES_));
  heading_correction_ += angle;
  bias_S_ += params_.zeta_vision * heading_error_rate * dt * up_S;  // (4.22) about gravity
}

void AttitudeFilter::applyVisionRate(double t, const Quat& q_VS, const Quat& q_gyro) {
  // A VO gap (tracking lost, relocalised) may hide a jump of the VO frame: start afresh.
  if (!rate_refs_.empty() && t - rate_refs_.back().t > params_.vision_max_dt) rate_refs_.clear();
  // Each reference is compared once, when it is a baseline old: reusing one would add its
  // noise to the bias again and again.
  const double dt_since_last = rate_refs_.empty() ? 0.0 : t - rate_refs_.back().t;
  const bool have_reference = !rate_refs_.empty() && t - rate_refs_.front().t >= params_.vision_rate_baseline;
  const RateReference ref = have_reference ? rate_refs_.front() : RateReference{};
  if (have_reference) rate_refs_.pop_front();
  rate_refs_.push_back(RateReference{t, q_VS, q_gyro});
  // As for the gravity integral: not before start-up is over and the power-on rest has ended.
  if (!have_reference || params_.vision_rate_gain <= 0.0 || startingUp() || resting_since_init_) return;
  // The rotation the corrected gyro missed since the reference, in S: -(bias error) x interval.
  const Quat dq_VS = quatMultiply(common::quatConjugate(ref.q_VS), q_VS);
  const Quat dq_gyro = quatMultiply(common::quatConjugate(ref.q_gyro), q_gyro);
  const Eigen::Vector3d missed_S =
      common::logSO3(common::quatToRotation(quatMultiply(common::quatConjugate(dq_gyro), dq_VS)));
  if (missed_S.norm() > params_.vision_rate_outlier) {
    rejects_.reject("vision_rate_outlier");
    return;
  }
  // Scaled so that a bias error decays at vision_rate_gain whatever the VO rate and baseline.
  bias_S_ -= params_.vision_rate_gain * (dt_since_last / (t - ref.t)) * missed_S;
  ++vision_rate_updates_;
}

Eigen::Matrix3d AttitudeFilter::orientationCovariance() const {
  if (!converged_) return Eigen::Matrix3d::Identity() * params_.unconverged_sigma * params_.unconverged_sigma;
  // Bounded by pi: beyond it the heading is simply unknown, and an unbounded growth over a
  // long (or absurdly stamped) gap would square to infinity.
  const double heading = std::min(common::kPi, params_.heading_sigma +
                                                   params_.heading_drift * std::max(0.0, t_last_ - t_last_heading_fix_));
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  P(0, 0) = P(1, 1) = params_.tilt_sigma * params_.tilt_sigma;
  P(2, 2) = heading * heading;
  return P;
}

}  // namespace attitude
}  // namespace monoquad
