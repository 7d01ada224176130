#include "monoquad/vo/camera.h"

#include <cmath>

#include <Eigen/LU>

namespace monoquad {
namespace vo {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Below this radius off axis (normalised units) the equidistant map is its first-order limit.
constexpr double kAxisRadius = 1e-12;
constexpr int kNewtonIterations = 30;
constexpr double kNewtonTolerance = 1e-15;

// Equidistant theta_d(theta) = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
// and its derivative.
double fisheyeThetaD(const std::array<double, 5>& k, double theta, double* slope) {
  const double t2 = theta * theta;
  if (slope) *slope = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
  return theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

// Plumb bob on normalised pinhole coordinates m, with d md / d m.
Eigen::Vector2d plumbBob(const std::array<double, 5>& d, const Eigen::Vector2d& m, Eigen::Matrix2d* J) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double x = m.x(), y = m.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  if (J) {
    const double dradial = k1 + r2 * (2 * k2 + r2 * 3 * k3);  // d radial / d r2
    (*J)(0, 0) = radial + 2 * x * x * dradial + 2 * p1 * y + 6 * p2 * x;
    (*J)(0, 1) = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
    (*J)(1, 0) = (*J)(0, 1);
    (*J)(1, 1) = radial + 2 * y * y * dradial + 6 * p1 * y + 2 * p2 * x;
  }
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw CameraError("camera_info field '" + field + "': " + what);
}

}  // namespace

Camera Camera::fromInfo(const CameraInfo& info) {
  Camera c;
  require(info.width >= 16 && info.height >= 16, "width/height", "must be at least 16 px");
  const auto& K = info.K;
  for (double k : K) require(std::isfinite(k), "K", "must be finite");
  require(K[1] == 0 && K[3] == 0 && K[6] == 0 && K[7] == 0 && K[8] == 1, "K",
          "must be [fx, 0, cx, 0, fy, cy, 0, 0, 1]");
  require(K[0] > 0 && K[4] > 0, "K", "fx and fy must be positive");
  c.width_ = info.width;
  c.height_ = info.height;
  c.fx_ = K[0];
  c.cx_ = K[2];
  c.fy_ = K[4];
  c.cy_ = K[5];
  std::size_t n = 0;
  if (info.distortion_model == "equidistant") {
    c.model_ = Model::kEquidistant;
    n = 4;
  } else if (info.distortion_model == "plumb_bob") {
    c.model_ = Model::kPlumbBob;
    n = 5;
  } else {
    require(false, "distortion_model", "'" + info.distortion_model + "' is not equidistant or plumb_bob");
  }
  require(info.D.size() == n, "D",
          info.distortion_model + " needs " + std::to_string(n) + " coefficients, got " +
              std::to_string(info.D.size()));
  for (std::size_t i = 0; i < n; ++i) {
    require(std::isfinite(info.D[i]), "D", "coefficients must be finite");
    c.d_[i] = info.D[i];
  }
  // The first angle where the distorted radius stops growing bounds project(): a polynomial
  // lens folds back there and would put far-away points into the image.
  const double step = 0.05 * kPi / 180.0;
  const double limit = c.model_ == Model::kEquidistant ? 0.5 * kPi - 1e-6 : 89.0 * kPi / 180.0;
  c.max_angle_ = limit;
  for (double a = step; a < limit; a += step) {
    double slope;
    if (c.model_ == Model::kEquidistant) {
      fisheyeThetaD(c.d_, a, &slope);
    } else {
      const double r2 = std::tan(a) * std::tan(a);
      slope = 1 + r2 * (3 * c.d_[0] + r2 * (5 * c.d_[1] + r2 * 7 * c.d_[4]));
    }
    if (slope <= 0) {
      c.max_angle_ = a - step;
      break;
    }
  }
  c.tan_max_angle_ = std::tan(c.max_angle_);
  const double r_max = c.model_ == Model::kEquidistant
                           ? fisheyeThetaD(c.d_, c.max_angle_, nullptr)
                           : plumbBob(c.d_, {std::tan(c.max_angle_), 0.0}, nullptr).x();
  for (double u : {-0.5, c.width_ - 0.5}) {
    for (double v : {-0.5, c.height_ - 0.5}) {
      require(Eigen::Vector2d((u - c.cx_) / c.fx_, (v - c.cy_) / c.fy_).norm() < r_max, "D",
              "the " + info.distortion_model + " distortion is not one-to-one out to the image corners");
    }
  }
  return c;
}

Eigen::Vector2d Camera::distortPoint(const Eigen::Vector3d& p, Eigen::Matrix<double, 2, 3>* J) const {
  const double x = p.x(), y = p.y(), z = p.z();
  if (model_ == Model::kEquidistant) {
    const double r = std::sqrt(x * x + y * y);
    if (r < kAxisRadius * std::abs(z)) {
      if (J) *J << 1 / z, 0, -x / (z * z), 0, 1 / z, -y / (z * z);
      return {x / z, y / z};
    }
    const double theta = std::atan2(r, z);
    double slope;
    const double theta_d = fisheyeThetaD(d_, theta, &slope);
    const double s = theta_d / r;
    if (J) {
      const double rho2 = r * r + z * z;
      const Eigen::RowVector3d dtheta(z * x / (rho2 * r), z * y / (rho2 * r), -r / rho2);
      const Eigen::RowVector3d dr(x / r, y / r, 0.0);
      const Eigen::RowVector3d ds = (slope * dtheta - s * dr) / r;
      J->row(0) = x * ds;
      J->row(1) = y * ds;
      (*J)(0, 0) += s;
      (*J)(1, 1) += s;
    }
    return {s * x, s * y};
  }
  const Eigen::Vector2d m(x / z, y / z);
  if (!J) return plumbBob(d_, m, nullptr);
  Eigen::Matrix2d Jd;
  const Eigen::Vector2d md = plumbBob(d_, m, &Jd);
  Eigen::Matrix<double, 2, 3> Jm;
  Jm << 1 / z, 0, -x / (z * z), 0, 1 / z, -y / (z * z);
  *J = Jd * Jm;
  return md;
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& p_C, Eigen::Matrix<double, 2, 3>* J) const {
  // The angle off axis exceeds max_angle_ (< 90 deg) where r > z tan(max_angle_).
  const double r = std::sqrt(p_C.x() * p_C.x() + p_C.y() * p_C.y());
  if (!(p_C.z() > 0) || r > p_C.z() * tan_max_angle_) return std::nullopt;
  const Eigen::Vector2d md = distortPoint(p_C, J);
  if (J) {
    J->row(0) *= fx_;
    J->row(1) *= fy_;
  }
  return Eigen::Vector2d(fx_ * md.x() + cx_, fy_ * md.y() + cy_);
}

Eigen::Matrix<double, 2, 3> Camera::projectJacobian(const Eigen::Vector3d& p_C) const {
  Eigen::Matrix<double, 2, 3> J;
  distortPoint(p_C, &J);
  J.row(0) *= fx_;
  J.row(1) *= fy_;
  return J;
}

Eigen::Vector3d Camera::unproject(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d md((px.x() - cx_) / fx_, (px.y() - cy_) / fy_);
  if (model_ == Model::kEquidistant) {
    const double theta_d = md.norm();
    if (theta_d < kAxisRadius) return Eigen::Vector3d(md.x(), md.y(), 1.0).normalized();
    double theta = theta_d;
    for (int i = 0; i < kNewtonIterations; ++i) {
      double slope;
      const double err = fisheyeThetaD(d_, theta, &slope) - theta_d;
      theta -= err / slope;
      if (std::abs(err) < kNewtonTolerance) break;
    }
    theta = std::min(theta, max_angle_);
    const Eigen::Vector2d dir = md / theta_d;
    return {std::sin(theta) * dir.x(), std::sin(theta) * dir.y(), std::cos(theta)};
  }
  Eigen::Vector2d m = md;
  for (int i = 0; i < kNewtonIterations; ++i) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d err = plumbBob(d_, m, &J) - md;
    if (err.norm() < kNewtonTolerance) break;
    m -= J.lu().solve(err);
  }
  return Eigen::Vector3d(m.x(), m.y(), 1.0).normalized();
}

bool Camera::inImage(const Eigen::Vector2d& px, double border) const {
  return px.x() >= border - 0.5 && px.y() >= border - 0.5 && px.x() <= width_ - 0.5 - border &&
         px.y() <= height_ - 0.5 - border;
}

}  // namespace vo
}  // namespace monoquad
