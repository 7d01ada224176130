// Scenario files config/sim_scenarios/NAME.yaml (format in docs/sim.md): what the world does
// during a simulated run — the hand that holds, wiggles and releases the vehicle or moves it
// along a trajectory, button presses and holds, and the faults (faults.h): pushes, wind, camera
// and IMU faults, a VO latency spike, a weak rotor.
#pragma once

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/sim/faults.h"
#include "monoquad/sim/trajectory.h"

namespace monoquad {
namespace sim {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Scenario {
  std::string name;
  double duration = 30.0;  // [s]
  std::string world;       // world YAML, relative to the package root unless absolute
  // The hand: kinematic motion from t = 0 (hand_hold or a trajectory); `held` false starts the
  // body free at motion.origin (at rest), e.g. standing on the ground.
  TrajectorySpec motion;
  bool held = true;
  double release_time = std::numeric_limits<double>::infinity();  // scripted release [s]
  bool release_on_button = false;  // let go release_delay after the first button press
  double release_delay = 0.5;      // [s]
  // The hand lets go only once the rotors carry this fraction of the weight, as a person does
  // when the motors spin up (a launch the controller refused never drops the vehicle).
  double release_min_thrust = 0.5;
  std::vector<Interval> buttons;            // pressed during each interval (press or hold)
  // `faults` and the older keys pushes, wind, camera_blackouts and imu_faults, in file order.
  FaultSchedule faults;
  // The power model (docs/power.md): the scenario's `power` block as YAML ("power: {...}", empty
  // without one), read over config/power.yaml; converter trips at converter_resets[i].start, the
  // ground supply absent during supply_losses.
  std::string power_yaml;
  std::vector<Interval> converter_resets;
  std::vector<Interval> supply_losses;

  // Throws ScenarioError naming the file and the bad field.
  static Scenario load(const std::string& path, std::uint64_t seed);
  static Scenario fromYaml(const std::string& text, std::uint64_t seed, const std::string& name = "scenario");

  // Sim time at which the hand lets go (+inf: never).
  double releaseTime() const;
  bool buttonPressed(double t) const;
  Eigen::Vector3d pushForce(double t) const;     // sum of active pushes [N]
  Eigen::Vector3d windVelocity(double t) const;  // sum of active winds [m/s]
  bool supplyLost(double t) const;
};

}  // namespace sim
}  // namespace monoquad
