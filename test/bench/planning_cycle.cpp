// Benchmark of the active-SLAM planner (issue 12): planning-cycle time with 2,000 map points
// and the default budget (HOO, and the grid and random baselines timed in the same run), and
// the evaluations HOO needs to reach the grid search's best cost, median over 100 random
// planning problems over the low_contrast world's carpets (config/worlds/low_contrast.yaml).
// Usage: bench_planning_cycle [config/active_planner.yaml]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <ctime>
#include <vector>

#include <Eigen/Geometry>

#include "monoquad/common/params.h"
#include "monoquad/common/random.h"
#include "monoquad/planning/planner.h"

using namespace monoquad;
using namespace monoquad::planning;
using Clock = std::chrono::steady_clock;

namespace {

struct Rect {
  double x0, y0, x1, y1;
};
// The textured regions of config/worlds/low_contrast.yaml: carpets A, B, runner, connectors.
const Rect kTextured[] = {{-1.5, -1.5, 1.5, 1.5}, {3.0, -1.0, 5.0, 1.0}, {-1.5, 2.2, 5.0, 3.0},
                          {0.3, 1.5, 1.1, 2.2}, {3.6, 1.0, 4.4, 2.2}};

std::vector<MapPoint> makeMap(int n, std::mt19937& rng) {
  std::vector<double> area;
  for (const Rect& r : kTextured) area.push_back((r.x1 - r.x0) * (r.y1 - r.y0));
  std::discrete_distribution<int> pick(area.begin(), area.end());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<MapPoint> map;
  for (int i = 0; i < n; ++i) {
    const Rect& r = kTextured[pick(rng)];
    MapPoint m;
    m.p_E = {r.x0 + u(rng) * (r.x1 - r.x0), r.y0 + u(rng) * (r.y1 - r.y0), 0.0};
    const double sigma = 0.005 + 0.01 * u(rng);
    m.cov_E = sigma * sigma * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d view = common::randomVector3(u, rng);
    m.first_view_E = m.p_E + Eigen::Vector3d(0.3 * (view.x() - 0.5), 0.3 * (view.y() - 0.5), 1.0 + 0.5 * view.z());
    map.push_back(m);
  }
  return map;
}

struct Problem {
  VehicleState state;
  Eigen::Vector3d goal;
};

std::vector<Problem> makeProblems(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Problem> out;
  for (int i = 0; i < n; ++i) {
    Problem p;
    p.state.p_E = {-1.5 + 6.5 * u(rng), -1.5 + 4.5 * u(rng), 1.0 + 0.8 * u(rng)};
    p.state.v_E = {0.8 * (u(rng) - 0.5), 0.8 * (u(rng) - 0.5), 0.2 * (u(rng) - 0.5)};
    p.state.yaw = 0.0;
    const double heading = 2 * M_PI * u(rng), dist = 1.0 + 3.0 * u(rng);
    p.goal = p.state.p_E + Eigen::Vector3d(dist * std::cos(heading), dist * std::sin(heading), 0.0);
    out.push_back(p);
  }
  return out;
}

// CPU time of this thread [ms]: the machine is shared, wall time measures the neighbours.
double threadMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

Eigen::Matrix3d mountR_SC() {  // config/airframe.urdf camera_joint
  return (Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

int main(int argc, char** argv) {
  // The package root from this file's path (test/bench/ below it).
  const std::string self = __FILE__;
  const std::string root = self.substr(0, self.rfind("/test/bench/"));
  const std::string config = argc > 1 ? argv[1] : root + "/config/active_planner.yaml";
  auto src = common::YamlParamSource::fromFile(config);
  common::ParamReader reader(src, "planner");
  const PlannerParams params = PlannerParams::fromParams(reader);
  auto cam_src = common::YamlParamSource::fromFile(root + "/config/camera.yaml");
  common::ParamReader cam_reader(cam_src);
  const vo::Camera camera = cameraFromParams(cam_reader);
  const Eigen::Vector3d p_SC(0, 0, -0.03);

  std::mt19937 rng(12);
  const std::vector<MapPoint> map = makeMap(2000, rng);
  const std::vector<Problem> problems = makeProblems(100, rng);
  std::printf("planning benchmark: %zu map points, %zu problems, budget %d, horizon %d, max_points %d (%s)\n",
              map.size(), problems.size(), params.budget, params.horizon, params.max_points, config.c_str());

  // 1. Cycle time of the whole default budget (the wall-time deadline set far off, so a loaded
  // machine does not cut the cycles short), each method 3 passes.
  PlannerParams full = params;
  full.time_budget = 1.0;
  Planner planner(full, camera, mountR_SC(), p_SC);
  for (SearchMethod m : {SearchMethod::kHoo, SearchMethod::kGrid, SearchMethod::kRandom}) {
    std::vector<double> ms, wall;
    int evals = 0, deadline_hits = 0;
    for (int pass = 0; pass < 3; ++pass) {
      for (const Problem& p : problems) {
        const auto t0 = Clock::now();
        const double c0 = threadMs();
        const Plan plan = planner.plan(p.state, p.goal, map, true, m, params.budget);
        ms.push_back(threadMs() - c0);
        wall.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        evals += plan.evaluations;
        deadline_hits += plan.deadline_hit;
      }
    }
    std::printf("  %-6s cycle CPU p50 %.3f ms  p99 %.3f ms  max %.3f ms; wall p50 %.3f p99 %.3f ms"
                " (mean %.0f evaluations, %d of %zu hit the %.0f ms wall deadline)\n",
                searchMethodName(m), percentile(ms, 0.5), percentile(ms, 0.99), percentile(ms, 1.0),
                percentile(wall, 0.5), percentile(wall, 0.99),
                static_cast<double>(evals) / ms.size(), deadline_hits, ms.size(), 1e3 * full.time_budget);
  }

  // 2. Evaluations HOO needs to reach the grid's best cost (no deadline). The grid is only
  // meaningful over one step (3-D; over 3N dimensions it has 1 point per axis below 2^(3N)
  // evaluations): one step with the default budget and with 5^3 and 6^3 grid points. Then HOO
  // against random sampling with the default horizon and budget.
  const int kGridBudgets[] = {params.budget, 126, 217};  // +1: the straight step
  for (int budget : kGridBudgets) {
    PlannerParams p = params;
    p.horizon = 1;
    p.budget = budget;
    p.time_budget = 60.0;
    Planner pl(p, camera, mountR_SC(), p_SC);
    std::vector<double> ratio;
    int reached = 0, grid_evals = 0;
    for (const Problem& pr : problems) {
      const Plan grid = pl.plan(pr.state, pr.goal, map, true, SearchMethod::kGrid, budget);
      const Plan hoo = pl.plan(pr.state, pr.goal, map, true, SearchMethod::kHoo, budget);
      grid_evals = grid.evaluations;
      const double target = grid.cost + 1e-12 * std::abs(grid.cost);
      int n = 0;
      while (n < static_cast<int>(hoo.best_after.size()) && hoo.best_after[n] > target) ++n;
      const bool ok = n < static_cast<int>(hoo.best_after.size());
      reached += ok;
      ratio.push_back(ok ? static_cast<double>(grid.evaluations) / (n + 1) : 0.0);
    }
    std::printf("  one step, grid %3d evaluations: HOO reaches the grid's best in %d of %zu problems,"
                " median grid/HOO evaluations %.1fx\n",
                grid_evals, reached, problems.size(), percentile(ratio, 0.5));
  }
  {
    PlannerParams p = params;
    p.time_budget = 60.0;
    Planner pl(p, camera, mountR_SC(), p_SC);
    std::vector<double> diff;
    int better = 0;
    for (const Problem& pr : problems) {
      const Plan hoo = pl.plan(pr.state, pr.goal, map, true, SearchMethod::kHoo, p.budget);
      const Plan rnd = pl.plan(pr.state, pr.goal, map, true, SearchMethod::kRandom, p.budget);
      diff.push_back(hoo.cost - rnd.cost);
      better += hoo.cost <= rnd.cost;
    }
    std::printf("  horizon %d, budget %d: HOO's best cost <= random's in %d of %zu problems,"
                " median HOO - random %.2e m^2\n",
                p.horizon, p.budget, better, problems.size(), percentile(diff, 0.5));
  }
  return 0;
}
