#include <gtest/gtest.h>

#include <cmath>

#include "closed_loop.h"
#include "monoquad/control/acceleration_controller.h"
#include "monoquad/control/attitude_controller.h"
#include "monoquad/control/mixer.h"
#include "monoquad/control/position_controller.h"

using namespace monoquad;
using namespace monoquad::control;
using common::expSO3;

TEST(AttitudeError, KnownRotationsGiveSineOfAngleAboutTheAxis) {
  // R = R* Exp(phi u): e_R = sin(phi) u for any R* (3.29), (3.30).
  const Eigen::Matrix3d R_des = common::fromRollPitchYaw(0.2, -0.3, 1.1);
  for (double phi : {0.1, 0.5, 1.0, 1.5, 2.5}) {
    for (const Eigen::Vector3d& u : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                     Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, -2, 0.5).normalized()}) {
      const Eigen::Matrix3d R = R_des * expSO3(phi * u);
      EXPECT_LT((attitudeError(R, R_des) - std::sin(phi) * u).norm(), 1e-12) << phi;
    }
  }
  EXPECT_LT(attitudeError(R_des, R_des).norm(), 1e-15);
}

TEST(AttitudeError, RateErrorMapsDesiredRateIntoTheBody) {
  const Eigen::Matrix3d R_des = common::fromRollPitchYaw(0.0, 0.0, 0.0);
  const Eigen::Matrix3d R = expSO3(Eigen::Vector3d(0, 0, M_PI / 2));  // yawed 90 deg
  // Desired roll rate about the desired x = world x is the current body's -y axis.
  const Eigen::Vector3d e = rateError(R, R_des, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0));
  EXPECT_LT((e - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT(rateError(R, R, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
}

TEST(AttitudeController, MomentIsInertiaTimesAlphaPlusGyroscopic) {
  AttitudeGains g;
  g.k_p = Eigen::Vector3d(200, 200, 30);
  g.k_d = Eigen::Vector3d(25, 25, 10);
  const Eigen::Matrix3d J = Eigen::Vector3d(1.5e-3, 1.7e-3, 2.6e-3).asDiagonal();
  const Eigen::Vector3d e_R(0.1, -0.05, 0.02), e_E(0.3, 0.2, -0.1), w(1.0, -2.0, 0.5);
  const Eigen::Vector3d alpha(-200 * 0.1 - 25 * 0.3, -200 * -0.05 - 25 * 0.2, -30 * 0.02 - 10 * -0.1);
  const Eigen::Vector3d expected = J * alpha + w.cross(J * w);
  EXPECT_LT((desiredMoment(g, J, e_R, e_E, w) - expected).norm(), 1e-15);
  // The thesis' printed J^-1 alpha* would be about 10^6 times larger: (3.34) corrected.
  EXPECT_LT(desiredMoment(g, J, e_R, e_E, w).norm(), 0.1);
}

TEST(DesiredRateFilter, RecoversConstantRateOfDesiredRotation) {
  DesiredRateFilter f;
  f.configure(15.0, 4.0);
  const Eigen::Vector3d w(0.3, -0.2, 0.5);  // body rate of R*
  const Eigen::Matrix3d R0 = common::fromRollPitchYaw(0.1, 0.2, 0.3);
  Eigen::Vector3d out;
  for (int k = 0; k <= 400; ++k) out = f.update(k * 0.0025, R0 * expSO3(w * k * 0.0025));
  EXPECT_LT((out - w).norm(), 1e-3);
  // A jump of R* is bounded by max_rate.
  out = f.update(401 * 0.0025, expSO3(Eigen::Vector3d(2.0, 0, 0)));
  EXPECT_LE(out.norm(), 4.0 + 1e-9);
}

class MixerTest : public ::testing::Test {
 protected:
  common::Airframe af = test::testAirframe();
  MotorMixer mixer{af};
};

TEST_F(MixerTest, RoundTripWithinLimits) {
  const double weight = af.mass * common::kGravity;
  for (const Eigen::Vector3d& M : {Eigen::Vector3d(0.05, -0.03, 0.01), Eigen::Vector3d(-0.1, 0.1, -0.02),
                                   Eigen::Vector3d(0, 0, 0)}) {
    const MixResult r = mixer.mix(M, weight);
    ASSERT_FALSE(r.saturated);
    const Eigen::Vector4d w = mixer.wrench(r.thrust_N);  // (3.35) of (3.36)
    EXPECT_LT((w.head<3>() - M).norm(), 1e-12);
    EXPECT_NEAR(w[3], weight, 1e-12);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(af.propulsion.thrust(r.delta[i]), r.thrust_N[i], 1e-9);  // (3.37) inverts (3.16)
    }
  }
}

TEST_F(MixerTest, YawIsGivenUpFirstWhenSaturated) {
  const double weight = af.mass * common::kGravity;
  const Eigen::Vector3d M(0.08, -0.05, 0.5);  // yaw far beyond what the rotors can give
  const MixResult r = mixer.mix(M, weight);
  EXPECT_TRUE(r.saturated);
  EXPECT_LT(r.yaw_scale, 1.0);
  EXPECT_GT(r.yaw_scale, 0.0);
  const Eigen::Vector4d w = mixer.wrench(r.thrust_N);
  EXPECT_LT((w.head<2>() - M.head<2>()).norm(), 1e-9);  // roll and pitch kept
  EXPECT_NEAR(w[3], weight, 1e-9);                      // total thrust kept
  EXPECT_NEAR(w[2], r.yaw_scale * M.z(), 1e-9);
  EXPECT_GE(r.thrust_N.minCoeff(), 0.0);
  EXPECT_LE(r.thrust_N.maxCoeff(), mixer.maxRotorThrust() + 1e-12);
  EXPECT_GE(r.delta.minCoeff(), 0.0);
  EXPECT_LE(r.delta.maxCoeff(), 1.0);
}

TEST_F(MixerTest, RollPitchKeptAtLowThrustByRaisingCollective) {
  const Eigen::Vector3d M(0.1, 0.0, 0.0);
  const MixResult r = mixer.mix(M, 0.2);
  EXPECT_TRUE(r.saturated);
  const Eigen::Vector4d w = mixer.wrench(r.thrust_N);
  EXPECT_NEAR(w[0], 0.1, 1e-9);
  EXPECT_GT(w[3], 0.2);
  EXPECT_GE(r.thrust_N.minCoeff(), -1e-12);
}

TEST_F(MixerTest, ExcessiveRollIsScaledIntoTheRotorRange) {
  const MixResult r = mixer.mix(Eigen::Vector3d(5.0, 0.0, 0.0), 10.0);
  EXPECT_LT(r.roll_pitch_scale, 1.0);
  EXPECT_GE(r.thrust_N.minCoeff(), 0.0);
  EXPECT_LE(r.thrust_N.maxCoeff(), mixer.maxRotorThrust() + 1e-12);
  EXPECT_GT(mixer.wrench(r.thrust_N)[0], 0.0);
  // Non-finite-free full range: delta never leaves [0, 1].
  const MixResult big = mixer.mix(Eigen::Vector3d(-3, 2, -1), 100.0);
  EXPECT_GE(big.delta.minCoeff(), 0.0);
  EXPECT_LE(big.delta.maxCoeff(), 1.0);
}

TEST(ThrustLimit, BetaPutsTheThrustExactlyAtTheLimitAlongTheSameDirection) {
  const double m = 0.6, g = common::kGravity, T80 = 0.8 * 20.4;
  for (const Eigen::Vector3d& a : {Eigen::Vector3d(0, 0, 30), Eigen::Vector3d(30, 0, 0),
                                   Eigen::Vector3d(-20, 24, 8), Eigen::Vector3d(30, 10, -4)}) {
    const double beta = thrustLimitBeta(a, m, g, T80);
    ASSERT_GT(beta, 0.0);
    ASSERT_LT(beta, 1.0);
    const Eigen::Vector3d F = m * beta * a + Eigen::Vector3d(0, 0, m * g);  // (3.44), (3.46)
    EXPECT_NEAR(F.norm(), T80, 1e-9);                                       // (3.45)
    // Root of a beta^2 + b beta + c with the derived coefficients (3.48)-(3.50).
    const double qa = (m * a).squaredNorm(), qb = 2 * m * m * g * a.z(), qc = m * m * g * g - T80 * T80;
    EXPECT_NEAR(qa * beta * beta + qb * beta + qc, 0.0, 1e-9);
  }
  EXPECT_EQ(thrustLimitBeta(Eigen::Vector3d(1, 0, 1), m, g, T80), 1.0);
}

TEST(AccelerationController, AttitudeFromAccelerationAndHeading) {
  const double m = 0.6, g = common::kGravity;
  AccelerationLimits lim;
  lim.thrust_limit = 16.3;
  lim.max_tilt = 35.0 * common::kDegToRad;
  const AccelerationCommand c = accelerationToAttitude(Eigen::Vector3d(2.0, -1.0, 0.5), 0.7, m, g, lim);
  const Eigen::Matrix3d& R = c.R_ES_des;
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d F = m * Eigen::Vector3d(2.0, -1.0, 0.5) + Eigen::Vector3d(0, 0, m * g);
  EXPECT_LT((R.col(2) - F.normalized()).norm(), 1e-12);  // (3.40)
  EXPECT_NEAR(c.thrust_total, F.norm(), 1e-12);           // (3.39)
  // (3.41): y_b* is horizontal-heading-orthogonal, x_b* leans along the heading.
  const Eigen::Vector3d h(std::cos(0.7), std::sin(0.7), 0.0);
  EXPECT_NEAR(R.col(1).dot(h), 0.0, 1e-12);
  EXPECT_GT(R.col(0).dot(h), 0.9);
  EXPECT_FALSE(c.limited);
  // Tilt bound: a large horizontal demand is cut to 35 deg, direction in the plane kept.
  const AccelerationCommand t = accelerationToAttitude(Eigen::Vector3d(30, 30, 0), 0.0, m, g, lim);
  EXPECT_TRUE(t.limited);
  EXPECT_NEAR(std::acos(t.R_ES_des(2, 2)), lim.max_tilt, 1e-9);
  EXPECT_NEAR(t.accel_E.x(), t.accel_E.y(), 1e-9);
  EXPECT_LE(t.thrust_total, lim.thrust_limit + 1e-9);
}

TEST(PositionController, PiALawFeedForwardAndAntiWindup) {
  PositionController pc;
  PositionGains g;
  g.k_i = Eigen::Vector3d(6, 6, 8);
  g.k_p = Eigen::Vector3d(4.5, 4.5, 5);
  g.k_a = Eigen::Vector3d(0.45, 0.45, 0.5);
  g.k_h = Eigen::Vector3d(0.6, 0.6, 1.2);
  g.integral_band = 0.25;
  g.integral_limit = 2.0;
  pc.setGains(g);
  PositionSetpoint sp;
  sp.p_E = Eigen::Vector3d(1, 2, 3);
  sp.v_E = Eigen::Vector3d(0.5, 0, 0);
  sp.a_E = Eigen::Vector3d(0, 0.3, 0);
  // On the setpoint, moving with it: the output is the feed-forward acceleration.
  EXPECT_LT((pc.update(0.0025, sp.p_E, sp.v_E, sp.a_E, sp, false) - sp.a_E).norm(), 1e-12);
  // (3.53) term by term.
  const Eigen::Vector3d p = sp.p_E + Eigen::Vector3d(0.1, -0.2, 0.05), v(0.4, 0.1, 0), a(0.2, 0.1, -0.1);
  const Eigen::Vector3d out = pc.update(0.0, p, v, a, sp, false);
  const Eigen::Vector3d expected = sp.a_E - g.k_i.cwiseProduct(p - sp.p_E) - g.k_p.cwiseProduct(v - sp.v_E) -
                                   g.k_a.cwiseProduct(a - sp.a_E);
  EXPECT_LT((out - expected).norm(), 1e-12);
  // Integral: runs inside the band only, clamped, frozen on request.
  pc.reset();
  pc.update(1.0, sp.p_E + Eigen::Vector3d(0.1, 0.5, 0), sp.v_E, sp.a_E, sp, false);
  EXPECT_NEAR(pc.accelOffset().x(), -0.06, 1e-12);
  EXPECT_EQ(pc.accelOffset().y(), 0.0);
  for (int i = 0; i < 100; ++i) pc.update(1.0, sp.p_E + Eigen::Vector3d(0.2, 0, 0), sp.v_E, sp.a_E, sp, false);
  EXPECT_NEAR(pc.accelOffset().x(), -2.0, 1e-12);
  pc.reset();
  pc.update(1.0, sp.p_E + Eigen::Vector3d(0.1, 0, 0), sp.v_E, sp.a_E, sp, true);
  EXPECT_EQ(pc.accelOffset().norm(), 0.0);
}
