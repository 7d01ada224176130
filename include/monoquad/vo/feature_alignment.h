// Feature alignment (Forster et al. 2014, SVO section IV.B, "relaxation"): each map point's
// patch in its best reference keyframe, warped affinely into the current frame by the
// point's depth and the relative pose, is aligned to the current image with sub-pixel
// accuracy (8 x 8 pixels, inverse compositional, with gain and bias), on the pyramid level
// where the warp is closest to a unit scale. Edgelets move only along their gradient.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/vo/frame.h"
#include "monoquad/vo/map.h"

namespace monoquad {
namespace vo {

struct FeatureAlignSettings {
  int max_iterations = 10;
  double min_step = 0.01;       // [px at the search level] converged below
  double max_residual = 12.0;   // [DN] RMS after gain and bias: a larger one is no match
  double max_shift = 4.0;       // [px at the search level] from the prediction
  // Patches lie on planes normal to the `vision` z axis (the floor: V is levelled by gravity at
  // initialisation, thesis 5.2.2) instead of on spheres around the reference camera.
  bool floor_patches = true;
};

// 2 x 2 affine warp from reference pixels at `level_ref` to current level-0 pixels of the patch
// around px_ref (bearing f_ref, point p_ref = distance f_ref in the reference camera). The
// patch is taken on the plane through p_ref with normal n_ref (reference camera frame) if
// given, else on the sphere of radius `distance` (SVO's choice, wrong by the obliquity of the
// surface: over a floor seen 30 deg off axis from a camera moved 12 % of the height, ~7 % in
// scale).
Eigen::Matrix2d affineWarp(const Camera& camera, const Eigen::Isometry3d& T_cur_ref, const Eigen::Vector2d& px_ref,
                           const Eigen::Vector3d& f_ref, double distance, int level_ref,
                           const std::optional<Eigen::Vector3d>& n_ref = std::nullopt);
// The current pyramid level where the warped patch keeps about its reference size.
int searchLevel(const Eigen::Matrix2d& A_cur_ref, int max_level);

constexpr int kAlignPatch = 8;                     // aligned patch side [px]
constexpr int kAlignBordered = kAlignPatch + 2;    // with the one-pixel border for gradients
// The bordered reference patch (row-major) as seen on current level `level`: each current pixel
// offset mapped back through the warp into ref_img (the reference pyramid at level_ref).
bool warpPatch(const cv::Mat& ref_img, const Eigen::Matrix2d& A_cur_ref, const Eigen::Vector2d& px_ref,
               int level_ref, int level, float* patch_with_border);

class FeatureAligner {
 public:
  explicit FeatureAligner(const FeatureAlignSettings& settings) : settings_(settings) {}

  // Finds `point` in `cur` from the predicted pixel px_cur (level 0; refined in place).
  // On success returns the feature (px, bearing, level, type and gradient of the reference
  // observation, mapped into the current frame; point not set).
  std::optional<Feature> findMatch(const Point& point, const Frame& cur, Eigen::Vector2d& px_cur) const;

  // The 2-D (or, with edge_dir, 1-D along it) alignment of a patch with a one-pixel border
  // (10 x 10, row-major) to `img` around px (pixels of img, refined in place).
  bool align(const cv::Mat& img, const float* patch_with_border, Eigen::Vector2d& px,
             const std::optional<Eigen::Vector2d>& edge_dir) const;

 private:
  FeatureAlignSettings settings_;
};

}  // namespace vo
}  // namespace monoquad
