#include "monoquad/planning/planner.h"

#include <algorithm>
#include <cmath>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace planning {

namespace {
// Steepest view off the vertical that is still searched for map points [rad] (a tilted camera
// near the horizon would otherwise keep the whole map in play).
constexpr double kMaxCullAngle = 80.0 * common::kDegToRad;
// Share of the braking acceleration the straight-line step plans with (margin for the
// discrete steps).
constexpr double kBrakeShare = 0.5;
// Smallest reward scale of HOO [m^2] (at the goal the goal term's spread vanishes).
constexpr double kMinCostScale = 1e-4;
}  // namespace

PlannerParams PlannerParams::fromParams(common::ParamReader& reader) {
  PlannerParams p;
  p.dt = reader.getDouble("dt", p.dt, common::Range::closed(0.01, 2.0));
  p.a_max = reader.getDouble("a_max", p.a_max, common::Range::positive());
  p.v_max = reader.getDouble("v_max", p.v_max, common::Range::positive());
  p.goal_weight = reader.getDouble("goal_weight", p.goal_weight, common::Range::positive());
  p.horizon = reader.getInt("horizon", p.horizon, common::Range::closed(1, kMaxSearchDims / 3));
  p.budget = reader.getInt("budget", p.budget, common::Range::closed(1, 100000));
  p.time_budget = reader.getDouble("time_budget", p.time_budget, common::Range::positive());
  const std::string method = reader.getString("method", searchMethodName(p.method), {"hoo", "grid", "random"});
  p.method = *searchMethodFromName(method);
  p.max_points = reader.getInt("max_points", p.max_points, common::Range::closed(1, 1000000));
  p.seed = static_cast<std::uint32_t>(reader.getInt("seed", static_cast<int>(p.seed), common::Range::nonNegative()));
  p.hoo = HooParams::fromParams(reader, "hoo/");
  p.quality = QualityParams::fromParams(reader, "quality/");
  p.route = RouteParams::fromParams(reader, "route/");
  return p;
}

const char* fallbackName(Fallback f) {
  switch (f) {
    case Fallback::kNone: return "none";
    case Fallback::kEmptyMap: return "empty_map";
    case Fallback::kNoCovariance: return "no_covariance";
    case Fallback::kBadInput: return "bad_input";
  }
  return "";
}

Planner::Planner(const PlannerParams& params, const vo::Camera& camera, const Eigen::Matrix3d& R_SC,
                 const Eigen::Vector3d& p_SC)
    : params_(params), model_(params.quality, camera, R_SC, p_SC), searcher_(params.hoo, params.budget) {
  active_.reserve(params.max_points);
}

double Planner::goalTerm(const PlanStep& step, const Eigen::Vector3d& goal) const {
  // thesis (6.2), second term, averaged with the same at the stopping point: zero only at rest
  // on the goal, so the greedy step brakes in time.
  const Eigen::Vector3d p_stop = step.p_E + step.v_E * step.v_E.norm() / (2.0 * params_.a_max);
  return 0.5 * params_.goal_weight * ((step.p_E - goal).squaredNorm() + (p_stop - goal).squaredNorm());
}

PlanStep Planner::straightStep(const VehicleState& s, const Eigen::Vector3d& goal) const {
  const double dt = params_.dt;
  const Eigen::Vector3d d = goal - s.p_E;
  const double dist = d.norm();
  Eigen::Vector3d v_des = Eigen::Vector3d::Zero();
  if (dist > 0) {
    const double speed =
        std::min({params_.v_max, std::sqrt(2.0 * kBrakeShare * params_.a_max * dist), dist / dt});
    v_des = d / dist * speed;
  }
  Eigen::Vector3d a = (v_des - s.v_E) / dt;
  if (a.norm() > params_.a_max) a *= params_.a_max / a.norm();
  const SearchBox box = SearchBox::reachable(s.p_E, s.v_E, dt, params_.a_max, params_.v_max);
  PlanStep step;
  step.p_E = box.clamp(s.p_E + s.v_E * dt + 0.5 * a * dt * dt);
  step.a_E = requiredAcceleration(s.p_E, s.v_E, step.p_E, dt);
  step.v_E = s.v_E + step.a_E * dt;
  return step;
}

