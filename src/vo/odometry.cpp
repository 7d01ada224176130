#include "monoquad/vo/odometry.h"

#include <algorithm>
#include <chrono>
#include <unordered_set>

#include "monoquad/common/rotation.h"
#include "monoquad/vo/thread_time.h"

namespace monoquad {
namespace vo {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(double& t) {
  const double now = threadCpuSeconds();
  const double s = now - t;
  t = now;
  return s;
}

// Reference features with points the sparse alignment needs at the least.
constexpr int kMinAlignFeatures = 10;

double median(std::vector<double>& v) {
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

Odometry::Odometry(const Camera& camera, const OdometrySettings& settings)
    : camera_(std::make_shared<const Camera>(camera)),
      settings_(settings),
      initializer_(settings.init, settings.detector),
      align_(settings.align),
      feature_aligner_(settings.feature_align),
      detector_(settings.detector, camera.width(), camera.height()),
      depth_filter_(settings.depth_filter, detector_),
      map_(settings.max_keyframes) {
  if (settings_.mapping_thread) depth_filter_.start();
}

Odometry::~Odometry() { depth_filter_.stop(); }

void Odometry::reset() {
  depth_filter_.reset();
  initializer_.reset();
  map_.clear();
  last_.reset();
  last_motion_ = Eigen::Isometry3d::Identity();
  stage_ = Stage::kInitializing;
  n_map_points_ = 0;
  ++reset_count_;
}

double Odometry::sceneDepth(const Frame& frame, double* min_depth) {
  std::vector<double> z;
  for (const Feature& f : frame.features) {
    if (f.point) z.push_back((frame.T_CV * f.point->p_V).z());
  }
  if (z.empty()) return 0.0;
  if (min_depth) *min_depth = *std::min_element(z.begin(), z.end());
  return median(z);
}

void Odometry::attachConverged() {
  std::unordered_set<const Frame*> live;
  for (const auto& kf : map_.keyframes()) live.insert(kf.get());
  for (ConvergedPoint& c : depth_filter_.takeConverged()) {
    if (!live.count(c.keyframe.get())) continue;
    std::size_t index;
    if (c.index) {
      index = *c.index;
      if (c.keyframe->features[index].point) continue;
    } else {
      // A feature the filter detected: the keyframe takes it now (only this thread writes
      // keyframe features).
      index = c.keyframe->features.size();
      c.keyframe->features.push_back(std::move(c.feature));
    }
    attach(c.keyframe, index, c.point);
    ++n_map_points_;
  }
}

void Odometry::addKeyframe(const std::shared_ptr<Frame>& frame, double scene_depth, bool add_observations) {
  double min_depth = scene_depth;
  sceneDepth(*frame, &min_depth);
  if (add_observations) {
    for (std::size_t i = 0; i < frame->features.size(); ++i) {
      if (frame->features[i].point) frame->features[i].point->observations.push_back({frame, i});
    }
  }
  map_.addKeyframe(frame);
  for (const auto& kf : map_.keyframes()) {
    for (const Feature& f : kf->features) {
      if (f.point) f.point->pruneObservations();
    }
  }
  depth_filter_.addKeyframe(frame, scene_depth, 0.5 * min_depth);
  n_map_points_ = static_cast<int>(map_.points().size());
}

MapSizes Odometry::sizes() const {
  MapSizes s;
  s.keyframes = map_.keyframes().size();
  for (const auto& kf : map_.keyframes()) s.keyframe_features += kf->features.size();
  const auto points = map_.points();
  s.points = points.size();
  for (const auto& p : points) s.observations += p->observations.size();
  s.seeds = depth_filter_.seedCount();
  s.seed_keyframes = depth_filter_.seedKeyframeCount();
  return s;
}

int Odometry::reproject(Frame& frame) const {
  // Candidates from the close keyframes, grouped by grid cell, most observed first (ties in
  // the order found).
  struct Candidate {
    int cell;
    int observations;
    int order;
    const std::shared_ptr<Point>* point;  // owned by a close keyframe's feature
    Eigen::Vector2d px;
  };
  std::vector<Candidate> candidates;
  const auto keyframes = map_.closestKeyframes(frame.centre(), settings_.close_keyframes);
  for (const auto& kf : keyframes) {
    for (const Feature& f : kf->features) {
      if (!f.point || f.point->last_projected_frame == frame.id()) continue;
      f.point->last_projected_frame = frame.id();
      const auto px = frame.visible(f.point->p_V, kAlignBordered);
      if (!px) continue;
      candidates.push_back({detector_.cellOf(*px), static_cast<int>(f.point->observations.size()),
                            static_cast<int>(candidates.size()), &f.point, *px});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.cell != b.cell) return a.cell < b.cell;
    if (a.observations != b.observations) return a.observations > b.observations;
    return a.order < b.order;
  });
  frame.features.clear();
  int matched = 0;
  for (std::size_t i = 0; i < candidates.size() && matched < settings_.max_features;) {
    const int cell = candidates[i].cell;
    for (; i < candidates.size() && candidates[i].cell == cell; ++i) {
      const std::shared_ptr<Point>& point = *candidates[i].point;
      Eigen::Vector2d px = candidates[i].px;
      auto feature = feature_aligner_.findMatch(*point, frame, px);
      if (!feature) {
        ++point->n_failed;
        continue;
      }
      ++point->n_found;
      feature->point = point;
      frame.features.push_back(std::move(*feature));
      ++matched;
      break;
    }
    while (i < candidates.size() && candidates[i].cell == cell) ++i;  // one match per cell
  }
  return matched;
}

std::optional<PoseRefinement> Odometry::track(const std::shared_ptr<Frame>& frame, const std::shared_ptr<Frame>& ref,
                                              StageTimes& times) {
  double t = threadCpuSeconds();
  int ref_points = 0;
  for (const Feature& f : ref->features) ref_points += f.point != nullptr;
  if (ref_points < kMinAlignFeatures) return std::nullopt;
  // Prior: the IMU's rotation, the last inter-frame translation (constant velocity).
  const Eigen::Matrix3d R_cur_ref = frame->R_VC_imu.transpose() * ref->R_VC_imu;
  Eigen::Isometry3d T_cur_ref = Eigen::Isometry3d::Identity();
  T_cur_ref.linear() = R_cur_ref;
  if (ref == last_) T_cur_ref.translation() = last_motion_.translation();
  align_.align(*ref, *frame, T_cur_ref, R_cur_ref);
  frame->T_CV = T_cur_ref * ref->T_CV;
  times.alignment = secondsSince(t);

  const int matched = reproject(*frame);
  times.feature_alignment = secondsSince(t);
  if (matched < settings_.min_features) return std::nullopt;

  const PoseRefinement refinement = refinePose(*frame, settings_.pose);
  if (refinement.n_inliers < settings_.min_features) {
    times.refinement = secondsSince(t);
    return std::nullopt;
  }
  int refined = 0;
  for (std::size_t i = 0; i < frame->features.size() && refined < settings_.structure_points; ++i) {
    // A different subset each frame.
    const std::size_t k = (i + frame->id() * settings_.structure_points) % frame->features.size();
    if (!frame->features[k].point) continue;
    refinePoint(*frame->features[k].point, 3, settings_.pose.pixel_sigma);
    ++refined;
  }
  times.refinement = secondsSince(t);
  return refinement;
}

Eigen::Matrix<double, 6, 6> Odometry::poseCovariance(const Frame& frame, const Matrix6d& cov_xi) const {
  // T_CV <- exp(xi) T_CV moves T_VS = T_VC T_CS by p_VS -= R_VC (v - [p_CS]x w), theta = -R_VC w.
  const Eigen::Matrix3d R_VC = frame.T_VC().linear();
  const Eigen::Vector3d p_CS = settings_.T_SC.inverse().translation();
  Matrix6d J = Matrix6d::Zero();
  J.block<3, 3>(0, 0) = -R_VC;
  J.block<3, 3>(0, 3) = R_VC * common::skew(p_CS);
  J.block<3, 3>(3, 3) = -R_VC;
  return J * cov_xi * J.transpose();
}

FrameResult Odometry::process(const cv::Mat& image, double stamp, const Eigen::Quaterniond& q_ES) {
  FrameResult result;
  const auto start = Clock::now();
  double t = threadCpuSeconds();
  const double cpu_start = t;
  auto frame = std::make_shared<Frame>(camera_, image, stamp, settings_.pyramid_levels);
  const Eigen::Matrix3d R_ES = q_ES.normalized().toRotationMatrix();
  frame->R_VC_imu = R_ES * settings_.T_SC.linear();
  result.times.pyramid = secondsSince(t);
  if (stage_ == Stage::kPaused) stage_ = Stage::kInitializing;

  if (stage_ == Stage::kInitializing) {
    // thesis 5.2.2: the first frame's base_link takes the IMU orientation at the origin.
    Eigen::Isometry3d T_VS_prior = Eigen::Isometry3d::Identity();
    T_VS_prior.linear() = R_ES;
    const auto status = initializer_.addFrame(frame, T_VS_prior * settings_.T_SC);
    result.times.initialization = secondsSince(t);
    if (status == Initializer::Status::kSuccess) {
      // The initializer linked both frames to the points; the refinement gives the
      // covariance (and polishes the homography's pose).
      const PoseRefinement refinement = refinePose(*frame, settings_.pose);
      result.covariance = poseCovariance(*frame, refinement.covariance);
      result.scene_depth = sceneDepth(*frame);
      map_.addKeyframe(initializer_.reference());
      addKeyframe(frame, result.scene_depth, false);
      initializer_.reset();
      last_ = frame;
      last_motion_ = Eigen::Isometry3d::Identity();
      stage_ = Stage::kTracking;
      result.keyframe = true;
      result.times.mapping = secondsSince(t);
    }
  } else if (stage_ == Stage::kTracking || stage_ == Stage::kRelocalizing) {
    attachConverged();
    std::shared_ptr<Frame> ref = last_;
    if (stage_ == Stage::kRelocalizing) {
      // Against the keyframe closest to the last pose, from its position and the IMU rotation.
      const auto close = map_.closestKeyframes(last_->centre(), 1);
      ref = close.empty() ? nullptr : close.front();
    }
    const std::optional<PoseRefinement> refinement =
        ref ? track(frame, ref, result.times) : std::optional<PoseRefinement>();
    t = threadCpuSeconds();
    if (refinement) {
      result.covariance = poseCovariance(*frame, refinement->covariance);
      const Eigen::Isometry3d T_prev = last_->T_CV;
      last_motion_ = frame->T_CV * T_prev.inverse();
      stage_ = Stage::kTracking;
      const double depth = sceneDepth(*frame);
      result.scene_depth = depth;
      bool far = true;
      for (const auto& kf : map_.closestKeyframes(frame->centre(), settings_.close_keyframes)) {
        if ((kf->centre() - frame->centre()).norm() < settings_.keyframe_distance * depth) far = false;
      }
      if (far) {
        addKeyframe(frame, depth, true);
        result.keyframe = true;
      } else {
        depth_filter_.addFrame(frame);
      }
      last_ = frame;
      result.times.mapping = secondsSince(t);
    } else if (stage_ == Stage::kTracking) {
      stage_ = Stage::kRelocalizing;
      lost_since_ = stamp;
      last_motion_ = Eigen::Isometry3d::Identity();
    } else if (stamp - lost_since_ > settings_.relocalize_timeout) {
      stage_ = Stage::kLost;
    }
  }

  result.stage = stage_;
  if (stage_ == Stage::kTracking && last_ == frame) {
    const Eigen::Isometry3d T_VC = frame->T_VC();
    result.T_VS = T_VC * settings_.T_SC.inverse();
    for (const Feature& f : frame->features) result.n_tracked += f.point != nullptr;
  }
  result.tracking_quality = std::min(1.0, static_cast<double>(result.n_tracked) / settings_.max_features);
  result.n_keyframes = static_cast<int>(map_.keyframes().size());
  result.n_map_points = n_map_points_;
  result.reset_count = reset_count_;
  result.depth_filter_updates = depth_filter_.takeUpdateTimes();
  result.depth_filter_dropped = depth_filter_.droppedFrames();
  result.times.total = std::chrono::duration<double>(Clock::now() - start).count();
  result.times.total_cpu = threadCpuSeconds() - cpu_start;
  return result;
}

}  // namespace vo
}  // namespace monoquad
