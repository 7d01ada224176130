// What the controller makes of power/state (docs/power.md): the thrust compensation for the
// measured bus voltage, and the two power reasons to land: a low battery, and a tether whose
// ground supply stays away longer than the backup battery is trusted to bridge.
#pragma once

#include <optional>
#include <string>

#include "monoquad/common/low_pass.h"
#include "monoquad/common/params.h"

namespace monoquad {
namespace control {

struct PowerGuardParams {
  // The ESC puts delta * V_bus on the motor, and the propulsion fit holds at the nominal
  // voltage: the command is scaled by nominal / measured so that the rotor sees the intended
  // delta whatever the battery's charge.
  bool voltage_compensation = true;
  double filter_hz = 20.0;         // low-pass of the measured voltage
  double timeout = 0.5;            // [s] an older reading is not used for the compensation
  double max_scale = 1.4;          // bound of nominal / measured (a bus below 79 % of nominal)
  double low_voltage = 10.5;       // [V] bus under load, 3.5 V per cell of a 3S pack
  double low_voltage_time = 2.0;   // [s] below low_voltage this long: land
  double supply_loss_hold = 10.0;  // [s] tether supply away this long: land on the backup battery
};
// Reads power/* (names as in config/controller.yaml); throws common::ParamError.
PowerGuardParams loadPowerGuardParams(common::ParamReader& reader);

struct PowerInput {
  double t = 0.0;
  double voltage = 0.0;   // [V] bus
  bool tethered = false;  // the source is the tether
  bool supply_feeding = true;  // on the tether: its converter feeds the bus
};

class PowerGuard {
 public:
  PowerGuard(const PowerGuardParams& params, double nominal_voltage);

  // The reject kind for a reading that cannot be a bus voltage (not finite, <= 0), else
  // nothing (accepted).
  std::optional<std::string> set(const PowerInput& in);
  // Command scale at time t: nominal / filtered voltage, 1 without a recent reading.
  double commandScale(double t) const;
  // Power asks to land (latched once it does).
  bool landRequested() const { return land_reason_.has_value(); }
  const std::optional<std::string>& landReason() const { return land_reason_; }
  std::optional<double> voltage() const;

 private:
  PowerGuardParams params_;
  double nominal_voltage_;
  common::LowPass<double> filter_;
  std::optional<double> last_t_;
  std::optional<double> low_since_, supply_away_since_;
  std::optional<std::string> land_reason_;
};

}  // namespace control
}  // namespace monoquad
