#include "monoquad/vo/geometry.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "monoquad/common/rotation.h"

namespace monoquad {
namespace vo {

namespace {
constexpr double kMadToSigma = 1.4826;
}  // namespace

Eigen::Isometry3d expSE3(const Vector6d& xi) {
  const Eigen::Vector3d v = xi.head<3>(), w = xi.tail<3>();
  const double theta = w.norm();
  const Eigen::Matrix3d W = common::skew(w);
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  if (theta > 1e-8) {
    V += (1 - std::cos(theta)) / (theta * theta) * W + (theta - std::sin(theta)) / (theta * theta * theta) * W * W;
  } else {
    V += 0.5 * W;
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = common::expSO3(w);
  T.translation() = V * v;
  return T;
}

double triangulateDepth(const Eigen::Isometry3d& T_BA, const Eigen::Vector3d& f_A, const Eigen::Vector3d& f_B) {
  Eigen::Matrix<double, 3, 2> A;
  A.col(0) = T_BA.linear() * f_A;
  A.col(1) = -f_B;
  const Eigen::Matrix2d AtA = A.transpose() * A;
  const double det = AtA.determinant();
  if (!(std::abs(det) > 1e-12)) return -1.0;
  const Eigen::Vector2d d = AtA.inverse() * (A.transpose() * -T_BA.translation());
  return d[1] > 0 ? d[0] : -1.0;
}

Eigen::Matrix3d rayCovariance(const Eigen::Vector3d& f, double sigma_perp, double sigma_along) {
  const Eigen::Matrix3d along = f * f.transpose();
  return sigma_perp * sigma_perp * (Eigen::Matrix3d::Identity() - along) + sigma_along * sigma_along * along;
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double robustSigma(std::vector<double>& abs_residuals) {
  if (abs_residuals.empty()) return 0.0;
  const auto mid = abs_residuals.begin() + abs_residuals.size() / 2;
  std::nth_element(abs_residuals.begin(), mid, abs_residuals.end());
  return kMadToSigma * *mid;
}

}  // namespace vo
}  // namespace monoquad
