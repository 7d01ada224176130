#include "monoquad/control/arming.h"

#include <algorithm>
#include <sstream>

namespace monoquad {
namespace control {

std::vector<std::string> PublisherAllowList::split(const std::string& list) {
  std::vector<std::string> names;
  std::istringstream in(list);
  for (std::string name; in >> name;) names.push_back(name);
  return names;
}

bool PublisherAllowList::allows(const std::string& node) const {
  return std::any_of(names_.begin(), names_.end(), [&](const std::string& n) { return n == kAnyPublisher || n == node; });
}

const char* armDecisionName(ArmDecision d) {
  switch (d) {
    case ArmDecision::kAccepted: return "accepted";
    case ArmDecision::kDisabled: return "the arm service is disabled (arm_service/enabled)";
    case ArmDecision::kRateLimited: return "rate limited (arm_service/min_interval)";
    case ArmDecision::kWrongConfirmation: return "wrong confirmation";
    case ArmDecision::kNotDisarmed: return "not DISARMED or ARMED";
  }
  return "unknown";
}

ArmDecision ArmGate::request(double t, const std::string& confirmation, FlightState state) {
  if (!params_.enabled) return ArmDecision::kDisabled;
  // t < window start: the clock stepped back; the window restarts rather than lasting forever.
  if (window_start_ && t >= *window_start_ && t - *window_start_ < params_.min_interval) {
    return ArmDecision::kRateLimited;
  }
  window_start_ = t;
  if (confirmation != params_.confirmation) return ArmDecision::kWrongConfirmation;
  if (state != FlightState::kDisarmed && state != FlightState::kArmed) return ArmDecision::kNotDisarmed;
  return ArmDecision::kAccepted;
}

ArmingParams loadArmingParams(common::ParamReader& r) {
  ArmingParams p;
  p.button_publishers = r.getString("inputs/button_publishers", p.button_publishers);
  p.setpoint_publishers = r.getString("inputs/setpoint_publishers", p.setpoint_publishers);
  p.service.enabled = r.getBool("arm_service/enabled", p.service.enabled);
  p.service.confirmation = r.getString("arm_service/confirmation", p.service.confirmation);
  p.service.min_interval = r.getDouble("arm_service/min_interval", p.service.min_interval, common::Range::closed(0.5, 3600.0));
  if (p.service.enabled && p.service.confirmation.size() < kMinConfirmationLength) {
    throw common::ParamError("arm_service/confirmation: an enabled arm service needs a confirmation of at least " +
                             std::to_string(kMinConfirmationLength) + " characters");
  }
  return p;
}

}  // namespace control
}  // namespace monoquad
