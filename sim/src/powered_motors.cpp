#include "monoquad/sim/powered_motors.h"

#include <algorithm>

#include "monoquad/sim/dynamics.h"

namespace monoquad {
namespace sim {

namespace {
double hoverPower(const power::PowerParams& params, const common::Airframe& airframe) {
  const common::Propulsion& prop = airframe.propulsion;
  const double s = (hoverDelta(airframe) - prop.c_o) / (1.0 - prop.c_o);
  return power::loadPower(params.load, power::RotorArray{s, s, s, s}, power::RotorArray{});
}
}  // namespace

PoweredMotors::PoweredMotors(const power::PowerParams& params, const common::Airframe& airframe)
    : propulsion_(airframe.propulsion),
      load_(params.load),
      system_(params, hoverPower(params, airframe)),
      bus_scale_(system_.state().bus_voltage / airframe.propulsion.nominal_voltage) {}

RotorArray PoweredMotors::command(const RotorArray& delta, const RotorArray& effective, double dt) {
  // Rotor speeds as fractions of full speed (thesis (3.15): linear in the effective command)
  // and their rates under the motor lag toward the command at the last bus voltage.
  const double span = 1.0 - propulsion_.c_o;
  power::RotorArray speed, rate;
  for (int i = 0; i < 4; ++i) {
    speed[i] = std::max(0.0, (effective[i] - propulsion_.c_o) / span);
    rate[i] = propulsion_.motor_time_constant > 0.0
                  ? (delta[i] * bus_scale_ - effective[i]) / (propulsion_.motor_time_constant * span)
                  : 0.0;
  }
  const power::PowerState& st = system_.step(power::loadPower(load_, speed, rate), dt);
  bus_scale_ = st.bus_voltage / propulsion_.nominal_voltage;
  RotorArray out;
  for (int i = 0; i < 4; ++i) out[i] = delta[i] * bus_scale_;
  return out;
}

}  // namespace sim
}  // namespace monoquad
