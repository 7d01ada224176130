#include "monoquad/planning/quality.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace planning {

QualityParams QualityParams::fromParams(common::ParamReader& reader, const std::string& prefix) {
  QualityParams p;
  p.pixel_sigma = reader.getDouble(prefix + "pixel_sigma", p.pixel_sigma, common::Range::positive());
  p.prior_sigma = reader.getDouble(prefix + "prior_sigma", p.prior_sigma, common::Range::positive());
  p.image_border = reader.getDouble(prefix + "image_border", p.image_border, common::Range::nonNegative());
  p.m_min = reader.getDouble(prefix + "m_min", p.m_min, common::Range::nonNegative());
  p.m_max = reader.getDouble(prefix + "m_max", p.m_max, common::Range::positive());
  if (!(p.m_max > p.m_min)) throw common::ParamError(reader.prefix() + "/" + prefix + "m_max: must exceed m_min");
  p.track_mixture = reader.getBool(prefix + "track_mixture", p.track_mixture);
  const std::string model = reader.getString(prefix + "track_model", p.track_share ? "share" : "points", {"share", "points"});
  p.track_share = model == "share";
  p.share_min = reader.getDouble(prefix + "share_min", p.share_min, common::Range::unit());
  p.share_max = reader.getDouble(prefix + "share_max", p.share_max, common::Range::unit());
  if (!(p.share_max > p.share_min)) throw common::ParamError(reader.prefix() + "/" + prefix + "share_max: must exceed share_min");
  p.angle_sigma = reader.getDouble(prefix + "angle_sigma", p.angle_sigma, common::Range::positive());
  p.scale_sigma = reader.getDouble(prefix + "scale_sigma", p.scale_sigma, common::Range::positive());
  return p;
}

// thesis (6.4)
Eigen::Vector3d requiredAcceleration(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                     const Eigen::Vector3d& p_next, double dt) {
  return (2.0 * (p_next - p) - 2.0 * v * dt) / (dt * dt);
}

