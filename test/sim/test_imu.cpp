// IMU model: statistics at rest, noise density, turn-on bias, scale/misalignment, saturation,
// quantisation and seeding.
#include <cmath>

#include <gtest/gtest.h>

#include "monoquad/common/constants.h"
#include "monoquad/sim/imu_model.h"

namespace monoquad {
namespace sim {
namespace {

using common::kGravity;
const Eigen::Vector3d kRestForce(0, 0, kGravity);

TEST(ImuModel, DefaultsAreMpu6050Class) {
  const ImuParams p = ImuParams::defaults();
  EXPECT_NEAR(p.gyro.noise_density, 0.005 * common::kDegToRad, 1e-12);
  EXPECT_NEAR(p.accel.noise_density, 400e-6 * kGravity, 1e-12);
  EXPECT_EQ(p.rate, 400);
}

TEST(ImuModel, AtRestMeanIsGravityAndZeroRateWithinThreeSigma) {
  ImuParams p = ImuParams::defaults();
  p.gyro.turn_on_bias_sigma = 0.0;
  p.accel.turn_on_bias_sigma = 0.0;
  ImuModel imu(p, 42);
  const int n = 10 * p.rate;  // 10 s
  Eigen::Vector3d gyro_sum = Eigen::Vector3d::Zero(), accel_sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const ImuSample s = imu.measure(k / 400.0, Eigen::Vector3d::Zero(), kRestForce);
    gyro_sum += s.gyro;
    accel_sum += s.accel;
  }
  // Sigma of a mean over T: white part N / sqrt(T), random-walk part K sqrt(T / 3).
  const double T = n / 400.0;
  auto sigmaOfMean = [&](const ImuAxisParams& a) {
    return std::hypot(a.noise_density / std::sqrt(T), a.bias_random_walk * std::sqrt(T / 3.0));
  };
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(gyro_sum(i) / n), 3.0 * sigmaOfMean(p.gyro)) << i;
    EXPECT_LT(std::abs(accel_sum(i) / n - kRestForce(i)), 3.0 * sigmaOfMean(p.accel)) << i;
  }
}

TEST(ImuModel, WhiteNoiseMatchesDensity) {
  ImuParams p = ImuParams::defaults();
  p.gyro.bias_random_walk = p.accel.bias_random_walk = 0.0;
  p.gyro.turn_on_bias_sigma = p.accel.turn_on_bias_sigma = 0.0;
  ImuModel imu(p, 7);
  const int n = 40000;
  Eigen::Vector3d g2 = Eigen::Vector3d::Zero(), a2 = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const ImuSample s = imu.measure(k / 400.0, Eigen::Vector3d::Zero(), kRestForce);
    g2 += s.gyro.cwiseAbs2();
    a2 += (s.accel - kRestForce).cwiseAbs2();
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::sqrt(g2(i) / n), p.gyro.noise_density * 20.0, 0.03 * p.gyro.noise_density * 20.0);
    EXPECT_NEAR(std::sqrt(a2(i) / n), p.accel.noise_density * 20.0, 0.03 * p.accel.noise_density * 20.0);
  }
}

TEST(ImuModel, TurnOnBiasIsConstantAndHasItsSigma) {
  ImuParams p = ImuParams::defaults();
  p.gyro.bias_random_walk = p.accel.bias_random_walk = 0.0;
  double sum2 = 0.0;
  const int seeds = 300;
  for (int s = 0; s < seeds; ++s) {
    ImuModel imu(p, s);
    const Eigen::Vector3d b0 = imu.gyroBias();
    imu.measure(0.0, Eigen::Vector3d::Zero(), kRestForce);
    EXPECT_EQ(imu.gyroBias(), b0);
    sum2 += b0.squaredNorm() / 3.0;
  }
  EXPECT_NEAR(std::sqrt(sum2 / seeds), p.gyro.turn_on_bias_sigma, 0.1 * p.gyro.turn_on_bias_sigma);
}

