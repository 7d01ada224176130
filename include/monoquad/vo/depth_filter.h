// Mapping: a depth filter per seed (a feature of a keyframe without a map point), after
// Vogiatzis & Hernandez 2011 as used by SVO (Forster et al. 2014, section V): the inverse depth
// has a Gaussian x uniform-inlier-ratio posterior (a Gaussian N(mu, sigma^2) for the good
// measurements, a Beta(a, b) for the inlier ratio, outliers uniform over [0, rho_max]). Each
// new frame measures the depth by a search along the epipolar curve (ZMSSD of the affinely
// warped 8 x 8 patch, then sub-pixel alignment along the curve); a seed whose sigma falls
// below rho_max / convergence_ratio becomes a map point with its 3 x 3 covariance.
//
// The filter runs in its own thread (start()) with a bounded queue of frames (keyframes are
// never dropped; beyond max_queued, the oldest plain frame is), or in the caller's thread
// (process*) for deterministic tests and benchmarks. Keyframes are read, never written, by
// the mapping side: converged points go to a queue the tracker drains (takeConverged) and
// attaches itself.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "monoquad/vo/feature_alignment.h"
#include "monoquad/vo/frame.h"
#include "monoquad/vo/map.h"

namespace monoquad {
namespace vo {

// The inverse-depth posterior of one seed: Gaussian (mu, sigma2) x Beta(a, b).
struct SeedPosterior {
  double mu = 0;         // [1 / VO unit] inverse depth mean
  double sigma2 = 0;     // its variance
  double a = 10, b = 10; // Beta parameters: inlier ratio a / (a + b)
  double rho_max = 0;    // [1 / VO unit] range of the uniform outlier model
};

// Starts a seed at the scene's mean depth, with sigma covering [0, 1 / depth_min].
SeedPosterior initialSeed(double depth_mean, double depth_min);
// One Bayesian update with the inverse-depth measurement x of variance tau2 (Vogiatzis &
// Hernandez 2011, eq. 19-26 moment matching; the same as SVO's updateSeed).
void updateSeed(SeedPosterior& s, double x, double tau2);
// Inverse-depth standard deviation of a measurement at depth z along f (reference camera)
// from a camera at t_ref_cur (its centre in the reference frame), for a bearing error of
// `angle_error` [rad].
double inverseDepthSigma(const Eigen::Vector3d& t_ref_cur, const Eigen::Vector3d& f, double z, double angle_error);

struct DepthFilterSettings {
  double convergence_ratio = 200.0;  // converged when sigma < rho_max / ratio (SVO's value)
  double min_inlier_ratio = 0.3;     // a / (a + b) below this: the seed is dropped
  double max_zmssd = 400.0;          // [DN^2] mean zero-mean squared difference of a match
  double search_step = 0.7;          // [px] sampling along the epipolar curve
  int max_search_steps = 400;
  double pixel_error = 1.0;          // [px] matching error behind tau
  int max_seed_frames = 80;          // a seed not converged after this many frames is dropped
  std::size_t max_queued = 3;        // plain frames waiting for the mapping thread
};

struct Seed {
  // The reference keyframe, held weakly: when the map drops it, its seeds go at the next
  // update (they could no longer become points) and its pyramid is freed at once.
  std::weak_ptr<Frame> keyframe;
  // Index of the feature in keyframe->features; none for a feature the filter detected itself
  // (not in keyframe->features until its point converges).
  std::optional<std::size_t> feature;
  Feature ref;                      // copy of the feature (the mapping side reads only this)
  SeedPosterior posterior;
  int frames = 0;                   // updates tried
};

struct ConvergedPoint {
  std::shared_ptr<Frame> keyframe;
  std::optional<std::size_t> index;  // the seed's feature in keyframe->features; none: append `feature`
  Feature feature;                   // the seed's feature (point not set)
  std::shared_ptr<Point> point;
};

// Cost of one update of the filter [s of the thread CPU time that ran it].
struct DepthFilterUpdate {
  bool keyframe = false;
  double total = 0;
  double detection = 0;  // FAST corners and edgelets of a new keyframe (with a detector)
};

class DepthFilter {
 public:
  // With a detector, a new keyframe's seeds are the features it detects in the keyframe's
  // empty cells, in the filter's thread (SVO's choice: FAST on a keyframe is the costliest
  // step of a frame and the tracker does not need it); without, the keyframe's features that
  // have no point.
  explicit DepthFilter(const DepthFilterSettings& settings, std::optional<FeatureDetector> detector = std::nullopt);
  ~DepthFilter();

  // Thread mode.
  void start();
  void stop();
  void addKeyframe(const std::shared_ptr<Frame>& keyframe, double depth_mean, double depth_min);
  void addFrame(const std::shared_ptr<Frame>& frame);
  // Drops every seed and queued frame (a new map).
  void reset();

  // The caller's-thread forms: seed a keyframe's point-less features / update all seeds.
  void processKeyframe(const std::shared_ptr<Frame>& keyframe, double depth_mean, double depth_min);
  void processFrame(const Frame& frame);

  std::vector<ConvergedPoint> takeConverged();
  // Thread CPU time [s] of each update (frame or keyframe) finished since the last call, in
  // the thread that ran it (the mapping thread, or the caller's).
  std::vector<DepthFilterUpdate> takeUpdateTimes();
  std::size_t seedCount() const;
  // Distinct keyframes that seeds refer to and that still exist.
  std::size_t seedKeyframeCount() const;
  std::uint64_t droppedFrames() const;

  // One epipolar search and sub-pixel match of `seed` (of `keyframe`) in `frame`: the inverse
  // depth measured.
  std::optional<double> measure(const Seed& seed, const Frame& keyframe, const Frame& frame, double& tau) const;

 private:
  struct Job {
    std::shared_ptr<Frame> frame;
    bool keyframe = false;
    double depth_mean = 0, depth_min = 0;
    std::vector<Eigen::Vector2d> occupied;  // keyframe feature pixels when it was handed over
  };
  void run();
  void handle(const Job& job);
  void seedKeyframe(const Job& job);
  Job keyframeJob(const std::shared_ptr<Frame>& keyframe, double depth_mean, double depth_min) const;
  // Every seed's measurement in `frame`, converged seeds moved out.
  void update(const Frame& frame);

  DepthFilterSettings settings_;
  FeatureAligner aligner_;
  std::optional<FeatureDetector> detector_;
  mutable std::mutex seeds_mutex_;
  std::vector<Seed> seeds_;
  std::vector<ConvergedPoint> converged_;
  std::vector<DepthFilterUpdate> update_times_;
  std::uint64_t epoch_ = 0;  // reset() count: an update started before a reset is discarded
  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Job> queue_;
  bool running_ = false;
  bool stop_requested_ = false;
  std::uint64_t dropped_frames_ = 0;
  std::thread thread_;
};

}  // namespace vo
}  // namespace monoquad
