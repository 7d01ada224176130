#include "monoquad/control/power_guard.h"

#include <algorithm>
#include <cmath>

namespace monoquad {
namespace control {

PowerGuardParams loadPowerGuardParams(common::ParamReader& r) {
  using common::Range;
  PowerGuardParams p;
  p.voltage_compensation = r.getBool("power/voltage_compensation", p.voltage_compensation);
  p.filter_hz = r.getDouble("power/filter_hz", p.filter_hz, Range::closed(0.1, 200.0));
  p.timeout = r.getDouble("power/timeout", p.timeout, Range::positive());
  p.max_scale = r.getDouble("power/max_scale", p.max_scale, Range::closed(1.0, 3.0));
  p.low_voltage = r.getDouble("power/low_voltage", p.low_voltage, Range::nonNegative());
  p.low_voltage_time = r.getDouble("power/low_voltage_time", p.low_voltage_time, Range::positive());
  p.supply_loss_hold = r.getDouble("power/supply_loss_hold", p.supply_loss_hold, Range::nonNegative());
  return p;
}

// BatteryState carries float32: the nominal voltage rounded the same way makes the simulator's
// ideal bus compensate by exactly 1 (commands bit-identical to a run without power/state).
PowerGuard::PowerGuard(const PowerGuardParams& params, double nominal_voltage)
    : params_(params), nominal_voltage_(static_cast<float>(nominal_voltage)) {}

std::optional<std::string> PowerGuard::set(const PowerInput& in) {
  if (!std::isfinite(in.voltage) || !std::isfinite(in.t)) return std::string("power_not_finite");
  if (in.voltage <= 0.0) return std::string("power_voltage_not_positive");
  if (last_t_ && in.t < *last_t_) return std::string("power_stamp_backwards");
  const double dt = last_t_ ? in.t - *last_t_ : 0.0;
  last_t_ = in.t;
  const double v = filter_.update(in.voltage, common::lowPassGainHz(dt, params_.filter_hz));

  if (v < params_.low_voltage) {
    if (!low_since_) low_since_ = in.t;
    if (in.t - *low_since_ >= params_.low_voltage_time && !land_reason_) land_reason_ = "low battery";
  } else {
    low_since_.reset();
  }
  if (in.tethered && !in.supply_feeding) {
    if (!supply_away_since_) supply_away_since_ = in.t;
    if (in.t - *supply_away_since_ >= params_.supply_loss_hold && !land_reason_) land_reason_ = "tether supply lost";
  } else {
    supply_away_since_.reset();
  }
  return std::nullopt;
}

double PowerGuard::commandScale(double t) const {
  if (!params_.voltage_compensation || !filter_.hasValue() || !last_t_ || t - *last_t_ > params_.timeout) return 1.0;
  return std::clamp(nominal_voltage_ / filter_.value(), 1.0 / params_.max_scale, params_.max_scale);
}

std::optional<double> PowerGuard::voltage() const {
  if (!filter_.hasValue()) return std::nullopt;
  return filter_.value();
}

}  // namespace control
}  // namespace monoquad
