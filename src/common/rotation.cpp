#include "monoquad/common/rotation.h"

#include <cmath>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace common {

bool isUnitQuaternion(const Quat& q) {
  return q.allFinite() && std::abs(q.norm() - 1.0) <= kUnitQuaternionTolerance;
}
bool isUnitQuaternion(const Eigen::Quaterniond& q) { return isUnitQuaternion(fromEigen(q)); }

Quat quatIdentity() { return Quat(1.0, 0.0, 0.0, 0.0); }

Quat quatMultiply(const Quat& a, const Quat& b) {
  return Quat(a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
              a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
              a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
              a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

Quat quatConjugate(const Quat& q) { return Quat(q[0], -q[1], -q[2], -q[3]); }

Quat quatNormalized(const Quat& q) { return q / q.norm(); }

Quat quatPure(const Eigen::Vector3d& v) { return Quat(0.0, v.x(), v.y(), v.z()); }

Eigen::Vector3d quatRotate(const Quat& q_AB, const Eigen::Vector3d& v_S) {
  // v + 2 w (u x v) + 2 u x (u x v), the expanded form of q v q^*.
  const Eigen::Vector3d u = q_AB.tail<3>();
  const Eigen::Vector3d t = 2.0 * u.cross(v_S);
  return v_S + q_AB[0] * t + u.cross(t);
}

Eigen::Matrix3d quatToRotation(const Quat& q_AB) { return toEigen(q_AB).toRotationMatrix(); }

Quat rotationToQuat(const Eigen::Matrix3d& R_AB) {
  Quat q = fromEigen(Eigen::Quaterniond(R_AB));
  return q[0] < 0.0 ? Quat(-q) : q;
}

Quat fromEigen(const Eigen::Quaterniond& q) { return Quat(q.w(), q.x(), q.y(), q.z()); }

Eigen::Quaterniond toEigen(const Quat& q) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]); }

Quat quatSlerp(const Quat& a, const Quat& b, double s) {
  return fromEigen(toEigen(a).slerp(s, toEigen(b)));
}

double quatAngleBetween(const Quat& a, const Quat& b) {
  const double d = std::min(1.0, std::abs(a.dot(b)) / (a.norm() * b.norm()));
  return 2.0 * std::acos(d);
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& M) {
  return 0.5 * Eigen::Vector3d(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + skew(phi);
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Eigen::Vector3d(roll, pitch, yaw);
}

Eigen::Matrix3d fromRollPitchYaw(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double yawOf(const Eigen::Matrix3d& R_AB) { return std::atan2(R_AB(1, 0), R_AB(0, 0)); }

double wrapAngle(double angle) {
  angle = std::fmod(angle + kPi, 2.0 * kPi);
  if (angle <= 0.0) angle += 2.0 * kPi;
  return angle - kPi;
}

}  // namespace common
}  // namespace monoquad
