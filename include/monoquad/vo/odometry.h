// The semi-direct monocular VO front object (issue 13): takes (image, stamp, IMU orientation)
// per frame and returns the pose of base_link in `vision` with the stage, quality and counts
// of msg/VoStatus.msg and per-stage timing. Pipeline per frame (Forster et al. 2014):
//   pyramid -> sparse image alignment to the last frame (IMU rotation prior) -> reprojection of
//   the close keyframes' points and feature alignment (one per grid cell) -> motion-only pose
//   refinement -> structure-only refinement of a few points -> keyframe selection -> depth
//   filter (mapping thread).
// Initialisation: Initializer (homography over the floor, IMU gravity check); the first
// frame takes the IMU orientation at the origin (thesis 5.2.2), 1 VO unit = the median scene
// depth at initialisation. After a tracking failure: RELOCALIZING against the keyframe closest
// to the last pose (same map, same scale), LOST after relocalize_timeout (thesis 5.2.3).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "monoquad/common/params.h"
#include "monoquad/vo/depth_filter.h"
#include "monoquad/vo/feature_alignment.h"
#include "monoquad/vo/frame.h"
#include "monoquad/vo/initializer.h"
#include "monoquad/vo/map.h"
#include "monoquad/vo/pose_optimizer.h"
#include "monoquad/vo/sparse_image_align.h"

namespace monoquad {
namespace vo {

// Values of msg/VoStatus.msg's stage field.
enum class Stage : std::uint8_t { kPaused = 0, kInitializing = 1, kTracking = 2, kRelocalizing = 3, kLost = 4 };

// Cost of one frame per stage [s of the tracking thread's CPU time], and its wall time.
struct StageTimes {
  double pyramid = 0;
  double initialization = 0;
  double alignment = 0;          // sparse image alignment
  double feature_alignment = 0;  // reprojection and feature alignment
  double refinement = 0;         // pose and structure refinement
  double mapping = 0;            // keyframe check, map update, hand-over to the depth filter
                                 // (with mapping_thread false also the depth filter's update)
  double total_cpu = 0;
  double total = 0;              // wall time (VoStatus processing_time)
};

struct OdometrySettings {
  int pyramid_levels = 4;
  DetectorSettings detector;
  InitSettings init;
  AlignSettings align;
  FeatureAlignSettings feature_align;
  PoseOptimizerSettings pose;
  DepthFilterSettings depth_filter;
  int max_features = 120;            // matched per frame (at most one per grid cell)
  int min_features = 40;             // fewer inliers: tracking failed
  // Keyframes whose points are reprojected, closest first: every keyframe of the default map
  // (a seed converges on its own keyframe, by then often not among the few closest: with 5 the
  // tracked points ran out over the floor at 0.7 m and 0.9 m/s, docs/vo.md).
  int close_keyframes = 12;
  std::size_t max_keyframes = 12;    // the bounded map
  double keyframe_distance = 0.12;   // new keyframe beyond this distance to every close one [scene depths]
  int structure_points = 20;         // points refined per frame
  double relocalize_timeout = 0.5;   // [s] RELOCALIZING -> LOST (thesis 5.2.3)
  bool mapping_thread = true;        // false: the depth filter runs inline (deterministic)
  Eigen::Isometry3d T_SC = Eigen::Isometry3d::Identity();  // base_link <- camera (URDF)

  // Reads config/vo.yaml's names (every value validated; T_SC is not read: the node takes it
  // from the URDF); throws common::ParamError naming the parameter.
  static OdometrySettings fromParams(common::ParamReader& reader);
};

struct FrameResult {
  Stage stage = Stage::kPaused;
  std::optional<Eigen::Isometry3d> T_VS;  // TRACKING only
  // Covariance of [p_VS; theta] (theta: rotation error in `vision` axes) [VO units^2, rad^2].
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  double tracking_quality = 0;  // [0, 1] inliers / max_features
  int n_tracked = 0;
  int n_map_points = 0;
  int n_keyframes = 0;
  double scene_depth = 0;       // [VO units] median depth of the tracked points (0: unknown)
  bool keyframe = false;
  std::uint32_t reset_count = 0;
  StageTimes times;
  // The depth filter's cost: thread CPU [s] of each update it finished since the last frame
  // (in the mapping thread, or inline), and the frames its bounded queue has dropped so far
  // (non-zero: the mapping thread does not keep up with the frame rate).
  std::vector<DepthFilterUpdate> depth_filter_updates;
  std::uint64_t depth_filter_dropped = 0;
};

// What the VO holds, for the memory bound (every count is bounded by the settings whatever the
// run length: tests, bench_vo_memory).
struct MapSizes {
  std::size_t keyframes = 0;
  std::size_t points = 0;             // distinct points of the keyframes
  std::size_t observations = 0;       // keyframe observations over those points
  std::size_t keyframe_features = 0;  // features of the keyframes
  std::size_t seeds = 0;              // depth-filter seeds
  std::size_t seed_keyframes = 0;     // distinct keyframes the seeds refer to (in the map or not)
};

class Odometry {
 public:
  Odometry(const Camera& camera, const OdometrySettings& settings);
  ~Odometry();

  // One frame: mono8 image of the camera's size, stamp [s], q_ES the IMU orientation.
  FrameResult process(const cv::Mat& image, double stamp, const Eigen::Quaterniond& q_ES);
  // Drops the map; the next frame starts a new initialisation (reset_count + 1).
  void reset();

  Stage stage() const { return stage_; }
  std::uint32_t resetCount() const { return reset_count_; }
  const Map& map() const { return map_; }
  MapSizes sizes() const;
  const std::shared_ptr<Frame>& lastFrame() const { return last_; }
  const Initializer& initializer() const { return initializer_; }

 private:
  // Aligns to ref, matches the map, refines; the refinement if tracking succeeded.
  std::optional<PoseRefinement> track(const std::shared_ptr<Frame>& frame, const std::shared_ptr<Frame>& ref,
                                      StageTimes& times);
  int reproject(Frame& frame) const;
  void attachConverged();
  // Makes `frame` a keyframe: observations of its matched points (unless the initializer added
  // them), the map bounded, and the depth filter seeds its empty cells.
  void addKeyframe(const std::shared_ptr<Frame>& frame, double scene_depth, bool add_observations);
  Eigen::Matrix<double, 6, 6> poseCovariance(const Frame& frame, const Matrix6d& cov_xi) const;
  static double sceneDepth(const Frame& frame, double* min_depth = nullptr);

  std::shared_ptr<const Camera> camera_;
  OdometrySettings settings_;
  Initializer initializer_;
  SparseImageAlign align_;
  FeatureAligner feature_aligner_;
  FeatureDetector detector_;
  DepthFilter depth_filter_;
  Map map_;
  Stage stage_ = Stage::kPaused;
  std::shared_ptr<Frame> last_;
  Eigen::Isometry3d last_motion_ = Eigen::Isometry3d::Identity();  // T_last_previous
  double lost_since_ = 0;
  std::uint32_t reset_count_ = 0;
  int n_map_points_ = 0;
};

}  // namespace vo
}  // namespace monoquad
