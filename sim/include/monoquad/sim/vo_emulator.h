// VO emulator: what an SVO-style monocular VO would report for a camera frame, made from the
// true pose (docs/vo_emulator.md). The fuser, controller and planner run against it before the
// real VO exists, so it reproduces the VO's contract: unscaled pose of base_link in `vision`,
// stages, (re)initialisation aligned to the given orientation (thesis 5.2.2), tracking loss on
// texture-poor ground, latency, noise, drift and the giant jumps after a bad initialisation.
//
// No ROS here: the world enters as a feature-quality lookup, the camera as a pinhole footprint.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/common/constants.h"
#include "monoquad/common/params.h"
#include "monoquad/common/rotation.h"

namespace monoquad {
namespace sim {

// Values of monoquad/VoStatus STAGE_* (the node checks they agree).
enum class VoStage : std::uint8_t { kPaused = 0, kInitializing = 1, kTracking = 2, kRelocalizing = 3, kLost = 4 };
const char* stageName(VoStage stage);

// Feature richness of the ground at world (x, y) in [0, 1] (World::featureQuality).
using FeatureQualityFn = std::function<double(double x, double y)>;

struct VoEmulatorParams {
  // Scale: "fixed" uses `scale`; "depth" sets it at each initialisation as SVO does, so that
  // the mean scene depth is `map_depth` VO units (lambda = map_depth / depth [m]).
  std::string scale_mode = "fixed";
  double scale = 1.26;       // lambda [VO units per metre], thesis 4.6.2
  double map_depth = 1.0;    // [VO units]
  // White noise per frame.
  double position_sigma = 0.005;                    // [VO units], thesis Table 4.1
  double orientation_sigma = 0.2 * common::kDegToRad;  // [rad] per axis (body side)
  double scene_depth_rel_sigma = 0.01;              // relative noise of the reported scene depth
  // Random walks, restarted with every map.
  double drift_position = 0.0;  // [VO units / sqrt(s)]
  double drift_yaw = 0.0;       // [rad / sqrt(s)]
  double drift_scale = 0.0;     // relative [1 / sqrt(s)]: lambda(t) = lambda0 exp(w(t))
  // Constant offset of `vision` applied to everything reported: T_V'V.
  Eigen::Vector3d offset_position = Eigen::Vector3d::Zero();  // [VO units]
  Eigen::Vector3d offset_rpy = Eigen::Vector3d::Zero();       // [rad]
  // Initialisation: frames of good texture and camera translation [m] before TRACKING.
  int init_frames = 10;
  double init_translation = 0.03;
  // Tracking: lost below quality_lost, recovered at or above quality_recover (hysteresis);
  // relocalisation gives up after relocalize_timeout [s] (thesis 5.2.1: 0.5 s).
  double quality_lost = 0.3;
  double quality_recover = 0.4;
  double relocalize_timeout = 0.5;
  double min_height = 0.1;   // [m] camera above ground; closer, nothing tracks (thesis 5.4)
  // Frames further apart than this [s] (camera blackout) count as tracking failed since the
  // last frame: LOST if the gap reaches relocalize_timeout, else relocalised on return.
  double max_frame_gap = 0.1;
  int max_features = 120;    // n_tracked_features at quality 1
  // LOST waits for reset(); > 0 resets by itself after this time [s].
  double lost_auto_reset = 0.0;
  // Dropouts: scripted windows [start, end) [s] and random ones (Poisson rate [1/s], duration
  // uniform in [min, max] s).
  std::vector<std::pair<double, double>> dropout_windows;
  double dropout_rate = 0.0;
  double dropout_min = 0.1;
  double dropout_max = 1.0;
  // Bad initialisation (thesis 5.2.2): with this probability a new map is faulty: during its
  // first bad_init_frames tracked frames the pose jumps (probability per frame, size [VO
  // units]), then tracking fails for good.
  double bad_init_probability = 0.0;
  int bad_init_frames = 30;
  double bad_init_jump_probability = 0.2;
  double bad_init_jump = 0.3;
  // Latency of the measurement: published at stamp + latency [s].
  double latency = 0.02;
  // Map: candidate points on a world grid of map_cell [m], kept where quality >=
  // map_point_quality, at most max_map_points in view; a keyframe when the camera moved more
  // than keyframe_distance x its height since the last one; pixel_sigma [px] drives the
  // triangulation covariance; n_keyframes saturates at max_keyframes.
  double map_cell = 0.15;
  double map_point_quality = 0.5;
  int max_map_points = 150;
  double keyframe_distance = 0.1;
  double pixel_sigma = 1.0;
  int max_keyframes = 10;
  std::uint64_t seed = 1;

  // Reads the parameters above (names as in config/vo_emulator.yaml), validated.
  static VoEmulatorParams fromParams(common::ParamReader& reader);
};

// The camera's view as a pinhole (distortion does not matter for which ground it sees).
struct Footprint {
  int width = 640;
  int height = 480;
  double fx = 400.0, fy = 400.0, cx = 320.0, cy = 240.0;
  int grid = 5;  // grid x grid rays sample the feature quality of the image

