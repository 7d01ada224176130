#include "monoquad/sim/motor_model.h"

#include <cmath>

#include "monoquad/common/low_pass.h"

namespace monoquad {
namespace sim {

MotorModel::MotorModel(const common::Propulsion& propulsion) : propulsion_(propulsion) {}

void MotorModel::step(const RotorArray& delta, double dt) {
  // Exact solution of the first-order lag over a zero-order-hold step.
  const double blend = common::lowPassGain(dt, propulsion_.motor_time_constant);
  for (int i = 0; i < 4; ++i) delta_eff_[i] += (delta[i] - delta_eff_[i]) * blend;
}

void MotorModel::reset(const RotorArray& delta) { delta_eff_ = delta; }

RotorArray MotorModel::thrusts() const {
  RotorArray T;
  for (int i = 0; i < 4; ++i) T[i] = propulsion_.thrust(delta_eff_[i]);  // thesis (3.16)
  return T;
}

MotorCommandGate::Result MotorCommandGate::submit(double t, const RotorArray& delta, bool armed) {
  for (double d : delta) {
    if (!std::isfinite(d) || d < 0.0 || d > 1.0) return Result::kRejected;
  }
  if (!armed) {
    active_ = false;
    return Result::kDisarmed;
  }
  delta_ = delta;
  valid_since_ = t;
  active_ = true;
  return Result::kAccepted;
}

RotorArray MotorCommandGate::at(double t) {
  if (active_ && t - valid_since_ > timeout_) {
    active_ = false;
    ++timeouts_;
  }
  return active_ ? delta_ : RotorArray{};
}

}  // namespace sim
}  // namespace monoquad
