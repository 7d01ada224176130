#include "monoquad/vo/map.h"

#include <algorithm>
#include <atomic>
#include <unordered_set>


namespace monoquad {
namespace vo {

namespace {
std::atomic<std::uint64_t> next_point_id{0};
}  // namespace

Point::Point(const Eigen::Vector3d& position_V) : id(next_point_id++), p_V(position_V) {}

void Point::setPrior(const Eigen::Matrix3d& cov_V) {
  cov = cov_V;
  p_prior = p_V;
  information_prior = cov_V.inverse();
}

std::optional<std::pair<std::shared_ptr<Frame>, std::size_t>> Point::closestObservation(
    const Eigen::Vector3d& centre_V) const {
  const Eigen::Vector3d dir = (centre_V - p_V).normalized();
  std::optional<std::pair<std::shared_ptr<Frame>, std::size_t>> best;
  double best_cos = -2;  // the smallest angle has the largest cosine
  for (const Observation& o : observations) {
    auto frame = o.frame.lock();
    if (!frame) continue;
    const double c = dir.dot((frame->centre() - p_V).normalized());
    if (c > best_cos) {
      best_cos = c;
      best = std::make_pair(frame, o.feature);
    }
  }
  return best;
}

void Point::pruneObservations() {
  observations.erase(std::remove_if(observations.begin(), observations.end(),
                                    [](const Observation& o) { return o.frame.expired(); }),
                     observations.end());
}

void attach(const std::shared_ptr<Frame>& frame, std::size_t index, const std::shared_ptr<Point>& point) {
  frame->features[index].point = point;
  point->observations.push_back({frame, index});
}

void Map::addKeyframe(const std::shared_ptr<Frame>& keyframe) {
  keyframe->is_keyframe = true;
  keyframes_.push_back(keyframe);
  if (keyframes_.size() <= max_keyframes_) return;
  const Eigen::Vector3d c = keyframe->centre();
  auto farthest = std::max_element(keyframes_.begin(), keyframes_.end() - 1, [&](const auto& a, const auto& b) {
    return (a->centre() - c).squaredNorm() < (b->centre() - c).squaredNorm();
  });
  keyframes_.erase(farthest);
}

std::vector<std::shared_ptr<Frame>> Map::closestKeyframes(const Eigen::Vector3d& centre_V, std::size_t n) const {
  std::vector<std::shared_ptr<Frame>> out(keyframes_.begin(), keyframes_.end());
  std::sort(out.begin(), out.end(), [&](const auto& a, const auto& b) {
    return (a->centre() - centre_V).squaredNorm() < (b->centre() - centre_V).squaredNorm();
  });
  if (out.size() > n) out.resize(n);
  return out;
}

std::vector<std::shared_ptr<Point>> Map::points() const {
  std::vector<std::shared_ptr<Point>> out;
  std::unordered_set<const Point*> seen;
  for (const auto& kf : keyframes_) {
    for (const Feature& f : kf->features) {
      if (f.point && seen.insert(f.point.get()).second) out.push_back(f.point);
    }
  }
  return out;
}

}  // namespace vo
}  // namespace monoquad
