// The controller on a real bus (docs/power.md): voltage compensation over a battery's
// discharge, low-battery and tether supply-loss landings, converter reset bridged by the backup
// battery, take-off spike and the converter's over-current, bad power readings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>

#include "closed_loop.h"
#include "monoquad/power/overlay_params.h"

using namespace monoquad;
using namespace monoquad::control;
using namespace monoquad::control::test;

namespace {

power::PowerParams powerParams(const std::string& overrides) {
  const auto file = common::YamlParamSource::fromFile(sourceFile("config/power.yaml"));
  const auto over = common::YamlParamSource::fromString(overrides);
  return power::PowerParams::fromParams(power::OverlayParamSource(over, file), testAirframe().propulsion.nominal_voltage);
}

PlantConfig poweredPlant(const std::string& overrides) {
  PlantConfig c;
  c.odom_delay = 0.025;
  c.power = powerParams(overrides);
  return c;
}

ControllerParams withCompensation(bool on) {
  ControllerParams p = defaultParams();
  p.power.voltage_compensation = on;
  return p;
}

struct DischargeRun {
  double max_height_error = 0.0;  // [m] from after the launch to the low-battery landing
  double flight_time = 0.0;       // [s] until LANDING
  double v_start = 0.0, v_end = 0.0;
};

// A 3S pack scaled down to 150 mAh so that full to the low-battery threshold takes a minute
// (the OCV curve, internal resistance and so the voltage's course are those of a full-size
// pack; only time is compressed, 8.7x faster than the 1300 mAh pack).
DischargeRun dischargeHover(bool compensation) {
  ClosedLoop loop(withCompensation(compensation), poweredPlant("power: {model: battery, battery: {capacity_mah: 150}}"));
  handLaunch(loop);
  loop.run(3.0);  // settle after the launch
  DischargeRun r;
  r.v_start = loop.power()->bus_voltage;
  const double z_sp = loop.controller().status().setpoint_E.z();
  const double t0 = loop.time();
  loop.run(200.0, [&] {
    if (loop.controller().state() != FlightState::kPositionHold) return;
    r.max_height_error = std::max(r.max_height_error, std::abs(loop.state().p.z() - z_sp));
    r.flight_time = loop.time() - t0;
    r.v_end = loop.power()->bus_voltage;
  });
  return r;
}

}  // namespace

TEST(PowerControl, HoverHeightHeldOverTheBatteryDischarge) {
  const DischargeRun on = dischargeHover(true);
  const DischargeRun off = dischargeHover(false);
  std::printf("[ figure ] battery hover, full to low-battery landing (%.2f -> %.2f V, %.0f s): max height error "
              "%.4f m compensated, %.4f m uncompensated (%.0f s)\n",
              on.v_start, on.v_end, on.flight_time, on.max_height_error, off.max_height_error, off.flight_time);
  EXPECT_GT(on.v_start - on.v_end, 1.0);  // the pack did sag
  EXPECT_LT(on.max_height_error, 0.03);
  EXPECT_GT(off.max_height_error, 1.5 * on.max_height_error);
}

TEST(PowerControl, LowBatteryLands) {
  ClosedLoop loop(defaultParams(), poweredPlant("power: {model: battery, battery: {capacity_mah: 150}}"));
  handLaunch(loop);
  bool landing = false;
  loop.run(200.0, [&] { landing = landing || loop.controller().state() == FlightState::kLanding; });
  EXPECT_TRUE(landing);
  ASSERT_TRUE(loop.controller().power().landReason());
  EXPECT_EQ(*loop.controller().power().landReason(), "low battery");
  EXPECT_EQ(loop.controller().state(), FlightState::kDisarmed);  // landed and disarmed
  EXPECT_LE(loop.state().p.z(), -1.0 + 0.01);
}

TEST(PowerControl, ConverterResetBridgedByTheBackupBattery) {
  ClosedLoop loop(defaultParams(), poweredPlant("power: {model: tether}"));
  handLaunch(loop);
  loop.run(5.0);
  const double z_sp = loop.controller().status().setpoint_E.z();
  loop.powerSystem()->tripConverter();
  double max_error = 0.0;
  bool reset_seen = false;
  loop.run(3.0, [&] {
    reset_seen = reset_seen || loop.power()->converter == power::ConverterState::kReset;
    max_error = std::max(max_error, std::abs(loop.state().p.z() - z_sp));
  });
  std::printf("[ figure ] tethered hover, converter reset (0.2 s): max height error %.4f m\n", max_error);
  EXPECT_TRUE(reset_seen);
  EXPECT_EQ(loop.power()->converter, power::ConverterState::kOn);
  EXPECT_LT(max_error, 0.05);
  EXPECT_EQ(loop.controller().state(), FlightState::kPositionHold);
}

TEST(PowerControl, SupplyLossHoldsThenLandsOnTheBackupBattery) {
  ClosedLoop loop(defaultParams(), poweredPlant("power: {model: tether}"));
  handLaunch(loop);
  loop.run(5.0);
  loop.powerSystem()->setSupplyPresent(false);
  const double t_loss = loop.time();
  double landing_at = -1.0, disarmed_at = -1.0, min_voltage = 1e9;
  loop.run(60.0, [&] {
    min_voltage = std::min(min_voltage, loop.power()->bus_voltage);
    if (landing_at < 0.0 && loop.controller().state() == FlightState::kLanding) landing_at = loop.time() - t_loss;
    if (disarmed_at < 0.0 && loop.controller().state() == FlightState::kDisarmed) disarmed_at = loop.time() - t_loss;
  });
  std::printf("[ figure ] tether supply lost: LANDING after %.1f s, disarmed on the ground after %.1f s, bus >= %.2f V\n",
              landing_at, disarmed_at, min_voltage);
  EXPECT_NEAR(landing_at, defaultParams().power.supply_loss_hold, 0.1);
  ASSERT_GT(disarmed_at, 0.0);
  EXPECT_LT(disarmed_at, 60.0);  // thesis 7.4: within the backup battery's minute
  EXPECT_LE(loop.state().p.z(), -1.0 + 0.01);
  EXPECT_GT(min_voltage, 10.0);  // the backup battery never ran flat
}

