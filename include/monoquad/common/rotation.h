// Rotation and quaternion helpers shared by every module.
//
// Conventions (thesis 4.2): quaternions are Hamilton, stored [w, x, y, z] as Eigen::Vector4d
// (type Quat) where the thesis writes them as 4-vectors; q_AB rotates a vector from frame B
// into frame A: v_A = q_AB (x) [0, v_S] (x) q_AB^*. Rotation matrices follow the same naming:
// v_A = R_AB v_S. Roll/pitch/yaw are the ZYX (yaw-pitch-roll) Euler angles of R_AB.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace monoquad {
namespace common {

using Quat = Eigen::Vector4d;  // [w, x, y, z]

// The one tolerance on |q| for an orientation taken from outside (a message, a file): a
// quaternion normalised in float precision passes by far, a scaled or garbled one does not.
constexpr double kUnitQuaternionTolerance = 0.01;
// Finite, with |q| within kUnitQuaternionTolerance of 1.
bool isUnitQuaternion(const Quat& q);
bool isUnitQuaternion(const Eigen::Quaterniond& q);

Quat quatIdentity();
// Hamilton product a (x) b.
Quat quatMultiply(const Quat& a, const Quat& b);
Quat quatConjugate(const Quat& q);
Quat quatNormalized(const Quat& q);
// Pure quaternion [0, v].
Quat quatPure(const Eigen::Vector3d& v);
// v_A = q_AB (x) [0, v_S] (x) q_AB^*.
Eigen::Vector3d quatRotate(const Quat& q_AB, const Eigen::Vector3d& v_S);
Eigen::Matrix3d quatToRotation(const Quat& q_AB);
Quat rotationToQuat(const Eigen::Matrix3d& R_AB);
Quat fromEigen(const Eigen::Quaterniond& q);
Eigen::Quaterniond toEigen(const Quat& q);
// Spherical interpolation from a (s = 0) to b (s = 1) along the shorter arc.
Quat quatSlerp(const Quat& a, const Quat& b, double s);
// Rotation angle [rad] between two orientations, in [0, pi].
double quatAngleBetween(const Quat& a, const Quat& b);

// [v]x such that skew(a) b = a x b.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);
// Inverse of skew() for the skew-symmetric part of M.
Eigen::Vector3d vee(const Eigen::Matrix3d& M);
// Rodrigues: rotation of |phi| about phi/|phi|.
Eigen::Matrix3d expSO3(const Eigen::Vector3d& phi);
Eigen::Vector3d logSO3(const Eigen::Matrix3d& R);

// ZYX Euler angles (roll, pitch, yaw) of R_AB and back.
Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R_AB);
Eigen::Matrix3d fromRollPitchYaw(double roll, double pitch, double yaw);
double yawOf(const Eigen::Matrix3d& R_AB);
// Angle wrapped to (-pi, pi].
double wrapAngle(double angle);

}  // namespace common
}  // namespace monoquad
