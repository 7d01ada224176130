#include "monoquad/planning/camera.h"

#include <algorithm>
#include <cmath>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace planning {

namespace {

using common::ParamError;

// Equidistant: theta_d(theta) = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8).
double thetaD(const std::vector<double>& k, double theta, double& slope) {
  const double t2 = theta * theta;
  slope = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
  return theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

// Plumb bob radial factor 1 + k1 r^2 + k2 r^4 + k3 r^6 and its derivative in r^2.
double radial(const std::vector<double>& D, double r2, double& d_dr2) {
  d_dr2 = D[0] + r2 * (2 * D[1] + 3 * D[4] * r2);
  return 1 + r2 * (D[0] + r2 * (D[1] + r2 * D[4]));
}

}  // namespace

LensCamera::LensCamera(const Intrinsics& in) : in_(in) {
  if (in_.width < 1 || in_.height < 1) throw ParamError("width/height: must be positive");
  if (!(in_.fx > 0 && in_.fy > 0 && std::isfinite(in_.fx) && std::isfinite(in_.fy))) {
    throw ParamError("K: fx and fy must be positive and finite");
  }
  if (!(std::isfinite(in_.cx) && std::isfinite(in_.cy))) throw ParamError("K: cx, cy must be finite");
  if (in_.distortion_model != "equidistant" && in_.distortion_model != "plumb_bob") {
    throw ParamError("distortion_model: '" + in_.distortion_model + "' is not one of plumb_bob, equidistant");
  }
  equidistant_ = in_.distortion_model == "equidistant";
  const std::size_t n = equidistant_ ? 4 : 5;
  if (in_.D.size() != n) {
    throw ParamError("D: " + in_.distortion_model + " needs " + std::to_string(n) + " coefficients");
  }
  for (double d : in_.D) {
    if (!std::isfinite(d)) throw ParamError("D: coefficients must be finite");
  }
  // Distorted radius as a function of the angle off axis; one-to-one up to max_angle_.
  auto distortedRadius = [&](double angle, double& slope) {
    if (equidistant_) return thetaD(in_.D, angle, slope);
    const double r = std::tan(angle), r2 = r * r;
    double dummy;
    slope = 1 + r2 * (3 * in_.D[0] + r2 * (5 * in_.D[1] + r2 * 7 * in_.D[4]));
    return r * radial(in_.D, r2, dummy);
  };
  const double step = 0.05 * common::kDegToRad;
  const double limit = 89.0 * common::kDegToRad;  // the model works on x/z, y/z
  max_angle_ = limit;
  double slope;
  for (double a = step; a < limit; a += step) {
    distortedRadius(a, slope);
    if (slope <= 0) {
      max_angle_ = a - step;
      break;
    }
  }
  double rd_corner = 0;
  for (double u : {-0.5, in_.width - 0.5}) {
    for (double v : {-0.5, in_.height - 0.5}) {
      rd_corner = std::max(rd_corner, Eigen::Vector2d((u - in_.cx) / in_.fx, (v - in_.cy) / in_.fy).norm());
    }
  }
  if (distortedRadius(max_angle_, slope) <= rd_corner) {
    throw ParamError("D: the " + in_.distortion_model + " distortion is not one-to-one out to the image corners");
  }
  max_tan2_ = std::tan(max_angle_) * std::tan(max_angle_);
  double lo = 0, hi = max_angle_;  // bisection: the angle of the farthest corner
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (distortedRadius(mid, slope) < rd_corner ? lo : hi) = mid;
  }
  max_view_angle_ = hi;
}

LensCamera LensCamera::fromParams(common::ParamReader& reader) {
  Intrinsics in;
  in.width = reader.getInt("width", in.width, common::Range::closed(16, 4096));
  in.height = reader.getInt("height", in.height, common::Range::closed(16, 4096));
  const std::vector<double> K =
      reader.getDoubleList("K", {in.fx, 0.0, in.cx, 0.0, in.fy, in.cy, 0.0, 0.0, 1.0}, 9);
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1) {
    throw ParamError(reader.prefix() + "/K: must be [fx, 0, cx, 0, fy, cy, 0, 0, 1]");
  }
  in.fx = K[0];
  in.cx = K[2];
  in.fy = K[4];
  in.cy = K[5];
  in.distortion_model = reader.getString("distortion_model", in.distortion_model, {"plumb_bob", "equidistant"});
  in.D = reader.getDoubleList("D", in.distortion_model == "equidistant" ? std::vector<double>(4, 0.0)
                                                                        : std::vector<double>(5, 0.0));
  try {
    return LensCamera(in);
  } catch (const ParamError& e) {
    throw ParamError(reader.prefix() + "/" + e.what());
  }
}

Eigen::Vector2d LensCamera::distort(const Eigen::Vector2d& m, Eigen::Matrix2d& J) const {
  const double r2 = m.squaredNorm();
  if (equidistant_) {
    const double r = std::sqrt(r2);
    if (r < 1e-9) {
      J.setIdentity();
      return m;
    }
    // md = g(r) m with g = theta_d(atan r) / r.
    const double theta = std::atan(r);
    double slope;
    const double td = thetaD(in_.D, theta, slope);
    const double g = td / r;
    const double dg_dr = (slope / (1 + r2) * r - td) / r2;
    J = g * Eigen::Matrix2d::Identity() + (dg_dr / r) * m * m.transpose();
    return g * m;
  }
  const double x = m.x(), y = m.y();
  const double k_p1 = in_.D[2], k_p2 = in_.D[3];
  double d_dr2;
  const double rad = radial(in_.D, r2, d_dr2);
  J(0, 0) = rad + 2 * x * x * d_dr2 + 2 * k_p1 * y + 6 * k_p2 * x;
  J(0, 1) = 2 * x * y * d_dr2 + 2 * k_p1 * x + 2 * k_p2 * y;
  J(1, 0) = J(0, 1);
  J(1, 1) = rad + 2 * y * y * d_dr2 + 6 * k_p1 * y + 2 * k_p2 * x;
  return {x * rad + 2 * k_p1 * x * y + k_p2 * (r2 + 2 * x * x), y * rad + k_p1 * (r2 + 2 * y * y) + 2 * k_p2 * x * y};
}

bool LensCamera::project(const Eigen::Vector3d& p_C, double border, Eigen::Vector2d& px,
                         Eigen::Matrix<double, 2, 3>& J) const {
  const double z = p_C.z();
  if (!(z > 0)) return false;
  const double inv_z = 1.0 / z;
  const Eigen::Vector2d m(p_C.x() * inv_z, p_C.y() * inv_z);
  if (m.squaredNorm() > max_tan2_) return false;
  Eigen::Matrix2d J_d;
  const Eigen::Vector2d md = distort(m, J_d);
  const Eigen::Vector2d uv(in_.fx * md.x() + in_.cx, in_.fy * md.y() + in_.cy);
  if (!(uv.x() >= border - 0.5 && uv.y() >= border - 0.5 && uv.x() <= in_.width - 0.5 - border &&
        uv.y() <= in_.height - 0.5 - border)) {
    return false;
  }
  Eigen::Matrix<double, 2, 3> J_m;  // d m / d p_C
  J_m << inv_z, 0, -m.x() * inv_z, 0, inv_z, -m.y() * inv_z;
  J = J_d * J_m;
  J.row(0) *= in_.fx;
  J.row(1) *= in_.fy;
  px = uv;
  return true;
}

}  // namespace planning
}  // namespace monoquad
