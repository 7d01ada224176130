#include <gtest/gtest.h>

#include "monoquad/common/params.h"
#include "monoquad/control/arming.h"
#include "monoquad/control/state_machine.h"

using namespace monoquad;
using namespace monoquad::control;

namespace {

ArmServiceParams enabledService() {
  ArmServiceParams p;
  p.enabled = true;
  p.confirmation = "clear of the rotors";
  p.min_interval = 5.0;
  return p;
}

}  // namespace

TEST(PublisherAllowList, OnlyTheNamedNodes) {
  const PublisherAllowList list(PublisherAllowList::split("  /mission /uav1/active_planner "));
  ASSERT_EQ(list.names().size(), 2u);
  EXPECT_TRUE(list.allows("/mission"));
  EXPECT_TRUE(list.allows("/uav1/active_planner"));
  EXPECT_FALSE(list.allows("/active_planner"));  // another namespace is another node
  EXPECT_FALSE(list.allows("/mission_2"));
  EXPECT_FALSE(list.allows(""));
  EXPECT_FALSE(PublisherAllowList().allows("/mission"));  // empty: nobody
  EXPECT_TRUE(PublisherAllowList({"*"}).allows("/anyone"));
}

TEST(ArmGate, DisabledRefusesEverything) {
  ArmGate gate(ArmServiceParams{});
  EXPECT_EQ(gate.request(0.0, "", FlightState::kDisarmed), ArmDecision::kDisabled);
  EXPECT_EQ(gate.request(100.0, "", FlightState::kDisarmed), ArmDecision::kDisabled);
}

TEST(ArmGate, NeedsTheConfirmation) {
  ArmGate gate(enabledService());
  EXPECT_EQ(gate.request(0.0, "clear of the rotor", FlightState::kDisarmed), ArmDecision::kWrongConfirmation);
  EXPECT_EQ(gate.request(10.0, "", FlightState::kDisarmed), ArmDecision::kWrongConfirmation);
  EXPECT_EQ(gate.request(20.0, "Clear of the rotors", FlightState::kDisarmed), ArmDecision::kWrongConfirmation);
  EXPECT_EQ(gate.request(30.0, "clear of the rotors", FlightState::kDisarmed), ArmDecision::kAccepted);
}

TEST(ArmGate, OnlyFromDisarmedOrArmed) {
  ArmGate gate(enabledService());
  EXPECT_EQ(gate.request(0.0, "clear of the rotors", FlightState::kArmed), ArmDecision::kAccepted);
  double t = 10.0;
  for (FlightState s : {FlightState::kLaunch, FlightState::kPositionHold, FlightState::kTracking,
                        FlightState::kOpenLoopHover, FlightState::kLanding}) {
    EXPECT_EQ(gate.request(t, "clear of the rotors", s), ArmDecision::kNotDisarmed) << stateName(s);
    t += 10.0;
  }
}

TEST(ArmGate, OneRequestPerInterval) {
  ArmGate gate(enabledService());
  EXPECT_EQ(gate.request(100.0, "wrong", FlightState::kDisarmed), ArmDecision::kWrongConfirmation);
  // A refused guess opens the window too: the right phrase right after it waits.
  EXPECT_EQ(gate.request(101.0, "clear of the rotors", FlightState::kDisarmed), ArmDecision::kRateLimited);
  EXPECT_EQ(gate.request(104.99, "clear of the rotors", FlightState::kDisarmed), ArmDecision::kRateLimited);
  EXPECT_EQ(gate.request(105.0, "clear of the rotors", FlightState::kDisarmed), ArmDecision::kAccepted);
  EXPECT_EQ(gate.request(105.1, "clear of the rotors", FlightState::kDisarmed), ArmDecision::kRateLimited);
}

TEST(ArmGate, AFloodDoesNotExtendTheWindow) {
  ArmGate gate(enabledService());
  EXPECT_EQ(gate.request(0.0, "guess", FlightState::kDisarmed), ArmDecision::kWrongConfirmation);
  // 1000 requests per second for 5 s: every one refused, none considered.
  int limited = 0;
  for (int i = 1; i < 5000; ++i) limited += gate.request(i * 1e-3, "guess", FlightState::kDisarmed) == ArmDecision::kRateLimited;
  EXPECT_EQ(limited, 4999);
  EXPECT_EQ(gate.request(5.0, "clear of the rotors", FlightState::kDisarmed), ArmDecision::kAccepted);
}

TEST(ArmGate, ClockSteppingBackRestartsTheWindow) {
  ArmGate gate(enabledService());
  EXPECT_EQ(gate.request(1000.0, "guess", FlightState::kDisarmed), ArmDecision::kWrongConfirmation);
  // Not locked out until the clock is back at 1005 s: the window restarts at the new time.
  EXPECT_EQ(gate.request(10.0, "clear of the rotors", FlightState::kDisarmed), ArmDecision::kAccepted);
  EXPECT_EQ(gate.request(12.0, "clear of the rotors", FlightState::kDisarmed), ArmDecision::kRateLimited);
}

TEST(ArmingParams, EnabledServiceNeedsAConfirmation) {
  auto load = [](const std::string& yaml) {
    const auto source = common::YamlParamSource::fromString(yaml);
    common::ParamReader reader(source);
    return loadArmingParams(reader);
  };
  const ArmingParams defaults = load("{}");
  EXPECT_FALSE(defaults.service.enabled);
  EXPECT_EQ(defaults.setpoint_publishers, "mission active_planner");
  EXPECT_THROW(load("arm_service: {enabled: true}"), common::ParamError);
  EXPECT_THROW(load("arm_service: {enabled: true, confirmation: 'ok'}"), common::ParamError);
  EXPECT_THROW(load("arm_service: {enabled: true, confirmation: 'clear', min_interval: 0.1}"), common::ParamError);
  const ArmingParams p = load("arm_service: {enabled: true, confirmation: 'clear', min_interval: 2.0}\n"
                              "inputs: {button_publishers: 'gpio_button'}");
  EXPECT_TRUE(p.service.enabled);
  EXPECT_EQ(p.service.min_interval, 2.0);
  EXPECT_EQ(p.button_publishers, "gpio_button");
}

// The service's accepted request acts as one short press: it arms (estimate not healthy) and
// launches (healthy), and does nothing in flight.
TEST(StateMachine, ArmRequestIsAShortPress) {
  FlightStateMachine sm;
  StateInputs in;
  in.t = 1.0;
  in.arm_request = true;
  EXPECT_TRUE(sm.update(in));
  EXPECT_EQ(sm.state(), FlightState::kArmed);
  in.arm_request = false;
  in.t += 0.0025;
  EXPECT_FALSE(sm.update(in));
  in.estimate_healthy = true;
  in.arm_request = true;
  in.t += 0.0025;
  EXPECT_TRUE(sm.update(in));
  EXPECT_EQ(sm.state(), FlightState::kLaunch);
  in.t += 0.0025;
  EXPECT_FALSE(sm.update(in));  // in flight a request changes nothing
  EXPECT_EQ(sm.state(), FlightState::kLaunch);
  // No launch while power asks to land.
  FlightStateMachine low;
  in.power_land = true;
  EXPECT_FALSE(low.update(in));
  EXPECT_EQ(low.state(), FlightState::kDisarmed);
  EXPECT_EQ(low.ignoredPresses(), 1u);
}
