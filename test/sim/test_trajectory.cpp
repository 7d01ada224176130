// Scripted trajectories: analytic derivatives against finite differences, start at rest,
// tilt bound, box bound, rotation about every axis.
#include <cmath>

#include <gtest/gtest.h>

#include "monoquad/common/constants.h"
#include "monoquad/common/rotation.h"
#include "monoquad/sim/trajectory.h"

namespace monoquad {
namespace sim {
namespace {

class TrajectoryTypes : public ::testing::TestWithParam<std::string> {};

TrajectorySpec specFor(const std::string& type) {
  TrajectorySpec s;
  s.type = type;
  s.seed = 5;
  s.origin = Eigen::Vector3d(0.5, -0.5, 1.5);
  s.size = type == "handheld" ? 2.0 : 1.0;
  s.height = 1.0;
  s.tilt_amplitude = 21.0 * common::kDegToRad;
  return s;
}

TEST_P(TrajectoryTypes, DerivativesMatchFiniteDifferences) {
  const auto traj = makeTrajectory(specFor(GetParam()));
  const double h = 1e-5;
  for (double t = 0.3; t < 60.0; t += 1.37) {
    const KinematicState s = traj->at(t), sp = traj->at(t + h), sm = traj->at(t - h);
    EXPECT_LT((s.v_ES - (sp.p_ES - sm.p_ES) / (2 * h)).norm(), 1e-6) << t;
    EXPECT_LT((s.a_ES - (sp.v_ES - sm.v_ES) / (2 * h)).norm(), 1e-5) << t;
    // omega_S = vee(R^T dR/dt)
    const Eigen::Vector3d w = common::logSO3(sm.q_ES.toRotationMatrix().transpose() * sp.q_ES.toRotationMatrix()) / (2 * h);
    EXPECT_LT((s.omega_S - w).norm(), 1e-6) << t;
  }
}

TEST_P(TrajectoryTypes, StartsAtRestStaysTiltedBelow30DegAndRotatesAboutAllAxes) {
  const TrajectorySpec spec = specFor(GetParam());
  const auto traj = makeTrajectory(spec);
  const KinematicState s0 = traj->at(0.0);
  EXPECT_LT(s0.v_ES.norm(), 1e-12);
  EXPECT_LT(s0.a_ES.norm(), 1e-12);
  EXPECT_LT(s0.omega_S.norm(), 1e-12);
  double max_tilt = 0;
  Eigen::Vector3d max_rate = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  double max_speed = 0;
  for (double t = 0.0; t < 120.0; t += 0.01) {
    const KinematicState s = traj->at(t);
    max_tilt = std::max(max_tilt, std::acos(std::min(1.0, s.q_ES.toRotationMatrix()(2, 2))));
    max_rate = max_rate.cwiseMax(s.omega_S.cwiseAbs());
    lo = lo.cwiseMin(s.p_ES);
    hi = hi.cwiseMax(s.p_ES);
    max_speed = std::max(max_speed, s.v_ES.norm());
  }
  EXPECT_LE(max_tilt, 30.0 * common::kDegToRad + 1e-9);
  EXPECT_GT(max_tilt, 10.0 * common::kDegToRad);
  for (int i = 0; i < 3; ++i) EXPECT_GT(max_rate(i), 0.05) << "axis " << i;
  EXPECT_GT(max_speed, 0.2);
  EXPECT_LT(max_speed, 3.0);  // hand-held speeds
  EXPECT_GT(lo.z(), 0.5);     // never near the floor from 1.5 m
  if (GetParam() == "handheld") {  // inside the 2 x 2 x 2 m box (height 1 m here)
    EXPECT_LE((hi - spec.origin).head<2>().maxCoeff(), 1.0 + 1e-9);
    EXPECT_GE((lo - spec.origin).head<2>().minCoeff(), -1.0 - 1e-9);
    EXPECT_GT((hi - lo).head<2>().minCoeff(), 0.8);  // uses the box
  }
}

INSTANTIATE_TEST_SUITE_P(All, TrajectoryTypes,
                         ::testing::Values("figure8", "cube", "handheld", "spiral", "helix"));

TEST(Trajectory, HandHoldWigglesGently) {
  TrajectorySpec spec;
  spec.type = "hand_hold";
  spec.seed = 3;
  const auto traj = makeTrajectory(spec);
  double max_offset = 0, max_tilt = 0, max_rate = 0;
  for (double t = 0.0; t < 30.0; t += 0.01) {
    const KinematicState s = traj->at(t);
    max_offset = std::max(max_offset, (s.p_ES - spec.origin).norm());
    max_tilt = std::max(max_tilt, std::acos(std::min(1.0, s.q_ES.toRotationMatrix()(2, 2))));
    max_rate = std::max(max_rate, s.omega_S.norm());
  }
  EXPECT_GT(max_offset, 0.01);
  EXPECT_LT(max_offset, 0.06);  // a few cm
  EXPECT_GT(max_tilt, 1.0 * common::kDegToRad);
  EXPECT_LT(max_tilt, 6.0 * common::kDegToRad);  // a few degrees
  EXPECT_GT(max_rate, 0.02);
}

TEST(Trajectory, CubeVisitsCornersAtRest) {
  TrajectorySpec spec;
  spec.type = "cube";
  spec.ramp = 0.0;
  spec.size = 1.0;
  spec.period = 16.0;
  spec.origin.setZero();
  const auto traj = makeTrajectory(spec);
  for (int k = 0; k < 9; ++k) {
    const KinematicState s = traj->at(2.0 * k);
    EXPECT_NEAR(s.p_ES.cwiseAbs().maxCoeff(), 0.5, 1e-9);
    EXPECT_NEAR(s.p_ES.cwiseAbs().minCoeff(), 0.5, 1e-9);
    EXPECT_LT(s.v_ES.norm(), 1e-9);
    EXPECT_LT(s.a_ES.norm(), 1e-9);
  }
}

TEST(Trajectory, SeedChangesHandheldPathOnly) {
  TrajectorySpec a = specFor("handheld"), b = a;
  b.seed = 6;
  EXPECT_GT((makeTrajectory(a)->at(30.0).p_ES - makeTrajectory(b)->at(30.0).p_ES).norm(), 1e-3);
  EXPECT_EQ(makeTrajectory(a)->at(30.0).p_ES, makeTrajectory(a)->at(30.0).p_ES);
}

TEST(Trajectory, RejectsBadSpecs) {
  TrajectorySpec s;
  s.type = "zigzag";
  EXPECT_THROW(makeTrajectory(s), TrajectoryError);
  s.type = "figure8";
  s.tilt_amplitude = 25.0 * common::kDegToRad;
  EXPECT_THROW(makeTrajectory(s), TrajectoryError);
}

TEST(Trajectory, BodyRateFromEulerRates) {
  // Pure yaw rate at zero roll/pitch is a body z rate; pure roll rate a body x rate.
  EXPECT_LT((bodyRateFromEulerRates({0, 0, 0}, {0, 0, 1}) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((bodyRateFromEulerRates({0.3, 0.2, 1}, {1, 0, 0}) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
}

}  // namespace
}  // namespace sim
}  // namespace monoquad
