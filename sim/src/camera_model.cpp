#include "monoquad/sim/camera_model.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace sim {

namespace {

using common::ParamError;

bool isEquidistant(const CameraModel& c) { return c.distortion_model == "equidistant"; }

// Equidistant: theta_d(theta) = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8).
double fisheyeThetaD(const std::vector<double>& k, double theta, double* derivative = nullptr) {
  const double t2 = theta * theta;
  const double poly = 1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])));
  if (derivative) {
    *derivative = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
  }
  return theta * poly;
}

// Plumb bob radial factor 1 + k1 r^2 + k2 r^4 + k3 r^6 (D = k1 k2 p1 p2 k3).
double radialFactor(const std::vector<double>& D, double r2) {
  return 1 + r2 * (D[0] + r2 * (D[1] + r2 * D[4]));
}

// Inverse of fisheyeThetaD by Newton (the function is monotonic within max_angle).
double fisheyeTheta(const std::vector<double>& k, double theta_d) {
  double theta = theta_d;
  for (int i = 0; i < 30; ++i) {
    double slope;
    const double err = fisheyeThetaD(k, theta, &slope) - theta_d;
    theta -= err / slope;
    if (std::abs(err) < 1e-15) break;
  }
  return theta;
}

}  // namespace

CameraModel CameraModel::fromParams(common::ParamReader& reader) {
  CameraModel c;
  c.width = reader.getInt("width", 640, common::Range::closed(16, 2048));
  c.height = reader.getInt("height", 480, common::Range::closed(16, 2048));
  const std::vector<double> K = reader.getDoubleList(
      "K", {360.0, 0.0, 319.5, 0.0, 360.0, 239.5, 0.0, 0.0, 1.0}, 9);
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1) {
    throw ParamError(reader.prefix() + "/K: must be [fx, 0, cx, 0, fy, cy, 0, 0, 1]");
  }
  c.fx = K[0];
  c.cx = K[2];
  c.fy = K[4];
  c.cy = K[5];
  c.distortion_model =
      reader.getString("distortion_model", "equidistant", {"plumb_bob", "equidistant"});
  c.D = reader.getDoubleList("D", isEquidistant(c) ? std::vector<double>{0, 0, 0, 0}
                                                   : std::vector<double>{0, 0, 0, 0, 0});
  try {
    c.validate();
  } catch (const ParamError& e) {
    throw ParamError(reader.prefix() + "/" + e.what());
  }
  return c;
}

PublishedCamera PublishedCamera::fromParams(common::ParamReader& reader, const CameraModel& truth) {
  // A 10 % focal error or 50 ms of offset is no calibration any more: a typo.
  constexpr double kMaxFocalError = 0.1, kMaxTimeOffset = 0.05, kMaxTransferLatency = 0.05;
  PublishedCamera p;
  p.info = truth;
  const double scale = reader.getDouble("calibration_error/focal_scale", 1.0,
                                        common::Range::closed(1.0 - kMaxFocalError, 1.0 + kMaxFocalError));
  p.info.fx *= scale;
  p.info.fy *= scale;
  const std::vector<double> offset = reader.getDoubleList("calibration_error/D_offset", {});
  if (!offset.empty()) {
    if (offset.size() != truth.D.size()) {
      throw ParamError(reader.prefix() + "/calibration_error/D_offset: needs " + std::to_string(truth.D.size()) +
                       " values (one per D coefficient) or none, got " + std::to_string(offset.size()));
    }
    for (std::size_t i = 0; i < offset.size(); ++i) p.info.D[i] += offset[i];
  }
  try {
    p.info.validate();
  } catch (const ParamError& e) {
    throw ParamError(reader.prefix() + "/calibration_error/D_offset: the published camera is invalid: " + e.what());
  }
  p.time_offset = reader.getDouble("time_offset", 0.0, common::Range::closed(-kMaxTimeOffset, kMaxTimeOffset));
  p.transfer_latency = reader.getDouble("transfer_latency", 0.0, common::Range::closed(0.0, kMaxTransferLatency));
  return p;
}

