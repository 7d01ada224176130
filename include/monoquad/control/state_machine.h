// Flight state machine with the hand launch (thesis figures 5.11 autopilot column and 5.24).
//
// Button semantics (one push-button on the body, thesis 5.4): a short press is acted on when
// the button is released before `button_hold_time`; holding it that long disarms at once (and
// the release that follows is not a press).
//   DISARMED --short press, estimate healthy--> LAUNCH   (one press arms and launches)
//   DISARMED --short press, estimate not healthy--> ARMED (motors still off)
//   ARMED --short press, estimate healthy--> LAUNCH;  ARMED --arm_timeout--> DISARMED
//   LAUNCH --launch_time--> POSITION_HOLD <--setpoints fresh / stale--> TRACKING
//   LAUNCH, POSITION_HOLD, TRACKING --estimate lost--> OPEN_LOOP_HOVER
//   OPEN_LOOP_HOVER --estimate healthy--> POSITION_HOLD;  --open_loop_timeout--> LANDING
//   LANDING --touchdown or landing_max_time--> DISARMED; --estimate healthy--> POSITION_HOLD
//   LAUNCH, POSITION_HOLD, TRACKING, OPEN_LOOP_HOVER --power asks to land (low battery, tether
//     supply lost past its hold)--> LANDING, which then does not resume; no launch while it asks
//   any state --button held--> DISARMED
//   an accepted arm service request (control/arming.h) is a short press
//   any state --IMU failsafe (disarm())--> DISARMED
#pragma once

#include <cstdint>

namespace monoquad {
namespace control {

// Values equal monoquad/ControllerStatus STATE_* and LED_*.
enum class FlightState : std::uint8_t {
  kDisarmed = 0,
  kArmed = 1,
  kLaunch = 2,
  kPositionHold = 3,
  kTracking = 4,
  kOpenLoopHover = 5,
  kLanding = 6,
};
enum class LedPattern : std::uint8_t { kOff = 0, kSolid = 1, kSlowBlink = 2, kFastBlink = 3, kDoubleBlink = 4 };

const char* stateName(FlightState s);
// DISARMED and ARMED show the estimate's health to the user wiggling the vehicle (slow blink:
// not yet, solid: ready to launch); ARMED unhealthy blinks fast; flight states: LAUNCH fast
// blink, HOLD/TRACKING solid, OPEN_LOOP_HOVER double blink, LANDING fast blink.
LedPattern ledPattern(FlightState s, bool estimate_healthy);
// Motors spinning (armed in MotorCommand).
bool motorsOn(FlightState s);
// States in which the position loop is closed on the estimate.
bool positionLoopEngaged(FlightState s);

struct StateMachineParams {
  double button_hold_time = 2.0;   // [s] press longer than this disarms
  double launch_time = 1.0;        // [s] spin-up before position hold
  double arm_timeout = 60.0;       // [s] ARMED without launch falls back to DISARMED
  double open_loop_timeout = 5.0;  // [s] estimate not back in this time: land
  double landing_max_time = 30.0;  // [s] disarm after this long in LANDING in any case
  bool resume_from_landing = true; // a healthy estimate during LANDING resumes position hold
};

struct StateInputs {
  double t = 0.0;
  bool button_pressed = false;
  bool arm_request = false;  // the arm service (control/arming.h) accepted a request: one short press
  bool estimate_healthy = false;
  bool setpoint_fresh = false;
  bool touchdown = false;
  bool power_land = false;  // low battery or tether supply lost (control::PowerGuard)
};

class FlightStateMachine {
 public:
  explicit FlightStateMachine(const StateMachineParams& params = {}) : params_(params) {}
  void setParams(const StateMachineParams& params) { params_ = params; }

  // Advances the machine; returns true when the state changed in this call.
  bool update(const StateInputs& in);
  // Motors off at once from any state (the controller's IMU failsafe); true when it changed.
  bool disarm(double t);
  FlightState state() const { return state_; }
  double enteredAt() const { return entered_at_; }
  // Short presses not acted upon (e.g. ARMED without a healthy estimate).
  unsigned ignoredPresses() const { return ignored_presses_; }

 private:
  void enter(FlightState s, double t);

  StateMachineParams params_;
  FlightState state_ = FlightState::kDisarmed;
  double entered_at_ = 0.0;
  bool was_pressed_ = false;
  bool hold_consumed_ = false;  // the current press already disarmed
  double pressed_at_ = 0.0;
  unsigned ignored_presses_ = 0;
};

}  // namespace control
}  // namespace monoquad
