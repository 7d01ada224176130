#include "monoquad/vo/initializer.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/video/tracking.hpp>

#include "monoquad/common/rotation.h"
#include "monoquad/vo/geometry.h"

namespace monoquad {
namespace vo {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr int kKltIterations = 30;
constexpr double kKltEpsilon = 0.01;
// Inliers in front of the plane a decomposition needs (the rest are noise near the horizon).
constexpr double kMinInFront = 0.9;
// Triangulated points off by more than this many RANSAC thresholds in the current frame go.
constexpr double kMaxTriangulationError = 2.0;
// Relative depth error of a point placed on the floor plane (the prior of its later
// refinement): a 0.5 deg error of gravity's normal changes a depth 45 deg off axis by 0.9 %,
// a lens calibration's leftovers add to it (docs/vo.md, "Rotation error").
constexpr double kPlaneDepthSigma = 0.03;

double median(std::vector<double> v) {
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Translation t of X2 = R X1 + t (in units of the reference's distance to the plane n^T X1 = 1)
// from bearing pairs on the plane, with R and n known: f2 x (R f1 + t n^T f1) = 0 is linear in
// t, three unknowns (the homography has eight).
Eigen::Vector3d translationOverPlane(const std::vector<Eigen::Vector3d>& f1, const std::vector<Eigen::Vector3d>& f2,
                                     const std::vector<std::size_t>& use, const Eigen::Matrix3d& R,
                                     const Eigen::Vector3d& n) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t k : use) {
    const Eigen::Matrix3d J = n.dot(f1[k]) * common::skew(f2[k]);
    A += J.transpose() * J;
    b -= J.transpose() * (f2[k].cross(R * f1[k]));
  }
  return A.ldlt().solve(b);
}

}  // namespace

Initializer::Initializer(const InitSettings& settings, const DetectorSettings& detector_settings)
    : settings_(settings), detector_settings_(detector_settings) {}

void Initializer::reset() {
  reference_.reset();
  ref_index_.clear();
  tracks_.clear();
  last_disparity_ = 0;
}

void Initializer::startFrom(const std::shared_ptr<Frame>& frame, const Eigen::Isometry3d& T_VC_prior) {
  reset();
  reference_ = frame;
  frame->T_CV = T_VC_prior.inverse();
  frame->features.clear();
  FeatureDetector(detector_settings_, frame->camera().width(), frame->camera().height()).detect(*frame);
  // KLT needs two-dimensional texture: corners only.
  auto& fs = frame->features;
  fs.erase(std::remove_if(fs.begin(), fs.end(), [](const Feature& f) { return f.type != FeatureType::kCorner; }),
           fs.end());
  for (std::size_t i = 0; i < fs.size(); ++i) {
    ref_index_.push_back(i);
    tracks_.push_back(fs[i].px);
  }
}

Initializer::Status Initializer::addFrame(const std::shared_ptr<Frame>& frame, const Eigen::Isometry3d& T_VC_prior) {
  if (!reference_) {
    startFrom(frame, T_VC_prior);
    return Status::kReference;
  }
  std::vector<cv::Point2f> ref_pts, cur_pts;
  for (std::size_t k = 0; k < ref_index_.size(); ++k) {
    const Eigen::Vector2d& p = reference_->features[ref_index_[k]].px;
    ref_pts.emplace_back(p.x(), p.y());
    cur_pts.emplace_back(tracks_[k].x(), tracks_[k].y());
  }
  std::vector<uchar> status;
  std::vector<float> error;
  if (!ref_pts.empty()) {
    cv::calcOpticalFlowPyrLK(reference_->image(), frame->image(), ref_pts, cur_pts, status, error,
                             cv::Size(settings_.klt_window, settings_.klt_window), settings_.klt_levels,
                             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, kKltIterations, kKltEpsilon),
                             cv::OPTFLOW_USE_INITIAL_FLOW);
  }
  const Eigen::Matrix3d R_21_prior = T_VC_prior.linear().transpose() * reference_->T_VC().linear();
  std::vector<std::size_t> kept_index;
  std::vector<Eigen::Vector2d> kept_tracks;
  std::vector<double> disparity;
  const double px_angle = frame->camera().pixelAngle();
  for (std::size_t k = 0; k < ref_pts.size(); ++k) {
    const Eigen::Vector2d px(cur_pts[k].x, cur_pts[k].y);
    if (!status[k] || !frame->camera().inImage(px, 1.0)) continue;
    kept_index.push_back(ref_index_[k]);
    kept_tracks.push_back(px);
    const Eigen::Vector3d f2 = frame->camera().unproject(px);
    disparity.push_back(angleBetween(f2, R_21_prior * reference_->features[ref_index_[k]].f) / px_angle);
  }
  ref_index_ = std::move(kept_index);
  tracks_ = std::move(kept_tracks);
  if (static_cast<int>(tracks_.size()) < settings_.min_tracks) {
    startFrom(frame, T_VC_prior);
    return Status::kReference;
  }
  last_disparity_ = median(disparity);
  if (last_disparity_ < settings_.min_disparity) return Status::kTracking;
  if (!solve(frame, R_21_prior)) {
    startFrom(frame, T_VC_prior);
    return Status::kFailed;
  }
  return Status::kSuccess;
}

