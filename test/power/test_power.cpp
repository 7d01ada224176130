// Power models: thesis table 7.1 and (7.1)-(7.3), the battery, the tether's bus with the
// converter's over-current reset and the backup battery (7.4), validation.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "monoquad/common/params.h"
#include "monoquad/power/adc_reading.h"
#include "monoquad/power/lipo.h"
#include "monoquad/power/overlay_params.h"
#include "monoquad/power/power_system.h"
#include "monoquad/power/tether.h"
#include "../support/source_tree.h"

namespace monoquad {
namespace power {
namespace {

constexpr double kHoverPower = 98.0;  // [W] config/power.yaml's load at hover

PowerParams fromYaml(const std::string& overrides) {
  const auto file = common::YamlParamSource::fromFile(test_support::sourceFile("config/power.yaml"));
  const auto over = common::YamlParamSource::fromString(overrides);
  const OverlayParamSource both(over, file);
  return PowerParams::fromParams(both, 11.1);
}

TEST(Tether, Table71FromEquations) {
  // Table 7.1's last two columns for 20 m of wire. Its resistances are 2.6 % above (7.2) with the
  // text's 1.68e-8 ohm m (they fit 1.724e-8, annealed copper): docs/power.md.
  const CopperParams annealed{8920.0, 1.724e-8};
  EXPECT_NEAR(wireResistance(*swgArea(22), 20.0, annealed), 0.868, 0.005);
  EXPECT_NEAR(wireResistance(*swgArea(10), 20.0, annealed), 0.0416, 0.0005);
  EXPECT_NEAR(copperMass(*swgArea(22), 20.0, annealed) * 1000.0, 70.8, 0.2);
  EXPECT_NEAR(copperMass(*swgArea(22), 20.0) * 1000.0, 71.1, 0.1);  // 8.96 g/cm^3
  EXPECT_NEAR(wireResistance(*swgArea(22), 20.0), 0.8463, 1e-3);
  EXPECT_FALSE(swgArea(9));
  EXPECT_FALSE(swgArea(36));
}

TEST(Tether, MaximumPowerTransfer) {
  const double R = wireResistance(*swgArea(22), 20.0);
  EXPECT_NEAR(maxTransferPower(48.0, R), 48.0 * 48.0 / (4.0 * R), 1e-9);
  EXPECT_NEAR(maxTransferPower(48.0, R), 680.6, 0.5);
  // 23 SWG: 500.5 W with 1.68e-8, 487 W with the table's 1.182 ohm.
  EXPECT_GT(maxTransferPower(48.0, wireResistance(*swgArea(23), 20.0)), 500.0);
  EXPECT_LT(maxTransferPower(48.0, 1.182), 500.0);
  // Above a 36 V lockout the wire delivers 36 x 12 / R, less than (7.3).
  EXPECT_NEAR(maxPowerAboveVoltage(48.0, R, 36.0), 36.0 * 12.0 / R, 1e-9);
  const auto v = loadEndVoltage(48.0, R, 300.0);
  ASSERT_TRUE(v);
  EXPECT_NEAR(*v * (48.0 - *v) / R, 300.0, 1e-9);
  EXPECT_FALSE(loadEndVoltage(48.0, R, 700.0));
}

TEST(Tether, ForceIsTheLiftedWeightAndDrag) {
  TetherMechanics m;
  m.mass_per_length = 0.01;
  m.drag_per_length = 0.02;
  const Eigen::Vector3d f = tetherForce(m, Eigen::Vector3d(0, 0, 2.0), Eigen::Vector3d(1.0, 0, 0), 9.81);
  EXPECT_NEAR(f.z(), -0.01 * 2.0 * 9.81, 1e-12);
  EXPECT_NEAR(f.x(), -0.02 * 2.0, 1e-12);
  // No more than the tether's length is ever lifted.
  EXPECT_NEAR(tetherForce(m, Eigen::Vector3d(0, 0, 50.0), Eigen::Vector3d::Zero(), 9.81).z(), -0.01 * 10.0 * 9.81, 1e-12);
}

TEST(Lipo, OcvAndCoulombCounting) {
  LipoParams p;
  p.capacity = 1.0;
  LipoBattery b(p);
  EXPECT_NEAR(b.ocv(), 12.6, 1e-12);
  b.step(1.0, 1800.0);  // 0.5 Ah out of 1 Ah
  EXPECT_NEAR(b.soc(), 0.5, 1e-12);
  EXPECT_NEAR(b.ocv(), 3 * 3.83, 1e-12);
  EXPECT_NEAR(b.socForOcv(3 * 3.83), 0.5, 1e-12);
  EXPECT_NEAR(b.terminalVoltage(10.0), 3 * 3.83 - 10.0 * p.internal_resistance, 1e-12);
  b.step(-10.0, 3600.0);  // charging stops at full
  EXPECT_DOUBLE_EQ(b.soc(), 1.0);
}

TEST(Lipo, BadTablesAreRefusedNamingTheParameter) {
  const auto src = common::YamlParamSource::fromString("b: {soc_points: [0, 0.5, 0.4], cell_ocv: [3.3, 3.8, 4.2]}");
  common::ParamReader r(src, "b");
  try {
    LipoParams::fromParams(r);
    FAIL();
  } catch (const common::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("b/soc_points"), std::string::npos) << e.what();
  }
}

TEST(PowerSystem, BatteryBusSagsWithLoadAndCharge) {
  PowerParams p = fromYaml("power: {model: battery}");
  PowerSystem s(p, kHoverPower);
  const double R = p.battery.internal_resistance;
  // Constant-power load on E behind R: V = (E + sqrt(E^2 - 4 R P)) / 2.
  EXPECT_NEAR(s.busVoltage(100.0), 0.5 * (12.6 + std::sqrt(12.6 * 12.6 - 4 * R * 100.0)), 1e-9);
  const double v0 = s.step(100.0, 1.0).bus_voltage;
  double drawn = s.state().battery_current / 3600.0;  // [Ah]
  for (int i = 0; i < 300; ++i) drawn += s.step(100.0, 1.0).battery_current / 3600.0;  // 5 min at 100 W
  EXPECT_LT(s.state().bus_voltage, v0 - 0.5);
  EXPECT_NEAR(s.state().charge, 1.3 - drawn, 1e-9);
  // Past its maximum power the pack browns out at half its voltage.
  const double E = LipoBattery(p.battery).ocvAt(s.state().soc);
  EXPECT_NEAR(s.busVoltage(1e5), 0.5 * E, 1e-9);
}

TEST(PowerSystem, TetherWithoutBackupTripsOnTheTakeOffSpike) {
  PowerParams p = fromYaml("power: {model: tether, tether: {backup: false}}");
  PowerSystem s(p, kHoverPower);
  const PowerState& hover = s.step(kHoverPower, 1e-3);
  EXPECT_EQ(hover.converter, ConverterState::kOn);
  EXPECT_NEAR(hover.bus_voltage, 11.65 - 0.0475 * hover.converter_current, 1e-6);
  EXPECT_GT(hover.converter_input_voltage, 40.0);
  const PowerState& spike = s.step(1000.0, 1e-3);  // thesis figure 7.4: 90 A, 1 kW
  EXPECT_EQ(spike.converter, ConverterState::kReset);
  EXPECT_EQ(spike.converter_trips, 1u);
  EXPECT_DOUBLE_EQ(spike.bus_voltage, 0.0);  // nothing else feeds the bus
  for (int i = 0; i < 199; ++i) s.step(kHoverPower, 1e-3);
  EXPECT_EQ(s.state().converter, ConverterState::kReset);
  s.step(kHoverPower, 1e-3);  // reset_time 0.2 s later it restarts
  EXPECT_EQ(s.state().converter, ConverterState::kOn);
}

TEST(PowerSystem, BackupBatteryTakesMostOfTheSpike) {
  PowerParams p = fromYaml("power: {model: tether}");
  PowerSystem s(p, kHoverPower);
  const PowerState& hover = s.step(kHoverPower, 1e-3);
  EXPECT_GT(hover.converter_current, 2.0);  // both carry the hover
  EXPECT_GT(hover.battery_current, 0.0);
  const PowerState& spike = s.step(1000.0, 1e-3);
  EXPECT_EQ(spike.converter, ConverterState::kOn);
  // Thesis figure 7.7: 35 A with the backup battery (31 A from 60 % charge, 37 A from 30 %).
  EXPECT_GT(spike.converter_current, 25.0);
  EXPECT_LT(spike.converter_current, 40.0);
  EXPECT_GT(spike.battery_current, 50.0);
}

TEST(PowerSystem, ResetAndSupplyLossAreBridgedByTheBackup) {
  PowerParams p = fromYaml("power: {model: tether}");
  PowerSystem s(p, kHoverPower);
  const double v_on = s.step(kHoverPower, 1e-3).bus_voltage;
  s.tripConverter();
  const PowerState& reset = s.step(kHoverPower, 1e-3);
  EXPECT_EQ(reset.converter, ConverterState::kReset);
  EXPECT_NEAR(reset.bus_voltage, v_on, 0.5);  // the battery holds the bus
  EXPECT_NEAR(reset.battery_current * reset.bus_voltage, kHoverPower, 1e-6);
  s.setSupplyPresent(false);
  double t = 0.0;
  while (s.state().bus_voltage > 3 * 3.5 && t < 600.0) {  // to 3.5 V per cell
    s.step(kHoverPower, 0.01);
    t += 0.01;
  }
  EXPECT_EQ(s.state().converter, ConverterState::kSupplyLost);
  // Thesis 7.4: 1 minute on the backup battery, from the unloaded converter's 60 % (from the
  // 30 % a long hover leaves it at, half of that: docs/power.md).
  EXPECT_GT(t, 60.0);
  EXPECT_LT(t, 120.0);
}

TEST(PowerSystem, ImpossibleTethersAreRefusedNamingTheParameter) {
  auto message = [](const std::string& overrides) {
    try {
      PowerSystem s(fromYaml(overrides), kHoverPower);
    } catch (const PowerConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // 35 SWG over 10 m: 9.3 ohm cannot carry 100 W above the 36 V lockout.
  EXPECT_NE(message("power: {model: tether, tether: {gauge_swg: 35}}").find("'power/tether/gauge_swg'"), std::string::npos);
  EXPECT_NE(message("power: {model: tether, tether: {gauge_swg: 40}}").find("not in thesis table 7.1"), std::string::npos);
  EXPECT_NE(message("power: {model: tether, tether: {supply_voltage: 30}}").find("'power/tether/supply_voltage'"), std::string::npos);
  EXPECT_NE(message("power: {model: tether, tether: {gauge_swg: 28, length: 40}}").find("gauge_swg"), std::string::npos);
  EXPECT_NE(message("power: {model: tether, tether: {converter: {trip_current: 5}}}").find("trip_current"), std::string::npos);
  EXPECT_NE(message("power: {model: battery, battery: {internal_resistance: 1.0}}").find("internal_resistance"), std::string::npos);
  EXPECT_EQ(message("power: {model: tether}"), "");
}

TEST(Load, CubicInSpeedPlusSpinUp) {
  RotorLoadParams l;
  const RotorArray half{0.5, 0.5, 0.5, 0.5}, still{};
  EXPECT_NEAR(loadPower(l, half, still), l.avionics_power + 4 * l.full_power / 8.0, 1e-9);
  const RotorArray rate{10.0, 10.0, 10.0, 10.0}, braking{-10.0, -10.0, -10.0, -10.0};
  const double spin_up = loadPower(l, half, rate) - loadPower(l, half, still);
  EXPECT_NEAR(spin_up, 4 * l.rotor_inertia * l.full_speed * l.full_speed * 0.5 * 10.0 / l.motor_efficiency, 1e-9);
  EXPECT_NEAR(loadPower(l, half, braking), loadPower(l, half, still), 1e-12);
}

}  // namespace
}  // namespace power
}  // namespace monoquad

namespace monoquad {
namespace power {
namespace {

TEST(Adc, ScaledReadingAndBadFiles) {
  const std::string path = ::testing::TempDir() + "/monoquad_adc_raw";
  {
    std::ofstream f(path);
    f << "2730\n";
  }
  AdcChannel c{path, 0.0045, 30.0};
  const auto v = readAdc(c);
  ASSERT_TRUE(v);
  EXPECT_NEAR(*v, (2730 - 30) * 0.0045, 1e-12);
  {
    std::ofstream f(path);
    f << "nan\n";
  }
  EXPECT_FALSE(readAdc(c));
  {
    std::ofstream f(path);
    f << "garbage\n";
  }
  EXPECT_FALSE(readAdc(c));
  c.path = path + "_missing";
  EXPECT_FALSE(readAdc(c));
}

}  // namespace
}  // namespace power
}  // namespace monoquad
