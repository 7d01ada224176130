// EstimatePredictor (thesis 5.2.4): a late estimate brought to the IMU time with the measured
// accelerations, and propagated between estimates.
#include <gtest/gtest.h>

#include "monoquad/control/estimate_predictor.h"

using monoquad::control::EstimatePredictor;

namespace {
constexpr double kDt = 0.0025;
const Eigen::Vector3d kA(0.4, -0.2, 1.0);  // constant world acceleration [m/s^2]
}  // namespace

TEST(EstimatePredictor, BringsALateEstimateToTheImuTimeExactlyForConstantAcceleration) {
  EstimatePredictor pred(true, 0.1);
  const Eigen::Vector3d p0(1.0, 2.0, 3.0), v0(0.5, 0.0, -0.3);
  for (int k = 0; k <= 40; ++k) pred.step(k * kDt, kDt, kA);  // 0 .. 0.1 s
  const double t_odom = 0.075, t_now = 40 * kDt;              // 25 ms old when it arrives
  pred.setEstimate(t_odom, p0, v0);
  EXPECT_TRUE(pred.step(t_now + kDt, kDt, kA));
  const double h = t_now + kDt - t_odom;
  EXPECT_LT((pred.v_E() - (v0 + kA * h)).norm(), 1e-12);
  EXPECT_LT((pred.p_E() - (p0 + v0 * h + 0.5 * kA * h * h)).norm(), 1e-12);
  // Then propagated per step until the next estimate.
  EXPECT_FALSE(pred.step(t_now + 2 * kDt, kDt, kA));
  const double h2 = h + kDt;
  EXPECT_LT((pred.p_E() - (p0 + v0 * h2 + 0.5 * kA * h2 * h2)).norm(), 1e-12);
}

TEST(EstimatePredictor, StopsPropagatingAfterMaxPrediction) {
  EstimatePredictor pred(true, 0.051);
  pred.setEstimate(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  pred.step(kDt, kDt, kA);
  for (int k = 2; k <= 100; ++k) pred.step(k * kDt, kDt, kA);  // 0.25 s
  const double h = 0.05;  // propagated up to the last step within max_prediction
  EXPECT_NEAR(pred.p_E().z(), 0.5 * kA.z() * h * h, 1e-9);
}

TEST(EstimatePredictor, WithoutDelayCompensationTheEstimateIsUsedAsItIs) {
  EstimatePredictor pred(false, 0.1);
  const Eigen::Vector3d p0(1.0, 0.0, 0.0), v0(0.0, 1.0, 0.0);
  pred.setEstimate(0.0, p0, v0);
  EXPECT_TRUE(pred.step(0.05, kDt, kA));
  for (int k = 0; k < 10; ++k) EXPECT_FALSE(pred.step(0.05 + k * kDt, kDt, kA));
  EXPECT_EQ(pred.p_E(), p0);
  EXPECT_EQ(pred.v_E(), v0);
}

TEST(EstimatePredictor, NothingBeforeTheFirstEstimate) {
  EstimatePredictor pred(true, 0.1);
  for (int k = 0; k < 10; ++k) EXPECT_FALSE(pred.step(k * kDt, kDt, kA));
  EXPECT_EQ(pred.p_E(), Eigen::Vector3d::Zero());
  EXPECT_EQ(pred.v_E(), Eigen::Vector3d::Zero());
}
