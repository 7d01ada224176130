// Each equation of thesis 4.3 against a derivation: numerical derivatives, the frame
// conventions, and the sign and normalisation slips.
#include <gtest/gtest.h>

#include "monoquad/attitude/field_objectives.h"
#include "monoquad/common/constants.h"

using namespace monoquad;
using namespace monoquad::attitude;
using common::kDegToRad;

namespace {

Quat someAttitude() {
  return common::rotationToQuat(common::fromRollPitchYaw(25 * kDegToRad, -15 * kDegToRad, 70 * kDegToRad));
}

// Numerical d f / d q of a function of the (unnormalised) quaternion.
template <typename F>
Matrix34 numericJacobian(F f, const Quat& q) {
  Matrix34 J;
  const double h = 1e-7;
  for (int i = 0; i < 4; ++i) {
    Quat dq = Quat::Zero();
    dq[i] = h;
    J.col(i) = (f(q + dq) - f(q - dq)) / (2 * h);
  }
  return J;
}

}  // namespace

TEST(GyroDerivative, MatchesTheDerivativeOfARotatingQuaternion) {
  // thesis (4.1): q(t) = q0 (x) exp(omega t / 2) for a constant body rate.
  const Quat q0 = someAttitude();
  const Eigen::Vector3d omega(0.3, -1.2, 0.7);
  auto q_at = [&](double t) {
    return common::quatMultiply(q0, common::rotationToQuat(common::expSO3(omega * t)));
  };
  const double h = 1e-6;
  Quat numeric = (q_at(h) - q_at(-h)) / (2 * h);
  if (numeric.dot(gyroDerivative(q0, omega)) < 0) numeric = -numeric;  // q and -q
  EXPECT_TRUE(numeric.isApprox(gyroDerivative(q0, omega), 1e-6));
}

TEST(GravityObjective, LevelAtRestIsZeroAtIdentity) {
  // An accelerometer at rest reads +1 g along z (specific force). The corrected objective
  // vanishes at the identity; the thesis' g_E = [0, 0, -1] would not.
  const Eigen::Vector3d a_rest(0, 0, 1);
  EXPECT_LT(gravityObjective(common::quatIdentity(), a_rest).norm(), 1e-12);
  const Eigen::Vector3d thesis_form = common::quatRotate(common::quatConjugate(common::quatIdentity()),
                                                         Eigen::Vector3d(0, 0, -1)) - a_rest;
  EXPECT_NEAR(thesis_form.norm(), 2.0, 1e-12);
}

TEST(GravityObjective, IsPredictedUpInSMinusMeasurement) {
  // thesis (4.5): q^* (x) d_E (x) q - a_S, for any attitude.
  const Quat q = someAttitude();
  const Eigen::Vector3d a(0.1, -0.3, 0.9);
  const Eigen::Vector3d expected = common::quatRotate(common::quatConjugate(q), Eigen::Vector3d::UnitZ()) - a;
  EXPECT_TRUE(gravityObjective(q, a).isApprox(expected, 1e-12));
}

TEST(GravityJacobian, MatchesNumericalDerivative) {
  // thesis (4.7) as the derivative of (4.6) in its polynomial form.
  const Eigen::Vector3d a(0.1, -0.3, 0.9);
  for (const Quat& q : {someAttitude(), common::quatIdentity(), Quat(Quat(0.1, 0.9, -0.3, 0.2).normalized())}) {
    const Matrix34 numeric = numericJacobian([&](const Quat& x) { return gravityObjective(x, a); }, q);
    EXPECT_TRUE(numeric.isApprox(gravityJacobian(q), 1e-6)) << numeric << "\n" << gravityJacobian(q);
  }
}

TEST(VisionObjective, IsEarthXInSMinusVisionField) {
  // thesis (4.8) = (4.12)
  const Quat q = someAttitude();
  const Eigen::Vector3d x_VS(0.2, 0.5, -0.1);
  const Eigen::Vector3d expected = common::quatRotate(common::quatConjugate(q), Eigen::Vector3d::UnitX()) - x_VS;
  EXPECT_TRUE(visionObjective(q, x_VS).isApprox(expected, 1e-12));
}

TEST(VisionJacobian, MatchesNumericalDerivative) {
  // thesis (4.13)
  const Eigen::Vector3d x_VS(0.2, 0.5, -0.1);
  for (const Quat& q : {someAttitude(), common::quatIdentity()}) {
    const Matrix34 numeric = numericJacobian([&](const Quat& x) { return visionObjective(x, x_VS); }, q);
    EXPECT_TRUE(numeric.isApprox(visionJacobian(q), 1e-6));
  }
}

