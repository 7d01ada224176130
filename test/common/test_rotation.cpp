#include <gtest/gtest.h>

#include <random>

#include "monoquad/common/constants.h"
#include "monoquad/common/random.h"
#include "monoquad/common/rotation.h"

using namespace monoquad::common;

namespace {
Quat randomQuat(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return quatNormalized(randomVector<4>(n, rng));
}
}  // namespace

TEST(Rotation, ProductAndConjugateMatchEigen) {
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Quat a = randomQuat(rng), b = randomQuat(rng);
    const Eigen::Quaterniond ea = toEigen(a), eb = toEigen(b);
    EXPECT_TRUE(quatMultiply(a, b).isApprox(fromEigen(ea * eb), 1e-12));
    EXPECT_TRUE(quatConjugate(a).isApprox(fromEigen(ea.conjugate()), 1e-12));
    EXPECT_TRUE(quatMultiply(a, quatConjugate(a)).isApprox(quatIdentity(), 1e-12));
  }
}

TEST(Rotation, RotateVectorMatchesSandwichAndMatrix) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Quat q = randomQuat(rng);
    const Eigen::Vector3d v = randomVector3(n, rng);
    const Quat sandwich = quatMultiply(quatMultiply(q, quatPure(v)), quatConjugate(q));
    EXPECT_NEAR(sandwich[0], 0.0, 1e-12);
    EXPECT_TRUE(quatRotate(q, v).isApprox(sandwich.tail<3>(), 1e-12));
    EXPECT_TRUE(quatRotate(q, v).isApprox(quatToRotation(q) * v, 1e-12));
    EXPECT_TRUE(quatRotate(q, v).isApprox(toEigen(q) * v, 1e-12));
  }
}

TEST(Rotation, KnownRotationAboutZ) {
  const Quat q_AB = rotationToQuat(fromRollPitchYaw(0.0, 0.0, kPi / 2));
  EXPECT_TRUE(quatRotate(q_AB, Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(Rotation, RoundTrips) {
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Quat q = randomQuat(rng);
    const Quat back = rotationToQuat(quatToRotation(q));
    EXPECT_NEAR(quatAngleBetween(q, back), 0.0, 1e-7);
    const Eigen::Matrix3d R = quatToRotation(q);
    EXPECT_TRUE(expSO3(logSO3(R)).isApprox(R, 1e-10));
    const Eigen::Vector3d rpy = rollPitchYaw(R);
    EXPECT_TRUE(fromRollPitchYaw(rpy[0], rpy[1], rpy[2]).isApprox(R, 1e-10));
    const Eigen::Vector3d v = R.col(0);
    EXPECT_TRUE(vee(skew(v)).isApprox(v, 1e-15));
    EXPECT_TRUE((skew(v) * R.col(1)).isApprox(v.cross(R.col(1)), 1e-12));
  }
}

TEST(Rotation, SlerpHalfway) {
  const Quat a = quatIdentity();
  const Quat b = rotationToQuat(fromRollPitchYaw(0.0, 0.0, 1.0));
  const Quat m = quatSlerp(a, b, 0.5);
  EXPECT_NEAR(yawOf(quatToRotation(m)), 0.5, 1e-12);
}

TEST(Rotation, WrapAngle) {
  EXPECT_NEAR(wrapAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(0.3), 0.3, 1e-15);
}
