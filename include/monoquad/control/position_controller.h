// Position/velocity controller (thesis 3.4.3): the PI-A law with feed-forward of the
// setpoint's velocity and acceleration and a position-error integral (k'_h) whose value is
// the acceleration offset learnt in flight (thesis 5.2.1), used again in open-loop hover.
#pragma once

#include <Eigen/Core>

namespace monoquad {
namespace control {

struct PositionGains {
  Eigen::Vector3d k_i = Eigen::Vector3d::Zero();  // k'_i [1/s^2] on e_p
  Eigen::Vector3d k_p = Eigen::Vector3d::Zero();  // k'_p [1/s] on e_v
  Eigen::Vector3d k_a = Eigen::Vector3d::Zero();  // k'_a [-] on the measured acceleration
  Eigen::Vector3d k_h = Eigen::Vector3d::Zero();  // k'_h [1/s^3] on the integral of e_p
  // Drag per unit mass [1/s] (frame and rotor drag, which thesis 3.3.2 neglects): a* gets
  // drag_ff * v* so that following the setpoint's velocity needs no position error.
  Eigen::Vector3d drag_ff = Eigen::Vector3d::Zero();
  double integral_limit = 2.0;  // [m/s^2] bound of each axis of the integral term
  double integral_band = 0.3;   // [m] the integral runs only while |e_p| on that axis is below
};

struct PositionSetpoint {
  Eigen::Vector3d p_E = Eigen::Vector3d::Zero();  // p* [m]
  Eigen::Vector3d v_E = Eigen::Vector3d::Zero();  // feed-forward velocity [m/s]
  Eigen::Vector3d a_E = Eigen::Vector3d::Zero();  // feed-forward acceleration [m/s^2]
  double heading = 0.0;                           // [rad] yaw of proj[x_b*]
};

class PositionController {
 public:
  void setGains(const PositionGains& gains) { gains_ = gains; }
  const PositionGains& gains() const { return gains_; }

  // a* = a_ff + drag_ff v* - k'_i e_p - k'_p e_v - k'_a (a - a_ff) + a_int, thesis (3.51) to (3.53), with
  // a_int = -k'_h integral(e_p): the thesis' z integral on all axes (x, y learn the
  // acceleration offset of 5.2.1). Anti-windup: the integral stops while `hold_integral`
  // (the previous a* was limited, or the vehicle is held by hand) or outside integral_band,
  // and is clamped to integral_limit.
  Eigen::Vector3d update(double dt, const Eigen::Vector3d& p_E, const Eigen::Vector3d& v_E,
                         const Eigen::Vector3d& a_E, const PositionSetpoint& setpoint,
                         bool hold_integral);

  // The integral term a_int [m/s^2]: constant disturbance (centre of mass, thrust model,
  // wind) the position loop has learnt.
  const Eigen::Vector3d& accelOffset() const { return accel_offset_; }
  void reset() { accel_offset_.setZero(); }

 private:
  PositionGains gains_;
  Eigen::Vector3d accel_offset_ = Eigen::Vector3d::Zero();
};

}  // namespace control
}  // namespace monoquad
