#include "monoquad/power/adc_reading.h"

#include <cmath>
#include <fstream>

namespace monoquad {
namespace power {

std::optional<double> readAdc(const AdcChannel& channel) {
  std::ifstream file(channel.path);
  double raw = 0.0;
  if (!(file >> raw) || !std::isfinite(raw)) return std::nullopt;
  return (raw - channel.offset) * channel.scale;
}

}  // namespace power
}  // namespace monoquad
