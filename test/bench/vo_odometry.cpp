// Benchmark of the semi-direct VO (issue 13) on the simulator's rendered frames of a
// trajectory, against a stock-OpenCV baseline in the same run (FAST + pyramidal KLT +
// essential-matrix RANSAC initialisation + PnP RANSAC tracking, its own triangulation).
// Prints per-stage timing (median, p99, thread CPU and wall) and accuracy against the truth:
// ATE RMSE after a Sim(3) alignment per map (% of the distance travelled), rotation error RMS,
// tracking ratio after initialisation, time to initialise, scale drift, the largest error of
// the relative pose between consecutive TRACKING frames.
//   bench_vo_odometry [scenario.yaml] [duration s] [camera.yaml] [threaded 0/1] [frame rate Hz] [vo.yaml]
//                     [world.yaml] [baseline 0/1] [frames.csv]
// The VO runs with vo.yaml's parameters (config/vo.yaml by default), the threaded argument
// overriding map/mapping_thread; world.yaml replaces the scenario's world ("" or "-": keep it);
// baseline 0 skips the OpenCV baseline (14 ms a frame: long runs); frames.csv receives the
// VO's stage, counts, estimate and truth per frame (for plots).
// Frames are rendered on the fly (not timed); the IMU orientation given is the truth. The
// frame rate defaults to the camera file's render/frame_rate (40 Hz; the uEye ran at up to 80).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/video/tracking.hpp>

#include "monoquad/vo/thread_time.h"
#include "vo_bench_scene.h"

using namespace monoquad;

