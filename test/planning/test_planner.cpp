#include <cmath>

#include <gtest/gtest.h>

#include "monoquad/planning/planner.h"
#include "test_planning_helpers.h"

namespace monoquad {
namespace planning {
namespace {

class PlannerTest : public ::testing::Test {
 protected:
  PlannerTest() : cam_(test::defaultFisheye()) {}
  Planner make(int horizon = 1) {
    PlannerParams p;
    p.horizon = horizon;
    p.time_budget = 10.0;  // tests never depend on the machine's speed
    return Planner(p, cam_, test::mountR_SC(), test::mountP_SC());
  }
  static void expectFinite(const Plan& plan) {
    ASSERT_FALSE(plan.steps.empty());
    for (const PlanStep& s : plan.steps) {
      EXPECT_TRUE(s.p_E.allFinite() && s.v_E.allFinite() && s.a_E.allFinite() && std::isfinite(s.trace_cov));
    }
    EXPECT_TRUE(std::isfinite(plan.cost));
  }
  vo::Camera cam_;
};

TEST_F(PlannerTest, EmptyMapGivesTheStraightStep) {
  Planner planner = make(3);
  VehicleState s;
  s.p_E = {0, 0, 1};
  const Eigen::Vector3d goal(3, 0, 1);
  const Plan plan = planner.plan(s, goal, {}, true);
  EXPECT_EQ(plan.fallback, Fallback::kEmptyMap);
  expectFinite(plan);
  EXPECT_EQ(plan.steps.size(), 3u);
  const PlanStep straight = planner.straightStep(s, goal);
  EXPECT_NEAR((plan.steps[0].p_E - straight.p_E).norm(), 0.0, 1e-12);
  EXPECT_GT(straight.p_E.x(), 0.0);
  EXPECT_NEAR(straight.p_E.y(), 0.0, 1e-12);
}

TEST_F(PlannerTest, NoCovarianceAndBadInputsAreSafe) {
  Planner planner = make(3);
  std::vector<MapPoint> map = test::floorPatch(-1.5, 1.5, -1.5, 1.5, 0.15, 0.01);
  VehicleState s;
  s.p_E = {0, 0, 1};
  const Eigen::Vector3d goal(3, 0, 1);
  Plan plan = planner.plan(s, goal, map, false);
  EXPECT_EQ(plan.fallback, Fallback::kNoCovariance);
  expectFinite(plan);

  map[3].p_E.x() = NAN;
  map[7].cov_E(1, 1) = NAN;
  map[9].first_view_E = Eigen::Vector3d(NAN, 0, 1);
  plan = planner.plan(s, goal, map, true);
  EXPECT_EQ(plan.fallback, Fallback::kNone);
  expectFinite(plan);
  EXPECT_EQ(planner.rejectedPoints(), 3u);

  plan = planner.plan(s, Eigen::Vector3d(NAN, 0, 1), map, true);  // no goal: brake and hold
  EXPECT_EQ(plan.fallback, Fallback::kBadInput);
  expectFinite(plan);
  EXPECT_NEAR((plan.steps[0].p_E - s.p_E).norm(), 0.0, 1e-12);

  VehicleState bad = s;
  bad.v_E.y() = NAN;
  plan = planner.plan(bad, goal, map, true);
  EXPECT_EQ(plan.fallback, Fallback::kBadInput);
  EXPECT_TRUE(plan.steps.empty());  // nothing to plan from
}

// The chosen sequence is never worse than the straight one in the planner's own cost, always
// inside the box, and the executed step's (v, a) reach its point (carry-forward consistency).
TEST_F(PlannerTest, ChosenStepIsInsideTheBoxAndConsistent) {
  for (int horizon : {1, 3}) {
    Planner planner = make(horizon);
    const std::vector<MapPoint> map = test::floorPatch(-1.5, 1.5, -1.5, 1.5, 0.15, 0.01);
    VehicleState s;
    s.p_E = {1.2, 0.3, 1.0};
    s.v_E = {0.3, 0.05, 0.0};
    const Eigen::Vector3d goal(4, 0, 1);
    const Plan plan = planner.plan(s, goal, map, true);
    expectFinite(plan);
    EXPECT_EQ(plan.fallback, Fallback::kNone);
    EXPECT_EQ(plan.evaluations, planner.params().budget);
    const PlanStep& st = plan.steps[0];
    const double dt = planner.params().dt;
    EXPECT_TRUE(SearchBox::reachable(s.p_E, s.v_E, dt, 1.0, 0.5).contains(st.p_E, 1e-9));
    EXPECT_NEAR((s.p_E + s.v_E * dt + 0.5 * st.a_E * dt * dt - st.p_E).norm(), 0.0, 1e-12);
    EXPECT_NEAR((s.v_E + st.a_E * dt - st.v_E).norm(), 0.0, 1e-12);
    VehicleState s_copy = s;
    double straight_cost = 0;
    {
      Planner passive = make(horizon);
      const Plan p0 = passive.plan(s_copy, goal, map, false);  // the straight sequence's cost
      straight_cost = p0.cost;
    }
    EXPECT_LE(plan.cost, straight_cost + 1e-12);
  }
}

// With the goal term weighted down, the search picks the point of best predicted quality.
TEST_F(PlannerTest, PrefersBetterQualityWhenTheGoalTermIsWeak) {
  PlannerParams p;
  p.horizon = 1;
  p.goal_weight = 1e-6;
  p.time_budget = 10.0;
  Planner planner(p, cam_, test::mountR_SC(), test::mountP_SC());
  const std::vector<MapPoint> map = test::floorPatch(0.0, 5.0, 0.0, 1.0, 0.15, 0.01, 2, 1.0);
  VehicleState s;
  s.p_E = {2.2, -0.5, 1.0};
  s.v_E = {0.3, 0.0, 0.0};
  const Eigen::Vector3d goal(5.0, -0.5, 1.0);
  const Plan plan = planner.plan(s, goal, map, true);
  expectFinite(plan);
  const PlanStep straight = planner.straightStep(s, goal);
  const Quality q_straight = planner.qualityAt(attitudeFor(straight.a_E, 0.0), straight.p_E, map);
  EXPECT_LT(plan.steps[0].trace_cov, q_straight.trace);
}

// Kinematic closed loop beside a textured strip with the goal over bare floor: flying the
// straight line loses the texture (P* falls back to the prior, 27 m^2), the planner stays over
// the strip (the strip alone keeps p_t near 0.8, Tr(P*) near 5 m^2).
TEST_F(PlannerTest, KeepsTrackWhereTheStraightLineLosesIt) {
  const std::vector<MapPoint> map = test::floorPatch(-1.0, 6.0, 0.0, 1.0, 0.15, 0.01, 3, 1.0);
  const Eigen::Vector3d goal(4.0, -2.5, 1.0);
  double max_trace_active = 0, max_trace_passive = 0;
  for (bool active : {true, false}) {
    Planner planner = make(3);
    VehicleState s;
    s.p_E = {0.0, 0.5, 1.0};
    for (int k = 0; k < 150; ++k) {
      const Plan plan = planner.plan(s, goal, map, active);
      s.p_E = plan.steps[0].p_E;
      s.v_E = plan.steps[0].v_E;
      const double tr = planner.qualityAt(attitudeFor(plan.steps[0].a_E, 0.0), s.p_E, map).trace;
      (active ? max_trace_active : max_trace_passive) = std::max(active ? max_trace_active : max_trace_passive, tr);
    }
  }
  EXPECT_GT(max_trace_passive, 25.0);
  EXPECT_LT(max_trace_active, 10.0);
}

TEST_F(PlannerTest, DeadlineReturnsTheBestSoFar) {
  PlannerParams p;
  p.time_budget = 1e-9;
  Planner planner(p, cam_, test::mountR_SC(), test::mountP_SC());
  VehicleState s;
  s.p_E = {0, 0, 1};
  const Plan plan = planner.plan(s, {3, 0, 1}, test::floorPatch(-1.5, 1.5, -1.5, 1.5, 0.15, 0.01), true);
  EXPECT_TRUE(plan.deadline_hit);
  EXPECT_LT(plan.evaluations, p.budget);
  expectFinite(plan);
}

TEST_F(PlannerTest, ReachesAGoalWithoutOvershoot) {
  // Kinematic closed loop: executing each plan's first step reaches and holds the goal (with
  // the map dense enough for p_t = 1 there; else (6.2) trades goal distance for quality).
  PlannerParams p;
  p.time_budget = 10.0;
  p.quality.m_min = 5.0;
  p.quality.m_max = 30.0;
  Planner planner(p, cam_, test::mountR_SC(), test::mountP_SC());
  const std::vector<MapPoint> map = test::floorPatch(-3, 6, -3, 3, 0.2, 0.01);  // the goal well inside
  VehicleState s;
  s.p_E = {0, 0, 1};
  const Eigen::Vector3d goal(3, 0, 1);
  double max_x = 0;
  for (int k = 0; k < 100; ++k) {
    const Plan plan = planner.plan(s, goal, map, true);
    s.p_E = plan.steps[0].p_E;
    s.v_E = plan.steps[0].v_E;
    max_x = std::max(max_x, s.p_E.x());
  }
  EXPECT_LT((s.p_E - goal).norm(), 0.05);
  EXPECT_LT(max_x, goal.x() + 0.1);
  EXPECT_LT(s.v_E.norm(), 0.05);
}

}  // namespace
}  // namespace planning
}  // namespace monoquad
