#include "monoquad/planning/search.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace monoquad {
namespace planning {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

// thesis (6.17) to (6.21)
SearchBox SearchBox::reachable(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double dt, double a_max,
                               double v_max) {
  const Eigen::Vector3d coast = p + v * dt;
  const double da = 0.5 * a_max * dt * dt, dv = v_max * dt;
  SearchBox b;
  for (int i = 0; i < 3; ++i) {
    b.hi[i] = std::min(coast[i] + da, p[i] + dv);  // (6.20)
    b.lo[i] = std::max(coast[i] - da, p[i] - dv);  // (6.21)
    if (b.lo[i] > b.hi[i]) {
      // S_a and S_v do not meet along this axis: brake as hard as a_max allows.
      b.lo[i] = b.hi[i] = v[i] > 0 ? coast[i] - da : coast[i] + da;
    }
  }
  return b;
}

bool SearchBox::contains(const Eigen::Vector3d& x, double tol) const {
  return (x.array() >= lo.array() - tol).all() && (x.array() <= hi.array() + tol).all();
}

std::optional<SearchMethod> searchMethodFromName(const std::string& name) {
  if (name == "hoo") return SearchMethod::kHoo;
  if (name == "grid") return SearchMethod::kGrid;
  if (name == "random") return SearchMethod::kRandom;
  return std::nullopt;
}

const char* searchMethodName(SearchMethod method) {
  switch (method) {
    case SearchMethod::kHoo: return "hoo";
    case SearchMethod::kGrid: return "grid";
    case SearchMethod::kRandom: return "random";
  }
  return "";
}

HooParams HooParams::fromParams(common::ParamReader& reader, const std::string& prefix) {
  HooParams p;
  p.nu1 = reader.getDouble(prefix + "nu1", p.nu1, common::Range::positive());
  p.rho = reader.getDouble(prefix + "rho", p.rho, {0.0, 1.0, false, true});
  p.exploration = reader.getDouble(prefix + "exploration", p.exploration, common::Range::nonNegative());
  p.sample_centre = reader.getBool(prefix + "sample_centre", p.sample_centre);
  return p;
}

Searcher::Searcher(const HooParams& hoo, int max_budget)
    : hoo_(hoo), max_budget_(std::max(1, max_budget)), nodes_(2 * static_cast<std::size_t>(max_budget_) + 3) {}

SearchResult Searcher::search(SearchMethod method, const SearchOptions& o, const CostFunction& cost) {
  SearchResult r;
  r.best = SearchPoint::Constant(o.dims, 0.5);
  r.best_cost = kInf;
  if (o.record_history) r.best_after.reserve(o.budget);
  rng_.seed(o.seed);
  switch (method) {
    case SearchMethod::kHoo: runHoo(o, cost, r); break;
    case SearchMethod::kGrid: runGrid(o, cost, r); break;
    case SearchMethod::kRandom: runRandom(o, cost, r); break;
  }
  return r;
}

bool Searcher::record(const SearchOptions& o, const CostFunction& cost, const SearchPoint& u, SearchResult& r,
                      double& c) {
  c = cost(u);
  ++r.evaluations;
  if (c < r.best_cost) {
    r.best_cost = c;
    r.best = u;
  }
  if (o.record_history) r.best_after.push_back(r.best_cost);
  if (o.deadline && std::chrono::steady_clock::now() >= *o.deadline) {
    r.deadline_hit = true;
    return false;
  }
  return true;
}

// Algorithm 1 with (6.22), (6.23), as HOO (Bubeck et al. 2011): descend along the larger
// B-value to a node never sampled, sample a point in it, back up the reward, split the node in
// two along its longest side (the thesis picks the axis at random), recompute the B-values.
void Searcher::runHoo(const SearchOptions& o, const CostFunction& cost, SearchResult& r) {
  int budget = std::min(o.budget, max_budget_);
  const double rho = hoo_.rho > 0 ? hoo_.rho : std::pow(2.0, -1.0 / o.dims);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Node& root = nodes_[0];
  root = Node();
  root.lo = SearchPoint::Zero(o.dims);
  root.hi = SearchPoint::Ones(o.dims);
  root.b_value = kInf;
  int n_nodes = 1;
  SearchPoint u(o.dims);
  for (int i = 1; i <= budget; ++i) {
    int idx = 0;
    while (nodes_[idx].child[0] >= 0) {
      const Node& n = nodes_[idx];
      const double b0 = nodes_[n.child[0]].b_value, b1 = nodes_[n.child[1]].b_value;
      idx = b0 > b1 ? n.child[0] : b1 > b0 ? n.child[1] : n.child[rng_() & 1u];  // ties at random
    }
    Node& leaf = nodes_[idx];
    for (int d = 0; d < o.dims; ++d) {
      const double t = hoo_.sample_centre ? 0.5 : unit(rng_);
      u[d] = leaf.lo[d] + t * (leaf.hi[d] - leaf.lo[d]);
    }
    double c;
    bool go_on = true;
    if (idx == 0 && hoo_.sample_centre && o.centre_cost) {
      c = *o.centre_cost;
      if (c < r.best_cost) {
        r.best_cost = c;
        r.best = u;
      }
      ++budget;  // not an evaluation
    } else {
      go_on = record(o, cost, u, r, c);
    }
    const double reward = 1.0 / (1.0 + std::max(0.0, c - o.cost_lo) / o.cost_scale);
    for (int k = idx; k >= 0; k = nodes_[k].parent) {
      ++nodes_[k].visits;
      nodes_[k].reward_sum += reward;
    }
    if (!go_on) return;
    int axis = 0;
    for (int d = 1; d < o.dims; ++d) {
      if (leaf.hi[d] - leaf.lo[d] > leaf.hi[axis] - leaf.lo[axis]) axis = d;
    }
    const double mid = 0.5 * (leaf.lo[axis] + leaf.hi[axis]);
    for (int side = 0; side < 2; ++side) {
      Node& c_node = nodes_[n_nodes];
      c_node = Node();
      c_node.lo = leaf.lo;
      c_node.hi = leaf.hi;
      (side == 0 ? c_node.hi : c_node.lo)[axis] = mid;
      c_node.depth = leaf.depth + 1;
      c_node.parent = idx;
      c_node.b_value = kInf;
      leaf.child[side] = n_nodes++;
    }
    // Children are stored after their parents: one backward pass updates every B-value.
    const double log_i = std::log(static_cast<double>(i));
    for (int k = n_nodes - 1; k >= 0; --k) {
      Node& n = nodes_[k];
      if (n.visits == 0) continue;
      const double U = n.reward_sum / n.visits + hoo_.exploration * std::sqrt(2.0 * log_i / n.visits) +
                       hoo_.nu1 * std::pow(rho, n.depth);  // (6.22)
      n.b_value = n.child[0] < 0
                      ? U
                      : std::min(U, std::max(nodes_[n.child[0]].b_value, nodes_[n.child[1]].b_value));  // (6.23)
    }
  }
}

void Searcher::runGrid(const SearchOptions& o, const CostFunction& cost, SearchResult& r) {
  const int k = std::max(1, static_cast<int>(std::floor(std::pow(o.budget, 1.0 / o.dims) + 1e-9)));
  std::vector<int> index(o.dims, 0);
  SearchPoint u(o.dims);
  double c;
  while (true) {
    for (int d = 0; d < o.dims; ++d) u[d] = (index[d] + 0.5) / k;
    if (!record(o, cost, u, r, c)) return;
    int d = 0;
    while (d < o.dims && ++index[d] == k) index[d++] = 0;
    if (d == o.dims) return;
  }
}

void Searcher::runRandom(const SearchOptions& o, const CostFunction& cost, SearchResult& r) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SearchPoint u(o.dims);
  double c;
  for (int i = 0; i < o.budget; ++i) {
    for (int d = 0; d < o.dims; ++d) u[d] = unit(rng_);
    if (!record(o, cost, u, r, c)) return;
  }
}

}  // namespace planning
}  // namespace monoquad
