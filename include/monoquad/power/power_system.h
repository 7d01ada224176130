// The vehicle's electrical power: a flight battery, or the tether of thesis chapter 7 (ground
// supply, twin copper wire, onboard converter with over-current reset, Schottky diode and series
// resistor to the bus, optional backup battery on the bus, thesis 7.4), feeding the rotors and the
// avionics. Each step solves the bus voltage for the load's power; the rotors' command scales with
// that voltage (docs/power.md).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "monoquad/common/params.h"
#include "monoquad/power/lipo.h"
#include "monoquad/power/tether.h"

namespace monoquad {
namespace power {

// A configuration that cannot work physically; the message names the parameter.
class PowerConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Electrical power of the rotors: the aerodynamic part grows with the cube of the rotor speed
// (momentum theory, P ~ T^1.5 with T ~ n^2), and spinning a rotor up takes J n dn/dt more, which
// makes the take-off spike of thesis figure 7.4. Braking returns nothing (ESCs without
// regeneration).
struct RotorLoadParams {
  double full_power = 150.0;      // [W] per rotor, steady, at full command and nominal voltage
  double rotor_inertia = 7e-6;    // [kg m^2] propeller and motor bell
  double full_speed = 2600.0;     // [rad/s] at full command and nominal voltage
  double motor_efficiency = 0.75; // electrical to mechanical for the acceleration power
  double avionics_power = 5.0;    // [W] computer, camera, receiver
  static RotorLoadParams fromParams(common::ParamReader& reader);
};
using RotorArray = std::array<double, 4>;
// Power [W] drawn at rotor speeds `speed` (fractions of full_speed) changing at `speed_rate` [1/s].
double loadPower(const RotorLoadParams& load, const RotorArray& speed, const RotorArray& speed_rate);

struct ConverterParams {
  double output_voltage = 12.0;   // [V] regulated (Murata DRQ-12/42-D48, thesis 7.2)
  double efficiency = 0.93;
  double power_limit = 500.0;     // [W] rating
  double trip_current = 52.0;     // [A] over-current protection (hiccup), above the 42 A rating
  double reset_time = 0.2;        // [s] off after a trip before it restarts
  double min_input_voltage = 36.0;  // [V] under-voltage lockout (48 V nominal input range 36-75 V)
  double diode_drop = 0.35;       // [V] Schottky forward voltage (thesis 7.4)
  double diode_resistance = 0.0255;  // [ohm] its slope resistance with the wiring
  double series_resistance = 0.022; // [ohm] the series resistor (thesis 7.4: 22 mOhm)
};

struct TetherParams {
  double supply_voltage = 48.0;   // [V] ground supply (thesis 7.2)
  int gauge_swg = 22;             // thesis 7.3
  double length = 10.0;           // [m] one way; the twin wire has 2 length of conductor
  CopperParams copper;
  double insulation_mass_per_length = 0.004;  // [kg/m] both insulations
  double drag_per_length = 0.01;  // [N s/m per m]
  Eigen::Vector3d anchor_E = Eigen::Vector3d::Zero();
  ConverterParams converter;
  std::optional<LipoParams> backup;  // the backup battery on the bus (thesis 7.4)

  double area() const;            // [m^2] of one conductor
  double resistance() const;      // [ohm] loop, thesis (7.2)
  double copperMass() const;      // [kg] thesis (7.1)
  TetherMechanics mechanics() const;
};

enum class Source { kIdeal, kBattery, kTether };
enum class ConverterState { kNone, kOn, kReset, kSupplyLost };
std::string sourceName(Source s);            // ideal, battery, tether
std::string converterStateName(ConverterState s);  // none, on, reset, lost

struct PowerParams {
  Source source = Source::kIdeal;
  double nominal_voltage = 11.1;  // [V] the bus of the ideal source (the propulsion fit's voltage)
  RotorLoadParams load;
  LipoParams battery;             // Source::kBattery
  TetherParams tether;            // Source::kTether
  // Reads power/model (ideal, battery, tether), power/load/*, power/battery/*, power/tether/*
  // (power/tether/backup: true uses power/backup_battery/*); throws common::ParamError naming a
  // bad value and PowerConfigError for an impossible configuration (see validate()).
  static PowerParams fromParams(const common::ParamSource& source, double nominal_voltage);
  // Refuses what cannot fly, naming the parameter: a tether that cannot deliver the hover power
  // above the converter's under-voltage lockout (too thin or too long a wire, too low a supply),
  // a converter whose rating or trip current is below the hover draw, a diode drop that leaves no
  // bus, a battery whose voltage at full charge cannot drive the hover power.
  void validate(double hover_power) const;
};

struct PowerState {
  double bus_voltage = 0.0;        // [V] at the ESCs
  double load_current = 0.0;       // [A] into the ESCs and avionics
  double load_power = 0.0;         // [W] delivered
  double demand_power = 0.0;       // [W] asked for (more than delivered in a brown-out)
  double battery_current = 0.0;    // [A] out of the flight or backup battery (negative: charging)
  double converter_current = 0.0;  // [A] out of the converter
  double tether_current = 0.0;     // [A] in the tether
  double converter_input_voltage = 0.0;  // [V]
  double soc = 1.0;                // of the flight or backup battery
  double charge = 0.0;             // [Ah] left in it
  double capacity = 0.0;           // [Ah]
  ConverterState converter = ConverterState::kNone;
  std::uint64_t converter_trips = 0;
};

class PowerSystem {
 public:
  // Throws PowerConfigError (params.validate() at hover_power).
  PowerSystem(const PowerParams& params, double hover_power);

  // Bus voltage [V] the ESCs see for a load demanding `power` [W] now, without advancing time.
  double busVoltage(double power) const;
  // Advances dt [s] with the load demanding `power` [W] over it: battery charge, converter
  // over-current trip and reset, supply events.
  const PowerState& step(double power, double dt);
  // Events (scenario): the converter trips as on an over-current; the ground supply goes away
  // (or comes back).
  void tripConverter();
  void setSupplyPresent(bool present);

  const PowerState& state() const { return state_; }
  const PowerParams& params() const { return params_; }

 private:
  struct Solution {
    double v_bus = 0.0, i_battery = 0.0, i_converter = 0.0, delivered = 0.0;
  };
  Solution solve(double power) const;
  bool converterOn() const;

  PowerParams params_;
  std::optional<LipoBattery> battery_;  // flight or backup battery
  double t_ = 0.0;
  std::optional<double> reset_until_;
  bool supply_present_ = true;
  PowerState state_;
};

}  // namespace power
}  // namespace monoquad
