// The filter core: frame management (4.25, 4.26), prediction (4.28-4.35), the two updates
// (4.38-4.42) and their Jacobians against numerical differentiation.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "monoquad/common/constants.h"
#include "monoquad/common/random.h"
#include "monoquad/common/rotation.h"
#include "monoquad/fusion/scale_kf.h"

using namespace monoquad;
using namespace monoquad::fusion;
using common::kGravity;

namespace {

StateVec someState() {
  StateVec x;
  x << 0.4, -0.7, 1.1, 0.3, 0.2, -0.5, 1.5, -0.8, 0.6, 0.05, -0.03, 0.02, 1.0 / 1.26;
  return x;
}

StateCov somePd(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, kStateDim, kStateDim> L;
  for (int i = 0; i < kStateDim; ++i)
    for (int j = 0; j < kStateDim; ++j) L(i, j) = 0.1 * n(rng);
  return L * L.transpose() + 0.01 * StateCov::Identity();
}

double minEigen(const StateCov& P) {
  return Eigen::SelfAdjointEigenSolver<StateCov>(P).eigenvalues().minCoeff();
}

}  // namespace

// thesis (4.25): a vehicle at rest in any attitude has zero dynamic acceleration.
TEST(FrameManagement, RestGivesZeroDynamicAcceleration) {
  for (double roll : {0.0, 0.4, -1.0}) {
    for (double pitch : {0.0, 0.3, -0.7}) {
      const Eigen::Matrix3d R_ES = common::fromRollPitchYaw(roll, pitch, 0.9);
      const Eigen::Vector3d ra_S = R_ES.transpose() * Eigen::Vector3d(0, 0, kGravity);
      const Eigen::Vector3d a = dynamicAccelerationE(Eigen::Quaterniond(R_ES), ra_S);
      EXPECT_LT(a.norm(), 1e-9) << roll << " " << pitch;
    }
  }
}

// The thesis form |ra| (q a q* - g_E) with g_E = [0,0,-1] gives 2 g at rest, and with the sign
// fixed it still loses vertical acceleration (it subtracts |ra| instead of g). The corrected
// form recovers any dynamic acceleration exactly.
TEST(FrameManagement, ThesisFormSlipAndCorrection) {
  const Eigen::Matrix3d R_ES = common::fromRollPitchYaw(0.2, -0.3, 0.5);
  const Eigen::Quaterniond q(R_ES);
  const Eigen::Vector3d a_true(0.7, -1.2, 1.5);
  const Eigen::Vector3d ra_S = R_ES.transpose() * (a_true + Eigen::Vector3d(0, 0, kGravity));
  EXPECT_LT((dynamicAccelerationE(q, ra_S) - a_true).norm(), 1e-9);

  const Eigen::Vector3d a_S = ra_S.normalized();
  const Eigen::Vector3d thesis = ra_S.norm() * (R_ES * a_S - Eigen::Vector3d(0, 0, -1));
  EXPECT_GT((thesis - a_true).norm(), kGravity);  // the printed sign
  const Eigen::Vector3d sign_fixed = ra_S.norm() * (R_ES * a_S + Eigen::Vector3d(0, 0, -1));
  EXPECT_GT((sign_fixed - a_true).norm(), 0.5);   // |ra| != g under acceleration
}

// thesis (4.26): with frames aligned the vision position passes through; a heading offset of
// the VO frame is removed through R_EV = R_ES R_VS^T.
TEST(FrameManagement, VisionPositionIntoEarth) {
  const Eigen::Matrix3d R_ES = common::fromRollPitchYaw(0.1, 0.2, 0.3);
  const Eigen::Vector3d pbar_E(0.5, -0.2, 0.9);
  const Eigen::Quaterniond q_ES(R_ES);
  EXPECT_LT((visionPositionE(q_ES, q_ES, pbar_E) - pbar_E).norm(), 1e-12);
  const Eigen::Matrix3d R_VE = common::fromRollPitchYaw(0.0, 0.0, 0.4);  // VO heading offset
  const Eigen::Vector3d pbar_V = R_VE * pbar_E;
  const Eigen::Quaterniond q_VS(R_VE * R_ES);
  EXPECT_LT((visionPositionE(q_ES, q_VS, pbar_V) - pbar_E).norm(), 1e-12);
}

