// Scripted kinematic motion: the hand-held trajectories of thesis 4.6 and 6.5 (figure8, cube,
// handheld random walk, spiral, helix) and the "hand hold" of the hand launch (thesis 5.4).
// Every trajectory is smooth, with analytic velocity, acceleration and body rate, so the
// simulated IMU in kinematic mode is exact.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/common/constants.h"
#include "monoquad/common/params.h"

namespace monoquad {
namespace sim {

// Pose and derivatives of the body (base_link) in world.
struct KinematicState {
  Eigen::Vector3d p_ES = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d v_ES = Eigen::Vector3d::Zero();  // [m/s], world axes
  Eigen::Vector3d a_ES = Eigen::Vector3d::Zero();  // [m/s^2], world axes
  Eigen::Quaterniond q_ES = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_S = Eigen::Vector3d::Zero();  // body rates [rad/s], body axes
};

class TrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  // State at time t [s] since the start of the motion.
  virtual KinematicState at(double t) const = 0;
};

// What a scenario asks for. Positions are offsets from `origin`; the attitude wiggle is added
// to `yaw0`. Sizes are the extent of the motion, not of the room.
struct TrajectorySpec {
  std::string type = "hand_hold";  // hand_hold, figure8, cube, handheld, spiral, helix
  Eigen::Vector3d origin = Eigen::Vector3d(0.0, 0.0, 1.0);  // [m]
  double yaw0 = 0.0;         // [rad]
  double size = 1.0;         // [m]: figure8 / spiral / helix radius, cube edge, handheld box half-width x 2
  double height = 0.5;       // [m]: helix climb, figure8 / spiral vertical wiggle
  double period = 10.0;      // [s]: one loop (figure8, spiral, helix, cube), handheld time scale
  double rest = 0.0;         // [s] still at the start (power-on at rest, thesis 5.4)
  double ramp = 2.0;         // [s]: the motion speeds up smoothly from rest over this time
  double tilt_amplitude = 15.0 * common::kDegToRad;  // [rad] roll/pitch wiggle
  double yaw_amplitude = 30.0 * common::kDegToRad;   // [rad]
  double hold_wiggle = 0.03;  // [m] hand_hold position wiggle
  double hold_frequency = 0.3;  // [Hz] base frequency of the hand_hold position wiggle
  double hold_tilt = 3.0 * common::kDegToRad;  // [rad] hand_hold attitude wiggle
  std::uint64_t seed = 0;     // handheld phases/frequencies and the hand wiggle phases

  static const std::vector<std::string>& types();
  // Reads type, origin, yaw0_deg, size, height, period, rest, ramp, tilt_amplitude_deg,
  // yaw_amplitude_deg, hold_wiggle, hold_frequency, hold_tilt_deg.
  static TrajectorySpec fromParams(common::ParamReader& reader, std::uint64_t seed);
};

// Throws TrajectoryError for an unknown type or sizes that break the tilt <= 30 deg bound.
std::unique_ptr<Trajectory> makeTrajectory(const TrajectorySpec& spec);

// Body rate [rad/s] (body axes) of the ZYX attitude R = Rz(yaw) Ry(pitch) Rx(roll) with
// Euler-angle rates rpy_dot.
Eigen::Vector3d bodyRateFromEulerRates(const Eigen::Vector3d& rpy, const Eigen::Vector3d& rpy_dot);

}  // namespace sim
}  // namespace monoquad