TEST(PowerControl, TakeOffSpikeTripsTheConverterOnlyWithoutTheBackup) {
  // A throttle step at launch (no spin-up ramp), the thesis' manual take-off of figure 7.4.
  // MONOQUAD_POWER_TRACE=file.csv writes the bus over the take-off (docs/power.md's figures).
  ControllerParams p = defaultParams();
  p.spin_up_time = 0.0;
  const char* trace_path = std::getenv("MONOQUAD_POWER_TRACE");
  std::ofstream trace;
  if (trace_path) {
    trace.open(trace_path);
    trace << "backup,t,bus_voltage,load_current,load_power,converter_current,battery_current,converter_on\n";
  }
  for (bool backup : {false, true}) {
    ClosedLoop loop(p, poweredPlant(backup ? "power: {model: tether}" : "power: {model: tether, tether: {backup: false}}"));
    double peak_converter = 0.0, peak_load = 0.0;
    loop.setHand(true);
    loop.run(0.5);
    loop.setButton(true);
    loop.run(0.2);
    loop.setButton(false);
    const double t_press = loop.time();
    loop.run(0.6, [&] {
      const power::PowerState& st = *loop.power();
      peak_converter = std::max(peak_converter, st.converter_current);
      peak_load = std::max(peak_load, st.load_power);
      if (trace_path) {
        trace << backup << "," << loop.time() - t_press << "," << st.bus_voltage << "," << st.load_current << ","
              << st.load_power << "," << st.converter_current << "," << st.battery_current << ","
              << (st.converter == power::ConverterState::kOn) << "\n";
      }
    });
    std::printf("[ figure ] throttle-step take-off %s backup battery: peak load %.0f W, peak converter current %.1f A, "
                "%lu converter trips\n",
                backup ? "with" : "without", peak_load, peak_converter,
                static_cast<unsigned long>(loop.power()->converter_trips));
    if (backup) {
      EXPECT_EQ(loop.power()->converter_trips, 0u);
      EXPECT_LT(peak_converter, 45.0);
    } else {
      EXPECT_GE(loop.power()->converter_trips, 1u);
    }
  }
}

TEST(PowerControl, SpinUpRampTakesOffWithoutTheBackup) {
  // The controller's own launch (state_machine/spin_up_time 0.3 s): the tether alone carries it.
  ClosedLoop loop(defaultParams(), poweredPlant("power: {model: tether, tether: {backup: false}}"));
  double peak_converter = 0.0;
  loop.setHand(true);
  loop.run(0.5);
  loop.setButton(true);
  loop.run(0.2);
  loop.setButton(false);
  loop.run(0.6, [&] { peak_converter = std::max(peak_converter, loop.power()->converter_current); });
  std::printf("[ figure ] 0.3 s spin-up ramp without backup battery: peak converter current %.1f A, %lu trips\n",
              peak_converter, static_cast<unsigned long>(loop.power()->converter_trips));
  EXPECT_EQ(loop.power()->converter_trips, 0u);
  loop.setHand(false);
  loop.run(3.0);
  EXPECT_EQ(loop.controller().state(), FlightState::kPositionHold);
  EXPECT_EQ(loop.power()->converter_trips, 0u);
}

TEST(PowerControl, BadReadingsRejectedAndCounted) {
  FlightController ctrl(defaultParams(), testAirframe());
  PowerInput in;
  in.t = 1.0;
  in.voltage = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(ctrl.setPower(in));
  EXPECT_EQ(ctrl.newRejectKind(), "power_not_finite");
  in.voltage = -3.0;
  EXPECT_FALSE(ctrl.setPower(in));
  EXPECT_EQ(ctrl.newRejectKind(), "power_voltage_not_positive");
  EXPECT_FALSE(ctrl.setPower(in));
  EXPECT_EQ(ctrl.newRejectKind(), "");  // counted, logged once
  EXPECT_EQ(ctrl.rejects().total(), 3u);
  EXPECT_FALSE(ctrl.power().voltage());  // nothing accepted: no compensation
  EXPECT_DOUBLE_EQ(ctrl.power().commandScale(1.0), 1.0);
  in.voltage = 10.0;
  EXPECT_TRUE(ctrl.setPower(in));
  EXPECT_NEAR(ctrl.power().commandScale(1.0), 11.1 / 10.0, 1e-6);
  EXPECT_DOUBLE_EQ(ctrl.power().commandScale(1.0 + 1.0), 1.0);  // stale: no compensation
  in.t = 3.0;
  in.voltage = static_cast<float>(testAirframe().propulsion.nominal_voltage);  // the ideal bus, as sent
  for (int i = 0; i < 10; ++i, in.t += 0.02) ASSERT_TRUE(ctrl.setPower(in));
  EXPECT_EQ(ctrl.power().commandScale(in.t), 1.0);  // exactly: nothing changes on the ideal bus
}