TEST(VisionField, ProjectionIsUnitAndHorizontal) {
  // thesis (4.10): normalised by sqrt(x1^2 + x2^2); the thesis' x1^2 + x2^2 is not unit.
  const Eigen::Vector3d x_V = Eigen::Vector3d(0.6, 0.3, 0.5).normalized();
  Eigen::Vector3d p;
  ASSERT_TRUE(projectToHorizontal(x_V, p));
  EXPECT_NEAR(p.norm(), 1.0, 1e-12);
  EXPECT_EQ(p.z(), 0.0);
  EXPECT_NEAR(std::atan2(p.y(), p.x()), std::atan2(0.3, 0.6), 1e-12);
  const double thesis_norm = std::hypot(x_V.x(), x_V.y()) / (x_V.x() * x_V.x() + x_V.y() * x_V.y());
  EXPECT_GT(std::abs(thesis_norm - 1.0), 0.1);
  EXPECT_FALSE(projectToHorizontal(Eigen::Vector3d::UnitZ(), p));
}

TEST(VisionField, AxisGivesTheHeadingErrorAtAnyTilt) {
  // thesis (4.9), corrected order: with vision = Rz(d) (x) filter, the projected axis is at
  // angle -d for any tilt. The thesis' order R_VS^T R_ES e_x is off once tilted.
  const double d = 10 * kDegToRad;
  const Quat q = common::rotationToQuat(common::fromRollPitchYaw(30 * kDegToRad, 20 * kDegToRad, 50 * kDegToRad));
  const Quat q_vision = common::quatMultiply(headingRotation(d), q);
  Eigen::Vector3d p;
  ASSERT_TRUE(projectToHorizontal(visionAxis_E(q, q_vision), p));
  EXPECT_NEAR(std::atan2(p.y(), p.x()), -d, 1e-9);
  const Eigen::Vector3d thesis = common::quatRotate(
      common::quatConjugate(q_vision), common::quatRotate(q, Eigen::Vector3d::UnitX()));
  ASSERT_TRUE(projectToHorizontal(thesis, p));
  EXPECT_GT(std::abs(std::atan2(p.y(), p.x()) + d), 1 * kDegToRad);
}

TEST(VisionField, GradientIsARotationAboutGravityOnly) {
  // With the normalised horizontal projection, the angular error of the vision step (4.21)
  // is along the S-frame up axis: it turns heading, never tilt.
  const Quat q = common::rotationToQuat(common::fromRollPitchYaw(30 * kDegToRad, -20 * kDegToRad, 50 * kDegToRad));
  const Quat q_vision = common::quatMultiply(
      common::rotationToQuat(common::fromRollPitchYaw(5 * kDegToRad, -8 * kDegToRad, 12 * kDegToRad)), q);
  Eigen::Vector3d p;
  ASSERT_TRUE(projectToHorizontal(visionAxis_E(q, q_vision), p));
  const Quat grad = errorDirection(visionJacobian(q), visionObjective(q, visionField_S(q, p)));
  const Eigen::Vector3d w = angularError_S(q, grad);
  const Eigen::Vector3d up_S = common::quatRotate(common::quatConjugate(q), Eigen::Vector3d::UnitZ());
  EXPECT_LT((w - w.dot(up_S) * up_S).norm(), 1e-9 * w.norm());
  EXPECT_GT(w.norm(), 0.1);
}

TEST(AngularError, InvertsTheGyroDerivative) {
  // thesis (4.21) inverts (4.1).
  const Quat q = someAttitude();
  const Eigen::Vector3d omega(0.4, -0.2, 1.1);
  EXPECT_TRUE(angularError_S(q, gyroDerivative(q, omega)).isApprox(omega, 1e-12));
}

TEST(GravityStep, DescendsTowardsTheMeasuredGravity) {
  // A step along -J^T f (4.15) reduces the tilt error for an arbitrary error.
  const Quat q = someAttitude();
  const Eigen::Vector3d a = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
  const Quat grad = errorDirection(gravityJacobian(q), gravityObjective(q, a));
  const Quat q_next = common::quatNormalized(q - 0.01 * grad / grad.norm());
  EXPECT_LT(gravityObjective(q_next, a).norm(), gravityObjective(q, a).norm());
}

TEST(HeadingRotation, TurnsAboutEarthZ) {
  const Quat r = headingRotation(0.3);
  EXPECT_NEAR(common::yawOf(common::quatToRotation(r)), 0.3, 1e-12);
  EXPECT_TRUE(common::quatRotate(r, Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ()));
}