bool Initializer::solve(const std::shared_ptr<Frame>& frame, const Eigen::Matrix3d& R_21_prior) {
  const std::size_t n = tracks_.size();
  std::vector<Eigen::Vector3d> f1(n), f2(n);
  std::vector<cv::Point2d> m1(n), m2(n);
  for (std::size_t k = 0; k < n; ++k) {
    f1[k] = reference_->features[ref_index_[k]].f;
    f2[k] = frame->camera().unproject(tracks_[k]);
    // Bearings stay within 90 deg of the axis (Camera::maxAngle), so normalised coordinates exist.
    m1[k] = cv::Point2d(f1[k].x() / f1[k].z(), f1[k].y() / f1[k].z());
    m2[k] = cv::Point2d(f2[k].x() / f2[k].z(), f2[k].y() / f2[k].z());
  }
  const double threshold = settings_.ransac_threshold * frame->camera().pixelAngle();
  std::vector<uchar> inlier_mask;
  const cv::Mat H = cv::findHomography(m1, m2, cv::RANSAC, threshold, inlier_mask);
  if (H.empty()) return false;
  std::vector<std::size_t> inliers;
  for (std::size_t k = 0; k < n; ++k) {
    if (inlier_mask[k]) inliers.push_back(k);
  }
  if (inliers.size() < settings_.min_inlier_ratio * n) return false;

  std::vector<cv::Mat> rotations, translations, normals;
  cv::decomposeHomographyMat(H, cv::Mat::eye(3, 3, CV_64F), rotations, translations, normals);
  // Gravity "down" in the reference camera: the floor normal n (n^T X = d > 0 on the floor,
  // pointing from the camera to the floor) must be parallel to it.
  const Eigen::Vector3d down_C1 = reference_->T_CV.linear() * Eigen::Vector3d(0, 0, -1);
  int best = -1;
  double best_normal_error = settings_.max_normal_error_deg * kDegToRad;
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    Eigen::Matrix3d R;
    Eigen::Vector3d nrm;
    cv::cv2eigen(rotations[i], R);
    cv::cv2eigen(normals[i], nrm);
    std::size_t in_front = 0;
    for (std::size_t k : inliers) in_front += nrm.dot(f1[k]) > 0;
    if (in_front < kMinInFront * inliers.size()) continue;
    const double rotation_error = common::logSO3(R * R_21_prior.transpose()).norm();
    if (rotation_error > settings_.max_rotation_error_deg * kDegToRad) continue;
    const double normal_error = angleBetween(nrm.normalized(), down_C1);
    if (normal_error <= best_normal_error) {
      best_normal_error = normal_error;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) return false;

  // The homography's solution agrees with the IMU: the motion is then solved again with the
  // IMU's rotation and gravity's floor normal (three unknowns instead of eight), which at the
  // small parallax of an early initialisation is far less noisy than the decomposition.
  Eigen::Isometry3d T_21 = Eigen::Isometry3d::Identity();
  T_21.linear() = R_21_prior;
  const Eigen::Vector3d nrm = down_C1;
  T_21.translation() = translationOverPlane(f1, f2, inliers, R_21_prior, nrm);

  // Inliers of the homography lie on the floor within the threshold: their depth from the
  // plane (n^T X = 1 in these units) is exact where two-ray triangulation at this small
  // parallax is not. Points off the floor are outliers here; the depth filter maps them later.
  std::vector<std::size_t> good;
  std::vector<double> depths1, depths2;
  for (std::size_t k : inliers) {
    const double d1 = 1.0 / nrm.dot(f1[k]);
    if (!(d1 > 0)) continue;
    const Eigen::Vector3d p2 = T_21 * (d1 * f1[k]);
    if (angleBetween(p2.normalized(), f2[k]) > kMaxTriangulationError * threshold) continue;
    good.push_back(k);
    depths1.push_back(d1);
    depths2.push_back(p2.z());
  }
  if (good.size() < settings_.min_inlier_ratio * n) return false;
  // 1 VO unit = the median depth seen from the current frame (as SVO's map scale).
  const double scale = 1.0 / median(depths2);
  T_21.translation() *= scale;
  frame->T_CV = T_21 * reference_->T_CV;

  const Eigen::Isometry3d T_VC1 = reference_->T_VC();
  frame->features.clear();
  for (std::size_t j = 0; j < good.size(); ++j) {
    const std::size_t k = good[j];
    const double z = scale * depths1[j];
    auto point = std::make_shared<Point>(T_VC1 * (z * f1[k]));
    const Eigen::Matrix3d cov_C1 =
        rayCovariance(f1[k], z * reference_->camera().pixelAngle(), z * kPlaneDepthSigma);
    point->setPrior(T_VC1.linear() * cov_C1 * T_VC1.linear().transpose());
    attach(reference_, ref_index_[k], point);
    Feature feature;
    feature.px = tracks_[k];
    feature.f = f2[k];
    feature.level = reference_->features[ref_index_[k]].level;
    feature.score = reference_->features[ref_index_[k]].score;
    frame->features.push_back(feature);
    attach(frame, frame->features.size() - 1, point);
  }
  // Reference features without a point are no use to tracking.
  auto& fs = reference_->features;
  std::vector<Feature> kept;
  for (Feature& f : fs) {
    if (f.point) kept.push_back(std::move(f));
  }
  fs = std::move(kept);
  for (std::size_t i = 0; i < fs.size(); ++i) {
    for (Observation& o : fs[i].point->observations) {
      if (o.frame.lock() == reference_) o.feature = i;
    }
  }
  return true;
}

}  // namespace vo
}  // namespace monoquad
