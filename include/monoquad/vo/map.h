// The VO's map: 3-D points in `vision` [VO units] with their covariance and the keyframes
// that measured them, and the bounded keyframe set. Ownership: a keyframe's features hold
// their points (shared_ptr), points refer back to keyframes weakly, so dropping a keyframe
// frees every point no other keyframe sees; memory is bounded by max_keyframes.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "monoquad/vo/frame.h"

namespace monoquad {
namespace vo {

struct Observation {
  std::weak_ptr<Frame> frame;
  std::size_t feature = 0;  // index into frame->features
};

struct Point {
  explicit Point(const Eigen::Vector3d& position_V);

  std::uint64_t id;
  Eigen::Vector3d p_V;                               // [VO units]
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();     // [VO units^2]
  // The estimate the point was made with and its information (inverse covariance; zero: no
  // prior), the prior of every structure refinement. The initialisation's points have one:
  // they lie on the floor plane, which two views at its few pixels of parallax do not
  // determine, and refined from those two views alone they tilt the map (docs/vo.md).
  Eigen::Vector3d p_prior = Eigen::Vector3d::Zero();
  Eigen::Matrix3d information_prior = Eigen::Matrix3d::Zero();
  std::vector<Observation> observations;             // keyframes
  int n_found = 0;   // frames where feature alignment found it
  int n_failed = 0;  // frames where it was predicted in view but not found
  // Id of the last frame whose reprojection considered it (the tracker's own bookkeeping: a
  // point seen by several close keyframes is projected once per frame).
  std::optional<std::uint64_t> last_projected_frame;

  // Takes the current position with covariance cov_V as the point's estimate and its prior.
  void setPrior(const Eigen::Matrix3d& cov_V);

  // The live keyframe observation whose viewing direction to the point is closest to the
  // one from `centre_V` (the reference patch with the least perspective change).
  std::optional<std::pair<std::shared_ptr<Frame>, std::size_t>> closestObservation(
      const Eigen::Vector3d& centre_V) const;
  // Drops observations of keyframes that no longer exist.
  void pruneObservations();
};

// Links the feature `index` of `frame` to `point` both ways.
void attach(const std::shared_ptr<Frame>& frame, std::size_t index, const std::shared_ptr<Point>& point);

class Map {
 public:
  explicit Map(std::size_t max_keyframes) : max_keyframes_(max_keyframes) {}

  // Adds a keyframe; beyond max_keyframes drops the one farthest from it.
  void addKeyframe(const std::shared_ptr<Frame>& keyframe);
  void clear() { keyframes_.clear(); }
  const std::deque<std::shared_ptr<Frame>>& keyframes() const { return keyframes_; }
  std::shared_ptr<Frame> lastKeyframe() const { return keyframes_.empty() ? nullptr : keyframes_.back(); }
  // Keyframes in order of distance to `centre_V`, at most n.
  std::vector<std::shared_ptr<Frame>> closestKeyframes(const Eigen::Vector3d& centre_V, std::size_t n) const;
  // Distinct points of all keyframes.
  std::vector<std::shared_ptr<Point>> points() const;

 private:
  std::size_t max_keyframes_;
  std::deque<std::shared_ptr<Frame>> keyframes_;
};

}  // namespace vo
}  // namespace monoquad
