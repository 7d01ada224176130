// The power tether of thesis chapter 7: a twin copper wire from a ground supply to the onboard
// converter. Wire sizing (thesis 7.3: table 7.1, (7.1) to (7.3)) and the tether's mechanical
// load on the vehicle (weight of the lifted length and its air drag).
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace monoquad {
namespace power {

// Standard wire gauge: cross-section [mm^2] of SWG 10 to 35 (thesis table 7.1, its first two
// columns; the other two follow from (7.1), (7.2)).
struct WireGauge {
  int swg = 0;
  double area_mm2 = 0.0;
};
const std::vector<WireGauge>& swgTable();
// Cross-section [m^2] of an SWG in the table, nothing for a gauge outside it.
std::optional<double> swgArea(int swg);

struct CopperParams {
  double density = 8960.0;        // [kg/m^3], thesis 7.3 (8.96 g/cm^3)
  double resistivity = 1.68e-8;   // [ohm m] at 20 C, thesis 7.3
};

// M_c = rho_c A_c l_c [kg]: conductor length l_c (both wires: twice the tether). thesis (7.1)
double copperMass(double area, double conductor_length, const CopperParams& copper = {});
// R_c = rho_Omega l_c / A_c [ohm]. thesis (7.2)
double wireResistance(double area, double conductor_length, const CopperParams& copper = {});
// P_o = V_i^2 / (4 R_c) [W]: the most a source V_i behind R_c delivers (into a matched load, at
// V_i / 2 and 50 % efficiency). thesis (7.3)
double maxTransferPower(double supply_voltage, double resistance);
// The most the tether delivers while the load end stays at or above v_min (a converter's
// under-voltage lockout): v_min (V_i - v_min) / R_c, or (7.3) when v_min <= V_i / 2.
double maxPowerAboveVoltage(double supply_voltage, double resistance, double v_min);
// Voltage at the load end when it draws `power` [W] through `resistance` from `supply_voltage`:
// the upper root of v (V_i - v) / R = P; nothing when power exceeds (7.3).
std::optional<double> loadEndVoltage(double supply_voltage, double resistance, double power);

// Mechanical tether: anchored on the ground at `anchor_E`, slack beyond what is lifted. The
// lifted part runs from the anchor to the vehicle (length = their distance, up to `length`); its
// weight hangs on the vehicle, and air drag on it, proportional to the lifted length, opposes the
// vehicle's velocity.
struct TetherMechanics {
  double length = 10.0;                 // [m]
  double mass_per_length = 0.0;         // [kg/m], conductors and insulation
  double drag_per_length = 0.0;         // [N s/m per m] linear air drag
  Eigen::Vector3d anchor_E = Eigen::Vector3d::Zero();
};
// Force [N] in world axes on the vehicle at p_E moving at v_E.
Eigen::Vector3d tetherForce(const TetherMechanics& tether, const Eigen::Vector3d& p_E,
                            const Eigen::Vector3d& v_E, double gravity);

}  // namespace power
}  // namespace monoquad
