// Search over the next trajectory point (thesis 6.4): the a_max / v_max box (6.17 to 6.21) and
// three optimisers with the same evaluation budget on the unit cube [0, 1]^D: HOO, the
// spatial Monte-Carlo tree search of Algorithm 1 (6.22, 6.23; Bubeck et al. 2011, "X-armed
// bandits"), a grid and uniform random sampling (the baselines). All minimise a cost; HOO
// maximises the bounded reward r = 1 / (1 + max(0, C - C_lo) / C_scale) in (0, 1] (the thesis
// writes (6.22) for a reward but feeds it the cost: DESIGN.md's list of slips).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/params.h"

namespace monoquad {
namespace planning {

constexpr int kMaxSearchDims = 15;  // 3 coordinates x up to 5 steps of look-ahead
using SearchPoint = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSearchDims, 1>;  // no heap

// thesis (6.20), (6.21): the axis-aligned box around the points reachable in dt with at most
// a_max and v_max per axis from position p and velocity v. Where the velocity already
// exceeds what one step can bring back within v_max, the box is the full-braking point.
struct SearchBox {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();

  static SearchBox reachable(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double dt, double a_max,
                             double v_max);
  Eigen::Vector3d at(const Eigen::Vector3d& u) const { return lo + u.cwiseProduct(hi - lo); }
  Eigen::Vector3d clamp(const Eigen::Vector3d& x) const { return x.cwiseMax(lo).cwiseMin(hi); }
  bool contains(const Eigen::Vector3d& x, double tol = 1e-12) const;
};

enum class SearchMethod { kHoo, kGrid, kRandom };
std::optional<SearchMethod> searchMethodFromName(const std::string& name);
const char* searchMethodName(SearchMethod method);

struct HooParams {
  double nu1 = 0.03;        // v1 of (6.22): smoothness at the root, in reward units
  double rho = 0.0;         // rho of (6.22); 0: 2^(-1/D), the diameter halving of the split
  double exploration = 0.0; // factor on sqrt(2 ln i / v): 1 = Bubeck's bound for noisy rewards; the cost here is deterministic
  bool sample_centre = true;  // the action of a node: its centre, or a uniform point in it (thesis)

  // Names under `prefix` ("hoo/").
  static HooParams fromParams(common::ParamReader& reader, const std::string& prefix);
};

struct SearchOptions {
  int dims = 3;
  int budget = 100;                   // evaluations
  double cost_lo = 0.0;               // reward transform (HOO only)
  double cost_scale = 1.0;
  std::optional<std::chrono::steady_clock::time_point> deadline;  // return the best so far
  std::uint32_t seed = 1;
  bool record_history = false;        // SearchResult::best_after
  // Cost of the cube's centre, already known: HOO with sample_centre takes it as the root's
  // action without evaluating it again (not counted).
  std::optional<double> centre_cost;
};

struct SearchResult {
  SearchPoint best;
  double best_cost = 0.0;
  int evaluations = 0;
  bool deadline_hit = false;
  std::vector<double> best_after;  // best cost after each evaluation (record_history)
};

using CostFunction = std::function<double(const SearchPoint& u)>;

// Optimisers with their storage allocated once (tree nodes for `max_budget` evaluations);
// search() allocates nothing while budget <= max_budget and history is off.
class Searcher {
 public:
  Searcher(const HooParams& hoo, int max_budget);
  SearchResult search(SearchMethod method, const SearchOptions& options, const CostFunction& cost);

 private:
  struct Node {
    SearchPoint lo, hi;
    int depth = 0;
    int parent = -1;
    int child[2] = {-1, -1};
    int visits = 0;
    double reward_sum = 0.0;
    double b_value = 0.0;
  };
  void runHoo(const SearchOptions& o, const CostFunction& cost, SearchResult& r);
  void runGrid(const SearchOptions& o, const CostFunction& cost, SearchResult& r);
  void runRandom(const SearchOptions& o, const CostFunction& cost, SearchResult& r);
  // Evaluates, keeps the best; false once the deadline has passed (after this evaluation).
  bool record(const SearchOptions& o, const CostFunction& cost, const SearchPoint& u, SearchResult& r,
              double& c);

  HooParams hoo_;
  int max_budget_;
  std::vector<Node> nodes_;
  std::mt19937 rng_;
};

}  // namespace planning
}  // namespace monoquad