namespace {

struct Stats {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double quantile(double q) const {
    if (v.empty()) return 0;
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    return s[std::min(s.size() - 1, static_cast<std::size_t>(q * s.size()))];
  }
};

// A pose estimate per frame with its map id (each map has its own scale and origin).
struct Track {
  std::vector<double> t;
  std::vector<int> map;
  std::vector<Eigen::Vector3d> p_est, p_true;
  std::vector<Eigen::Matrix3d> R_est, R_true;
  std::vector<bool> follows_previous;  // tracked, and the previous frame was tracked in the same map
  bool tracked_previous = false;
  int frames_after_init = 0, tracked_after_init = 0;
  double first_track_time = -1;
};

// ATE after Sim(3) (Umeyama) per map, rotation error RMS after the alignment's rotation.
struct Accuracy {
  double ate_rmse = 0, path = 0, rot_rms_deg = 0;
  // The rotation error without the Sim(3) fit's rotation (V takes E's axes at each map's
  // initialisation, so R_ES_est R_ES_true^T is the VO's own error): RMS [deg], RMS of its
  // components about E's x, y, z [deg], and RMS of its change between consecutive tracked
  // frames [deg] (the noise part; the rest is drift).
  double rot_raw_rms_deg = 0, rot_step_rms_deg = 0;
  Eigen::Vector3d rot_raw_axis_rms_deg = Eigen::Vector3d::Zero();
  int maps = 0;
  // Largest |s R dp_est - dp_true| between consecutive tracked frames (after the map's Sim(3)),
  // and when.
  double max_step_error = 0, max_step_error_time = 0;
  // Scale drift: the Sim(3) scale of consecutive stretches of kDriftStretch metres of path
  // against the map's; the slope of a line through them per kDriftPath metres [% of the
  // map's scale], and the largest stretch's deviation [%].
  double drift_per_path = 0, drift_max_dev = 0;
  int stretches = 0;
};

constexpr double kDriftStretch = 5.0;  // [m]
constexpr double kDriftPath = 50.0;    // [m] issue 13: scale drift <= 1 % per 50 m

double sim3Scale(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst) {
  return Eigen::umeyama(src, dst, true).block<3, 3>(0, 0).col(0).norm();
}

Accuracy score(const Track& tr) {
  Accuracy acc;
  std::map<int, std::vector<std::size_t>> by_map;
  for (std::size_t i = 0; i < tr.t.size(); ++i) by_map[tr.map[i]].push_back(i);
  double sse = 0, rot2 = 0, raw2 = 0, step2 = 0;
  Eigen::Vector3d axis2 = Eigen::Vector3d::Zero();
  std::size_t n = 0, n_step = 0;
  for (const auto& [id, idx] : by_map) {
    if (idx.size() < 3) continue;
    ++acc.maps;
    Eigen::Matrix3Xd src(3, idx.size()), dst(3, idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k) {
      src.col(k) = tr.p_est[idx[k]];
      dst.col(k) = tr.p_true[idx[k]];
      if (k > 0) acc.path += (tr.p_true[idx[k]] - tr.p_true[idx[k - 1]]).norm();
    }
    const Eigen::Matrix4d S = Eigen::umeyama(src, dst, true);
    const double s = S.block<3, 3>(0, 0).col(0).norm();
    const Eigen::Matrix3d R = S.block<3, 3>(0, 0) / s;
    // Scale of each stretch of path against the map's, against the path at its middle.
    std::vector<double> along, ratio;
    double walked = 0, stretch = 0;
    for (std::size_t a = 0, k = 1; k < idx.size(); ++k) {
      const double step = (tr.p_true[idx[k]] - tr.p_true[idx[k - 1]]).norm();
      walked += step;
      stretch += step;
      if (stretch < kDriftStretch) continue;
      const auto cols = static_cast<Eigen::Index>(k - a + 1);
      const double s_k = sim3Scale(src.middleCols(a, cols), dst.middleCols(a, cols));
      along.push_back(walked - 0.5 * stretch);
      ratio.push_back(s_k / s - 1);
      a = k;
      stretch = 0;
    }
    if (ratio.size() >= 2) {
      const double n_r = static_cast<double>(ratio.size());
      double mx = 0, my = 0;
      for (std::size_t j = 0; j < ratio.size(); ++j) {
        mx += along[j] / n_r;
        my += ratio[j] / n_r;
      }
      double sxy = 0, sxx = 0;
      for (std::size_t j = 0; j < ratio.size(); ++j) {
        sxy += (along[j] - mx) * (ratio[j] - my);
        sxx += (along[j] - mx) * (along[j] - mx);
      }
      acc.drift_per_path = std::max(acc.drift_per_path, std::abs(100 * kDriftPath * sxy / sxx));
    }
    for (double r : ratio) acc.drift_max_dev = std::max(acc.drift_max_dev, 100 * std::abs(r));
    acc.stretches += static_cast<int>(ratio.size());
    for (std::size_t k = 1; k < idx.size(); ++k) {
      if (!tr.follows_previous[idx[k]]) continue;
      const Eigen::Vector3d e = s * R * (src.col(k) - src.col(k - 1)) - (dst.col(k) - dst.col(k - 1));
      if (e.norm() > acc.max_step_error) {
        acc.max_step_error = e.norm();
        acc.max_step_error_time = tr.t[idx[k]];
      }
    }
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const Eigen::Vector3d e = S.block<3, 3>(0, 0) * src.col(k) + S.block<3, 1>(0, 3) - dst.col(k);
      sse += e.squaredNorm();
      const Eigen::AngleAxisd d(tr.R_true[idx[k]].transpose() * R * tr.R_est[idx[k]]);
      rot2 += d.angle() * d.angle();
      const Eigen::AngleAxisd raw(tr.R_est[idx[k]] * tr.R_true[idx[k]].transpose());
      const Eigen::Vector3d e_raw = raw.angle() * raw.axis();
      raw2 += e_raw.squaredNorm();
      axis2 += e_raw.cwiseAbs2();
      if (k > 0 && tr.follows_previous[idx[k]]) {
        const Eigen::AngleAxisd prev(tr.R_est[idx[k - 1]] * tr.R_true[idx[k - 1]].transpose());
        step2 += (e_raw - prev.angle() * prev.axis()).squaredNorm();
        ++n_step;
      }
      ++n;
    }
  }
  if (n) {
    acc.ate_rmse = std::sqrt(sse / n);
    acc.rot_rms_deg = std::sqrt(rot2 / n) * 180 / M_PI;
    acc.rot_raw_rms_deg = std::sqrt(raw2 / n) * 180 / M_PI;
    acc.rot_raw_axis_rms_deg = (axis2 / n).cwiseSqrt() * 180 / M_PI;
  }
  if (n_step) acc.rot_step_rms_deg = std::sqrt(step2 / n_step) * 180 / M_PI;
  return acc;
}