void CameraModel::validate() {
  if (width < 1 || height < 1) throw ParamError("width/height: must be positive");
  if (!(fx > 0 && fy > 0 && std::isfinite(fx) && std::isfinite(fy))) {
    throw ParamError("K: fx and fy must be positive and finite");
  }
  if (!(std::isfinite(cx) && std::isfinite(cy))) throw ParamError("K: cx, cy must be finite");
  const std::size_t n = isEquidistant(*this) ? 4 : 5;
  if (distortion_model != "equidistant" && distortion_model != "plumb_bob") {
    throw ParamError("distortion_model: '" + distortion_model +
                     "' is not one of plumb_bob, equidistant");
  }
  if (D.size() != n) {
    throw ParamError("D: " + distortion_model + " needs " + std::to_string(n) +
                     " coefficients, got " + std::to_string(D.size()));
  }
  for (double d : D) {
    if (!std::isfinite(d)) throw ParamError("D: coefficients must be finite");
  }
  // The distortion must be one-to-one out to the image corners: find the first angle where
  // the distorted radius stops growing, scanning in 0.05 deg steps.
  const double step = 0.05 * common::kDegToRad;
  const double limit = isEquidistant(*this) ? 0.5 * common::kPi - 1e-6 : 89.0 * common::kDegToRad;
  max_angle = limit;
  for (double a = step; a < limit; a += step) {
    double slope;
    if (isEquidistant(*this)) {
      fisheyeThetaD(D, a, &slope);
    } else {
      const double r = std::tan(a), r2 = r * r;
      slope = 1 + r2 * (3 * D[0] + r2 * (5 * D[1] + r2 * 7 * D[4]));
    }
    if (slope <= 0) {
      max_angle = a - step;
      break;
    }
  }
  // Every image corner must lie inside the one-to-one part (the tangential terms of plumb_bob
  // are small next to the radial ones and are left out of this check).
  const double rd_max = isEquidistant(*this)
                            ? fisheyeThetaD(D, max_angle)
                            : std::tan(max_angle) * radialFactor(D, std::pow(std::tan(max_angle), 2));
  for (double u : {-0.5, width - 0.5}) {
    for (double v : {-0.5, height - 0.5}) {
      if (Eigen::Vector2d((u - cx) / fx, (v - cy) / fy).norm() >= rd_max) {
        throw ParamError("D: the " + distortion_model +
                         " distortion is not one-to-one out to the image corners");
      }
    }
  }
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& m) const {
  const double x = m.x(), y = m.y(), r2 = x * x + y * y;
  if (isEquidistant(*this)) {
    const double r = std::sqrt(r2);
    if (r < 1e-12) return m;
    return m * (fisheyeThetaD(D, std::atan(r)) / r);
  }
  const double radial = radialFactor(D, r2);
  const double p1 = D[2], p2 = D[3];
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& md) const {
  if (isEquidistant(*this)) {
    const double theta_d = md.norm();
    if (theta_d < 1e-12) return md;
    return md * (std::tan(fisheyeTheta(D, theta_d)) / theta_d);
  }
  // Newton on the 2-D plumb bob map, started at the distorted point.
  Eigen::Vector2d m = md;
  const double k1 = D[0], k2 = D[1], p1 = D[2], p2 = D[3], k3 = D[4];
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector2d err = distort(m) - md;
    if (err.norm() < 1e-14) break;
    const double x = m.x(), y = m.y(), r2 = x * x + y * y;
    const double radial = radialFactor(D, r2);
    const double dradial = k1 + r2 * (2 * k2 + 3 * k3 * r2);  // d radial / d r2
    Eigen::Matrix2d J;
    J(0, 0) = radial + 2 * x * x * dradial + 2 * p1 * y + 6 * p2 * x;
    J(0, 1) = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
    J(1, 0) = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
    J(1, 1) = radial + 2 * y * y * dradial + 6 * p1 * y + 2 * p2 * x;
    m -= J.inverse() * err;
  }
  return m;
}

bool CameraModel::inImage(const Eigen::Vector2d& px) const {
  return px.x() >= -0.5 && px.y() >= -0.5 && px.x() <= width - 0.5 && px.y() <= height - 0.5;
}

bool CameraModel::project(const Eigen::Vector3d& p_C, Eigen::Vector2d& px) const {
  if (!(p_C.z() > 0) || !p_C.allFinite()) return false;
  const Eigen::Vector2d m = p_C.head<2>() / p_C.z();
  if (std::atan(m.norm()) > max_angle) return false;
  const Eigen::Vector2d md = distort(m);
  px = {fx * md.x() + cx, fy * md.y() + cy};
  return inImage(px);
}

Eigen::Vector3d CameraModel::unproject(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d md((px.x() - cx) / fx, (px.y() - cy) / fy);
  if (isEquidistant(*this)) {
    // Straight from theta, so angles near 90 deg stay exact.
    const double theta_d = md.norm();
    if (theta_d < 1e-12) return Eigen::Vector3d::UnitZ();
    const double theta = fisheyeTheta(D, theta_d);
    const Eigen::Vector2d dir = md / theta_d;
    return {std::sin(theta) * dir.x(), std::sin(theta) * dir.y(), std::cos(theta)};
  }
  const Eigen::Vector2d m = undistort(md);
  return Eigen::Vector3d(m.x(), m.y(), 1.0).normalized();
}

double CameraModel::horizontalFov() const {
  const Eigen::Vector3d left = unproject({-0.5, cy});
  const Eigen::Vector3d right = unproject({width - 0.5, cy});
  return std::acos(std::clamp(left.dot(right), -1.0, 1.0));
}

}  // namespace sim
}  // namespace monoquad
