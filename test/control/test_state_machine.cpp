#include <gtest/gtest.h>

#include "monoquad/control/state_machine.h"

using namespace monoquad::control;

namespace {

// Drives the machine at 400 Hz with fixed inputs for `seconds`.
struct Driver {
  FlightStateMachine sm;
  StateInputs in;
  explicit Driver(const StateMachineParams& p = {}) : sm(p) {}
  FlightState run(double seconds) {
    const int n = static_cast<int>(seconds / 0.0025 + 0.5);
    for (int i = 0; i < n; ++i) {
      in.t += 0.0025;
      sm.update(in);
    }
    return sm.state();
  }
  FlightState press(double seconds) {
    in.button_pressed = true;
    run(seconds);
    in.button_pressed = false;
    return run(0.01);
  }
};

}  // namespace

TEST(StateMachine, OnePressWithHealthyEstimateLaunchesThenHolds) {
  Driver d;
  d.in.estimate_healthy = true;
  EXPECT_EQ(d.run(1.0), FlightState::kDisarmed);
  EXPECT_EQ(ledPattern(FlightState::kDisarmed, true), LedPattern::kSolid);  // ready to launch
  // Pressing does nothing until the release (a hold must never launch).
  d.in.button_pressed = true;
  EXPECT_EQ(d.run(0.2), FlightState::kDisarmed);
  d.in.button_pressed = false;
  EXPECT_EQ(d.run(0.01), FlightState::kLaunch);
  EXPECT_TRUE(motorsOn(d.sm.state()));
  EXPECT_EQ(d.run(1.2), FlightState::kPositionHold);
  d.in.setpoint_fresh = true;
  EXPECT_EQ(d.run(0.01), FlightState::kTracking);
  d.in.setpoint_fresh = false;
  EXPECT_EQ(d.run(0.01), FlightState::kPositionHold);
}

TEST(StateMachine, PressWithoutHealthyEstimateOnlyArms) {
  Driver d;
  EXPECT_EQ(ledPattern(FlightState::kDisarmed, false), LedPattern::kSlowBlink);
  EXPECT_EQ(d.press(0.2), FlightState::kArmed);
  EXPECT_FALSE(motorsOn(FlightState::kArmed));
  EXPECT_EQ(d.press(0.2), FlightState::kArmed);  // still not healthy: ignored
  EXPECT_EQ(d.sm.ignoredPresses(), 1u);
  d.in.estimate_healthy = true;
  EXPECT_EQ(d.run(1.0), FlightState::kArmed);    // healthy alone does not launch
  EXPECT_EQ(d.press(0.2), FlightState::kLaunch);
}

TEST(StateMachine, ArmedTimesOut) {
  StateMachineParams p;
  p.arm_timeout = 5.0;
  Driver d(p);
  d.press(0.2);
  EXPECT_EQ(d.run(4.0), FlightState::kArmed);
  EXPECT_EQ(d.run(1.5), FlightState::kDisarmed);
}

TEST(StateMachine, HoldingTheButtonDisarmsFromAnyState) {
  Driver d;
  d.in.estimate_healthy = true;
  d.press(0.2);
  d.run(2.0);
  ASSERT_EQ(d.sm.state(), FlightState::kPositionHold);
  d.in.button_pressed = true;
  EXPECT_EQ(d.run(1.9), FlightState::kPositionHold);
  EXPECT_EQ(d.run(0.2), FlightState::kDisarmed);
  // The release after the hold is not a press.
  d.in.button_pressed = false;
  EXPECT_EQ(d.run(0.1), FlightState::kDisarmed);
  // Also from open-loop hover and from ARMED.
  d.press(0.2);
  d.run(1.5);
  d.in.estimate_healthy = false;
  EXPECT_EQ(d.run(0.1), FlightState::kOpenLoopHover);
  EXPECT_EQ(d.press(2.1), FlightState::kDisarmed);
  EXPECT_EQ(d.press(0.2), FlightState::kArmed);
  EXPECT_EQ(d.press(2.1), FlightState::kDisarmed);
}

TEST(StateMachine, EstimatorLossRecoveryAndLanding) {
  StateMachineParams p;
  p.open_loop_timeout = 3.0;
  Driver d(p);
  d.in.estimate_healthy = true;
  d.press(0.2);
  d.in.setpoint_fresh = true;
  EXPECT_EQ(d.run(1.5), FlightState::kTracking);
  // Loss: open-loop hover; back within the timeout: position hold (the mission resumes).
  d.in.estimate_healthy = false;
  EXPECT_EQ(d.run(0.01), FlightState::kOpenLoopHover);
  EXPECT_EQ(ledPattern(FlightState::kOpenLoopHover, false), LedPattern::kDoubleBlink);
  EXPECT_EQ(d.run(2.5), FlightState::kOpenLoopHover);
  d.in.estimate_healthy = true;
  EXPECT_EQ(d.run(0.0025), FlightState::kPositionHold);
  // Loss for longer than the timeout: landing, then touchdown disarms.
  d.in.estimate_healthy = false;
  d.run(0.01);
  EXPECT_EQ(d.run(3.1), FlightState::kLanding);
  EXPECT_EQ(d.run(5.0), FlightState::kLanding);
  d.in.touchdown = true;
  EXPECT_EQ(d.run(0.01), FlightState::kDisarmed);
}

TEST(StateMachine, LandingResumesOrGivesUp) {
  StateMachineParams p;
  p.open_loop_timeout = 1.0;
  p.landing_max_time = 4.0;
  Driver d(p);
  d.in.estimate_healthy = true;
  d.press(0.2);
  d.run(1.5);
  d.in.estimate_healthy = false;
  d.run(1.1);
  ASSERT_EQ(d.sm.state(), FlightState::kLanding);
  d.in.estimate_healthy = true;
  EXPECT_EQ(d.run(0.01), FlightState::kPositionHold);
  d.in.estimate_healthy = false;
  d.run(1.1);
  ASSERT_EQ(d.sm.state(), FlightState::kLanding);
  EXPECT_EQ(d.run(4.1), FlightState::kDisarmed);
}

TEST(StateMachine, LossDuringLaunchGoesOpenLoop) {
  Driver d;
  d.in.estimate_healthy = true;
  d.press(0.2);
  ASSERT_EQ(d.sm.state(), FlightState::kLaunch);
  d.in.estimate_healthy = false;
  EXPECT_EQ(d.run(0.01), FlightState::kOpenLoopHover);
  EXPECT_STREQ(stateName(d.sm.state()), "OPEN_LOOP_HOVER");
}
