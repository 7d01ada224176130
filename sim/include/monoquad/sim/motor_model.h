// Rotor model of the simulator: first-order ESC/motor lag and thrust per rotor, and the gate
// that turns /motor_command messages into the command the motors see.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "monoquad/common/airframe.h"

namespace monoquad {
namespace sim {

using RotorArray = std::array<double, 4>;

// Four identical ESC/motor/propeller sets. The lag acts on the rotor speed, which is linear in
// the command (thesis (3.15): n = k delta - c), so the state is the effective command delta_eff
// with d(delta_eff)/dt = (delta - delta_eff) / tau; thrust and torque then follow thesis (3.16),
// (3.17) from delta_eff.
class MotorModel {
 public:
  explicit MotorModel(const common::Propulsion& propulsion);

  // Advances the lag by dt [s] with `delta` held constant over the step (exact discretisation).
  void step(const RotorArray& delta, double dt);
  // Sets the rotors to a steady state at `delta` (e.g. spinning at hover at the start).
  void reset(const RotorArray& delta);

  const RotorArray& effectiveDelta() const { return delta_eff_; }
  RotorArray thrusts() const;  // [N], thesis (3.16)

 private:
  common::Propulsion propulsion_;
  RotorArray delta_eff_{};
};

// Validated motor command with a time-out, in sim time. A malformed command (non-finite or out
// of [0, 1]) is rejected and leaves the last valid one in force for `timeout` seconds after that
// valid one arrived; after that the motors get zero. armed = false stops the motors at once.
class MotorCommandGate {
 public:
  enum class Result { kAccepted, kDisarmed, kRejected };

  explicit MotorCommandGate(double timeout) : timeout_(timeout) {}

  Result submit(double t, const RotorArray& delta, bool armed);
  // Command in force at sim time t; counts a time-out once per expiry.
  RotorArray at(double t);

  std::uint64_t timeouts() const { return timeouts_; }

 private:
  double timeout_;
  RotorArray delta_{};
  double valid_since_ = 0.0;
  bool active_ = false;  // a valid armed command is in force
  std::uint64_t timeouts_ = 0;
};

}  // namespace sim
}  // namespace monoquad
