#include "monoquad/control/mixer.h"

#include <algorithm>
#include <cmath>

namespace monoquad {
namespace control {

MotorMixer::MotorMixer(const common::Airframe& airframe)
    : mixer_(airframe.mixer()),
      inverse_(mixer_.inverse()),
      propulsion_(airframe.propulsion),
      t_max_(airframe.propulsion.maxThrust()) {}

MixResult MotorMixer::mix(const Eigen::Vector3d& M_S, double thrust_total) const {
  MixResult out;
  // thesis (3.36), split into the roll/pitch, yaw and collective parts of mixer^-1.
  Eigen::Vector4d rp = inverse_.col(0) * M_S.x() + inverse_.col(1) * M_S.y();
  const Eigen::Vector4d yaw = inverse_.col(2) * M_S.z();
  const Eigen::Vector4d collective = inverse_.col(3) * std::max(thrust_total, 0.0);

  const Eigen::Vector4d full = rp + yaw + collective;
  out.saturated = full.minCoeff() < 0.0 || full.maxCoeff() > t_max_;
  if (!out.saturated) {
    out.thrust_N = full;
  } else {
    const double spread = rp.maxCoeff() - rp.minCoeff();
    if (spread > t_max_) {
      out.roll_pitch_scale = t_max_ / spread;
      rp *= out.roll_pitch_scale;
    }
    // Shift all rotors equally (the x layout's moment rows sum to zero, so only the total
    // thrust changes) until roll and pitch fit.
    Eigen::Vector4d base = rp + collective;
    if (base.minCoeff() < 0.0) base.array() -= base.minCoeff();
    if (base.maxCoeff() > t_max_) base.array() -= base.maxCoeff() - t_max_;
    // Largest share s of the yaw part that keeps every rotor within [0, T_max].
    double s = 1.0;
    for (int i = 0; i < 4; ++i) {
      if (yaw[i] > 0.0) s = std::min(s, (t_max_ - base[i]) / yaw[i]);
      if (yaw[i] < 0.0) s = std::min(s, -base[i] / yaw[i]);
    }
    out.yaw_scale = std::max(s, 0.0);
    out.thrust_N = (base + out.yaw_scale * yaw).cwiseMax(0.0).cwiseMin(t_max_);
  }
  for (int i = 0; i < 4; ++i) {
    out.delta[i] = std::clamp(propulsion_.deltaForThrust(out.thrust_N[i]), 0.0, 1.0);  // (3.37)
  }
  return out;
}

}  // namespace control
}  // namespace monoquad
