#include <cmath>

#include <gtest/gtest.h>

#include "monoquad/planning/search.h"

namespace monoquad {
namespace planning {
namespace {

// cost_lo: the function's lower bound, so rewards span (0, 1].
SearchOptions options(int dims, int budget, double cost_lo = 0.0) {
  SearchOptions o;
  o.dims = dims;
  o.budget = budget;
  o.cost_lo = cost_lo;
  o.cost_scale = 0.5;
  return o;
}

TEST(SearchBox, AtRestIsTheSmallerOfBothLimits) {
  const Eigen::Vector3d p(1, 2, 3);
  const double dt = 0.2;
  SearchBox b = SearchBox::reachable(p, Eigen::Vector3d::Zero(), dt, 1.0, 0.5);  // a: 0.02, v: 0.1
  EXPECT_NEAR((b.hi - p - Eigen::Vector3d::Constant(0.02)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((p - b.lo - Eigen::Vector3d::Constant(0.02)).norm(), 0.0, 1e-12);
  b = SearchBox::reachable(p, Eigen::Vector3d::Zero(), dt, 10.0, 0.5);  // a: 0.2, v: 0.1
  EXPECT_NEAR((b.hi - p - Eigen::Vector3d::Constant(0.1)).norm(), 0.0, 1e-12);
}

// Every point of the box keeps (6.4)'s acceleration and the mean speed within limits per
// axis; a velocity beyond v_max leaves only the full-braking point on that axis.
TEST(SearchBox, PointsRespectTheLimits) {
  const double dt = 0.2, a_max = 2.0, v_max = 0.6;
  for (const Eigen::Vector3d v : {Eigen::Vector3d(0.3, -0.5, 0.0), Eigen::Vector3d(0.55, 0.0, -0.2),
                                  Eigen::Vector3d(0.9, -0.2, 0.0)}) {
    const Eigen::Vector3d p(0.1, 0.2, 1.0);
    const SearchBox b = SearchBox::reachable(p, v, dt, a_max, v_max);
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d u(c & 1, (c >> 1) & 1, (c >> 2) & 1);
      const Eigen::Vector3d x = b.at(u);
      const Eigen::Vector3d a = (2 * (x - p) - 2 * v * dt) / (dt * dt);
      for (int i = 0; i < 3; ++i) {
        EXPECT_LE(std::abs(a[i]), a_max + 1e-9);
        if (std::abs(v[i]) <= v_max) EXPECT_LE(std::abs(x[i] - p[i]), v_max * dt + 1e-9);
      }
    }
    if (v.x() > v_max + 0.5 * a_max * dt) {
      EXPECT_EQ(b.lo.x(), b.hi.x());
      EXPECT_NEAR(b.lo.x(), p.x() + v.x() * dt - 0.5 * a_max * dt * dt, 1e-12);
    }
  }
}

TEST(Search, MethodNames) {
  for (auto m : {SearchMethod::kHoo, SearchMethod::kGrid, SearchMethod::kRandom}) {
    EXPECT_EQ(searchMethodFromName(searchMethodName(m)), m);
  }
  EXPECT_FALSE(searchMethodFromName("nope"));
}

TEST(Search, GridAndRandomUseTheBudget) {
  Searcher s(HooParams(), 200);
  const auto f = [](const SearchPoint& u) { return (u.array() - 0.4).square().sum(); };
  SearchResult g = s.search(SearchMethod::kGrid, options(3, 130), f);
  EXPECT_EQ(g.evaluations, 125);  // 5^3
  EXPECT_NEAR(g.best_cost, 0.03, 1e-12);  // cell centres 0.1, 0.3, ...: 0.1 off on each axis
  SearchResult r = s.search(SearchMethod::kRandom, options(3, 130), f);
  EXPECT_EQ(r.evaluations, 130);
}

// A smooth bowl: HOO ends next to the optimum and beats random sampling.
TEST(Hoo, FindsTheMinimumOfASmoothFunction) {
  Searcher s(HooParams(), 300);
  const Eigen::Vector3d opt(0.71, 0.23, 0.48);
  const auto f = [&](const SearchPoint& u) { return (u - opt).squaredNorm(); };
  const SearchResult h = s.search(SearchMethod::kHoo, options(3, 300), f);
  EXPECT_EQ(h.evaluations, 300);
  EXPECT_LT((h.best - opt).norm(), 0.05);
  const SearchResult r = s.search(SearchMethod::kRandom, options(3, 300), f);
  EXPECT_LT(h.best_cost, r.best_cost);
}

// A broad bowl with a narrow well (width 0.02) between grid points: the grid's 125 points miss
// the well, HOO's refinement of the bowl's best region finds it.
TEST(Hoo, FindsANarrowOptimumTheGridMisses) {
  const Eigen::Vector3d well(0.2, 0.2, 0.2);  // midway between grid points 0.1 and 0.3
  const auto f = [&](const SearchPoint& u) {
    const double d2 = (u - well).squaredNorm();
    return 0.5 * d2 - std::exp(-d2 / (2 * 0.02 * 0.02));
  };
  Searcher s(HooParams(), 300);
  const SearchResult g = s.search(SearchMethod::kGrid, options(3, 125), f);
  const SearchResult h = s.search(SearchMethod::kHoo, options(3, 125, -1.0), f);
  EXPECT_GT(g.best_cost, -0.01);  // the grid never sees the well
  EXPECT_LT(h.best_cost, -0.5);   // HOO lands in it
}

TEST(Hoo, OneDimensionalAndHistory) {
  Searcher s(HooParams(), 64);
  SearchOptions o = options(1, 64);
  o.record_history = true;
  const auto f = [](const SearchPoint& u) { return std::abs(u[0] - 0.8123); };
  const SearchResult h = s.search(SearchMethod::kHoo, o, f);
  ASSERT_EQ(h.best_after.size(), 64u);
  for (std::size_t i = 1; i < h.best_after.size(); ++i) EXPECT_LE(h.best_after[i], h.best_after[i - 1]);
  EXPECT_LT(h.best_cost, 0.005);
}

TEST(Hoo, DeterministicForASeedAndBudgetCapped) {
  Searcher s(HooParams(), 50);
  const auto f = [](const SearchPoint& u) { return std::sin(7 * u[0]) + std::cos(5 * u[1]) + u[2]; };
  const SearchResult a = s.search(SearchMethod::kHoo, options(3, 80), f);
  const SearchResult b = s.search(SearchMethod::kHoo, options(3, 80), f);
  EXPECT_EQ(a.evaluations, 50);  // the tree holds max_budget evaluations
  EXPECT_EQ(a.best, b.best);
}

TEST(Hoo, DeadlineReturnsTheBestSoFar) {
  Searcher s(HooParams(), 100);
  SearchOptions o = options(3, 100);
  o.deadline = std::chrono::steady_clock::now();  // already passed
  const auto f = [](const SearchPoint& u) { return u.sum(); };
  const SearchResult h = s.search(SearchMethod::kHoo, o, f);
  EXPECT_TRUE(h.deadline_hit);
  EXPECT_EQ(h.evaluations, 1);
  EXPECT_TRUE(std::isfinite(h.best_cost));
}

}  // namespace
}  // namespace planning
}  // namespace monoquad
