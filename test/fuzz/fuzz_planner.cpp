// Map points (and the vehicle state and goal) into the active planner: any map, including
// oversized ones and points with NaN or negative covariances, gives a finite plan.
#include <vector>

#include <Eigen/Core>

#include "fuzz_input.h"
#include "monoquad/planning/planner.h"

using monoquad::fuzz::FuzzInput;
using monoquad::fuzz::require;
namespace planning = monoquad::planning;

namespace {
constexpr int kMaxCycles = 4;
constexpr int kMaxPoints = 3000;  // beyond params.max_points: the thinning is exercised too

// The tree's downward camera (config/camera.yaml's size and lens; a fixed one: the camera is
// configuration, not input).
monoquad::vo::Camera camera() {
  monoquad::vo::CameraInfo info;
  info.width = 320;
  info.height = 240;
  info.K = {160, 0, 159.5, 0, 160, 119.5, 0, 0, 1};
  info.distortion_model = "equidistant";
  info.D = {0, 0, 0, 0};
  return monoquad::vo::Camera::fromInfo(info);
}

Eigen::Vector3d vec(FuzzInput& in, double lo, double hi) {
  return Eigen::Vector3d(in.number(lo, hi), in.number(lo, hi), in.number(lo, hi));
}
}  // namespace

MONOQUAD_FUZZ_TARGET(planner) {
  FuzzInput in(data, size);
  planning::PlannerParams params;
  params.time_budget = 1e3;  // the evaluation budget alone ends a cycle: the input decides the run
  static const monoquad::vo::Camera cam = camera();
  const Eigen::Matrix3d R_SC = Eigen::Vector3d(1, -1, -1).asDiagonal();  // looking down
  planning::Planner planner(params, cam, R_SC, Eigen::Vector3d(0, 0, -0.05));
  for (int cycle = 0; cycle < kMaxCycles && !in.done(); ++cycle) {
    planning::VehicleState state;
    state.p_E = vec(in, -3, 3);
    state.v_E = vec(in, -1, 1);
    state.yaw = in.number(-4, 4);
    const Eigen::Vector3d goal = vec(in, -5, 5);
    std::vector<planning::MapPoint> map(in.u16() % (kMaxPoints + 1));
    const bool fill = in.flag();  // else every point repeats the first one (a degenerate map)
    for (std::size_t i = 0; i < map.size() && (i == 0 || fill) && !in.done(); ++i) {
      map[i].p_E = vec(in, -5, 5);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) map[i].cov_E(r, c) = r == c ? in.number(-1e-3, 0.05) : in.number(-0.01, 0.01);
      }
      if (in.flag()) map[i].first_view_E = vec(in, -5, 5);
    }
    if (!fill && !map.empty()) {
      for (auto& p : map) p = map.front();
    }
    const auto method = static_cast<planning::SearchMethod>(in.u8() % 3);
    const planning::Plan plan = planner.plan(state, goal, map, in.flag(), method, 2 + in.u8() % 30);
    for (const auto& s : plan.steps) {
      require(s.p_E.allFinite() && s.v_E.allFinite() && s.a_E.allFinite(), "plan step finite");
      require(std::isfinite(s.trace_cov) && s.trace_cov >= 0.0, "plan step covariance trace finite");
    }
    require(plan.fallback == planning::Fallback::kBadInput || !plan.steps.empty(), "a plan has steps");
  }
  return 0;
}