  bool valid() const;
  // In-image test of a point in camera coordinates (z forward).
  bool sees(const Eigen::Vector3d& p_C) const;
  // Ray direction (camera frame, not normalised) of pixel (u, v).
  Eigen::Vector3d ray(double u, double v) const;
};

struct VoFrameInput {
  double t = 0.0;                                      // image stamp [s]
  Eigen::Isometry3d T_E_S = Eigen::Isometry3d::Identity();  // true pose of base_link
  std::optional<common::Quat> q_ES_given;              // latest /imu/data orientation
  // Camera faults (FaultSchedule::camera): a frozen image shows the scene of the last frame
  // that was not frozen, so the VO sees no motion; quality_factor scales the feature quality
  // (a changed exposure, motion blur).
  bool frozen = false;
  double quality_factor = 1.0;
};

struct VoMapPoint {
  std::uint64_t id = 0;
  Eigen::Vector3d p_V = Eigen::Vector3d::Zero();        // [VO units], frame vision
  Eigen::Matrix3d cov_V = Eigen::Matrix3d::Zero();      // [VO units^2]
  std::uint32_t n_observations = 0;                     // keyframes observing it
};

struct VoOutput {
  double stamp = 0.0;          // image stamp [s]
  double publish_time = 0.0;   // stamp + latency [s]
  VoStage stage = VoStage::kPaused;
  double tracking_quality = 0.0;
  std::uint32_t n_tracked_features = 0;
  std::uint32_t n_map_points = 0;
  std::uint32_t n_keyframes = 0;
  double processing_time = 0.0;  // the emulated VO's: the latency
  std::uint32_t frame_count = 0;
  std::uint32_t reset_count = 0;
  bool has_pose = false;         // only while TRACKING
  double scene_depth = 0.0;      // [VO units] mean depth of the view along the optical axis (tracking)
  Eigen::Isometry3d T_V_B = Eigen::Isometry3d::Identity();  // translation [VO units]
  Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Zero();  // x y z rx ry rz
  bool keyframe = false;         // map is set on keyframes only
  std::vector<VoMapPoint> map;
  bool used_fallback_orientation = false;  // this frame's init had no given orientation
};

class VoEmulator {
 public:
  VoEmulator(const VoEmulatorParams& params, const Eigen::Isometry3d& T_S_C, FeatureQualityFn quality,
             const Footprint& footprint);

  // Why a frame cannot be processed ("" when it can): non-finite pose or time, stamp not after
  // the previous frame, invalid orientation given.
  std::string check(const VoFrameInput& in) const;
  // Processes one frame; throws std::invalid_argument when check() fails.
  VoOutput processFrame(const VoFrameInput& in);
  // /vo/reset: drop the map; the next frames re-initialise a new `vision` frame.
  void reset();
  void setFootprint(const Footprint& footprint) { footprint_ = footprint; }

  VoStage stage() const { return stage_; }
  std::uint32_t resetCount() const { return reset_count_; }
  double scale() const;  // current lambda incl. drift [VO units / m]
  const VoEmulatorParams& params() const { return params_; }

  // Mean feature quality seen by the camera at T_E_C (0 where rays miss the ground) and the
  // mean depth [m] of the ground hit along the optical axis.
  double viewQuality(const Eigen::Isometry3d& T_E_C, double* mean_depth = nullptr) const;

 private:
  struct MapState {
    Eigen::Matrix3d R_VW = Eigen::Matrix3d::Identity();  // alignment at init
    Eigen::Vector3d p_W0 = Eigen::Vector3d::Zero();      // base_link at init
    double lambda0 = 1.0;
    Eigen::Vector3d drift_p = Eigen::Vector3d::Zero();
    double drift_yaw = 0.0;
    double drift_log_scale = 0.0;
    Eigen::Vector3d jump = Eigen::Vector3d::Zero();
    bool bad = false;
    int tracked_frames = 0;
    Eigen::Vector3d p_W_last_kf = Eigen::Vector3d::Zero();  // camera at the last keyframe
    double kf_height = 0.0;                                  // its height above ground [m]
    int n_keyframes = 0;
    std::unordered_map<std::uint64_t, std::uint32_t> observations;  // id -> keyframes
  };

  bool inDropout(double t, double dt);
  void startTracking(const VoFrameInput& in, const Eigen::Isometry3d& T_E_C, double depth, VoOutput& out);
  void advanceDrift(double dt);
  // World -> reported `vision` (scaled), and the rotation part of it.
  Eigen::Vector3d toVision(const Eigen::Vector3d& p_E) const;
  Eigen::Matrix3d rotationVW() const;
  void makePose(const VoFrameInput& in, VoOutput& out);
  void makeMap(const Eigen::Isometry3d& T_E_C, VoOutput& out);

  VoEmulatorParams params_;
  Eigen::Isometry3d T_S_C_;
  FeatureQualityFn quality_;
  Footprint footprint_;
  Eigen::Matrix3d R_off_;
  std::mt19937_64 noise_rng_;   // pose noise and drift
  std::mt19937_64 event_rng_;   // dropouts, bad initialisations, jumps

  VoStage stage_ = VoStage::kInitializing;
  std::optional<double> last_t_;
  std::optional<Eigen::Isometry3d> last_live_T_E_S_;  // of the last frame that was not frozen
  std::uint32_t frame_count_ = 0;
  std::uint32_t reset_count_ = 0;
  int init_good_frames_ = 0;
  Eigen::Vector3d init_p_W_C0_ = Eigen::Vector3d::Zero();
  double reloc_since_ = 0.0;
  double lost_since_ = 0.0;
  double random_dropout_end_ = -1.0;
  std::optional<MapState> map_;
};

// Holds outputs until their publish time (stamp + latency) has come.
class LatencyQueue {
 public:
  void push(VoOutput out);
  // Outputs with publish_time <= now, oldest first.
  std::vector<VoOutput> popDue(double now);
  std::size_t size() const { return queue_.size(); }
  void clear() { queue_.clear(); }

 private:
  std::deque<VoOutput> queue_;
};

}  // namespace sim
}  // namespace monoquad
