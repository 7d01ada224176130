// The rotors on a real bus (docs/power.md): the ESC puts delta * V_bus on the motor, so the
// rotor follows delta V_bus / nominal_voltage; the rotors' speeds and spin-up draw the load
// power that sets V_bus (power::PowerSystem). Used by the simulator and the controller tests'
// plant.
#pragma once

#include "monoquad/common/airframe.h"
#include "monoquad/power/power_system.h"
#include "monoquad/sim/motor_model.h"

namespace monoquad {
namespace sim {

class PoweredMotors {
 public:
  // Throws power::PowerConfigError for a supply that cannot hover the airframe.
  PoweredMotors(const power::PowerParams& params, const common::Airframe& airframe);

  // Advances the power model over a step of dt [s] with the ESC command `delta` and the rotors'
  // present effective command `effective` (MotorModel::effectiveDelta); returns the command the
  // rotors follow over that step.
  RotorArray command(const RotorArray& delta, const RotorArray& effective, double dt);
  power::PowerSystem& system() { return system_; }
  const power::PowerSystem& system() const { return system_; }

 private:
  common::Propulsion propulsion_;
  power::RotorLoadParams load_;
  power::PowerSystem system_;
  double bus_scale_;  // V_bus / nominal voltage over the last step
};

}  // namespace sim
}  // namespace monoquad
