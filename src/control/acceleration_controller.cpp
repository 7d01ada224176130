#include "monoquad/control/acceleration_controller.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace monoquad {
namespace control {

double thrustLimitBeta(const Eigen::Vector3d& accel_E, double mass, double g, double thrust_limit) {
  const Eigen::Vector3d F = mass * accel_E + Eigen::Vector3d(0.0, 0.0, mass * g);  // (3.38)
  if (F.norm() <= thrust_limit) return 1.0;
  // |m beta a* + m g z_w|^2 = T_limit^2 expands to (3.47) with (3.48) to (3.50).
  const double qa = (mass * accel_E).squaredNorm();            // (3.48)
  const double qb = 2.0 * mass * mass * g * accel_E.z();       // (3.49)
  const double qc = mass * mass * g * g - thrust_limit * thrust_limit;  // (3.50), < 0 if T_limit > mg
  if (qa <= 0.0) return 1.0;
  const double disc = std::max(qb * qb - 4.0 * qa * qc, 0.0);
  return std::clamp((-qb + std::sqrt(disc)) / (2.0 * qa), 0.0, 1.0);
}

Eigen::Matrix3d desiredRotation(const Eigen::Vector3d& z_b_des, double heading) {
  const Eigen::Vector3d proj_x(std::cos(heading), std::sin(heading), 0.0);
  const Eigen::Vector3d y_b = z_b_des.cross(proj_x).normalized();  // (3.41)
  const Eigen::Vector3d x_b = y_b.cross(z_b_des);                  // (3.42)
  Eigen::Matrix3d R;
  R << x_b, y_b, z_b_des;  // (3.43)
  return R;
}

AccelerationCommand accelerationToAttitude(const Eigen::Vector3d& accel_E, double heading,
                                           double mass, double g, const AccelerationLimits& limits) {
  AccelerationCommand out;
  Eigen::Vector3d a = accel_E;
  if (a.z() < limits.min_accel_z) a.z() = limits.min_accel_z;
  // Tilt bound on the horizontal part (beta below only lowers the tilt further).
  const double horizontal = a.head<2>().norm();
  const double max_horizontal = (a.z() + g) * std::tan(limits.max_tilt);
  if (horizontal > max_horizontal) a.head<2>() *= max_horizontal / horizontal;
  out.beta = thrustLimitBeta(a, mass, g, limits.thrust_limit);
  a *= out.beta;  // (3.46)
  out.limited = (a - accel_E).norm() > 1e-9;
  out.accel_E = a;
  const Eigen::Vector3d F = mass * a + Eigen::Vector3d(0.0, 0.0, mass * g);  // (3.38), (3.44)
  out.thrust_total = F.norm();                                              // (3.39), (3.45)
  out.R_ES_des = desiredRotation(F / out.thrust_total, heading);            // (3.40)-(3.43)
  return out;
}

}  // namespace control
}  // namespace monoquad