void printTiming(const char* name, const Stats& s) {
  std::printf("  %-34s median %7.3f ms   p99 %7.3f ms\n", name, 1e3 * s.quantile(0.5), 1e3 * s.quantile(0.99));
}

void printAccuracy(const char* name, const Track& tr, double motion_start) {
  const Accuracy a = score(tr);
  std::printf("  %-12s tracked %6.2f %% of %d frames after init (first pose at %.2f s, %.3f s after the motion starts), %d map(s)\n",
              name, tr.frames_after_init ? 100.0 * tr.tracked_after_init / tr.frames_after_init : 0.0,
              tr.frames_after_init, tr.first_track_time, tr.first_track_time - motion_start, a.maps);
  std::printf("  %-12s ATE %.2f mm RMSE over %.2f m = %.4f %% of the path, rotation error RMS %.3f deg\n", "",
              1e3 * a.ate_rmse, a.path, a.path > 0 ? 100 * a.ate_rmse / a.path : 0.0, a.rot_rms_deg);
  std::printf("  %-12s largest frame-to-frame error %.2f mm (at %.2f s); scale drift %.2f %% per %.0f m "
              "(%d stretches of %.0f m, largest deviation %.2f %%)\n",
              "", 1e3 * a.max_step_error, a.max_step_error_time, a.drift_per_path, kDriftPath, a.stretches, kDriftStretch,
              a.drift_max_dev);
  std::printf("  %-12s rotation error without the fit's rotation RMS %.3f deg (about E x %.3f, y %.3f, z %.3f deg), "
              "frame-to-frame change RMS %.4f deg\n",
              "", a.rot_raw_rms_deg, a.rot_raw_axis_rms_deg.x(), a.rot_raw_axis_rms_deg.y(), a.rot_raw_axis_rms_deg.z(),
              a.rot_step_rms_deg);
}

// Stock-OpenCV monocular VO: FAST + pyramidal KLT frame to frame; initialisation by the
// essential matrix (RANSAC) between the first frame and the first with 20 px median flow;
// then PnP RANSAC on the tracked map points, and new points triangulated against the last
// keyframe when fewer than half remain. Works on normalised bearings (the fisheye whole).
class OpenCvBaseline {
 public:
  static constexpr int kMaxTracks = 500;

  explicit OpenCvBaseline(const vo::Camera& cam) : cam_(cam) {}

  // Returns T_CW-like pose (camera <- map) when tracking.
  std::optional<Eigen::Isometry3d> process(const cv::Mat& img) {
    std::optional<Eigen::Isometry3d> out;
    if (!prev_.empty() && !pts_.empty()) {
      std::vector<cv::Point2f> next;
      std::vector<uchar> status;
      std::vector<float> err;
      cv::calcOpticalFlowPyrLK(prev_, img, pts_, next, status, err, cv::Size(21, 21), 3);
      std::vector<cv::Point2f> kp, kf_kept;
      std::vector<int> ids;
      for (std::size_t i = 0; i < pts_.size(); ++i) {
        if (!status[i] || next[i].x < 0 || next[i].y < 0 || next[i].x > img.cols - 1 || next[i].y > img.rows - 1) continue;
        kp.push_back(next[i]);
        kf_kept.push_back(kf_pts_[i]);
        ids.push_back(ids_[i]);
      }
      pts_ = kp;
      kf_pts_ = kf_kept;
      ids_ = ids;
    }
    if (!initialised_) {
      if (pts_.size() < 100) {
        restart(img);
      } else if (medianFlow() > 20.0) {
        initialise();
      }
    } else {
      std::vector<cv::Point3f> obj;
      std::vector<cv::Point2f> im;
      for (std::size_t i = 0; i < pts_.size(); ++i) {
        if (ids_[i] < 0) continue;
        obj.push_back(points_[ids_[i]]);
        im.push_back(normalised(pts_[i]));
      }
      cv::Mat rvec, tvec;
      std::vector<int> inliers;
      if (obj.size() >= 12 && std::all_of(obj.begin(), obj.end(), [](const cv::Point3f& q) { return std::isfinite(q.x + q.y + q.z); }) &&
          cv::solvePnPRansac(obj, im, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, false, 100,
                             2.0 * cam_.pixelAngle(), 0.99, inliers) &&
          inliers.size() >= 12) {
        T_cur_ = toIsometry(rvec, tvec);
        out = T_cur_;
        if (static_cast<int>(inliers.size()) < kf_inliers_ / 2) newKeyframe(img, static_cast<int>(inliers.size()));
      } else {
        initialised_ = false;
        restart(img);
      }
    }
    prev_ = img.clone();  // the caller reuses its buffer
    return out;
  }

