// Small geometry helpers of the VO: SE(3) increments, two-view triangulation on bearings,
// robust weights.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace monoquad {
namespace vo {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// exp of the twist xi = [v; w] (translation part first). Perturbations act on points from the
// left, exp(xi) p = p + v + w x p to first order, so d(exp(xi) p)/d xi at 0 is [I, -[p]x].
Eigen::Isometry3d expSE3(const Vector6d& xi);

// Depth along f_A of the point seen along bearing f_A from A and f_B from B, with T_BA
// mapping A coordinates into B (least squares on d_B f_B = R_BA d_A f_A + t_BA). Negative when
// the rays are parallel or meet behind either camera.
double triangulateDepth(const Eigen::Isometry3d& T_BA, const Eigen::Vector3d& f_A, const Eigen::Vector3d& f_B);

// Covariance of a point along the unit bearing f: sigma_perp across the ray, sigma_along along it.
Eigen::Matrix3d rayCovariance(const Eigen::Vector3d& f, double sigma_perp, double sigma_along);

// Angle [rad] between two unit vectors, accurate for small angles.
double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// Robust IRLS weights on a residual r with scale sigma: Huber (k = 1.345) and Tukey
// (c = 4.685, zero beyond), both 1 at r = 0. Inline templates: the photometric inner loops
// call them per pixel in float.
constexpr double kHuberK = 1.345;
constexpr double kTukeyC = 4.685;

template <typename Scalar>
inline Scalar huberWeight(Scalar r, Scalar sigma) {
  const Scalar a = std::abs(r) / sigma;
  return a <= Scalar(kHuberK) ? Scalar(1) : Scalar(kHuberK) / a;
}

template <typename Scalar>
inline Scalar tukeyWeight(Scalar r, Scalar sigma) {
  const Scalar a = std::abs(r) / (sigma * Scalar(kTukeyC));
  if (a >= Scalar(1)) return Scalar(0);
  const Scalar b = 1 - a * a;
  return b * b;
}

// Robust scale of residuals: 1.4826 median(|r|) (a std for Gaussian inliers); destroys `r`'s order.
double robustSigma(std::vector<double>& abs_residuals);

}  // namespace vo
}  // namespace monoquad
