// Map initialisation for a downward camera over a floor (issue 13; thesis 5.2.2): KLT tracks
// from a reference frame until the rotation-compensated median disparity is enough, then a
// homography by RANSAC on normalised bearings, its decomposition, the solution whose floor
// normal is parallel to gravity and whose rotation agrees with the IMU's, triangulation, and
// the map scaled so that the median depth of the current frame is 1 VO unit.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/vo/frame.h"
#include "monoquad/vo/map.h"

namespace monoquad {
namespace vo {

struct InitSettings {
  int min_tracks = 50;                  // fewer tracked features: restart from the current frame
  double min_disparity = 9.0;           // [px] median disparity after removing the IMU rotation
  double ransac_threshold = 1.5;        // [px] homography inlier threshold (at the image centre)
  double min_inlier_ratio = 0.7;        // of the tracks
  double max_normal_error_deg = 12.0;   // floor normal against gravity
  double max_rotation_error_deg = 3.0;  // homography rotation against the IMU's
  int klt_window = 21;                  // [px]
  int klt_levels = 3;                   // pyramid levels above 0
};

class Initializer {
 public:
  enum class Status {
    kReference,        // this frame became the reference (first frame or a restart)
    kTracking,         // tracks alive, not enough parallax yet
    kFailed,           // enough parallax but no consistent floor: restarted from this frame
    kSuccess,          // reference and frame posed, their features attached to the new points
  };

  Initializer(const InitSettings& settings, const DetectorSettings& detector_settings);

  // Feeds a frame with its prior pose T_VC_prior: the IMU orientation R_EC with `vision`
  // aligned to E at the origin of the body (thesis 5.2.2: T_VS = [R_ES, 0], so
  // T_VC = [R_ES, 0] T_SC). The reference takes this pose; later frames use its rotation as
  // the IMU prior for the disparity and the solution check.
  Status addFrame(const std::shared_ptr<Frame>& frame, const Eigen::Isometry3d& T_VC_prior);
  void reset();

  const std::shared_ptr<Frame>& reference() const { return reference_; }
  // Current tracks (pixels in the last frame), for display.
  const std::vector<Eigen::Vector2d>& tracks() const { return tracks_; }
  double lastDisparity() const { return last_disparity_; }

 private:
  void startFrom(const std::shared_ptr<Frame>& frame, const Eigen::Isometry3d& T_VC_prior);
  bool solve(const std::shared_ptr<Frame>& frame, const Eigen::Matrix3d& R_21_prior);

  InitSettings settings_;
  DetectorSettings detector_settings_;
  std::shared_ptr<Frame> reference_;
  std::vector<std::size_t> ref_index_;      // reference feature of each track
  std::vector<Eigen::Vector2d> tracks_;     // track pixels in the last frame
  double last_disparity_ = 0;
};

}  // namespace vo
}  // namespace monoquad