// thesis (6.5) to (6.8)
Eigen::Matrix3d attitudeFor(const Eigen::Vector3d& a_E, double yaw) {
  const Eigen::Vector3d g_E(0.0, 0.0, -common::kGravity);
  Eigen::Vector3d z = a_E - g_E;
  // A free fall or faster downward command has no thrust direction: keep the body level.
  z = z.z() > 1e-6 ? z.normalized() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d x_yaw(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d y = z.cross(x_yaw).normalized();  // never degenerate: z has z > 0
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  return R;
}

// thesis (6.15)
double trackProbability(double m, double m_min, double m_max) {
  if (m <= m_min) return 0.0;
  if (m >= m_max) return 1.0;
  const double s = (m - m_min) / (m_max - m_min);
  return s * s;
}

vo::Camera cameraFromParams(common::ParamReader& reader) {
  vo::CameraInfo info;
  info.width = reader.getInt("width", 640, common::Range::closed(16, 4096));
  info.height = reader.getInt("height", 480, common::Range::closed(16, 4096));
  const std::vector<double> K = reader.requireDoubleList("K", 9);
  std::copy(K.begin(), K.end(), info.K.begin());
  info.distortion_model = reader.getString("distortion_model", "equidistant", {"plumb_bob", "equidistant"});
  info.D = reader.getDoubleList("D", std::vector<double>(info.distortion_model == "equidistant" ? 4 : 5, 0.0));
  try {
    return vo::Camera::fromInfo(info);
  } catch (const vo::CameraError& e) {
    throw common::ParamError(reader.prefix() + ": " + e.what());
  }
}

double maxViewAngle(const vo::Camera& camera) {
  double angle = 0.0;
  for (double u : {-0.5, camera.width() - 0.5}) {
    for (double v : {-0.5, camera.height() - 0.5}) {
      angle = std::max(angle, std::acos(std::clamp(camera.unproject({u, v}).z(), -1.0, 1.0)));
    }
  }
  return angle;
}

QualityModel::QualityModel(const QualityParams& params, const vo::Camera& camera, const Eigen::Matrix3d& R_SC,
                           const Eigen::Vector3d& p_SC)
    : params_(params), camera_(camera), max_view_angle_(planning::maxViewAngle(camera)), R_SC_(R_SC), p_SC_(p_SC),
      R_c_(params.pixel_sigma * params.pixel_sigma) {}

CameraPose QualityModel::cameraPose(const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& p_ES) const {
  return {R_ES * R_SC_, p_ES + R_ES * p_SC_};
}

// thesis (6.9) to (6.14). Linearising (6.11) about the map point:
//   u_k ~ pi(l_C) + J R_EC^T (e_lk - dp) + e_ck,  with J = d pi / d l_C,
// so H = d u / d p = -J R_EC^T, V = d u / d e_lk = J R_EC^T = -H, and the image residual has
// covariance S = V R_lk V^T + R_ck. Without R_ck (thesis 6.14) an isotropic R_lk gives
// I_k = V^T (V V^T)^-1 V / sigma_l^2, a projector that does not depend on the distance to the
// point or on the pixel noise at all; with it, far points (small J) inform less, as they must.
bool QualityModel::pointInformation(const CameraPose& pose, const MapPoint& point, Eigen::Matrix3d& I_k) const {
  const Eigen::Vector3d l_C = pose.R_EC.transpose() * (point.p_E - pose.p_EC);  // (6.10)
  if (!(l_C.z() > 0)) return false;
  const std::optional<Eigen::Vector2d> px = camera_.project(l_C);
  if (!px || !camera_.inImage(*px, params_.image_border)) return false;
  const Eigen::Matrix<double, 2, 3> V = camera_.projectJacobian(l_C) * pose.R_EC.transpose();
  Eigen::Matrix2d S = V * point.cov_E * V.transpose();
  S(0, 0) += R_c_;
  S(1, 1) += R_c_;
  I_k.noalias() = V.transpose() * S.inverse() * V;
  return I_k.allFinite();
}

double QualityModel::recognitionProbability(const MapPoint& point, const Eigen::Vector3d& p_EC) const {
  // exp(-(1 - cos a) / angle_sigma^2 - ln(s)^2 / (2 scale_sigma^2)): for small angles the
  // Gaussian in a; written in cos a and s^2 so no acos and one log per point.
  const Eigen::Vector3d ray = p_EC - point.p_E;  // point -> camera
  const double d2 = ray.squaredNorm();
  if (!(d2 > 0)) return 0.0;
  double cos_a, log_scale = 0.0;
  if (point.first_view_E) {
    const Eigen::Vector3d ray0 = *point.first_view_E - point.p_E;
    const double d02 = ray0.squaredNorm();
    if (!(d02 > 0)) return 0.0;
    cos_a = ray.dot(ray0) / std::sqrt(d2 * d02);
    log_scale = 0.5 * std::log(d2 / d02);
  } else {
    cos_a = ray.z() / std::sqrt(d2);  // against the floor normal
  }
  const double sa = params_.angle_sigma, ss = params_.scale_sigma;
  return std::exp(-(1.0 - cos_a) / (sa * sa) - 0.5 * log_scale * log_scale / (ss * ss));
}

// thesis (6.15), (6.16)
Quality QualityModel::evaluate(const CameraPose& pose, const std::vector<MapPoint>& points, double weight,
                               std::optional<double> view_share) const {
  Quality q;
  Eigen::Matrix3d info_sum = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d I_k;
  for (const MapPoint& point : points) {
    if (!pointInformation(pose, point, I_k)) continue;
    const double p_k = recognitionProbability(point, pose.p_EC);
    info_sum += p_k * I_k;
    q.expected_points += p_k;
    ++q.n_active;
  }
  q.expected_points *= weight;
  q.p_track = params_.track_share && view_share
                  ? trackProbability(*view_share, params_.share_min, params_.share_max)
                  : trackProbability(q.expected_points, params_.m_min, params_.m_max);
  const double prior_var = params_.prior_sigma * params_.prior_sigma;
  Eigen::Matrix3d info = ((params_.track_mixture ? 1.0 : q.p_track) * weight) * info_sum;
  info.diagonal().array() += 1.0 / prior_var;
  q.P = info.llt().solve(Eigen::Matrix3d::Identity());
  if (params_.track_mixture) {
    q.P *= q.p_track;
    q.P.diagonal().array() += (1.0 - q.p_track) * prior_var;
  }
  q.trace = q.P.trace();
  return q;
}

}  // namespace planning
}  // namespace monoquad
