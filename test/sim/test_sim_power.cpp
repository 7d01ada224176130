// The power model in the simulation (docs/power.md): the scenario's power block, thrust on the
// bus voltage, the converter events, the tether's weight on the free vehicle.
#include <glob.h>

#include <gtest/gtest.h>

#include "monoquad/power/overlay_params.h"
#include "monoquad/sim/scenario.h"
#include "monoquad/sim/simulation.h"
#include "sim_test_util.h"
#include "../support/source_tree.h"

namespace monoquad {
namespace sim {
namespace {

const char* kFree = R"(
duration: 1.0
motion: {type: hand_hold, origin: [0.0, 0.0, 1.0], held: false}
)";

power::PowerParams powerFor(const Scenario& s) {
  const auto file = common::YamlParamSource::fromFile(test_support::sourceFile("config/power.yaml"));
  const auto over = common::YamlParamSource::fromString(s.power_yaml.empty() ? "{}" : s.power_yaml);
  return power::PowerParams::fromParams(power::OverlayParamSource(over, file), testing::airframe().propulsion.nominal_voltage);
}

// Runs `seconds` at a constant command; returns the height.
double flyConstant(Simulation& sim, double delta, double seconds) {
  while (sim.time() < seconds - 1e-9) {
    sim.submitCommand(RotorArray{delta, delta, delta, delta}, true);
    sim.step();
  }
  return sim.dynamics().state().p_ES.z();
}

TEST(SimPower, ScenarioPowerBlockAndEvents) {
  const Scenario s = Scenario::fromYaml(std::string(kFree) + R"(
power:
  model: tether
  tether: {backup: false}
  converter_resets: [{time: 0.5, duration: 0.0}]
  supply_losses: [{start: 0.8, duration: 1.0}]
)", 1);
  ASSERT_EQ(s.converter_resets.size(), 1u);
  EXPECT_FALSE(s.supplyLost(0.79));
  EXPECT_TRUE(s.supplyLost(0.8));
  const power::PowerParams p = powerFor(s);
  EXPECT_EQ(p.source, power::Source::kTether);
  EXPECT_FALSE(p.tether.backup);
  EXPECT_TRUE(Scenario::fromYaml(kFree, 1).power_yaml.empty());
}

TEST(SimPower, ShippedPowerScenariosBuildTheirModel) {
  glob_t g;
  ASSERT_EQ(glob(test_support::sourceFile("config/sim_scenarios/*.yaml").c_str(), 0, nullptr, &g), 0);
  int powered = 0;
  for (std::size_t i = 0; i < g.gl_pathc; ++i) {
    const Scenario s = Scenario::load(g.gl_pathv[i], 1);
    if (s.power_yaml.empty()) continue;
    ++powered;
    SimulationParams p;
    p.dynamics = testing::dynamicsParams();
    p.power = powerFor(s);
    EXPECT_NO_THROW(Simulation(testing::airframe(), s, p, 1)) << g.gl_pathv[i];
  }
  globfree(&g);
  EXPECT_EQ(powered, 4);  // tether_hover, tether_square, tether_supply_loss, battery_hover
}

TEST(SimPower, ThrustFollowsTheBusVoltage) {
  const common::Airframe af = testing::airframe();
  const double hover = hoverDelta(af);
  SimulationParams ideal;
  ideal.dynamics = testing::dynamicsParams();
  SimulationParams battery = ideal;
  const Scenario s = Scenario::fromYaml(std::string(kFree) + "power: {model: battery}\n", 1);
  battery.power = powerFor(s);
  Simulation a(af, Scenario::fromYaml(kFree, 1), ideal, 1), b(af, s, battery, 1);
  flyConstant(a, hover, 0.3);
  flyConstant(b, hover, 0.3);
  double Ta = 0.0, Tb = 0.0;
  for (double t : a.dynamics().thrusts()) Ta += t;
  for (double t : b.dynamics().thrusts()) Tb += t;
  ASSERT_NE(b.powerState(), nullptr);
  const double scale = b.powerState()->bus_voltage / af.propulsion.nominal_voltage;
  EXPECT_GT(scale, 1.05);  // a full pack is above the fit's 11.1 V
  const double c_o = af.propulsion.c_o;
  EXPECT_NEAR(Tb / Ta, std::pow((hover * scale - c_o) / (hover - c_o), 2), 0.01);
  EXPECT_EQ(a.powerState(), nullptr);  // no power block: the ideal bus, no model
}

TEST(SimPower, TetherWeightTakeOffTripAndResetOnTheBackup) {
  const common::Airframe af = testing::airframe();
  SimulationParams p;
  p.dynamics = testing::dynamicsParams();
  const Scenario ideal_s = Scenario::fromYaml(kFree, 1);
  const Scenario tether_s = Scenario::fromYaml(std::string(kFree) + R"(
power:
  model: tether
  tether: {backup: false}
  converter_resets: [{time: 0.5, duration: 0.0}]
)", 1);
  SimulationParams pt = p;
  pt.power = powerFor(tether_s);
  Simulation a(af, ideal_s, p, 1), b(af, tether_s, pt, 1);
  // Rotors off: free fall, plus the tether's weight 1 m of it (7.1 g/m copper + 4 g/m insulation).
  const double za = flyConstant(a, 0.0, 0.1), zb = flyConstant(b, 0.0, 0.1);
  const double lambda = pt.power->tether.mechanics().mass_per_length;
  EXPECT_NEAR(za - zb, 0.5 * lambda * 1.0 * common::kGravity / af.mass * 0.1 * 0.1, 2e-4);
  // A throttle step from rest to hover without the backup battery: the spin-up trips the
  // converter at once and the bus is dead for the reset.
  Simulation c(af, tether_s, pt, 1);
  flyConstant(c, hoverDelta(af), 0.05);
  EXPECT_GE(c.powerState()->converter_trips, 1u);
  EXPECT_EQ(c.powerState()->converter, power::ConverterState::kReset);
  EXPECT_DOUBLE_EQ(c.powerState()->bus_voltage, 0.0);
  // With it: no trip at the step; the scheduled reset at 0.5 s is carried by the battery.
  const Scenario backup_s = Scenario::fromYaml(std::string(kFree) + R"(
power:
  model: tether
  converter_resets: [{time: 0.5, duration: 0.0}]
)", 1);
  SimulationParams pb = p;
  pb.power = powerFor(backup_s);
  Simulation d(af, backup_s, pb, 1);
  flyConstant(d, hoverDelta(af), 0.49);
  EXPECT_EQ(d.powerState()->converter_trips, 0u);
  flyConstant(d, hoverDelta(af), 0.6);
  EXPECT_EQ(d.powerState()->converter, power::ConverterState::kReset);
  EXPECT_GT(d.powerState()->bus_voltage, 10.5);
  double T = 0.0;
  for (double t : d.dynamics().thrusts()) T += t;
  EXPECT_GT(T, 0.9 * af.weight(common::kGravity));
}

}  // namespace
}  // namespace sim
}  // namespace monoquad
