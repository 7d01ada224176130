#include <gtest/gtest.h>

#include <cmath>
#include <dirent.h>

#include "monoquad/common/params.h"
#include "monoquad/common/constants.h"
#include "monoquad/control/setpoint_script.h"

using namespace monoquad;
using namespace monoquad::control;

namespace {
// Finite differences of p and v agree with v and a: the feed-forward is consistent.
void expectConsistent(const SetpointScript& s, double v_tol, double a_tol) {
  const double h = 1e-4;
  for (double t = 0.0; t < s.duration(); t += 0.01) {
    const PositionSetpoint a = s.at(t), b = s.at(t + h);
    ASSERT_LT(((b.p_E - a.p_E) / h - 0.5 * (a.v_E + b.v_E)).norm(), v_tol) << t;
    ASSERT_LT(((b.v_E - a.v_E) / h - 0.5 * (a.a_E + b.a_E)).norm(), a_tol) << t;
  }
}
}  // namespace

TEST(SmoothProfile, RestToRestWithCruise) {
  const SmoothProfile p(2.0, 0.5, 1.0);
  EXPECT_NEAR(p.duration(), 5.0, 1e-12);
  double s, v, a;
  p.sample(2.5, s, v, a);
  EXPECT_NEAR(s, 1.0, 1e-12);
  EXPECT_NEAR(v, 0.5, 1e-12);
  p.sample(5.0, s, v, a);
  EXPECT_NEAR(s, 2.0, 1e-12);
  EXPECT_EQ(v, 0.0);
  // Short segment: no cruise, still rest to rest.
  const SmoothProfile q(0.2, 0.5, 1.0);
  EXPECT_NEAR(q.duration(), 2.0, 1e-12);
  q.sample(2.0, s, v, a);
  EXPECT_NEAR(s, 0.2, 1e-12);
}

TEST(SetpointScript, BlendedSquareIsSmoothAndStaysNearTheSquare) {
  SetpointScript s;
  s.setWaypoints({{0, 0, 0.5, 0}, {2, 0, 0.5, 0}, {2, 2, 0.5, 0}, {0, 2, 0.5, 0}, {0, 0, 0.5, 1}}, 0.5, 1.0, true);
  s.setEndHold(2.0);
  expectConsistent(s, 1e-3, 1e-2);
  double vmax = 0.0, amax = 0.0;
  for (double t = 0.0; t <= s.duration(); t += 0.01) {
    const PositionSetpoint p = s.at(t);
    vmax = std::max(vmax, p.v_E.norm());
    amax = std::max(amax, p.a_E.norm());
    // On the square's sides or cutting a corner by at most the ramp distance (0.25 m).
    const double dx = std::min(std::abs(p.p_E.x()), std::abs(p.p_E.x() - 2.0));
    const double dy = std::min(std::abs(p.p_E.y()), std::abs(p.p_E.y() - 2.0));
    if (t > 3.0) {
      EXPECT_LT(std::min(dx, dy), 0.26) << t;
    }
  }
  EXPECT_LE(vmax, 0.5 + 1e-9);
  EXPECT_LT(amax, 1.2);
  EXPECT_LT((s.at(s.duration()).p_E - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-9);
  EXPECT_EQ(s.at(s.duration()).v_E.norm(), 0.0);
}

TEST(SetpointScript, Figure8AroundTheLastWaypoint) {
  SetpointScript s;
  s.setWaypoints({{0, 0, 0.5, 1.0}}, 0.25, 1.0, true);
  s.setPattern(SetpointScript::Pattern::kFigure8, 1.0, 1.0, 10.0, 2.0, 3.0);
  expectConsistent(s, 1e-3, 1e-2);
  EXPECT_LT((s.at(s.duration()).p_E - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-9);
}

// Circle of radius 1 m at 0.5 m/s (period 4 pi s): on the circle, at the cruise speed, back at
// the start at rest.
TEST(SetpointScript, CircleFromTheLastWaypoint) {
  SetpointScript s;
  s.setWaypoints({{0, 0, 0.5, 1.0}}, 0.25, 1.0, true);
  s.setPattern(SetpointScript::Pattern::kCircle, 1.0, 1.0, 4.0 * common::kPi, 2.0, 2.0);
  expectConsistent(s, 1e-3, 1e-2);
  const Eigen::Vector3d centre(-1.0, 0.0, 0.5);
  double vmax = 0.0;
  for (double t = 5.0; t < s.duration(); t += 0.05) {
    const PositionSetpoint p = s.at(t);
    EXPECT_NEAR((p.p_E - centre).norm(), 1.0, 1e-9) << t;
    vmax = std::max(vmax, p.v_E.norm());
  }
  EXPECT_NEAR(vmax, 0.5, 1e-6);
  EXPECT_LT((s.at(s.duration()).p_E - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-9);
  EXPECT_EQ(s.at(s.duration()).v_E.norm(), 0.0);
}

TEST(SetpointScript, EveryMissionFileLoads) {
  const std::string dir = std::string(MONOQUAD_SOURCE_DIR) + "/config/missions";
  DIR* d = opendir(dir.c_str());
  ASSERT_NE(d, nullptr);
  int n = 0;
  for (dirent* e = readdir(d); e; e = readdir(d)) {
    const std::string f = e->d_name;
    if (f.size() < 6 || f.substr(f.size() - 5) != ".yaml") continue;
    auto src = common::YamlParamSource::fromFile(dir + "/" + f);
    common::ParamReader r(src);
    const SetpointScript s = SetpointScript::load(r);
    EXPECT_EQ(s.name() + ".yaml", f);
    EXPECT_GT(s.duration(), 10.0) << f;
    expectConsistent(s, 2e-3, 2e-2);
    ++n;
  }
  closedir(d);
  EXPECT_GE(n, 6);
}

TEST(SetpointScript, BadWaypointListIsNamed) {
  auto src = common::YamlParamSource::fromString("mission: {name: x, waypoints: [0, 0, 1]}");
  common::ParamReader r(src);
  try {
    SetpointScript::load(r);
    FAIL();
  } catch (const common::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("mission/waypoints"), std::string::npos);
  }
}
