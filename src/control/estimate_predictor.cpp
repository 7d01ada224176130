#include "monoquad/control/estimate_predictor.h"

namespace monoquad {
namespace control {

void EstimatePredictor::setEstimate(double t, const Eigen::Vector3d& p_E, const Eigen::Vector3d& v_E) {
  t_estimate_ = t;
  p_estimate_E_ = p_E;
  v_estimate_E_ = v_E;
  have_estimate_ = true;
  estimate_new_ = true;
}

bool EstimatePredictor::step(double t, double dt, const Eigen::Vector3d& a_E) {
  if (delay_compensation_) {
    history_.push_back({t, a_E});
    while (history_.size() > 1 && history_.front().t < t - max_prediction_) history_.pop_front();
  }
  // Each step integrates a constant acceleration exactly: v += a h, p += v h - a h^2 / 2 with
  // the new v (= old v h + a h^2 / 2).
  if (estimate_new_) {
    p_E_ = p_estimate_E_;
    v_E_ = v_estimate_E_;
    if (delay_compensation_) {
      double t_prev = t_estimate_;
      for (const auto& s : history_) {
        if (s.t <= t_estimate_) continue;
        const double h = s.t - t_prev;
        v_E_ += s.a_E * h;
        p_E_ += v_E_ * h - 0.5 * s.a_E * h * h;
        t_prev = s.t;
      }
    }
    estimate_new_ = false;
    return true;
  }
  if (delay_compensation_ && have_estimate_ && t - t_estimate_ <= max_prediction_) {
    v_E_ += a_E * dt;
    p_E_ += v_E_ * dt - 0.5 * a_E * dt * dt;
  }
  return false;
}

}  // namespace control
}  // namespace monoquad