Quality Planner::qualityAt(const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& p_ES,
                           const std::vector<MapPoint>& map) const {
  return model_.evaluate(model_.cameraPose(R_ES, p_ES), map, 1.0,
                         share_source_ ? share_source_->trackShareAt(p_ES.head<2>()) : std::nullopt);
}

void Planner::selectPoints(const VehicleState& s, const std::vector<MapPoint>& map) {
  active_.clear();
  weight_ = 1.0;
  // Every candidate lies within horizon * v_max * dt of p (per axis) and tilts by at most the
  // angle of a_max on two axes against gravity.
  const double reach = std::sqrt(3.0) * params_.horizon * params_.v_max * params_.dt;
  const double a_h = std::sqrt(2.0) * params_.a_max;
  const double tilt = std::atan2(a_h, std::max(common::kGravity - params_.a_max, 1e-3));
  const Eigen::Vector3d axis_S = model_.R_SC().col(2);  // optical axis in base_link
  const double mount = std::acos(std::clamp(-axis_S.z(), -1.0, 1.0));
  const double tan_view = std::tan(std::min(model_.maxViewAngle() + tilt + mount, kMaxCullAngle));
  const Eigen::Vector3d c = s.p_E + model_.p_SC();
  std::size_t kept = 0;
  std::vector<const MapPoint*> in_view;
  in_view.reserve(map.size());
  for (const MapPoint& m : map) {
    if (!m.p_E.allFinite() || !m.cov_E.allFinite() || (m.first_view_E && !m.first_view_E->allFinite())) {
      ++rejected_points_;
      continue;
    }
    const double below = c.z() + reach - m.p_E.z();
    if (below <= 0) continue;
    if ((m.p_E.head<2>() - c.head<2>()).norm() > below * tan_view + reach) continue;
    in_view.push_back(&m);
    ++kept;
  }
  const std::size_t stride = (kept + params_.max_points - 1) / std::max<std::size_t>(params_.max_points, 1);
  for (std::size_t i = 0; i < kept; i += std::max<std::size_t>(stride, 1)) active_.push_back(*in_view[i]);
  if (!active_.empty()) weight_ = static_cast<double>(kept) / static_cast<double>(active_.size());
}

Eigen::Vector3d Planner::warpedPoint(const VehicleState& s, const Eigen::Vector3d& goal,
                                     const Eigen::Vector3d& u) const {
  const SearchBox box = SearchBox::reachable(s.p_E, s.v_E, params_.dt, params_.a_max, params_.v_max);
  const Eigen::Vector3d mid = straightStep(s, goal).p_E;
  Eigen::Vector3d x;
  for (int k = 0; k < 3; ++k) {
    x[k] = u[k] < 0.5 ? box.lo[k] + (mid[k] - box.lo[k]) * 2.0 * u[k]
                      : mid[k] + (box.hi[k] - mid[k]) * (2.0 * u[k] - 1.0);
  }
  return x;
}

double Planner::rollout(const VehicleState& s0, const Eigen::Vector3d& goal, const SearchPoint& u, int horizon,
                        std::vector<PlanStep>* steps, double* trace_term, double* goal_term) const {
  VehicleState s = s0;
  double trace_sum = 0.0, goal_sum = 0.0;
  for (int i = 0; i < horizon; ++i) {
    PlanStep step;
    if (u.size() == 0) {
      step = straightStep(s, goal);
    } else {
      step.p_E = warpedPoint(s, goal, u.segment<3>(3 * i));
      step.a_E = requiredAcceleration(s.p_E, s.v_E, step.p_E, params_.dt);
      step.v_E = s.v_E + step.a_E * params_.dt;
    }
    if (active_.empty()) {
      step.trace_cov = 3.0 * params_.quality.prior_sigma * params_.quality.prior_sigma;
    } else {
      const CameraPose pose = model_.cameraPose(attitudeFor(step.a_E, s.yaw), step.p_E);
      const std::optional<double> share =
          share_source_ ? share_source_->trackShareAt(step.p_E.head<2>()) : std::nullopt;
      step.trace_cov = model_.evaluate(pose, active_, weight_, share).trace;
    }
    trace_sum += step.trace_cov;
    goal_sum += goalTerm(step, goal);
    if (steps) steps->push_back(step);
    s.p_E = step.p_E;
    s.v_E = step.v_E;
  }
  if (trace_term) *trace_term = trace_sum / horizon;
  if (goal_term) *goal_term = goal_sum / horizon;
  return (trace_sum + goal_sum) / horizon;
}

