// Acceleration controller (thesis 3.4.2): desired acceleration a* (world) and heading to the
// desired attitude R* and total thrust, with the thrust limit of (3.44) to (3.50).
#pragma once

#include <Eigen/Core>

namespace monoquad {
namespace control {

struct AccelerationLimits {
  double thrust_limit = 0.0;      // T_80% [N]: 80 % of the four rotors' maximum
  double max_tilt = 0.6;          // [rad] bound on the angle between z_b* and world z
  double min_accel_z = -5.0;      // [m/s^2] lowest a*_z (keeps thrust positive, z_b* up)
};

struct AccelerationCommand {
  Eigen::Vector3d accel_E = Eigen::Vector3d::Zero();  // a* actually used (after the limits)
  double thrust_total = 0.0;                          // T*_total [N]
  Eigen::Matrix3d R_ES_des = Eigen::Matrix3d::Identity();
  double beta = 1.0;                                  // (3.46); 1 when the thrust limit is inactive
  bool limited = false;                               // any limit changed a*
};

// beta such that |m beta a* - F_gravity| = T_limit, the positive root of (3.47) with
// a = |m a*|^2 (3.48), b = 2 m^2 g a*_z (3.49), c = m^2 g^2 - T_limit^2 (3.50); 1 if the
// unscaled thrust is within the limit.
double thrustLimitBeta(const Eigen::Vector3d& accel_E, double mass, double g, double thrust_limit);

// R* = [x_b*, y_b*, z_b*] from z_b* and the heading proj[x_b*] = (cos psi, sin psi, 0),
// thesis (3.41) to (3.43). z_b* must not be horizontal.
Eigen::Matrix3d desiredRotation(const Eigen::Vector3d& z_b_des, double heading);

// F*_thrust = m a* - F_gravity (3.38), T* = |F*| (3.39), z_b* = F*/T* (3.40), after the
// vertical and tilt bounds and the thrust limit (3.44)-(3.50), which keep a*'s direction.
AccelerationCommand accelerationToAttitude(const Eigen::Vector3d& accel_E, double heading,
                                           double mass, double g, const AccelerationLimits& limits);

}  // namespace control
}  // namespace monoquad
