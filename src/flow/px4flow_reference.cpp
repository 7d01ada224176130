#include "monoquad/flow/px4flow_reference.h"

namespace monoquad {
namespace flow {

Eigen::Vector2d px4flowCameraVelocity(const Eigen::Vector2d& flow_px, const Eigen::Vector3d& omega_C, double dt,
                                      double focal_px, double range) {
  const Eigen::Vector2d rotation_px = focal_px * dt * Eigen::Vector2d(-omega_C.y(), omega_C.x());
  return -(flow_px - rotation_px) * range / (focal_px * dt);
}

// thesis (3.55)
Eigen::Vector3d headingVelocity(const Eigen::Matrix3d& R_ES, const Eigen::Vector2d& v_c) {
  const Eigen::Vector3d proj(R_ES.col(0).head<2>().norm(), R_ES.col(1).head<2>().norm(), 0.0);
  return proj.cwiseProduct(Eigen::Vector3d(v_c.x(), v_c.y(), 0.0));
}

void ComplementaryVelocityFilter::setHeight(double h, double t) {
  if (h_ && t > *h_t_) h_rate_ = (h - *h_) / (t - *h_t_);
  h_ = h;
  h_t_ = t;
}

// thesis (3.56)-(3.58)
void ComplementaryVelocityFilter::step(double dt, const Eigen::Vector3d& a_w) {
  const double n = tau_ / (tau_ + dt);  // (3.57)
  const Eigen::Vector2d inertial = v_.head<2>() + dt * a_w.head<2>();
  v_.head<2>() = v_meas_ ? Eigen::Vector2d(n * inertial + (1.0 - n) * v_meas_->head<2>()) : inertial;  // (3.56)
  v_.z() = h_rate_;
  p_ += dt * v_;  // (3.58)
}

}  // namespace flow
}  // namespace monoquad