TEST(Jacobians, MatchNumericalDifferentiation) {
  const StateVec x = someState();
  const Eigen::Matrix3d R_ES = common::fromRollPitchYaw(0.3, -0.2, 1.0);
  const Eigen::Vector3d z(0.6, -1.1, 1.3);
  const MeasJacobian Ha = ScaleKf::accelJacobian(R_ES);
  const MeasJacobian Hv = ScaleKf::visionJacobian(z);
  const double h = 1e-6;
  for (int i = 0; i < kStateDim; ++i) {
    StateVec xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const Eigen::Vector3d da = (ScaleKf::accelModel(xp, R_ES) - ScaleKf::accelModel(xm, R_ES)) / (2 * h);
    const Eigen::Vector3d dv =
        (ScaleKf::visionConstraint(xp, z) - ScaleKf::visionConstraint(xm, z)) / (2 * h);
    EXPECT_LT((da - Ha.col(i)).norm(), 1e-7) << "accel column " << i;
    EXPECT_LT((dv - Hv.col(i)).norm(), 1e-7) << "vision column " << i;
  }
}

// thesis (4.39), corrected reading: H_vs = [lambda I3, 0, p] is the Jacobian of the predicted
// measurement h = lambda p = p / mu with respect to [p, lambda]. Checked numerically through
// the mu state (dmu/dlambda = -mu^2).
TEST(Jacobians, ThesisVisionJacobianIsDerivativeOfLambdaP) {
  const StateVec x = someState();
  const double lambda = 1.0 / x[kS];
  const double h = 1e-6;
  Eigen::Matrix<double, 3, 4> numeric;
  for (int i = 0; i < 3; ++i) {
    StateVec xp = x, xm = x;
    xp[kP + i] += h;
    xm[kP + i] -= h;
    numeric.col(i) = (ScaleKf::visionModel(xp) - ScaleKf::visionModel(xm)) / (2 * h);
  }
  StateVec xp = x, xm = x;
  xp[kS] = 1.0 / (lambda + h);
  xm[kS] = 1.0 / (lambda - h);
  numeric.col(3) = (ScaleKf::visionModel(xp) - ScaleKf::visionModel(xm)) / (2 * h);
  Eigen::Matrix<double, 3, 4> thesis;
  thesis << lambda * Eigen::Matrix3d::Identity(), x.segment<3>(kP);
  EXPECT_LT((numeric - thesis).cwiseAbs().maxCoeff(), 1e-6);
}

// The structured A P A^T + Q equals the dense product with Q integrated numerically.
TEST(Predict, MatchesDenseTransitionAndNoiseIntegral) {
  KfNoise noise;
  noise.sigma_a = 1.7;
  noise.sigma_b = 0.01;
  noise.sigma_s = 0.02;
  ScaleKf kf(noise);
  const StateVec x0 = someState();
  const StateCov P0 = somePd(3);
  kf.reset(x0, P0);
  const double dt = 0.01;
  kf.predict(dt);

  auto transition = [](double tau) {
    StateCov A = StateCov::Identity();
    for (int i = 0; i < 3; ++i) {
      A(kP + i, kV + i) = tau;
      A(kP + i, kA + i) = 0.5 * tau * tau;
      A(kV + i, kA + i) = tau;
    }
    return A;
  };
  const StateCov A = transition(dt);
  StateVec x_ref = A * x0;
  // Q = int_0^dt Phi(tau) G Qc G^T Phi(tau)^T dtau, midpoint rule.
  Eigen::Matrix<double, kStateDim, kStateDim> GQG = StateCov::Zero();
  for (int i = 0; i < 3; ++i) {
    GQG(kA + i, kA + i) = noise.sigma_a * noise.sigma_a;
    GQG(kB + i, kB + i) = noise.sigma_b * noise.sigma_b;
  }
  GQG(kS, kS) = std::pow(noise.sigma_s * x0[kS], 2);  // relative walk: sigma_mu = sigma_s mu
  StateCov Q = StateCov::Zero();
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const StateCov Phi = transition((k + 0.5) * dt / n);
    Q += Phi * GQG * Phi.transpose() * (dt / n);
  }
  const StateCov P_ref = A * P0 * A.transpose() + Q;
  EXPECT_LT((kf.x() - x_ref).norm(), 1e-12);
  EXPECT_LT((kf.P() - P_ref).cwiseAbs().maxCoeff(), 1e-10);
}

