#include "monoquad/control/position_controller.h"

#include <algorithm>
#include <cmath>

namespace monoquad {
namespace control {

Eigen::Vector3d PositionController::update(double dt, const Eigen::Vector3d& p_E,
                                           const Eigen::Vector3d& v_E, const Eigen::Vector3d& a_E,
                                           const PositionSetpoint& setpoint, bool hold_integral) {
  const Eigen::Vector3d e_p = p_E - setpoint.p_E;  // thesis (3.51)
  const Eigen::Vector3d e_v = v_E - setpoint.v_E;  // thesis (3.52)
  if (!hold_integral && dt > 0.0) {
    for (int i = 0; i < 3; ++i) {
      if (std::abs(e_p[i]) < gains_.integral_band) {
        accel_offset_[i] -= gains_.k_h[i] * e_p[i] * dt;
        accel_offset_[i] = std::clamp(accel_offset_[i], -gains_.integral_limit, gains_.integral_limit);
      }
    }
  }
  // thesis (3.53) with the acceleration term on the error to the feed-forward, so that a
  // setpoint followed exactly needs no correction.
  return setpoint.a_E + gains_.drag_ff.cwiseProduct(setpoint.v_E) - gains_.k_i.cwiseProduct(e_p) -
         gains_.k_p.cwiseProduct(e_v) -
         gains_.k_a.cwiseProduct(a_E - setpoint.a_E) + accel_offset_;
}

}  // namespace control
}  // namespace monoquad
