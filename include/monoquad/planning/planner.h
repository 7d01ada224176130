// The active-SLAM planner (thesis 6.2 to 6.4): each cycle picks the next trajectory point p*
// within the a_max / v_max box that minimises C = Tr(P*) + w ||p* - w*||^2 (6.2), P* predicted
// from the map (quality.h), searched by HOO (search.h). Beyond the thesis: an N-step
// receding horizon (the tree searches sequences of N points, the first is executed), the goal
// term averaged between p* and the point where the vehicle could stop from p* (so a greedy
// step brakes in time instead of overshooting), and the passive straight-line step always evaluated as one
// candidate (the planner never chooses a point its own cost rates worse than passive flight).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/params.h"
#include "monoquad/planning/quality.h"
#include "monoquad/planning/route.h"
#include "monoquad/planning/search.h"

namespace monoquad {
namespace planning {

struct PlannerParams {
  double dt = 0.2;           // [s] planning step (delta t of 6.4, 6.17 to 6.21)
  double a_max = 1.0;        // [m/s^2] per axis (6.17)
  double v_max = 0.5;        // [m/s] per axis (6.18)
  // w of (6.2) [1]: both terms are m^2; w = 1 is the thesis' E[(p_a - w*)^2]. With the prior
  // below, losing track (P* -> prior) costs as much as being sqrt(3) prior_sigma / sqrt(w)
  // further from the goal.
  double goal_weight = 1.0;
  int horizon = 3;           // steps planned (1 = the thesis' one-step look-ahead)
  int budget = 150;          // cost evaluations per cycle
  double time_budget = 0.004;  // [s] wall time per cycle; the best point so far when it runs out
  SearchMethod method = SearchMethod::kHoo;
  HooParams hoo;
  int max_points = 400;      // map points per cycle at most (a thinned map is weighted up)
  std::uint32_t seed = 1;    // HOO / random sampling, reseeded every cycle (reproducible)
  QualityParams quality;
  RouteParams route;         // the global route the node's local goal follows (route.h)

  static PlannerParams fromParams(common::ParamReader& reader);
};

struct VehicleState {
  Eigen::Vector3d p_E = Eigen::Vector3d::Zero();  // base_link position [m]
  Eigen::Vector3d v_E = Eigen::Vector3d::Zero();  // [m/s]
  double yaw = 0.0;                               // heading command [rad]
};

// Why a cycle fell back to the straight-line step.
enum class Fallback { kNone, kEmptyMap, kNoCovariance, kBadInput };
const char* fallbackName(Fallback f);

struct PlanStep {
  Eigen::Vector3d p_E = Eigen::Vector3d::Zero();  // point reached at the end of the step
  Eigen::Vector3d v_E = Eigen::Vector3d::Zero();  // velocity there
  Eigen::Vector3d a_E = Eigen::Vector3d::Zero();  // constant acceleration over the step (6.4)
  double trace_cov = 0.0;                         // predicted Tr(P*) there [m^2]
};

struct Candidate {
  Eigen::Vector3d p_E;  // first point of the evaluated sequence
  double cost;
};

struct Plan {
  std::vector<PlanStep> steps;   // the chosen sequence (horizon steps); steps[0] is executed
  double cost = 0.0;             // of the chosen sequence
  double trace_term = 0.0;       // mean Tr(P*) over the sequence [m^2]
  double goal_term = 0.0;        // mean goal term over the sequence [m^2] (goalTerm)
  int evaluations = 0;
  bool deadline_hit = false;
  Fallback fallback = Fallback::kNone;
  int points_used = 0;           // map points the cycle considered (after culling, thinning)
  std::vector<Candidate> candidates;  // every evaluated sequence (for the rviz markers)
  std::vector<double> best_after;     // lowest cost after each evaluation (the first: straight)
};

class Planner {
 public:
  Planner(const PlannerParams& params, const vo::Camera& camera, const Eigen::Matrix3d& R_SC,
          const Eigen::Vector3d& p_SC);

  // One cycle from `state` toward `goal`. `map` in E [m]; non-finite points are skipped and
  // counted (rejectedPoints()). `have_covariance`: the pose estimate carries a usable
  // covariance; without it the quality prediction is not trusted (straight-line step).
  // `method` and `budget` (<= params().budget) override the parameters (the benchmark).
  Plan plan(const VehicleState& state, const Eigen::Vector3d& goal, const std::vector<MapPoint>& map,
            bool have_covariance, SearchMethod method, int budget);
  Plan plan(const VehicleState& state, const Eigen::Vector3d& goal, const std::vector<MapPoint>& map,
            bool have_covariance) {
    return plan(state, goal, map, have_covariance, params_.method, params_.budget);
  }

  // The passive step: toward the goal along the straight line, braking to stop on it.
  PlanStep straightStep(const VehicleState& state, const Eigen::Vector3d& goal) const;
  // Predicted quality at a pose (the current one for the trend checks of thesis 6.5).
  Quality qualityAt(const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& p_ES, const std::vector<MapPoint>& map) const;
  // w (||p* - w*||^2 + ||p_stop - w*||^2) / 2 at the end of a step (the goal term of 6.2).
  double goalTerm(const PlanStep& step, const Eigen::Vector3d& goal) const;

  // The share of the view on mapped texture at a candidate point comes from `route`'s last
  // plan() (quality/track_model "share"); nullptr: from the map's point count.
  void useTrackShare(const RouteMap* route) { share_source_ = route; }

  const PlannerParams& params() const { return params_; }
  const QualityModel& model() const { return model_; }
  std::uint64_t rejectedPoints() const { return rejected_points_; }

 private:
  // Map points that can be in view from any candidate of this cycle, thinned to max_points.
  void selectPoints(const VehicleState& state, const std::vector<MapPoint>& map);
  // The box point of normalised u: piecewise linear, u = 1/2 the straight step, so the search
  // (HOO's first sample, the cube's centre) starts from the passive path.
  Eigen::Vector3d warpedPoint(const VehicleState& s, const Eigen::Vector3d& goal, const Eigen::Vector3d& u) const;
  // Rolls a normalised sequence u (3 per step; empty: the straight steps) out into steps;
  // returns the sequence cost.
  double rollout(const VehicleState& state, const Eigen::Vector3d& goal, const SearchPoint& u, int horizon,
                 std::vector<PlanStep>* steps, double* trace_term, double* goal_term) const;

  PlannerParams params_;
  QualityModel model_;
  Searcher searcher_;
  std::vector<MapPoint> active_;  // this cycle's points
  double weight_ = 1.0;           // information weight of the thinned points
  std::uint64_t rejected_points_ = 0;
  const RouteMap* share_source_ = nullptr;
};

}  // namespace planning
}  // namespace monoquad
