// Sparse model-based image alignment (Forster et al. 2014, SVO section IV.A): the pose of the
// current frame relative to a reference frame with known 3-D points, by minimising the
// photometric error of small patches around the projected points, coarse to fine on the
// pyramid. Inverse compositional (the reference's patch gradients and Jacobians are computed
// once per level), robust (Huber) weights on a MAD scale, an affine brightness model
// I_ref ~ alpha I_cur + beta estimated with the pose, and an optional rotation prior (the IMU's
// rotation between the frames).
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/vo/frame.h"
#include "monoquad/vo/geometry.h"

namespace monoquad {
namespace vo {

struct AlignSettings {
  // Coarsest pyramid level aligned: level 2 (160 x 120) takes the ~5 px per frame of 1 m/s at
  // 1.2 m and 40 Hz within its 4 x 4 patches, given the IMU rotation and the last translation.
  int max_level = 2;
  int min_level = 1;          // finest (feature alignment refines below it)
  int max_iterations = 15;    // per level
  double min_step = 1e-4;     // stop when the twist step is smaller [rad, VO units] (0.025 px at the centre)
  bool estimate_brightness = true;
  double rotation_prior_sigma = 0.2 * 3.14159265358979323846 / 180.0;  // [rad] of the IMU rotation prior
};

struct AlignResult {
  int n_features = 0;         // reference features used at the finest level
  double residual_sigma = 0;  // [DN] robust residual scale at the finest level
  double alpha = 1, beta = 0; // brightness: I_ref ~ alpha I_cur + beta
  int iterations = 0;         // over all levels
};

class SparseImageAlign {
 public:
  explicit SparseImageAlign(const AlignSettings& settings) : settings_(settings) {}

  // Refines T_cur_ref (current camera <- reference camera, the initial guess in and the result
  // out) from the reference's features that have map points. R_cur_ref_prior: the IMU's
  // rotation between the frames, weighted by rotation_prior_sigma.
  AlignResult align(const Frame& ref, const Frame& cur, Eigen::Isometry3d& T_cur_ref,
                    const std::optional<Eigen::Matrix3d>& R_cur_ref_prior = std::nullopt) const;

 private:
  AlignSettings settings_;
};

}  // namespace vo
}  // namespace monoquad
