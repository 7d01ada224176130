#include "monoquad/fusion/vo_initialiser.h"

namespace monoquad {
namespace fusion {

VoInitialiser::VoInitialiser(int good_count, double max_speed) : good_count_(good_count), max_speed_(max_speed) {}

bool VoInitialiser::add(double t, const Eigen::Vector3d& pbar_E) {
  const bool jump = !track_.empty() && (pbar_E - track_.back().pbar_E).norm() > max_speed_ * (t - track_.back().t);
  if (jump) clear();
  ++count_;
  track_.push_back(Point{t, pbar_E});
  while (track_.size() > kVelocityFitWindow) track_.pop_front();
  return !jump;
}

void VoInitialiser::clear() {
  count_ = 0;
  track_.clear();
}

Eigen::Vector3d VoInitialiser::velocity() const {
  const std::size_t n = track_.size();
  if (n < 2) return Eigen::Vector3d::Zero();
  double t_mean = 0.0;
  Eigen::Vector3d p_mean = Eigen::Vector3d::Zero();
  for (const Point& p : track_) {
    t_mean += p.t / n;
    p_mean += p.pbar_E / n;
  }
  double stt = 0.0;
  Eigen::Vector3d stp = Eigen::Vector3d::Zero();
  for (const Point& p : track_) {
    const double dt = p.t - t_mean;
    stt += dt * dt;
    stp += dt * (p.pbar_E - p_mean);
  }
  return stt > 0.0 ? Eigen::Vector3d(stp / stt) : Eigen::Vector3d::Zero();
}

}  // namespace fusion
}  // namespace monoquad