// Constant acceleration is propagated exactly (the model is exact for it).
TEST(Predict, ConstantAccelerationExact) {
  ScaleKf kf;
  StateVec x = StateVec::Zero();
  x.segment<3>(kV) << 1.0, 0.0, -0.5;
  x.segment<3>(kA) << 0.2, -0.4, 1.0;
  kf.reset(x, StateCov::Identity());
  for (int k = 0; k < 400; ++k) kf.predict(0.0025);
  const double t = 1.0;
  const Eigen::Vector3d p = x.segment<3>(kV) * t + 0.5 * x.segment<3>(kA) * t * t;
  EXPECT_LT((kf.x().segment<3>(kP) - p).norm(), 1e-9);
}

// Joseph form equals the textbook (I - K H) P for the optimal gain, and keeps P positive
// definite after many updates with both sensors.
TEST(Update, JosephFormSymmetricPositive) {
  ScaleKf kf;
  const StateVec x = someState();
  const StateCov P = somePd(5);
  kf.reset(x, P);
  const Eigen::Vector3d z(0.6, -0.8, 1.4);
  kf.updateVision(z, 0.0);
  const MeasJacobian H = ScaleKf::visionJacobian(z);
  const double mu_hi = std::max(kf.noise().vision_mu_floor,
                                x[kS] + kf.noise().vision_mu_sigmas * std::sqrt(P(kS, kS)));
  const Eigen::Matrix3d R = std::pow(mu_hi * kf.noise().sigma_vs, 2) * Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, kStateDim, 3> K = P * H.transpose() * (H * P * H.transpose() + R).inverse();
  const StateCov P_ref = (StateCov::Identity() - K * H) * P;  // thesis (4.42) with I_13
  const StateVec x_ref = x + K * (x[kS] * z - x.segment<3>(kP));
  EXPECT_LT((kf.P() - P_ref).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((kf.x() - x_ref).norm(), 1e-9);

  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 4000; ++k) {
    kf.predict(0.0025);
    kf.updateAccel(common::randomVector3(n, rng) * 0.1, common::fromRollPitchYaw(0.01 * k, 0.2, 0.0));
    if (k % 10 == 0) {
      kf.updateVision(ScaleKf::visionModel(kf.x()) + 0.005 * common::randomVector3(n, rng), 0.0);
    }
  }
  EXPECT_GT(minEigen(kf.P()), 0.0);
  EXPECT_LT((kf.P() - kf.P().transpose()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(kf.isHealthy(1e4));
}

// The Mahalanobis gate drops a jump and leaves the state untouched; NIS is reported.
TEST(Update, GateRejectsJump) {
  ScaleKf kf;
  StateVec x = someState();
  StateCov P = StateCov::Identity() * 1e-4;
  kf.reset(x, P);
  const Eigen::Vector3d h = ScaleKf::visionModel(x);
  const UpdateResult jump = kf.updateVision(h + Eigen::Vector3d(0.5, 0, 0), 16.27);
  EXPECT_FALSE(jump.applied);
  EXPECT_GT(jump.nis, 16.27);
  EXPECT_EQ(kf.x(), x);
  const UpdateResult ok = kf.updateVision(h + Eigen::Vector3d(0.005, 0, 0), 16.27);
  EXPECT_TRUE(ok.applied);
  EXPECT_LT(ok.nis, 16.27);
}

// The clamp keeps mu, hence lambda, positive under measurements that pull mu below zero.
TEST(Update, ScaleStaysPositive) {
  ScaleKf kf;
  StateVec x = StateVec::Zero();
  x.segment<3>(kP) << 1.0, 1.0, 1.0;
  x[kS] = 0.1;
  kf.reset(x, StateCov::Identity());
  for (int k = 0; k < 50; ++k) kf.updateVision(Eigen::Vector3d(-5.0, -5.0, -5.0), 0.0);
  EXPECT_GE(kf.x()[kS], kMinInverseScale);
  EXPECT_GT(kf.scale(), 0.0);
  EXPECT_LE(kf.scale(), 1.0 / kMinInverseScale);
  EXPECT_TRUE(kf.x().allFinite());
}
