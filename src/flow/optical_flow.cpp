#include "monoquad/flow/optical_flow.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "monoquad/common/rotation.h"

namespace monoquad {
namespace flow {

namespace {

double median(std::vector<double> v) {
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

FlowParams FlowParams::fromParams(common::ParamReader& reader) {
  FlowParams p;
  p.window = reader.getInt("window", p.window, common::Range::closed(16, 1024));
  p.grid = reader.getInt("grid", p.grid, common::Range::closed(2, 32));
  p.patch = reader.getInt("patch", p.patch, common::Range::closed(5, 31));
  if (p.patch % 2 == 0) throw common::ParamError("patch: must be odd");
  p.pyramid_levels = reader.getInt("pyramid_levels", p.pyramid_levels, common::Range::closed(0, 4));
  p.max_iterations = reader.getInt("max_iterations", p.max_iterations, common::Range::closed(1, 100));
  p.min_eigen = reader.getDouble("min_eigen", p.min_eigen, common::Range::positive());
  p.min_contrast = reader.getDouble("min_contrast", p.min_contrast, common::Range::nonNegative());
  p.inlier_px = reader.getDouble("inlier_px", p.inlier_px, common::Range::positive());
  p.min_quality = reader.getDouble("min_quality", p.min_quality, common::Range::closed(0.0, 1.0));
  p.min_range = reader.getDouble("min_range", p.min_range, common::Range::positive());
  p.max_range = reader.getDouble("max_range", p.max_range, common::Range::positive());
  if (p.max_range <= p.min_range) throw common::ParamError("max_range: must exceed flow/min_range");
  p.max_dt = reader.getDouble("max_dt", p.max_dt, common::Range::positive());
  p.range_rel_std = reader.getDouble("range_rel_std", p.range_rel_std, common::Range::closed(0.0, 1.0));
  p.rotation_rel_std = reader.getDouble("rotation_rel_std", p.rotation_rel_std, common::Range::closed(0.0, 1.0));
  p.pixel_noise = reader.getDouble("pixel_noise", p.pixel_noise, common::Range::positive());
  return p;
}

const char* statusName(FlowStatus status) {
  switch (status) {
    case FlowStatus::Ok: return "OK";
    case FlowStatus::FirstFrame: return "FIRST_FRAME";
    case FlowStatus::LowQuality: return "LOW_QUALITY";
    case FlowStatus::NoRange: return "NO_RANGE";
    case FlowStatus::BadInput: return "BAD_INPUT";
  }
  return "?";
}

Eigen::Matrix3d cameraRotation(const Eigen::Matrix3d& R_SC, const Eigen::Vector3d& gyro_S, double dt) {
  return R_SC.transpose() * common::expSO3(gyro_S * dt) * R_SC;
}

Eigen::Vector2d cameraVelocityFromFlow(const Eigen::Vector2d& flow_rate, double depth) { return -depth * flow_rate; }

OpticalFlow::OpticalFlow(const FlowParams& params) : params_(params) {
  if (!(params_.camera.fx > 0.0 && params_.camera.fy > 0.0) ||
      params_.window > std::min(params_.camera.width, params_.camera.height)) {
    throw std::invalid_argument("flow: the window must fit the image and the focal lengths be positive");
  }
  const double margin = 0.5 * params_.patch + 1.0;
  const double step = (params_.window - 1 - 2.0 * margin) / (params_.grid - 1);
  for (int i = 0; i < params_.grid; ++i) {
    for (int j = 0; j < params_.grid; ++j) {
      grid_.emplace_back(static_cast<float>(margin + j * step), static_cast<float>(margin + i * step));
    }
  }
  predicted_.resize(grid_.size());
}

void OpticalFlow::reset() {
  prev_t_.reset();
}

bool OpticalFlow::windowHasContrast(const cv::Mat& window) const {
  cv::Scalar mean, stddev;
  cv::meanStdDev(window, mean, stddev);
  return stddev[0] >= params_.min_contrast;
}

FlowResult OpticalFlow::update(const cv::Mat& image, double t, const Eigen::Vector3d& gyro_S,
                               std::optional<double> range) {
  FlowResult r;
  r.t = t;
  if (image.type() != CV_8UC1 || image.cols != params_.camera.width || image.rows != params_.camera.height ||
      !std::isfinite(t) || !gyro_S.allFinite() || (prev_t_ && t <= *prev_t_)) {
    r.status = FlowStatus::BadInput;
    return r;
  }
  roi_ = cv::Rect((image.cols - params_.window) / 2, (image.rows - params_.window) / 2, params_.window, params_.window);
  const cv::Mat window = image(roi_);
  const bool textured = windowHasContrast(window);
  const cv::Size patch(params_.patch, params_.patch);
  // This frame's pyramid replaces the one before the previous frame's.
  std::vector<cv::Mat>& current = pyramids_[next_];
  const std::vector<cv::Mat>& previous = pyramids_[1 - next_];
  cv::buildOpticalFlowPyramid(window, current, patch, params_.pyramid_levels, false);
  next_ = 1 - next_;

  const double dt = prev_t_ ? t - *prev_t_ : 0.0;
  const bool have_prev = prev_t_ && dt <= params_.max_dt;
  const bool prev_textured = prev_textured_;
  prev_t_ = t;
  prev_textured_ = textured;
  if (!have_prev) {
    r.status = FlowStatus::FirstFrame;
    return r;
  }
  r.dt = dt;
  r.status = FlowStatus::LowQuality;
  if (!textured || !prev_textured) return r;

  // Predict every point under the gyro's rotation (a fixed floor point's bearing rotates by
  // R_C2C1), so Lucas-Kanade only searches the translational flow.
  const Intrinsics& K = params_.camera;
  const double ox = roi_.x, oy = roi_.y;
  const Eigen::Matrix3d R_C1C2 = cameraRotation(params_.R_SC, gyro_S, dt);
  const Eigen::Matrix3d R_C2C1 = R_C1C2.transpose();
  std::vector<Eigen::Vector2d> m1(grid_.size());
  for (std::size_t i = 0; i < grid_.size(); ++i) {
    m1[i] = Eigen::Vector2d((grid_[i].x + ox - K.cx) / K.fx, (grid_[i].y + oy - K.cy) / K.fy);
    const Eigen::Vector3d f2 = R_C2C1 * Eigen::Vector3d(m1[i].x(), m1[i].y(), 1.0);
    predicted_[i] = cv::Point2f(static_cast<float>(K.fx * f2.x() / f2.z() + K.cx - ox),
                                static_cast<float>(K.fy * f2.y() / f2.z() + K.cy - oy));
  }
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, params_.max_iterations, 0.01);
  cv::calcOpticalFlowPyrLK(previous, current, grid_, predicted_, status_, err_, patch, params_.pyramid_levels, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW, params_.min_eigen);

  // Derotated flow of each tracked point in normalised image units: the new bearing rotated
  // back into the previous frame, minus the old one.
  std::vector<Eigen::Vector2d> dm;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < grid_.size(); ++i) {
    const cv::Point2f& u2 = predicted_[i];
    if (!status_[i] || u2.x < 0 || u2.y < 0 || u2.x > params_.window - 1 || u2.y > params_.window - 1) continue;
    const Eigen::Vector3d g = R_C1C2 * Eigen::Vector3d((u2.x + ox - K.cx) / K.fx, (u2.y + oy - K.cy) / K.fy, 1.0);
    dm.push_back(g.head<2>() / g.z() - m1[i]);
    index.push_back(i);
  }
  r.tracked = static_cast<int>(dm.size());
  if (dm.empty()) return r;
  std::vector<double> xs, ys;
  for (const auto& d : dm) {
    xs.push_back(d.x());
    ys.push_back(d.y());
  }
  const Eigen::Vector2d med(median(xs), median(ys));
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum2 = Eigen::Vector2d::Zero();
  Eigen::Vector2d raw = Eigen::Vector2d::Zero(), rot = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < dm.size(); ++k) {
    const Eigen::Vector2d e = dm[k] - med;
    if (std::hypot(e.x() * K.fx, e.y() * K.fy) > params_.inlier_px) continue;
    ++r.inliers;
    sum += dm[k];
    sum2 += dm[k].cwiseProduct(dm[k]);
    const std::size_t i = index[k];
    raw += Eigen::Vector2d(predicted_[i].x - grid_[i].x, predicted_[i].y - grid_[i].y);
    const Eigen::Vector3d f2 = R_C2C1 * Eigen::Vector3d(m1[i].x(), m1[i].y(), 1.0);
    rot += Eigen::Vector2d(K.fx * f2.x() / f2.z(), K.fy * f2.y() / f2.z()) -
           Eigen::Vector2d(K.fx * m1[i].x(), K.fy * m1[i].y());
  }
  r.quality = static_cast<double>(r.inliers) / static_cast<double>(grid_.size());
  if (r.inliers == 0) return r;
  const double n = r.inliers;
  const Eigen::Vector2d mean = sum / n;
  r.flow_px = raw / n;
  r.rotation_px = rot / n;
  r.flow_rate = mean / dt;
  if (r.quality < params_.min_quality) return r;
  if (!range || !std::isfinite(*range) || *range < params_.min_range || *range > params_.max_range) {
    r.status = FlowStatus::NoRange;
    return r;
  }
  const Eigen::Vector2d v_xy = cameraVelocityFromFlow(r.flow_rate, *range);
  // Variance of the mean flow: the larger of the per-point noise and the inliers' own spread.
  const Eigen::Vector2d floor_var(std::pow(params_.pixel_noise / K.fx, 2), std::pow(params_.pixel_noise / K.fy, 2));
  const Eigen::Vector2d spread = (sum2 / n - mean.cwiseProduct(mean)).cwiseMax(0.0) * (n / std::max(1.0, n - 1.0));
  const Eigen::Vector2d rotation_var = (params_.rotation_rel_std * r.rotation_px.cwiseQuotient(Eigen::Vector2d(K.fx, K.fy)))
                                           .cwiseAbs2();
  const Eigen::Vector2d var_v = (spread.cwiseMax(floor_var) / n + rotation_var) * std::pow(*range / dt, 2) +
                                (params_.range_rel_std * v_xy).cwiseAbs2();
  Eigen::Matrix3d cov_C = Eigen::Matrix3d::Zero();
  cov_C(0, 0) = var_v.x();
  cov_C(1, 1) = var_v.y();
  cov_C(2, 2) = kUnobservedVariance;
  // The camera's velocity across its axis, less the lever arm's w x p_SC (3 cm at 1 rad/s: 3 cm/s).
  Eigen::Vector3d v_S = params_.R_SC * Eigen::Vector3d(v_xy.x(), v_xy.y(), 0.0) - gyro_S.cross(params_.p_SC);
  const Eigen::Vector3d axis_S = params_.R_SC.col(2);
  v_S -= axis_S * axis_S.dot(v_S);  // along the optical axis: unobserved, zero
  r.v_S = v_S;
  r.cov_v_S = params_.R_SC * cov_C * params_.R_SC.transpose();
  r.status = FlowStatus::Ok;
  return r;
}

}  // namespace flow
}  // namespace monoquad
