#include "monoquad/control/attitude_controller.h"


#include "monoquad/common/rotation.h"

namespace monoquad {
namespace control {

Eigen::Vector3d attitudeError(const Eigen::Matrix3d& R_ES, const Eigen::Matrix3d& R_ES_des) {
  // thesis (3.29), (3.30); common::vee takes the skew-symmetric part, i.e. the 1/2 (A - A^T).
  return common::vee(R_ES_des.transpose() * R_ES);
}

Eigen::Vector3d rateError(const Eigen::Matrix3d& R_ES, const Eigen::Matrix3d& R_ES_des,
                          const Eigen::Vector3d& omega_S, const Eigen::Vector3d& omega_des) {
  return omega_S - R_ES.transpose() * (R_ES_des * omega_des);  // thesis (3.31)
}

Eigen::Vector3d desiredMoment(const AttitudeGains& gains, const Eigen::Matrix3d& J_S,
                              const Eigen::Vector3d& e_R, const Eigen::Vector3d& e_Omega,
                              const Eigen::Vector3d& omega_S) {
  const Eigen::Vector3d alpha_des =
      -gains.k_p.cwiseProduct(e_R) - gains.k_d.cwiseProduct(e_Omega);  // thesis (3.33)
  return J_S * alpha_des + omega_S.cross(J_S * omega_S);  // thesis (3.34), corrected: J alpha*
}

namespace {
// [s] a longer step between two R* is a gap (the motors were off, the IMU stalled): no
// derivative across it.
constexpr double kMaxDerivativeStep = 0.1;
}  // namespace

void DesiredRateFilter::configure(double cutoff_hz, double max_rate) {
  cutoff_hz_ = cutoff_hz;
  max_rate_ = max_rate;
}

void DesiredRateFilter::reset() {
  has_prev_ = false;
  omega_des_.reset(Eigen::Vector3d::Zero());
}

Eigen::Vector3d DesiredRateFilter::update(double t, const Eigen::Matrix3d& R_ES_des) {
  const double dt = t - t_prev_;
  if (has_prev_ && dt > 0.0 && dt < kMaxDerivativeStep) {
    // thesis (3.32): R*^T dR*/dt ~ (R*_prev^T R* - I) / dt; its skew part for small steps.
    const Eigen::Vector3d raw = common::vee(R_prev_.transpose() * R_ES_des) / dt;
    const Eigen::Vector3d w = omega_des_.update(raw, common::lowPassGainHz(dt, cutoff_hz_));
    const double n = w.norm();
    if (n > max_rate_) omega_des_.reset(w * (max_rate_ / n));
  } else if (has_prev_ && dt >= kMaxDerivativeStep) {
    omega_des_.reset(Eigen::Vector3d::Zero());
  }
  has_prev_ = true;
  t_prev_ = t;
  R_prev_ = R_ES_des;
  return omega_des_.value();
}

}  // namespace control
}  // namespace monoquad
