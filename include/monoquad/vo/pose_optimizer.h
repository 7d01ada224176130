// Refinement after feature alignment (Forster et al. 2014, SVO section IV.C): motion-only
// Gauss-Newton on the reprojection errors of the frame's matched points (corners in two
// directions, edgelets along their gradient), with Tukey weights on a MAD scale, outliers
// unlinked; and structure-only Gauss-Newton of each point over its observations.
#pragma once

#include <Eigen/Core>

#include "monoquad/vo/frame.h"
#include "monoquad/vo/geometry.h"
#include "monoquad/vo/map.h"

namespace monoquad {
namespace vo {

struct PoseOptimizerSettings {
  int iterations = 10;
  double outlier_threshold = 2.0;   // [px] final reprojection error beyond which a match goes
  double pixel_sigma = 0.5;         // [px] measurement noise for the covariance (lower bound
                                    // of the observed scale)
};

struct PoseRefinement {
  int n_inliers = 0;
  int n_outliers = 0;
  double sigma = 0;             // [px] robust reprojection scale of the inliers
  // Covariance of the left perturbation xi = [v; w] of T_CV, T_CV <- exp(xi) T_CV.
  Matrix6d covariance = Matrix6d::Zero();
};

// Refines frame.T_CV from its features with points; unlinks the outliers' points.
PoseRefinement refinePose(Frame& frame, const PoseOptimizerSettings& settings);

// Refines the position of `point` from all its observations (keyframes and, if given, the
// feature `index` of `frame`) and its prior (Point::information_prior), `iterations`
// Gauss-Newton steps, Huber weights; updates cov.
void refinePoint(Point& point, int iterations, double pixel_sigma, const Frame* frame = nullptr, std::size_t index = 0);

}  // namespace vo
}  // namespace monoquad
