#include "monoquad/vo/pose_optimizer.h"

#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "monoquad/common/rotation.h"

namespace monoquad {
namespace vo {

namespace {

// A pose step below this [rad, VO units] has converged: over a scene one VO unit away it moves
// a pixel by less than 1e-3 px.
constexpr double kConvergedStep = 1e-6;

// Reprojection residual of a feature (2-D for corners; edgelets fill the first row with the
// error along the gradient and the second with zero) and its Jacobian w.r.t. p_C.
int residual(const Camera& cam, const Feature& f, const Eigen::Vector3d& p_C, Eigen::Vector2d& r,
             Eigen::Matrix<double, 2, 3>& J) {
  Eigen::Matrix<double, 2, 3> Jp;
  const auto px = cam.project(p_C, &Jp);
  if (!px) return 0;
  const Eigen::Vector2d e = f.px - *px;
  if (f.type == FeatureType::kEdgelet) {
    r << f.grad.dot(e), 0.0;
    J.row(0) = f.grad.transpose() * Jp;
    J.row(1).setZero();
    return 1;
  }
  r = e;
  J = Jp;
  return 2;
}

}  // namespace

PoseRefinement refinePose(Frame& frame, const PoseOptimizerSettings& settings) {
  PoseRefinement out;
  const Camera& cam = frame.camera();
  int n_points = 0;
  for (const Feature& f : frame.features) n_points += f.point != nullptr;
  if (n_points < 6) return out;
  // Residuals and Jacobians at the current pose, once per iteration.
  struct Measurement {
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 6> J;
  };
  std::vector<Measurement> measurements;
  measurements.reserve(n_points);
  std::vector<double> abs_r;
  abs_r.reserve(n_points);
  Matrix6d H;
  for (int it = 0; it < settings.iterations; ++it) {
    measurements.clear();
    abs_r.clear();
    for (const Feature& f : frame.features) {
      if (!f.point) continue;
      const Eigen::Vector3d p_C = frame.T_CV * f.point->p_V;
      Measurement m;
      Eigen::Matrix<double, 2, 3> Jp;
      const int dim = residual(cam, f, p_C, m.r, Jp);
      if (dim == 0) continue;
      m.J.leftCols<3>() = Jp;
      m.J.rightCols<3>() = -Jp * common::skew(p_C);
      abs_r.push_back(m.r.head(dim).norm() / std::sqrt(static_cast<double>(dim)));
      measurements.push_back(m);
    }
    // The scale follows the inliers as the pose converges (from a poor start it is large and
    // would keep gross outliers in).
    const double sigma = std::max(robustSigma(abs_r), 0.5 * settings.pixel_sigma);
    H.setZero();
    Vector6d b = Vector6d::Zero();
    for (const Measurement& m : measurements) {
      const double w = tukeyWeight(m.r.norm(), sigma);
      H += w * m.J.transpose() * m.J;
      b += w * m.J.transpose() * m.r;
    }
    const Vector6d xi = H.ldlt().solve(b);
    if (!xi.allFinite()) break;
    frame.T_CV = expSE3(xi) * frame.T_CV;
    if (xi.norm() < kConvergedStep) break;
  }
  std::vector<double> inlier_r;
  H.setZero();
  for (Feature& f : frame.features) {
    if (!f.point) continue;
    const Eigen::Vector3d p_C = frame.T_CV * f.point->p_V;
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 3> Jp;
    const int dim = residual(cam, f, p_C, r, Jp);
    if (dim == 0 || r.norm() > settings.outlier_threshold) {
      f.point.reset();
      ++out.n_outliers;
      continue;
    }
    Eigen::Matrix<double, 2, 6> J;
    J.leftCols<3>() = Jp;
    J.rightCols<3>() = -Jp * common::skew(p_C);
    H += J.transpose() * J;
    inlier_r.push_back(r.norm() / std::sqrt(static_cast<double>(dim)));
    ++out.n_inliers;
  }
  out.sigma = robustSigma(inlier_r);
  const double s = std::max(out.sigma, settings.pixel_sigma);
  out.covariance = H.ldlt().solve(Matrix6d::Identity()) * (s * s);
  return out;
}

void refinePoint(Point& point, int iterations, double pixel_sigma, const Frame* frame, std::size_t index) {
  struct Obs {
    const Frame* frame;
    const Feature* feature;
  };
  std::vector<Obs> obs;
  std::vector<std::shared_ptr<Frame>> keep_alive;
  for (const Observation& o : point.observations) {
    auto kf = o.frame.lock();
    if (!kf) continue;
    obs.push_back({kf.get(), &kf->features[o.feature]});
    keep_alive.push_back(std::move(kf));
  }
  if (frame) obs.push_back({frame, &frame->features[index]});
  if (obs.size() < 2) return;
  // Information [1 / VO units^2]: the observations' at pixel_sigma, and the point's prior.
  const double w_px = 1.0 / (pixel_sigma * pixel_sigma);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int it = 0; it < iterations; ++it) {
    H = point.information_prior;
    Eigen::Vector3d b = point.information_prior * (point.p_prior - point.p_V);
    for (const Obs& o : obs) {
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, 3> Jp;
      if (residual(o.frame->camera(), *o.feature, o.frame->T_CV * point.p_V, r, Jp) == 0) continue;
      const Eigen::Matrix<double, 2, 3> J = Jp * o.frame->T_CV.linear();
      const double w = w_px * huberWeight(r.norm(), pixel_sigma);
      H += w * J.transpose() * J;
      b += w * J.transpose() * r;
    }
    const Eigen::Vector3d dp = H.ldlt().solve(b);
    if (!dp.allFinite()) return;
    point.p_V += dp;
    if (dp.norm() < 1e-10) break;
  }
  const Eigen::Matrix3d cov = H.inverse();
  if (cov.allFinite()) point.cov = cov;
}

}  // namespace vo
}  // namespace monoquad
