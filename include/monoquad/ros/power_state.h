// power/state (sensor_msgs/BatteryState) as the simulator and the onboard power monitor publish
// it, and as the controller reads it (docs/power.md "power/state"):
//   voltage     bus voltage at the ESCs [V]
//   current     bus load current [A], negative while the bus is drained (the message's convention)
//   charge, capacity, design_capacity, percentage: the flight or backup battery [Ah], [0, 1]
//               (NaN when unknown)
//   location    the source and, on the tether, the converter: "battery", "tether/on",
//               "tether/reset" (over-current hiccup), "tether/lost" (no ground supply), "ideal"
//   power_supply_status CHARGING while the tether's converter feeds the bus, else DISCHARGING
//   power_supply_health GOOD, UNSPEC_FAILURE while the ground supply is lost
#pragma once

#include <limits>
#include <optional>
#include <string>

#include <sensor_msgs/BatteryState.h>

namespace monoquad {
namespace ros_conv {

inline constexpr const char* kTetherLocationPrefix = "tether";

struct PowerReading {
  double voltage = 0.0;
  double load_current = 0.0;                 // [A] >= 0 drawn from the bus
  std::optional<double> charge, capacity;    // [Ah]
  std::optional<double> soc;                 // [0, 1]
  std::string location = "battery";
  bool supply_feeding = false;               // tether converter on
  bool supply_lost = false;
};

inline sensor_msgs::BatteryState toBatteryState(const PowerReading& r) {
  constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
  sensor_msgs::BatteryState m;
  m.voltage = static_cast<float>(r.voltage);
  m.current = static_cast<float>(-r.load_current);
  m.charge = r.charge ? static_cast<float>(*r.charge) : kUnknown;
  m.capacity = r.capacity ? static_cast<float>(*r.capacity) : kUnknown;
  m.design_capacity = m.capacity;
  m.percentage = r.soc ? static_cast<float>(*r.soc) : kUnknown;
  m.temperature = kUnknown;
  m.power_supply_status = r.supply_feeding ? sensor_msgs::BatteryState::POWER_SUPPLY_STATUS_CHARGING
                                           : sensor_msgs::BatteryState::POWER_SUPPLY_STATUS_DISCHARGING;
  m.power_supply_health = r.supply_lost ? sensor_msgs::BatteryState::POWER_SUPPLY_HEALTH_UNSPEC_FAILURE
                                        : sensor_msgs::BatteryState::POWER_SUPPLY_HEALTH_GOOD;
  m.power_supply_technology = sensor_msgs::BatteryState::POWER_SUPPLY_TECHNOLOGY_LIPO;
  m.present = true;
  m.location = r.location;
  return m;
}

}  // namespace ros_conv
}  // namespace monoquad