Plan Planner::plan(const VehicleState& state, const Eigen::Vector3d& goal_in, const std::vector<MapPoint>& map,
                   bool have_covariance, SearchMethod method, int budget) {
  const auto start = std::chrono::steady_clock::now();
  Plan plan;
  if (!state.p_E.allFinite() || !state.v_E.allFinite() || !std::isfinite(state.yaw)) {
    plan.fallback = Fallback::kBadInput;  // nothing to plan from: no steps
    return plan;
  }
  Eigen::Vector3d goal = goal_in;
  if (!goal.allFinite()) {
    plan.fallback = Fallback::kBadInput;
    goal = state.p_E;  // brake and hold
  }
  selectPoints(state, map);
  plan.points_used = static_cast<int>(active_.size());
  const int horizon = params_.horizon;
  const SearchPoint straight(0);
  plan.cost = rollout(state, goal, straight, horizon, nullptr, &plan.trace_term, &plan.goal_term);
  plan.evaluations = 1;
  plan.best_after.reserve(budget);
  plan.best_after.push_back(plan.cost);
  if (plan.fallback == Fallback::kNone && active_.empty()) plan.fallback = Fallback::kEmptyMap;
  if (plan.fallback == Fallback::kNone && !have_covariance) plan.fallback = Fallback::kNoCovariance;
  budget = std::min(budget, params_.budget);
  if (plan.fallback != Fallback::kNone || budget < 2) {
    rollout(state, goal, straight, horizon, &plan.steps, nullptr, nullptr);
    return plan;
  }

  // HOO's reward scale: the spread of the goal term over the reachable sequences, so the
  // straight sequence's cost maps to reward 1/2 and losing track (the prior's trace) to ~0.
  const double reach = std::sqrt(3.0) * horizon * params_.v_max * params_.dt;
  const double d_goal = std::sqrt(plan.goal_term / params_.goal_weight);
  const double spread = params_.goal_weight * reach * (2.0 * d_goal + reach) + kMinCostScale;
  SearchOptions o;
  o.dims = 3 * horizon;
  o.budget = budget - 1;
  o.cost_lo = plan.cost - spread;
  o.cost_scale = spread;
  o.seed = params_.seed;
  o.centre_cost = plan.cost;  // the warped box's centre is the straight sequence
  o.deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(params_.time_budget));
  plan.candidates.reserve(params_.budget);
  const auto cost = [&](const SearchPoint& u) {
    const double c = rollout(state, goal, u, horizon, nullptr, nullptr, nullptr);
    plan.candidates.push_back({warpedPoint(state, goal, u.head<3>()), c});
    plan.best_after.push_back(std::min(plan.best_after.back(), c));
    return c;
  };
  const SearchResult r = searcher_.search(method, o, cost);
  plan.evaluations += r.evaluations;
  plan.deadline_hit = r.deadline_hit;
  if (r.best_cost < plan.cost) {
    plan.cost = rollout(state, goal, r.best, horizon, &plan.steps, &plan.trace_term, &plan.goal_term);
  } else {
    rollout(state, goal, straight, horizon, &plan.steps, nullptr, nullptr);
  }
  return plan;
}

}  // namespace planning
}  // namespace monoquad
