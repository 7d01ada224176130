// Attitude controller on SO(3) (thesis 3.4.1, after Lee et al. 2010): attitude and rate
// errors, the PD law and the desired moment. Frames: R_ES rotates base_link (S = the IMU and
// body frame) vectors into world (E); rates are in base_link.
#pragma once

#include <Eigen/Core>

#include "monoquad/common/low_pass.h"

namespace monoquad {
namespace control {

// e_R = 1/2 (R*^T R - R^T R*)^vee, thesis (3.29), (3.30): for a rotation of angle phi about a
// body axis u between R and R*, |e_R| = sin(phi).
Eigen::Vector3d attitudeError(const Eigen::Matrix3d& R_ES, const Eigen::Matrix3d& R_ES_des);

// e_Omega = Omega - R^T R* Omega*, thesis (3.31); omega_des is in the desired body frame.
Eigen::Vector3d rateError(const Eigen::Matrix3d& R_ES, const Eigen::Matrix3d& R_ES_des,
                          const Eigen::Vector3d& omega_S, const Eigen::Vector3d& omega_des);

struct AttitudeGains {
  Eigen::Vector3d k_p = Eigen::Vector3d::Zero();  // [1/s^2] angular acceleration per unit e_R
  Eigen::Vector3d k_d = Eigen::Vector3d::Zero();  // [1/s] angular acceleration per rad/s
};

// M* = J alpha* + Omega x J Omega with alpha* = -k_p e_R - k_d e_Omega, thesis (3.33), (3.34)
// corrected (the thesis prints J^-1 alpha*); the gyroscopic term cancels the rigid-body
// coupling of (3.27) written in full (J Omega' + Omega x J Omega = M).
Eigen::Vector3d desiredMoment(const AttitudeGains& gains, const Eigen::Matrix3d& J_S,
                              const Eigen::Vector3d& e_R, const Eigen::Vector3d& e_Omega,
                              const Eigen::Vector3d& omega_S);

// Omega* = (R*^T dR*/dt)^vee, thesis (3.32), by a finite difference of consecutive R* and a
// first-order low-pass (R* comes from the position loop and carries its estimate noise).
class DesiredRateFilter {
 public:
  DesiredRateFilter() { reset(); }
  // cutoff_hz > 0; max_rate [rad/s] bounds the output (a jump of R* must not kick the motors).
  void configure(double cutoff_hz, double max_rate);
  Eigen::Vector3d update(double t, const Eigen::Matrix3d& R_ES_des);
  void reset();
  const Eigen::Vector3d& value() const { return omega_des_.value(); }

 private:
  double cutoff_hz_ = 8.0;
  double max_rate_ = 3.0;
  bool has_prev_ = false;
  double t_prev_ = 0.0;
  Eigen::Matrix3d R_prev_ = Eigen::Matrix3d::Identity();
  common::LowPass<Eigen::Vector3d> omega_des_;
};

}  // namespace control
}  // namespace monoquad