 private:
  static Eigen::Isometry3d toIsometry(const cv::Mat& rvec, const cv::Mat& tvec) {
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = R.at<double>(r, c);
      T.translation()[r] = tvec.at<double>(r);
    }
    return T;
  }
  cv::Point2f normalised(const cv::Point2f& px) const {
    const Eigen::Vector3d f = cam_.unproject(Eigen::Vector2d(px.x, px.y));
    return cv::Point2f(f.x() / f.z(), f.y() / f.z());
  }
  double medianFlow() const {
    std::vector<double> d;
    for (std::size_t i = 0; i < pts_.size(); ++i) d.push_back(cv::norm(pts_[i] - kf_pts_[i]));
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
  }
  void detect(const cv::Mat& img) {
    std::vector<cv::KeyPoint> kps;
    cv::FAST(img, kps, 20, true);
    cv::KeyPointsFilter::retainBest(kps, kMaxTracks);
    pts_.clear();
    for (const auto& k : kps) pts_.push_back(k.pt);
    kf_pts_ = pts_;
    ids_.assign(pts_.size(), -1);
  }
  void restart(const cv::Mat& img) {
    detect(img);
    T_kf_ = Eigen::Isometry3d::Identity();
    points_.clear();
  }
  // Triangulates the tracks between the keyframe (pose T_kf_) and the current pose.
  int triangulate(const Eigen::Isometry3d& T_kf, const Eigen::Isometry3d& T_cur) {
    std::vector<cv::Point2f> a, b;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      if (ids_[i] >= 0) continue;
      a.push_back(normalised(kf_pts_[i]));
      b.push_back(normalised(pts_[i]));
      idx.push_back(i);
    }
    if (a.empty()) return 0;
    cv::Mat P1(3, 4, CV_64F), P2(3, 4, CV_64F), X;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        P1.at<double>(r, c) = T_kf.matrix()(r, c);
        P2.at<double>(r, c) = T_cur.matrix()(r, c);
      }
    }
    cv::triangulatePoints(P1, P2, a, b, X);
    int added = 0;
    for (int k = 0; k < X.cols; ++k) {
      const double w = X.at<float>(3, k);
      const Eigen::Vector3d p(X.at<float>(0, k) / w, X.at<float>(1, k) / w, X.at<float>(2, k) / w);
      if (!p.allFinite() || (T_kf * p).z() <= 0 || (T_cur * p).z() <= 0) continue;
      // At least 1 deg of parallax: nearly parallel rays give points at infinity (and NaN
      // poses from PnP).
      const Eigen::Vector3d c_kf = T_kf.inverse().translation(), c_cur = T_cur.inverse().translation();
      const double cos_parallax = (p - c_kf).normalized().dot((p - c_cur).normalized());
      if (cos_parallax > std::cos(M_PI / 180)) continue;
      ids_[idx[k]] = static_cast<int>(points_.size());
      points_.emplace_back(p.x(), p.y(), p.z());
      ++added;
    }
    return added;
  }
  void initialise() {
    std::vector<cv::Point2f> a, b;
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      a.push_back(normalised(kf_pts_[i]));
      b.push_back(normalised(pts_[i]));
    }
    cv::Mat mask, R, t;
    const cv::Mat E = cv::findEssentialMat(a, b, 1.0, cv::Point2d(0, 0), cv::RANSAC, 0.999, cam_.pixelAngle(), mask);
    if (E.rows != 3) return;
    cv::recoverPose(E, a, b, R, t, 1.0, cv::Point2d(0, 0), mask);
    cv::Mat rvec;
    cv::Rodrigues(R, rvec);
    const Eigen::Isometry3d T = toIsometry(rvec, t);
    points_.clear();
    if (triangulate(Eigen::Isometry3d::Identity(), T) < 50) return;
    T_kf_ = Eigen::Isometry3d::Identity();
    T_cur_ = T;
    kf_inliers_ = static_cast<int>(points_.size());
    initialised_ = true;
  }
  void newKeyframe(const cv::Mat& img, int inliers) {
    // Keep the mapped tracks, add fresh corners as new tracks from this keyframe.
    std::vector<cv::Point2f> kept;
    std::vector<int> kept_ids;
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      if (ids_[i] >= 0) {
        kept.push_back(pts_[i]);
        kept_ids.push_back(ids_[i]);
      }
    }
    triangulate(T_kf_, T_cur_);
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      if (ids_[i] >= 0 && std::find(kept_ids.begin(), kept_ids.end(), ids_[i]) == kept_ids.end()) {
        kept.push_back(pts_[i]);
        kept_ids.push_back(ids_[i]);
      }
    }
    // New corners up to kMaxTracks in all, at least 10 px from every kept track.
    std::vector<cv::KeyPoint> kps;
    cv::FAST(img, kps, 20, true);
    cv::Mat taken(img.size(), CV_8UC1, cv::Scalar(0));
    for (const auto& p : kept) cv::circle(taken, p, 10, cv::Scalar(255), -1);
    kps.erase(std::remove_if(kps.begin(), kps.end(), [&](const cv::KeyPoint& k) { return taken.at<uchar>(k.pt) != 0; }),
              kps.end());
    cv::KeyPointsFilter::retainBest(kps, std::max(0, kMaxTracks - static_cast<int>(kept.size())));
    pts_ = kept;
    ids_ = kept_ids;
    kf_inliers_ = std::max(inliers, static_cast<int>(kept.size()));
    for (const auto& k : kps) {
      pts_.push_back(k.pt);
      ids_.push_back(-1);
    }
    kf_pts_ = pts_;
    T_kf_ = T_cur_;
  }

  const vo::Camera& cam_;
  cv::Mat prev_;
  std::vector<cv::Point2f> pts_, kf_pts_;
  std::vector<int> ids_;
  std::vector<cv::Point3f> points_;
  Eigen::Isometry3d T_kf_ = Eigen::Isometry3d::Identity(), T_cur_ = Eigen::Isometry3d::Identity();
  int kf_inliers_ = 0;
  bool initialised_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const std::string root = vo::bench::sourceRoot();
  const std::string scenario_path = argc > 1 ? argv[1] : root + "/config/sim_scenarios/estimation_figure8.yaml";
  const std::string camera_path = argc > 3 ? argv[3] : root + "/config/camera.yaml";
  const bool threaded = argc > 4 ? std::stoi(argv[4]) != 0 : true;
  const std::string vo_path = argc > 6 ? argv[6] : root + "/config/vo.yaml";
  const std::string world_path = argc > 7 && std::string(argv[7]) != "-" ? argv[7] : "";
  const bool run_baseline = argc > 8 ? std::stoi(argv[8]) != 0 : true;
  std::FILE* csv = argc > 9 ? std::fopen(argv[9], "w") : nullptr;
  if (csv) std::fprintf(csv, "t,stage,n_tracked,keyframe,map,px,py,pz,qw,qx,qy,qz,tx,ty,tz,tqw,tqx,tqy,tqz\n");
  vo::bench::BenchScene scene(scenario_path, camera_path, vo_path,
                              argc > 5 ? std::optional<double>(std::stod(argv[5])) : std::nullopt, world_path);
  const double duration = argc > 2 ? std::stod(argv[2]) : std::min(30.0, scene.scenario.duration);
  const sim::RenderSettings& render_settings = scene.render_settings;
  const vo::Camera& camera = *scene.camera;
  const common::Airframe& airframe = scene.airframe;
  scene.settings.mapping_thread = threaded;
  vo::Odometry odometry(camera, scene.settings);
  OpenCvBaseline baseline(camera);

  Stats pyramid, features, alignment, feature_alignment, refinement, mapping, total, total_cpu, init_time, base_cpu;
  Stats tracking_cpu, depth_filter, depth_filter_kf;  // TRACKING frames (keyframes included); depth-filter updates
  std::uint64_t depth_filter_dropped = 0;
  Track vo_track, base_track;
  int lost = 0, keyframes = 0, relocalizing = 0;
  const double dt = 1.0 / render_settings.frame_rate;
  const double motion_start = scene.scenario.motion.rest;
  cv::Mat image;
  Eigen::Isometry3d T_ES;
  int frames = 0;
  int base_map = 0;
  bool base_tracking = false;
  for (double t = 0; t < duration; t += dt, ++frames) {
    const sim::KinematicState s = scene.render(t, image, T_ES);

    const vo::FrameResult r = odometry.process(image, scene.stamp(t), scene.imuOrientation(t));
    total_cpu.add(r.times.total_cpu);
    total.add(r.times.total);
    pyramid.add(r.times.pyramid);
    if (r.stage == vo::Stage::kInitializing) init_time.add(r.times.initialization);
    for (const vo::DepthFilterUpdate& u : r.depth_filter_updates) {
      if (u.keyframe) {
        depth_filter_kf.add(u.total);
        features.add(u.detection);
      } else {
        depth_filter.add(u.total);
      }
    }
    depth_filter_dropped = r.depth_filter_dropped;
    if (r.T_VS) tracking_cpu.add(r.times.total_cpu);
    if (r.stage == vo::Stage::kTracking && !r.keyframe) {
      alignment.add(r.times.alignment);
      feature_alignment.add(r.times.feature_alignment);
      refinement.add(r.times.refinement);
      mapping.add(r.times.mapping);
    }
    keyframes += r.keyframe;
    relocalizing += r.stage == vo::Stage::kRelocalizing;
    if (vo_track.first_track_time >= 0) {
      ++vo_track.frames_after_init;
      vo_track.tracked_after_init += r.T_VS.has_value();
    }
    if (r.T_VS) {
      if (vo_track.first_track_time < 0) vo_track.first_track_time = t;
      vo_track.follows_previous.push_back(vo_track.tracked_previous && !vo_track.map.empty() &&
                                          vo_track.map.back() == static_cast<int>(r.reset_count));
      vo_track.t.push_back(t);
      vo_track.map.push_back(static_cast<int>(r.reset_count));
      vo_track.p_est.push_back(r.T_VS->translation());
      vo_track.R_est.push_back(r.T_VS->linear());
      vo_track.p_true.push_back(s.p_ES);
      vo_track.R_true.push_back(T_ES.linear());
    }
    vo_track.tracked_previous = r.T_VS.has_value();
    if (csv) {
      const Eigen::Isometry3d T = r.T_VS.value_or(Eigen::Isometry3d::Identity());
      const Eigen::Quaterniond q(T.linear()), qt(T_ES.linear());
      std::fprintf(csv, "%.4f,%d,%d,%d,%u,%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%.7f,%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%.7f\n", t,
                   static_cast<int>(r.stage), r.n_tracked, r.keyframe ? 1 : 0, r.reset_count, T.translation().x(),
                   T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z(), s.p_ES.x(), s.p_ES.y(),
                   s.p_ES.z(), qt.w(), qt.x(), qt.y(), qt.z());
    }
    if (r.stage == vo::Stage::kLost) {
      ++lost;
      odometry.reset();
    }

    if (!run_baseline) continue;
    const double b0 = vo::threadCpuSeconds();
    const auto T_CW = baseline.process(image);
    base_cpu.add(vo::threadCpuSeconds() - b0);
    if (base_track.first_track_time >= 0) {
      ++base_track.frames_after_init;
      base_track.tracked_after_init += T_CW.has_value();
    }
    if (T_CW) {
      if (!base_tracking) ++base_map;
      if (base_track.first_track_time < 0) base_track.first_track_time = t;
      const Eigen::Isometry3d T_M_S = T_CW->inverse() * airframe.T_S_camera.inverse();
      base_track.follows_previous.push_back(base_tracking);
      base_track.t.push_back(t);
      base_track.map.push_back(base_map);
      base_track.p_est.push_back(T_M_S.translation());
      base_track.R_est.push_back(T_M_S.linear());
      base_track.p_true.push_back(s.p_ES);
      base_track.R_true.push_back(T_ES.linear());
    }
    base_tracking = T_CW.has_value();
  }

  std::printf("bench_vo_odometry: %s, world %s, camera %s, %.1f s, %d frames at %.0f Hz, %s mapping\n",
              scenario_path.c_str(), scene.world_name.c_str(), camera_path.c_str(), duration, frames,
              render_settings.frame_rate, threaded ? "threaded" : "inline");
  std::printf("semi-direct VO, tracking thread CPU per frame (stages: TRACKING frames that are not keyframes):\n");
  printTiming("pyramid", pyramid);
  printTiming("sparse image alignment", alignment);
  printTiming("reprojection + feature alignment", feature_alignment);
  printTiming("pose + structure refinement", refinement);
  printTiming("keyframe check / depth filter hand-off", mapping);
  printTiming("initialisation frames", init_time);
  printTiming("total (wall, all frames)", total);
  printTiming("total (thread CPU, all frames)", total_cpu);
  printTiming("total (thread CPU, TRACKING frames)", tracking_cpu);
  std::printf("  onboard budget (x6, Odroid-class), TRACKING frames: median %.2f ms, p99 %.2f ms\n",
              6e3 * tracking_cpu.quantile(0.5), 6e3 * tracking_cpu.quantile(0.99));
  std::printf("  keyframes %d, RELOCALIZING frames %d, LOST %d (auto reset)\n", keyframes, relocalizing, lost);
  // The mapping thread keeps up when its updates take less than a frame period and the
  // bounded queue dropped no frame.
  const double period = 1.0 / render_settings.frame_rate;
  double depth_sum = 0;
  for (const Stats* st : {&depth_filter, &depth_filter_kf}) {
    for (double u : st->v) depth_sum += u;
  }
  std::printf("mapping (%s), thread CPU per update:\n", threaded ? "mapping thread" : "inline in the tracking thread");
  printTiming("depth filter, per frame", depth_filter);
  printTiming("new keyframe: seeds and depth filter", depth_filter_kf);
  printTiming("  of which features (FAST + edgelets)", features);
  std::printf("  load at %.0f Hz: %.1f %% of one core (mean %.3f ms of a %.1f ms period), frames dropped %llu: %s\n",
              render_settings.frame_rate, 100 * depth_sum / std::max(1, frames) / period,
              1e3 * depth_sum / std::max<std::size_t>(1, depth_filter.v.size() + depth_filter_kf.v.size()), 1e3 * period,
              static_cast<unsigned long long>(depth_filter_dropped),
              depth_filter_dropped == 0 && depth_filter.quantile(0.99) < period ? "keeps up" : "falls behind");
  if (run_baseline) {
    std::printf("OpenCV baseline (FAST + KLT + essential / PnP RANSAC):\n");
    printTiming("total (thread CPU)", base_cpu);
    std::printf("  ratio VO / baseline median CPU: %.2f\n", total_cpu.quantile(0.5) / std::max(1e-9, base_cpu.quantile(0.5)));
  }
  std::printf("accuracy against the truth (motion starts at %.1f s):\n", motion_start);
  printAccuracy("semi-direct", vo_track, motion_start);
  if (run_baseline) printAccuracy("baseline", base_track, motion_start);
  if (csv) std::fclose(csv);
  return 0;
}
