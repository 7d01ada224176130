// The (re)initialisation condition of thesis 5.2.2: the filter starts after a run of
// consecutive good VO positions without a jump, and its initial velocity is their slope.
#pragma once

#include <cstddef>
#include <deque>

#include <Eigen/Core>

namespace monoquad {
namespace fusion {

class VoInitialiser {
 public:
  // Points of the velocity fit (0.2 s at 40 Hz). The slope is the velocity of the window's
  // middle: under hand-held acceleration that lag stays inside initial_velocity_std, and a
  // short linear fit is less noisy than a quadratic one evaluated at the end.
  static constexpr std::size_t kVelocityFitWindow = 8;

  // good_count: consecutive good positions needed; max_speed [VO units/s]: faster motion
  // between two positions is a jump.
  VoInitialiser(int good_count, double max_speed);

  // Adds a good VO position pbar_E [VO units, rotated into E] stamped t. Returns false when it
  // jumped from the previous one: the run then restarts at this position.
  bool add(double t, const Eigen::Vector3d& pbar_E);
  // The run is broken (VO not tracking, filter stopped).
  void clear();

  int count() const { return count_; }
  int goodCount() const { return good_count_; }
  bool ready() const { return count_ >= good_count_; }
  // Least-squares slope [VO units/s] of the newest kVelocityFitWindow positions (zero with
  // fewer than two).
  Eigen::Vector3d velocity() const;

 private:
  struct Point {
    double t;
    Eigen::Vector3d pbar_E;
  };
  int good_count_;
  double max_speed_;
  int count_ = 0;
  std::deque<Point> track_;  // the newest kVelocityFitWindow points of the run
};

}  // namespace fusion
}  // namespace monoquad
