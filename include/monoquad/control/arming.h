// Who may command the vehicle (docs/security.md): the node(s) the button and the setpoints are
// accepted from, and the gate of the arm service (a confirmation and a rate limit). ROS 1 has no
// authentication: a publisher's node name is what it claims, and the parameter server (with the
// confirmation) is readable by anyone on the ROS network. These checks keep out a stray
// `rostopic pub`, a second ground station or a forgotten test node, not an attacker who has
// joined the network: keeping the network private does that (docs/security.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "monoquad/common/params.h"
#include "monoquad/control/state_machine.h"

namespace monoquad {
namespace control {

// Node names (as the caller resolved them) a topic is accepted from; "*" admits every publisher.
class PublisherAllowList {
 public:
  static constexpr const char* kAnyPublisher = "*";
  PublisherAllowList() = default;
  explicit PublisherAllowList(std::vector<std::string> names) : names_(std::move(names)) {}
  // The names of a space-separated list ("mission active_planner").
  static std::vector<std::string> split(const std::string& list);
  bool allows(const std::string& node) const;
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::vector<std::string> names_;
};

struct ArmServiceParams {
  bool enabled = false;
  std::string confirmation;   // the phrase a request must carry (not a secret: see above)
  double min_interval = 5.0;  // [s] between two requests considered
};

enum class ArmDecision { kAccepted, kDisabled, kRateLimited, kWrongConfirmation, kNotDisarmed };
const char* armDecisionName(ArmDecision d);

// The arm service's checks. A request that is considered (accepted, or refused for its
// confirmation or the state) opens a window of min_interval in which every further request is
// refused as rate limited; a rate-limited request does not extend the window, so a flood does
// not lock the user out for longer than min_interval after it ends.
class ArmGate {
 public:
  explicit ArmGate(const ArmServiceParams& params) : params_(params) {}
  // A request at time t [s] (wall clock: the guard must not depend on a paused sim clock)
  // while the state machine is in `state`; kAccepted means: act as one short button press.
  ArmDecision request(double t, const std::string& confirmation, FlightState state);

 private:
  ArmServiceParams params_;
  std::optional<double> window_start_;
};

struct ArmingParams {
  std::string button_publishers = "button_driver";
  std::string setpoint_publishers = "mission active_planner";
  ArmServiceParams service;
};
// inputs/button_publishers, inputs/setpoint_publishers, arm_service/{enabled,confirmation,
// min_interval}; an enabled service needs a confirmation of at least kMinConfirmationLength.
ArmingParams loadArmingParams(common::ParamReader& r);
constexpr std::size_t kMinConfirmationLength = 4;

}  // namespace control
}  // namespace monoquad
