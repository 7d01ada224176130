#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Core>

#include "monoquad/common/low_pass.h"
#include "monoquad/common/rotation.h"

using namespace monoquad::common;

TEST(LowPass, GainIsTheExactFirstOrderStep) {
  // After one time constant a unit step has reached 1 - 1/e, whatever the step size.
  for (double dt : {0.0025, 0.01, 0.1}) {
    LowPass<double> f;
    f.reset(0.0);
    const int n = static_cast<int>(std::lround(0.5 / dt));
    for (int i = 0; i < n; ++i) f.update(1.0, lowPassGain(dt, 0.5));
    EXPECT_NEAR(f.value(), 1.0 - std::exp(-1.0), 1e-9) << "dt " << dt;
  }
  EXPECT_DOUBLE_EQ(lowPassGain(0.01, 0.0), 1.0);
  EXPECT_NEAR(lowPassGainHz(0.01, 1.0), lowPassGain(0.01, 1.0 / (2.0 * kPi)), 1e-15);
}

TEST(LowPass, FirstSampleInitialisesAndResetClears) {
  LowPass<Eigen::Vector3d> f;
  EXPECT_FALSE(f.hasValue());
  EXPECT_TRUE(f.valueOr(Eigen::Vector3d::Ones()).isApprox(Eigen::Vector3d::Ones()));
  f.update(Eigen::Vector3d(1, 2, 3), 0.1);
  EXPECT_TRUE(f.value().isApprox(Eigen::Vector3d(1, 2, 3)));
  f.update(Eigen::Vector3d(11, 2, 3), 0.1);
  EXPECT_NEAR(f.value().x(), 2.0, 1e-12);
  f.reset();
  EXPECT_FALSE(f.hasValue());
}

TEST(Rotation, UnitQuaternionCheckUsesOneTolerance) {
  EXPECT_TRUE(isUnitQuaternion(quatIdentity()));
  EXPECT_TRUE(isUnitQuaternion(Quat(1.0 + 0.5 * kUnitQuaternionTolerance, 0, 0, 0)));
  EXPECT_FALSE(isUnitQuaternion(Quat(1.0 + 2.0 * kUnitQuaternionTolerance, 0, 0, 0)));
  EXPECT_FALSE(isUnitQuaternion(Quat(NAN, 0, 0, 0)));
  EXPECT_FALSE(isUnitQuaternion(Eigen::Quaterniond(0, 0, 0, 0)));
  EXPECT_TRUE(isUnitQuaternion(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()))));
}
