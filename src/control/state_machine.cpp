#include "monoquad/control/state_machine.h"

namespace monoquad {
namespace control {

const char* stateName(FlightState s) {
  switch (s) {
    case FlightState::kDisarmed: return "DISARMED";
    case FlightState::kArmed: return "ARMED";
    case FlightState::kLaunch: return "LAUNCH";
    case FlightState::kPositionHold: return "POSITION_HOLD";
    case FlightState::kTracking: return "TRACKING";
    case FlightState::kOpenLoopHover: return "OPEN_LOOP_HOVER";
    case FlightState::kLanding: return "LANDING";
  }
  return "UNKNOWN";
}

LedPattern ledPattern(FlightState s, bool estimate_healthy) {
  switch (s) {
    case FlightState::kDisarmed: return estimate_healthy ? LedPattern::kSolid : LedPattern::kSlowBlink;
    case FlightState::kArmed: return estimate_healthy ? LedPattern::kSolid : LedPattern::kFastBlink;
    case FlightState::kLaunch: return LedPattern::kFastBlink;
    case FlightState::kPositionHold:
    case FlightState::kTracking: return LedPattern::kSolid;
    case FlightState::kOpenLoopHover: return LedPattern::kDoubleBlink;
    case FlightState::kLanding: return LedPattern::kFastBlink;
  }
  return LedPattern::kOff;
}

bool motorsOn(FlightState s) {
  return s != FlightState::kDisarmed && s != FlightState::kArmed;
}

bool positionLoopEngaged(FlightState s) {
  return s == FlightState::kLaunch || s == FlightState::kPositionHold || s == FlightState::kTracking;
}

void FlightStateMachine::enter(FlightState s, double t) {
  state_ = s;
  entered_at_ = t;
}

bool FlightStateMachine::disarm(double t) {
  if (state_ == FlightState::kDisarmed) return false;
  enter(FlightState::kDisarmed, t);
  return true;
}

bool FlightStateMachine::update(const StateInputs& in) {
  const FlightState before = state_;
  const double in_state = in.t - entered_at_;

  // Button: a long hold disarms from anywhere; a short press acts on release.
  bool short_press = false;
  if (in.button_pressed && !was_pressed_) {
    pressed_at_ = in.t;
    hold_consumed_ = false;
  }
  if (in.button_pressed && !hold_consumed_ && in.t - pressed_at_ >= params_.button_hold_time) {
    hold_consumed_ = true;
    enter(FlightState::kDisarmed, in.t);
  }
  if ((!in.button_pressed && was_pressed_ && !hold_consumed_) || in.arm_request) short_press = true;
  was_pressed_ = in.button_pressed;
  if (state_ != before) return true;

  const bool flying = state_ == FlightState::kLaunch || state_ == FlightState::kPositionHold ||
                      state_ == FlightState::kTracking || state_ == FlightState::kOpenLoopHover;
  if (in.power_land && flying) {
    enter(FlightState::kLanding, in.t);
    return true;
  }
  if (in.power_land && short_press && (state_ == FlightState::kDisarmed || state_ == FlightState::kArmed)) {
    ++ignored_presses_;
    short_press = false;
  }

  switch (state_) {
    case FlightState::kDisarmed:
      if (short_press) enter(in.estimate_healthy ? FlightState::kLaunch : FlightState::kArmed, in.t);
      break;
    case FlightState::kArmed:
      if (short_press && in.estimate_healthy) {
        enter(FlightState::kLaunch, in.t);
      } else if (short_press) {
        ++ignored_presses_;
      } else if (in_state > params_.arm_timeout) {
        enter(FlightState::kDisarmed, in.t);
      }
      break;
    case FlightState::kLaunch:
      if (!in.estimate_healthy) {
        enter(FlightState::kOpenLoopHover, in.t);
      } else if (in_state >= params_.launch_time) {
        enter(in.setpoint_fresh ? FlightState::kTracking : FlightState::kPositionHold, in.t);
      }
      break;
    case FlightState::kPositionHold:
    case FlightState::kTracking:
      if (!in.estimate_healthy) {
        enter(FlightState::kOpenLoopHover, in.t);
      } else if (in.setpoint_fresh != (state_ == FlightState::kTracking)) {
        enter(in.setpoint_fresh ? FlightState::kTracking : FlightState::kPositionHold, in.t);
      }
      break;
    case FlightState::kOpenLoopHover:
      if (in.estimate_healthy) {
        enter(FlightState::kPositionHold, in.t);
      } else if (in_state >= params_.open_loop_timeout) {
        enter(FlightState::kLanding, in.t);
      }
      break;
    case FlightState::kLanding:
      if (in.touchdown || in_state >= params_.landing_max_time) {
        enter(FlightState::kDisarmed, in.t);
      } else if (in.estimate_healthy && params_.resume_from_landing && !in.power_land) {
        enter(FlightState::kPositionHold, in.t);
      }
      break;
  }
  return state_ != before;
}

}  // namespace control
}  // namespace monoquad
