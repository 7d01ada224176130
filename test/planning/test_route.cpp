#include <cmath>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "monoquad/planning/route.h"
#include "test_planning_helpers.h"

namespace monoquad {
namespace planning {
namespace {

// The low_contrast world's layout (config/worlds/low_contrast.yaml), the floor at z = 0.
bool lowContrastTexture(double x, double y) {
  const auto in = [&](double x0, double y0, double x1, double y1) { return x >= x0 && x <= x1 && y >= y0 && y <= y1; };
  return in(-1.5, -1.5, 1.5, 1.5) || in(3.0, -1.0, 5.0, 1.0) || in(-1.5, 2.2, 5.0, 3.0) || in(0.3, 1.5, 1.1, 2.2) ||
         in(3.6, 1.0, 4.4, 2.2);
}

class RouteTest : public ::testing::Test {
 protected:
  RouteTest() : cam_(test::defaultFisheye()) {}
  // Level views at `height` over a lattice covering [x0, x1] x [y0, y1], each given the points
  // of the textured ground a pinhole of the same K sees (a 0.15 m grid: the VO emulator's map,
  // which covers less than the fisheye's image).
  void observeWorld(RouteMap& route, double x0, double x1, double y0, double y1, double height) {
    QualityModel model(QualityParams(), cam_, test::mountR_SC(), test::mountP_SC());
    std::vector<MapPoint> floor;
    for (double x = -3.0; x <= 7.0; x += 0.15) {
      for (double y = -3.0; y <= 5.0; y += 0.15) {
        if (!lowContrastTexture(x, y)) continue;
        MapPoint m;
        m.p_E = {x, y, 0.0};
        floor.push_back(m);
      }
    }
    for (double x = x0; x <= x1 + 1e-9; x += 0.5) {
      for (double y = y0; y <= y1 + 1e-9; y += 0.5) {
        const CameraPose pose = model.cameraPose(Eigen::Matrix3d::Identity(), {x, y, height});
        std::vector<MapPoint> seen;
        for (const MapPoint& m : floor) {
          const Eigen::Vector3d l_C = pose.R_EC.transpose() * (m.p_E - pose.p_EC);
          if (l_C.z() > 0 && std::abs(cam_.fx() * l_C.x() / l_C.z()) < 0.5 * cam_.width() &&
              std::abs(cam_.fy() * l_C.y() / l_C.z()) < 0.5 * cam_.height()) {
            seen.push_back(m);
          }
        }
        route.observe(pose, seen);
      }
    }
  }
  RouteMap make(const RouteParams& p = RouteParams()) { return RouteMap(p, cam_, test::mountR_SC()); }
  vo::Camera cam_;
};

TEST_F(RouteTest, WithoutGroundTheCarrotIsTheGoal) {
  RouteMap route = make();
  const Route r = route.plan({0, 0, 2}, {4, 0.5, 2}, 0.0);
  EXPECT_FALSE(r.planned);
  EXPECT_FALSE(route.trackShareAt({0, 0}));
  EXPECT_NEAR((r.carrot - Eigen::Vector3d(4, 0.5, 2)).norm(), 0.0, 1e-12);
}

TEST_F(RouteTest, UnknownGroundGivesTheStraightLine) {
  RouteMap route = make();
  observeWorld(route, 0.0, 0.0, 0.0, 0.0, 2.0);  // one view of carpet A: the rest is unknown
  ASSERT_TRUE(route.groundZ());
  EXPECT_NEAR(*route.groundZ(), 0.0, 1e-12);
  const Eigen::Vector3d goal(-4, 0, 2);  // away from everything seen
  const Route r = route.plan({0, 0, 2}, goal, 0.0);
  ASSERT_TRUE(r.planned);
  EXPECT_LT(r.length, 4.0 * 1.05);
  EXPECT_NEAR(r.carrot.y(), 0.0, 0.2);
  EXPECT_NEAR(r.carrot.x(), -RouteParams().lookahead, 0.2);
  EXPECT_EQ(r.carrot.z(), 2.0);
  // Ground never seen counts as unknown_share.
  ASSERT_TRUE(route.trackShareAt({-3.5, 0.0}));
  EXPECT_NEAR(*route.trackShareAt({-3.5, 0.0}), RouteParams().unknown_share, 1e-9);
  EXPECT_GT(*route.trackShareAt({0.0, 0.0}), 0.3);
  EXPECT_FALSE(route.trackShareAt({-20.0, 0.0}));  // outside the window
}

// Thesis figure 6.1 in the low_contrast world at 2 m: the straight line from carpet A to carpet
// B crosses 1.5 m of bare floor; the route turns north, where the runner stays in view, and is
// at most 40 % longer.
TEST_F(RouteTest, GoesRoundTheBareFloorWhereTheViewKeepsTexture) {
  RouteMap route = make();
  observeWorld(route, -1.5, 5.0, -1.5, 3.0, 2.0);
  EXPECT_GT(route.texturedCells(), 100);
  EXPECT_GT(route.bareCells(), 50);
  const double h = 2.0;
  EXPECT_GT(route.predictedShare({0.0, 0.0}, h, 0.0), 0.8);
  const double gap = route.predictedShare({2.25, 0.25}, h, 0.0);
  const Eigen::Vector3d start(0, 0, h), goal(4, 0.5, h);
  const Route r = route.plan(start, goal, 0.0);
  ASSERT_TRUE(r.planned);
  EXPECT_GT(r.min_share, gap);
  EXPECT_GE(r.min_share, RouteParams().min_share);
  double y_max = -1e9;
  for (const Eigen::Vector2d& p : r.points) {
    if (p.x() > 1.7 && p.x() < 2.8) y_max = std::max(y_max, p.y());
  }
  EXPECT_GT(y_max, 0.8);  // crosses the gap north of the straight line
  const double straight = (goal - start).head<2>().norm();
  EXPECT_GT(r.length, straight);
  EXPECT_LT(r.length, 1.4 * straight);
  // The view shares the local search keeps track by: the carpet, the gap.
  EXPECT_GT(*route.trackShareAt({0.0, 0.0}), 0.8);
  EXPECT_LT(*route.trackShareAt({2.25, 0.25}), RouteParams().min_share);
  // The carrot: on the route, lookahead along it.
  EXPECT_NEAR((r.carrot.head<2>() - start.head<2>()).norm(), RouteParams().lookahead, 0.15);
  EXPECT_EQ(r.carrot.z(), h);
  // Close to the goal the carrot is the goal.
  const Route near = route.plan({3.9, 0.4, h}, goal, 0.0);
  EXPECT_NEAR((near.carrot - goal).norm(), 0.0, 1e-12);
  // clear() forgets everything.
  route.clear();
  EXPECT_FALSE(route.plan(start, goal, 0.0).planned);
}

TEST_F(RouteTest, NonFiniteInputsKeepTheGoal) {
  RouteMap route = make();
  observeWorld(route, 0.0, 0.0, 0.0, 0.0, 2.0);
  const Route r = route.plan({NAN, 0, 2}, {4, 0, 2}, 0.0);
  EXPECT_FALSE(r.planned);
  EXPECT_TRUE(r.carrot.allFinite());
}

}  // namespace
}  // namespace planning
}  // namespace monoquad
