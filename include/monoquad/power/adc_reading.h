// An ADC channel read from a text file (a Linux IIO/hwmon sysfs node such as
// /sys/bus/iio/devices/iio:device0/in_voltage0_raw): one number, scaled to SI as
// value = (raw - offset) * scale. The onboard power monitor reads the bus voltage and current so.
#pragma once

#include <optional>
#include <string>

namespace monoquad {
namespace power {

struct AdcChannel {
  std::string path;
  double scale = 1.0;   // [SI unit per count], e.g. V per ADC count through the divider
  double offset = 0.0;  // [counts] subtracted first (a current sensor's zero)
};

// The scaled value, nothing when the file cannot be read or does not start with a finite number.
std::optional<double> readAdc(const AdcChannel& channel);

}  // namespace power
}  // namespace monoquad
