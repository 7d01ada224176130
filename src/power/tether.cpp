#include "monoquad/power/tether.h"

#include <algorithm>
#include <cmath>

namespace monoquad {
namespace power {

namespace {
constexpr double kMm2 = 1e-6;  // [m^2] per mm^2
}

const std::vector<WireGauge>& swgTable() {
  static const std::vector<WireGauge> table{
      {10, 8.30}, {11, 6.82}, {12, 5.48}, {13, 4.29}, {14, 3.24}, {15, 2.63}, {16, 2.08},
      {17, 1.59}, {18, 1.17}, {19, 0.811}, {20, 0.657}, {21, 0.519}, {22, 0.397}, {23, 0.292},
      {24, 0.245}, {25, 0.203}, {26, 0.164}, {27, 0.136}, {28, 0.111}, {29, 0.094}, {30, 0.078},
      {31, 0.068}, {32, 0.059}, {33, 0.051}, {34, 0.043}, {35, 0.036}};
  return table;
}

std::optional<double> swgArea(int swg) {
  for (const WireGauge& g : swgTable()) {
    if (g.swg == swg) return g.area_mm2 * kMm2;
  }
  return std::nullopt;
}

double copperMass(double area, double conductor_length, const CopperParams& copper) {
  return copper.density * area * conductor_length;  // thesis (7.1)
}

double wireResistance(double area, double conductor_length, const CopperParams& copper) {
  return copper.resistivity * conductor_length / area;  // thesis (7.2)
}

double maxTransferPower(double supply_voltage, double resistance) {
  return supply_voltage * supply_voltage / (4.0 * resistance);  // thesis (7.3)
}

double maxPowerAboveVoltage(double supply_voltage, double resistance, double v_min) {
  if (v_min <= 0.5 * supply_voltage) return maxTransferPower(supply_voltage, resistance);
  return std::max(0.0, v_min * (supply_voltage - v_min) / resistance);
}

std::optional<double> loadEndVoltage(double supply_voltage, double resistance, double power) {
  const double disc = supply_voltage * supply_voltage - 4.0 * resistance * power;
  if (disc < 0.0) return std::nullopt;
  return 0.5 * (supply_voltage + std::sqrt(disc));
}

Eigen::Vector3d tetherForce(const TetherMechanics& tether, const Eigen::Vector3d& p_E,
                            const Eigen::Vector3d& v_E, double gravity) {
  const double lifted = std::min((p_E - tether.anchor_E).norm(), tether.length);
  return Eigen::Vector3d(0.0, 0.0, -tether.mass_per_length * lifted * gravity) -
         tether.drag_per_length * lifted * v_E;
}

}  // namespace power
}  // namespace monoquad
