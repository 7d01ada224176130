// Lithium-polymer pack: open-circuit voltage against state of charge, a series internal
// resistance and coulomb counting. Used for the flight battery (free flight) and the tether's
// backup battery (thesis 7.4).
#pragma once

#include <vector>

#include "monoquad/common/params.h"

namespace monoquad {
namespace power {

struct LipoParams {
  int cells = 3;                  // in series (3S)
  double capacity = 1.3;          // [Ah]
  double internal_resistance = 0.03;  // [ohm], whole pack
  double initial_soc = 1.0;       // state of charge at the start, [0, 1]
  // Open-circuit voltage per cell [V] at the states of charge soc_points (ascending, 0..1).
  std::vector<double> soc_points{0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  std::vector<double> cell_ocv{3.30, 3.50, 3.60, 3.70, 3.75, 3.79, 3.83, 3.87, 3.92, 3.98, 4.08, 4.20};

  // Reads cells, capacity_mah, internal_resistance, initial_soc, soc_points, cell_ocv under the
  // reader's prefix; throws common::ParamError naming a bad one (also a table that is not
  // ascending or of unequal lengths).
  static LipoParams fromParams(common::ParamReader& reader);
};

class LipoBattery {
 public:
  explicit LipoBattery(const LipoParams& params);

  double ocv() const;                   // [V] pack open-circuit voltage at the current charge
  double ocvAt(double soc) const;       // [V] pack
  // State of charge whose open-circuit voltage is `pack_voltage` (clamped to the table).
  double socForOcv(double pack_voltage) const;
  double terminalVoltage(double current) const { return ocv() - current * params_.internal_resistance; }
  // Draws `current` [A] (negative charges) for dt [s]; the charge stays within [0, capacity].
  void step(double current, double dt);
  void setSoc(double soc);

  double soc() const { return soc_; }
  double charge() const { return soc_ * params_.capacity; }  // [Ah] left
  const LipoParams& params() const { return params_; }

 private:
  LipoParams params_;
  double soc_;
};

}  // namespace power
}  // namespace monoquad
