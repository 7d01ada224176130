// The estimate brought to the IMU time (thesis 5.2.4): /odom is stamped when it was valid and
// arrives late; the world accelerations measured since bring it to the latest IMU sample (the
// autopilot's pre-integration buffer), and between two /odom the IMU propagates it.
#pragma once

#include <deque>

#include <Eigen/Core>

namespace monoquad {
namespace control {

class EstimatePredictor {
 public:
  // delay_compensation false: the estimate is used as it arrives, not propagated;
  // max_prediction [s]: longest propagation past the estimate's stamp.
  EstimatePredictor(bool delay_compensation, double max_prediction)
      : delay_compensation_(delay_compensation), max_prediction_(max_prediction) {}

  // A new estimate valid at t: position and velocity in world. Taken at the next step().
  void setEstimate(double t, const Eigen::Vector3d& p_E, const Eigen::Vector3d& v_E);

  // One IMU step at time t (dt since the previous one) with the world acceleration a_E.
  // Returns true when the step took a new estimate (brought from its stamp to t).
  bool step(double t, double dt, const Eigen::Vector3d& a_E);

  const Eigen::Vector3d& p_E() const { return p_E_; }
  const Eigen::Vector3d& v_E() const { return v_E_; }

 private:
  struct AccelSample {
    double t;
    Eigen::Vector3d a_E;
  };

  bool delay_compensation_;
  double max_prediction_;
  bool have_estimate_ = false;
  bool estimate_new_ = false;
  double t_estimate_ = 0.0;
  Eigen::Vector3d p_estimate_E_ = Eigen::Vector3d::Zero(), v_estimate_E_ = Eigen::Vector3d::Zero();
  std::deque<AccelSample> history_;  // IMU accelerations of the last max_prediction
  Eigen::Vector3d p_E_ = Eigen::Vector3d::Zero(), v_E_ = Eigen::Vector3d::Zero();
};

}  // namespace control
}  // namespace monoquad
