// Eigen <-> ROS message conversions shared by every node (src/nodes and sim/nodes).
// Header-only. Quaternions: common::Quat is [w, x, y, z] (monoquad/common/rotation.h);
// geometry_msgs::Quaternion and Eigen::Quaterniond name their fields, so only the Quat
// overloads reorder. Covariances in messages are row-major square arrays (6x6 in
// geometry_msgs/nav_msgs, 3x3 in sensor_msgs/Imu and monoquad/MapPoint).
#pragma once

#include <cstddef>

#include <boost/array.hpp>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <geometry_msgs/Point.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Quaternion.h>
#include <geometry_msgs/Transform.h>
#include <geometry_msgs/Vector3.h>

#include "monoquad/common/rotation.h"

namespace monoquad {
namespace ros_conv {

namespace detail {
// Any message with fields x, y, z (geometry_msgs Vector3, Point).
template <typename Msg>
inline Msg xyzMsg(const Eigen::Vector3d& v) {
  Msg m;
  m.x = v.x();
  m.y = v.y();
  m.z = v.z();
  return m;
}
template <typename Msg>
inline Eigen::Vector3d xyzEigen(const Msg& m) {
  return Eigen::Vector3d(m.x, m.y, m.z);
}
inline geometry_msgs::Quaternion quatMsg(double w, double x, double y, double z) {
  geometry_msgs::Quaternion m;
  m.w = w;
  m.x = x;
  m.y = y;
  m.z = z;
  return m;
}
// Side of a row-major square covariance array of N entries.
template <std::size_t N>
constexpr int squareSide() {
  static_assert(N == 36 || N == 9, "covariance arrays are 6x6 (36) or 3x3 (9)");
  return N == 36 ? 6 : 3;
}
}  // namespace detail

// ---- messages -> Eigen ----

inline Eigen::Vector3d toEigen(const geometry_msgs::Vector3& m) { return detail::xyzEigen(m); }
inline Eigen::Vector3d toEigen(const geometry_msgs::Point& m) { return detail::xyzEigen(m); }
// [w, x, y, z], not normalised.
inline common::Quat toQuat(const geometry_msgs::Quaternion& m) { return common::Quat(m.w, m.x, m.y, m.z); }

// ---- Eigen -> messages ----

inline geometry_msgs::Vector3 toVector3Msg(const Eigen::Vector3d& v) {
  return detail::xyzMsg<geometry_msgs::Vector3>(v);
}
inline geometry_msgs::Point toPointMsg(const Eigen::Vector3d& v) { return detail::xyzMsg<geometry_msgs::Point>(v); }

// q is [w, x, y, z].
inline geometry_msgs::Quaternion toQuatMsg(const common::Quat& q) { return detail::quatMsg(q[0], q[1], q[2], q[3]); }
inline geometry_msgs::Quaternion toQuatMsg(const Eigen::Quaterniond& q) {
  return detail::quatMsg(q.w(), q.x(), q.y(), q.z());
}

// Q: common::Quat ([w, x, y, z]) or Eigen::Quaterniond.
template <typename Q>
inline geometry_msgs::Pose toPoseMsg(const Eigen::Vector3d& p, const Q& q) {
  geometry_msgs::Pose m;
  m.position = toPointMsg(p);
  m.orientation = toQuatMsg(q);
  return m;
}

// The transform that places a frame at `pose` (TF parent -> child from an odometry pose).
inline geometry_msgs::Transform toTransformMsg(const geometry_msgs::Pose& pose) {
  geometry_msgs::Transform m;
  m.translation.x = pose.position.x;
  m.translation.y = pose.position.y;
  m.translation.z = pose.position.z;
  m.rotation = pose.orientation;
  return m;
}

// ---- covariances: row-major square arrays (36 = 6x6, 9 = 3x3) ----

// std^2 on the diagonal: an isotropic covariance of standard deviation `std`.
inline Eigen::Matrix3d diagonalCovariance(double std) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m.diagonal().setConstant(std * std);
  return m;
}

// The 3x3 block at (offset, offset) of a row-major covariance array.
template <typename T, std::size_t N>
inline Eigen::Matrix3d covarianceBlock(const boost::array<T, N>& c, int offset = 0) {
  constexpr int n = detail::squareSide<N>();
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) m(r, k) = c[n * (r + offset) + k + offset];
  return m;
}

// Writes m at (offset, offset) of a row-major covariance array; the rest is left as it is.
template <typename T, std::size_t N, typename Derived>
inline void setCovarianceBlock(boost::array<T, N>& c, const Eigen::MatrixBase<Derived>& m, int offset = 0) {
  constexpr int n = detail::squareSide<N>();
  for (int r = 0; r < m.rows(); ++r)
    for (int k = 0; k < m.cols(); ++k) c[n * (r + offset) + k + offset] = m(r, k);
}

}  // namespace ros_conv
}  // namespace monoquad