TEST(ImuModel, KnownTurnOnBiasIsTheMeanOfTheDraw) {
  ImuParams p = ImuParams::defaults();
  p.gyro.bias_random_walk = p.accel.bias_random_walk = 0.0;
  ImuModel drawn(p, 5);
  p.gyro.turn_on_bias_mean = Eigen::Vector3d(0.01, -0.02, 0.03);
  p.accel.turn_on_bias_mean = Eigen::Vector3d(0.1, 0.0, -0.1);
  ImuModel shifted(p, 5);
  // The same draw (same seed) moved by the mean: existing seeds keep their noise streams.
  EXPECT_TRUE(shifted.gyroBias().isApprox(drawn.gyroBias() + p.gyro.turn_on_bias_mean, 1e-12));
  EXPECT_TRUE(shifted.accelBias().isApprox(drawn.accelBias() + p.accel.turn_on_bias_mean, 1e-12));
  p.gyro.turn_on_bias_sigma = 0.0;
  EXPECT_EQ(ImuModel(p, 5).gyroBias(), p.gyro.turn_on_bias_mean);
}

TEST(ImuModel, SaturatesAndQuantises) {
  ImuParams p = ImuParams::defaults();
  p.gyro = ImuAxisParams{};
  p.gyro.range = 1000.0 * common::kDegToRad;
  p.gyro.resolution = 2.0 * p.gyro.range / 65536.0;
  p.accel = p.gyro;
  ImuModel imu(p, 1);
  const ImuSample s = imu.measure(0.0, Eigen::Vector3d(100.0, -100.0, 0.123456), Eigen::Vector3d(0.01, 0, 0));
  EXPECT_NEAR(s.gyro.x(), p.gyro.range, p.gyro.resolution);
  EXPECT_NEAR(s.gyro.y(), -p.gyro.range, p.gyro.resolution);
  EXPECT_NEAR(s.gyro.z(), 0.123456, 0.5 * p.gyro.resolution + 1e-15);
  const double lsb = s.gyro.z() / p.gyro.resolution;
  EXPECT_NEAR(lsb, std::round(lsb), 1e-9);
}

TEST(ImuModel, ScaleFactorAndMisalignment) {
  ImuParams p;
  p.gyro.range = p.accel.range = 1e9;
  p.accel.scale_factor_sigma = 0.01;
  p.accel.misalignment_sigma = 0.01;
  ImuModel imu(p, 3);
  const Eigen::Vector3d x(1.0, 0.0, 0.0), y(0.0, 1.0, 0.0);
  const Eigen::Vector3d mx = imu.measure(0, Eigen::Vector3d::Zero(), x).accel;
  const Eigen::Vector3d my = imu.measure(0, Eigen::Vector3d::Zero(), y).accel;
  EXPECT_GT(std::abs(mx.x() - 1.0), 1e-6);   // scale error present
  EXPECT_LT(std::abs(mx.x() - 1.0), 0.05);
  EXPECT_GT(std::abs(mx.y()), 1e-6);         // cross-axis coupling present
  EXPECT_LT(std::abs(mx.y()), 0.05);
  EXPECT_NE(mx.y(), my.x());                 // not a pure rotation
  // Linear in the input.
  EXPECT_LT((imu.measure(0, Eigen::Vector3d::Zero(), 2.0 * x).accel - 2.0 * mx).norm(), 1e-12);
}

TEST(ImuModel, SeededNoiseIsReproducible) {
  const ImuParams p = ImuParams::defaults();
  ImuModel a(p, 11), b(p, 11), c(p, 12);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const ImuSample sa = a.measure(k, Eigen::Vector3d::Zero(), kRestForce);
    const ImuSample sb = b.measure(k, Eigen::Vector3d::Zero(), kRestForce);
    const ImuSample sc = c.measure(k, Eigen::Vector3d::Zero(), kRestForce);
    EXPECT_EQ(sa.gyro, sb.gyro);
    EXPECT_EQ(sa.accel, sb.accel);
    differs = differs || sa.gyro != sc.gyro;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace sim
}  // namespace monoquad
