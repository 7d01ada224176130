#include "monoquad/attitude/field_objectives.h"

#include <algorithm>
#include <cmath>

namespace monoquad {
namespace attitude {

using common::quatConjugate;
using common::quatMultiply;
using common::quatPure;

Quat gyroDerivative(const Quat& q_ES, const Eigen::Vector3d& omega_S) {
  // thesis (4.1)
  return 0.5 * quatMultiply(q_ES, quatPure(omega_S));
}

Eigen::Vector3d gravityObjective(const Quat& q, const Eigen::Vector3d& a_S) {
  // thesis (4.6) with d_E = [0, 0, 1]: the third row of R_ES, minus the measurement.
  return Eigen::Vector3d(2.0 * (q[1] * q[3] - q[0] * q[2]) - a_S.x(),
                         2.0 * (q[0] * q[1] + q[2] * q[3]) - a_S.y(),
                         2.0 * (0.5 - q[1] * q[1] - q[2] * q[2]) - a_S.z());
}

Matrix34 gravityJacobian(const Quat& q) {
  // thesis (4.7), sign corrected with (4.6)
  Matrix34 J;
  J << -2.0 * q[2], 2.0 * q[3], -2.0 * q[0], 2.0 * q[1],
        2.0 * q[1], 2.0 * q[0], 2.0 * q[3], 2.0 * q[2],
        0.0, -4.0 * q[1], -4.0 * q[2], 0.0;
  return J;
}

Eigen::Vector3d visionAxis_E(const Quat& q_ES, const Quat& q_ES_vision) {
  // thesis (4.9), order corrected: x_V = R_ES R_ES,vision^T e_x.
  const Quat q_ES_SV = quatMultiply(q_ES, quatConjugate(q_ES_vision));
  return common::quatRotate(q_ES_SV, Eigen::Vector3d::UnitX());
}

bool projectToHorizontal(const Eigen::Vector3d& x_V, Eigen::Vector3d& proj_E) {
  // thesis (4.10), normalised by sqrt(x1^2 + x2^2)
  const double n = std::hypot(x_V.x(), x_V.y());
  if (!(n > 1e-6)) return false;
  proj_E = Eigen::Vector3d(x_V.x() / n, x_V.y() / n, 0.0);
  return true;
}

Eigen::Vector3d visionField_S(const Quat& q_ES, const Eigen::Vector3d& proj_E) {
  // thesis (4.11)
  return common::quatRotate(quatConjugate(q_ES), proj_E);
}

Eigen::Vector3d visionObjective(const Quat& q, const Eigen::Vector3d& x_VS) {
  // thesis (4.12): the first row of R_ES, minus the vision field.
  return Eigen::Vector3d(2.0 * (0.5 - q[2] * q[2] - q[3] * q[3]) - x_VS.x(),
                         2.0 * (q[1] * q[2] - q[0] * q[3]) - x_VS.y(),
                         2.0 * (q[0] * q[2] + q[1] * q[3]) - x_VS.z());
}

Matrix34 visionJacobian(const Quat& q) {
  // thesis (4.13)
  Matrix34 J;
  J << 0.0, 0.0, -4.0 * q[2], -4.0 * q[3],
       -2.0 * q[3], 2.0 * q[2], 2.0 * q[1], -2.0 * q[0],
        2.0 * q[2], 2.0 * q[3], 2.0 * q[0], 2.0 * q[1];
  return J;
}

Quat tangentialPart(const Quat& q, const Quat& grad) { return grad - grad.dot(q) * q; }

Quat saturatedDirection(const Quat& grad, double knee) {
  // thesis (4.16) above the knee
  return grad / std::max(grad.norm(), 4.0 * std::sin(0.5 * knee));
}

Eigen::Vector3d angularError_S(const Quat& q_ES, const Quat& qdot_eps) {
  // thesis (4.21)
  return 2.0 * quatMultiply(quatConjugate(q_ES), qdot_eps).tail<3>();
}

Quat headingRotation(double angle) {
  return Quat(std::cos(0.5 * angle), 0.0, 0.0, std::sin(0.5 * angle));
}

}  // namespace attitude
}  // namespace monoquad
