// Synthetic downward camera: renders the textured ground plane z = 0 of a World (and the low
// boxes standing on it) as a mono8 image, with exact lens distortion, footprint-filtered (texture pyramid, blended levels) sampling,
// motion blur, exposure, gain, vignetting and sensor noise. Parameters and model in
// docs/sim_camera.md.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "monoquad/common/params.h"
#include "monoquad/sim/camera_model.h"
#include "monoquad/sim/faults.h"
#include "monoquad/sim/texture.h"
#include "monoquad/sim/world.h"

namespace monoquad {
namespace sim {

struct RenderSettings {
  double frame_rate = 40.0;       // [Hz] images per second (quad_sim's camera period)
  double exposure_time = 0.004;   // [s] at exposure scale 1; the motion-blur window
  int subframes = 1;              // poses averaged per frame across the exposure (1: no blur)
  double gain = 1.0;              // output DN per texture DN at exposure scale 1 and lighting 1
  // Scheduled gain changes [t0, g0, t1, g1, ...]: gain g_i from time t_i [s] on.
  std::vector<double> gain_steps;
  // Slow auto exposure: scales the exposure so the mean image level goes to ae_target [DN]
  // with time constant ae_time_constant [s], within [ae_min_scale, ae_max_scale].
  bool auto_exposure = false;
  double ae_target = 110.0;
  double ae_time_constant = 1.0;
  double ae_min_scale = 0.1;
  double ae_max_scale = 10.0;
  double vignetting_exponent = 1.0;  // relative illumination cos(angle off axis)^n; 0 = none
  double read_noise = 1.5;           // [DN] standard deviation
  double shot_noise = 0.04;          // [DN^2 per DN] noise variance growing with the signal
  int noise_bank_frames = 4;         // precomputed noise frames, cycled with random offsets
  double sky_grey = 128.0;           // [texture DN] seen where the ray misses the texture
  double lod_bias = 0.0;             // [pyramid levels] added to the footprint level (+ = blurrier)
  // Width [levels] of the blend between two pyramid levels around each switch: 1 = full
  // trilinear, 0 = nearest level (pops with height); in between, fewer pixels read two levels.
  double level_blend = 0.5;
  // Rolling shutter: readout delay between rows [s] (0: global shutter). Rows are exposed at
  // t + (row - (height - 1) / 2) line_time; `subframes` poses (at least 2) span the readout
  // and each row interpolates its pose (no blur within a row in this mode).
  double line_time = 0.0;

  // Reads the "render/..." names from the reader (config/camera.yaml); throws ParamError.
  static RenderSettings fromParams(common::ParamReader& reader);
};

// T_E_S of a state with p_ES and q_ES (TruthSample, KinematicState).
template <typename State>
Eigen::Isometry3d bodyPose(const State& s) {
  Eigen::Isometry3d T_E_S = Eigen::Isometry3d::Identity();
  T_E_S.linear() = s.q_ES.toRotationMatrix();
  T_E_S.translation() = s.p_ES;
  return T_E_S;
}

class CameraRenderer {
 public:
  CameraRenderer(const CameraModel& camera, std::shared_ptr<const World> world,
                 const RenderSettings& settings, uint64_t seed);

  // Times [s] at which the caller samples T_E_C for the frame stamped t (the middle of the
  // exposure): settings.subframes instants evenly spread over the current exposure time
  // (rolling shutter: over the readout, first to last row).
  std::vector<double> subframeTimes(double t) const;
  // The camera poses of the frame stamped t: the body pose T_E_S_at(ts) (a callable of time)
  // at each of subframeTimes(t), times the camera's mounting T_S_C.
  template <typename BodyPoseAt>
  std::vector<Eigen::Isometry3d> subframePoses(double t, BodyPoseAt T_E_S_at, const Eigen::Isometry3d& T_S_C) const {
    std::vector<Eigen::Isometry3d> T_E_C;
    for (double ts : subframeTimes(t)) T_E_C.push_back(T_E_S_at(ts) * T_S_C);
    return T_E_C;
  }

  // mono8 frame exposed over the sub-frame poses (T_E_C: world <- camera optical), time t [s].
  // Non-finite poses are skipped; with none left the frame shows the uniform sky grey.
  void render(const std::vector<Eigen::Isometry3d>& T_W_C_subframes, double t, cv::Mat& image);

  // The two stages of render(), public for the benchmark and the tests:
  // adds the scene radiance [texture DN] seen from one pose to `accumulator` (CV_32FC1, size
  // of the image);
  void accumulateRadiance(const Eigen::Isometry3d& T_E_C, cv::Mat& accumulator) const;
  // The same for image rows [row_begin, row_end) only.
  void accumulateRows(const Eigen::Isometry3d& T_E_C, int row_begin, int row_end, cv::Mat& accumulator) const;
  // exposure, gain, lighting, vignetting, noise and quantisation of radiance summed over
  // `n_subframes` poses; advances the auto exposure and the noise bank.
  void expose(const cv::Mat& accumulator, int n_subframes, double t, cv::Mat& image);

  // The scenario's camera faults (exposure steps and hunting, motion-blur bursts) by frame
  // time; the schedule must outlive the renderer. nullptr: none.
  void setFaults(const FaultSchedule* faults) { faults_ = faults; }
  static constexpr int kBlurSubframes = 8;  // poses of a motion-blur burst frame at least

  double exposureScale() const { return exposure_scale_; }
  double gainAt(double t) const;
  const CameraModel& camera() const { return camera_; }
  const RenderSettings& settings() const { return settings_; }
  std::uint64_t skippedPoses() const { return skipped_poses_; }

 private:
  // A box and the texel rectangle of the floor where rays that can hit it land (any_ray: the
  // camera is not above the box, every ray is tested).
  struct BoxShadow {
    const FloorBox* box = nullptr;
    float u_min = 0, u_max = 0, v_min = 0, v_max = 0;
    bool any_ray = false;
  };
  std::vector<BoxShadow> boxShadows(const Eigen::Vector3d& p_EC) const;
  // Radiance of a pixel whose ray (from p_EC, rotation R_EC, floor hit at texel (U, V)) hits a
  // box; nothing if it sees the floor.
  std::optional<float> boxRadiance(const std::vector<BoxShadow>& shadows, const Eigen::Vector3d& p_EC,
                                   const Eigen::Matrix3d& R_EC, std::size_t pixel, float U, float V) const;

  // Pose at time t, linear in position and slerp in rotation between the sampled poses.
  static Eigen::Isometry3d interpolatePose(const std::vector<Eigen::Isometry3d>& T_E_C,
                                           const std::vector<double>& times, double t);

  CameraFaults faultsAt(double t) const;

  CameraModel camera_;
  std::shared_ptr<const World> world_;
  const FaultSchedule* faults_ = nullptr;
  RenderSettings settings_;
  TexturePyramid pyramid_;
  // Per pixel (row-major): unit bearing in the camera frame, and the level offset
  // 0.5 log2(solid angle [sr]) of the pixel's footprint; relative illumination.
  std::vector<float> bearing_x_, bearing_y_, bearing_z_, log2_footprint_;
  std::vector<float> vignetting_;
  std::vector<float> noise_bank_;  // unit Gaussian samples
  std::mt19937_64 rng_;
  cv::Mat accumulator_;
  double exposure_scale_ = 1.0;
  double last_expose_t_ = 0.0;
  bool exposed_once_ = false;
  std::uint64_t skipped_poses_ = 0;
};

}  // namespace sim
}  // namespace monoquad
