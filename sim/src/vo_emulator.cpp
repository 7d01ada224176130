#include "monoquad/sim/vo_emulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "monoquad/common/random.h"
#include "monoquad/sim/hash_noise.h"

namespace monoquad {
namespace sim {

using common::ParamError;
using common::Range;

const char* stageName(VoStage stage) {
  switch (stage) {
    case VoStage::kPaused: return "PAUSED";
    case VoStage::kInitializing: return "INITIALIZING";
    case VoStage::kTracking: return "TRACKING";
    case VoStage::kRelocalizing: return "RELOCALIZING";
    case VoStage::kLost: return "LOST";
  }
  return "?";
}

VoEmulatorParams VoEmulatorParams::fromParams(common::ParamReader& r) {
  VoEmulatorParams p;
  const std::string& pre = r.prefix().empty() ? std::string() : r.prefix() + "/";
  p.scale_mode = r.getString("scale/mode", p.scale_mode, {"fixed", "depth"});
  p.scale = r.getDouble("scale/lambda", p.scale, Range::positive());
  p.map_depth = r.getDouble("scale/map_depth", p.map_depth, Range::positive());
  p.position_sigma = r.getDouble("noise/position_sigma", p.position_sigma, Range::nonNegative());
  p.orientation_sigma =
      r.getDouble("noise/orientation_sigma_deg", 0.2, Range::closed(0.0, 10.0)) * common::kDegToRad;
  p.scene_depth_rel_sigma =
      r.getDouble("noise/scene_depth_rel_sigma", p.scene_depth_rel_sigma, Range::closed(0.0, 0.5));
  p.drift_position = r.getDouble("drift/position", p.drift_position, Range::nonNegative());
  p.drift_yaw = r.getDouble("drift/yaw_deg", 0.0, Range::closed(0.0, 10.0)) * common::kDegToRad;
  p.drift_scale = r.getDouble("drift/scale", p.drift_scale, Range::closed(0.0, 1.0));
  const auto off_p = r.getDoubleList("offset/position", {0.0, 0.0, 0.0}, 3);
  const auto off_r = r.getDoubleList("offset/rpy_deg", {0.0, 0.0, 0.0}, 3, Range::closed(-180.0, 180.0));
  p.offset_position = Eigen::Vector3d(off_p[0], off_p[1], off_p[2]);
  p.offset_rpy = Eigen::Vector3d(off_r[0], off_r[1], off_r[2]) * common::kDegToRad;
  p.init_frames = r.getInt("init/frames", p.init_frames, Range::closed(1, 10000));
  p.init_translation = r.getDouble("init/translation", p.init_translation, Range::closed(0.0, 10.0));
  p.quality_lost = r.getDouble("tracking/quality_lost", p.quality_lost, Range::unit());
  p.quality_recover = r.getDouble("tracking/quality_recover", p.quality_recover, Range::unit());
  if (p.quality_recover < p.quality_lost) {
    throw ParamError("parameter '" + pre + "tracking/quality_recover' must be >= tracking/quality_lost");
  }
  p.relocalize_timeout = r.getDouble("tracking/relocalize_timeout", p.relocalize_timeout, Range::nonNegative());
  p.min_height = r.getDouble("tracking/min_height", p.min_height, Range::nonNegative());
  p.max_frame_gap = r.getDouble("tracking/max_frame_gap", p.max_frame_gap, Range::positive());
  p.max_features = r.getInt("tracking/max_features", p.max_features, Range::closed(1, 100000));
  p.lost_auto_reset = r.getDouble("tracking/lost_auto_reset", p.lost_auto_reset, Range::nonNegative());
  const auto windows = r.getDoubleList("dropout/windows", {});
  if (windows.size() % 2 != 0) {
    throw ParamError("parameter '" + pre + "dropout/windows' must list [start, end] pairs");
  }
  for (std::size_t i = 0; i < windows.size(); i += 2) {
    if (!std::isfinite(windows[i]) || !std::isfinite(windows[i + 1]) || windows[i + 1] <= windows[i]) {
      throw ParamError("parameter '" + pre + "dropout/windows' needs finite pairs with end > start");
    }
    p.dropout_windows.emplace_back(windows[i], windows[i + 1]);
  }
  p.dropout_rate = r.getDouble("dropout/rate", p.dropout_rate, Range::closed(0.0, 10.0));
  p.dropout_min = r.getDouble("dropout/min_duration", p.dropout_min, Range::positive());
  p.dropout_max = r.getDouble("dropout/max_duration", p.dropout_max, Range::positive());
  if (p.dropout_max < p.dropout_min) {
    throw ParamError("parameter '" + pre + "dropout/max_duration' must be >= dropout/min_duration");
  }
  p.bad_init_probability = r.getDouble("bad_init/probability", p.bad_init_probability, Range::unit());
  p.bad_init_frames = r.getInt("bad_init/frames", p.bad_init_frames, Range::closed(1, 10000));
  p.bad_init_jump_probability = r.getDouble("bad_init/jump_probability", p.bad_init_jump_probability, Range::unit());
  p.bad_init_jump = r.getDouble("bad_init/jump", p.bad_init_jump, Range::nonNegative());
  p.latency = r.getDouble("latency", p.latency, Range::closed(0.0, 1.0));
  p.map_cell = r.getDouble("map/cell", p.map_cell, Range::closed(0.01, 10.0));
  p.map_point_quality = r.getDouble("map/point_quality", p.map_point_quality, Range::unit());
  p.max_map_points = r.getInt("map/max_points", p.max_map_points, Range::closed(0, 100000));
  p.keyframe_distance = r.getDouble("map/keyframe_distance", p.keyframe_distance, Range::closed(0.01, 10.0));
  p.pixel_sigma = r.getDouble("map/pixel_sigma", p.pixel_sigma, Range::positive());
  p.max_keyframes = r.getInt("map/max_keyframes", p.max_keyframes, Range::closed(1, 10000));
  p.seed = static_cast<std::uint64_t>(r.getInt("seed", 1, Range::closed(0, 2147483647)));
  return p;
}

bool Footprint::valid() const {
  return width > 0 && height > 0 && std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0 &&
         std::isfinite(cx) && std::isfinite(cy) && grid >= 1;
}

bool Footprint::sees(const Eigen::Vector3d& p_C) const {
  if (p_C.z() <= 0.0) return false;
  const double u = fx * p_C.x() / p_C.z() + cx;
  const double v = fy * p_C.y() / p_C.z() + cy;
  return u >= 0.0 && u < width && v >= 0.0 && v < height;
}

Eigen::Vector3d Footprint::ray(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }

namespace {

// Frame stamps are sums of a frame period: compare durations with a tolerance far below it.
constexpr double kTimeTolerance = 1e-9;

Eigen::Matrix3d rotZ(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

}  // namespace

VoEmulator::VoEmulator(const VoEmulatorParams& params, const Eigen::Isometry3d& T_S_C, FeatureQualityFn quality,
                       const Footprint& footprint)
    : params_(params),
      T_S_C_(T_S_C),
      quality_(std::move(quality)),
      footprint_(footprint),
      R_off_(common::fromRollPitchYaw(params.offset_rpy.x(), params.offset_rpy.y(), params.offset_rpy.z())),
      noise_rng_(mix(params.seed)),
      event_rng_(mix(params.seed ^ 0x5eedf00dULL)) {
  if (!quality_) throw std::invalid_argument("VoEmulator: no feature-quality lookup");
  if (!footprint_.valid()) throw std::invalid_argument("VoEmulator: invalid camera footprint");
}

std::string VoEmulator::check(const VoFrameInput& in) const {
  if (!std::isfinite(in.t)) return "non-finite stamp";
  if (!in.T_E_S.matrix().allFinite()) return "non-finite pose";
  const Eigen::Matrix3d R = in.T_E_S.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6)) return "pose rotation not orthonormal";
  if (last_t_ && in.t == *last_t_) return "duplicate stamp";
  if (last_t_ && in.t < *last_t_) return "time going backwards";
  if (in.q_ES_given) {
    const common::Quat& q = *in.q_ES_given;
    if (!q.allFinite() || std::abs(q.norm() - 1.0) > 0.05) return "invalid given orientation";
  }
  return "";
}

double VoEmulator::scale() const {
  return map_ ? map_->lambda0 * std::exp(map_->drift_log_scale) : params_.scale;
}

double VoEmulator::viewQuality(const Eigen::Isometry3d& T_E_C, double* mean_depth) const {
  const Eigen::Vector3d c = T_E_C.translation();
  if (mean_depth) *mean_depth = 0.0;
  if (c.z() < params_.min_height) return 0.0;
  const Eigen::Matrix3d R_EC = T_E_C.linear();
  const int n = footprint_.grid;
  double sum_q = 0.0;
  double sum_depth = 0.0;
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double u = (i + 0.5) * footprint_.width / n;
      const double v = (j + 0.5) * footprint_.height / n;
      const Eigen::Vector3d d_C = footprint_.ray(u, v);
      const Eigen::Vector3d d_E = R_EC * d_C;
      if (d_E.z() > -1e-9) continue;  // above the horizon: sees no ground
      const double s = -c.z() / d_E.z();  // d_C.z = 1, so s is the depth along the optical axis
      const Eigen::Vector3d g = c + s * d_E;
      const double q = quality_(g.x(), g.y());
      if (std::isfinite(q)) sum_q += std::clamp(q, 0.0, 1.0);
      sum_depth += s;
      ++hits;
    }
  }
  if (mean_depth && hits > 0) *mean_depth = sum_depth / hits;
  return sum_q / (n * n);
}

bool VoEmulator::inDropout(double t, double dt) {
  bool active = false;
  for (const auto& w : params_.dropout_windows) active = active || (t >= w.first && t < w.second);
  if (params_.dropout_rate > 0.0) {
    if (t < random_dropout_end_) {
      active = true;
    } else if (dt > 0.0) {
      std::uniform_real_distribution<double> uni(0.0, 1.0);
      // Poisson arrivals: probability of at least one start within this frame interval.
      if (uni(event_rng_) < 1.0 - std::exp(-params_.dropout_rate * dt)) {
        std::uniform_real_distribution<double> dur(params_.dropout_min, params_.dropout_max);
        random_dropout_end_ = t + dur(event_rng_);
        active = true;
      }
    }
  }
  return active;
}

void VoEmulator::advanceDrift(double dt) {
  if (dt <= 0.0) return;
  std::normal_distribution<double> n01(0.0, 1.0);
  const double s = std::sqrt(dt);
  for (int k = 0; k < 3; ++k) map_->drift_p[k] += params_.drift_position * s * n01(noise_rng_);
  map_->drift_yaw += params_.drift_yaw * s * n01(noise_rng_);
  map_->drift_log_scale += params_.drift_scale * s * n01(noise_rng_);
}

Eigen::Matrix3d VoEmulator::rotationVW() const { return R_off_ * rotZ(map_->drift_yaw) * map_->R_VW; }

Eigen::Vector3d VoEmulator::toVision(const Eigen::Vector3d& p_E) const {
  // pbar = lambda p, the h(x) of thesis (4.39), of the motion since the init point, in the aligned
  // frame, then the drift and the constant offset of `vision`.
  const Eigen::Vector3d p_aligned = scale() * (map_->R_VW * (p_E - map_->p_W0));
  const Eigen::Vector3d p_drifted = rotZ(map_->drift_yaw) * p_aligned + map_->drift_p + map_->jump;
  return R_off_ * p_drifted + params_.offset_position;
}

void VoEmulator::startTracking(const VoFrameInput& in, const Eigen::Isometry3d& T_E_C, double depth,
                               VoOutput& out) {
  // thesis 5.2.2: the VO takes the given orientation and the origin as its initial pose, so
  // T_V_B(t) = [R_init, 0] * scaled(T_E_S(t0)^-1 T_E_S(t)).
  const Eigen::Matrix3d R_ES = in.T_E_S.linear();
  Eigen::Matrix3d R_init;
  if (in.q_ES_given) {
    R_init = common::quatToRotation(common::quatNormalized(*in.q_ES_given));
  } else {
    const Eigen::Vector3d rpy = common::rollPitchYaw(R_ES);
    R_init = common::fromRollPitchYaw(rpy.x(), rpy.y(), 0.0);
    out.used_fallback_orientation = true;
  }
  MapState m;
  m.R_VW = R_init * R_ES.transpose();
  m.p_W0 = in.T_E_S.translation();
  m.lambda0 = params_.scale_mode == "depth" && depth > 0.0 ? params_.map_depth / depth : params_.scale;
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  m.bad = uni(event_rng_) < params_.bad_init_probability;
  m.p_W_last_kf = T_E_C.translation();
  m.kf_height = T_E_C.translation().z();
  map_ = std::move(m);
  stage_ = VoStage::kTracking;
}

void VoEmulator::makePose(const VoFrameInput& in, VoOutput& out) {
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Vector3d n_p = common::randomVector3(n01, noise_rng_);
  const Eigen::Vector3d n_r = common::randomVector3(n01, noise_rng_);
  if (map_->bad && map_->tracked_frames < params_.bad_init_frames) {
    // The "discontinuous pose giant jump" after a faulty triangulation (thesis 5.2.2).
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    if (uni(event_rng_) < params_.bad_init_jump_probability) {
      std::normal_distribution<double> dir(0.0, 1.0);
      const Eigen::Vector3d d = common::randomVector3(dir, event_rng_);
      map_->jump += params_.bad_init_jump * d.normalized();
    }
  }
  out.has_pose = true;
  out.T_V_B.linear() = rotationVW() * in.T_E_S.linear() * common::expSO3(params_.orientation_sigma * n_r);
  out.T_V_B.translation() = toVision(in.T_E_S.translation()) + params_.position_sigma * n_p;
  out.pose_covariance.setZero();
  out.pose_covariance.topLeftCorner<3, 3>().diagonal().setConstant(params_.position_sigma * params_.position_sigma);
  out.pose_covariance.bottomRightCorner<3, 3>().diagonal().setConstant(params_.orientation_sigma *
                                                                        params_.orientation_sigma);
  ++map_->tracked_frames;
}

void VoEmulator::makeMap(const Eigen::Isometry3d& T_E_C, VoOutput& out) {
  const Eigen::Vector3d c = T_E_C.translation();
  const Eigen::Isometry3d T_C_E = T_E_C.inverse();
  const double cell = params_.map_cell;
  // Ground seen: bounding box of the border rays' hits, rays beyond max_range clipped to it.
  const double max_range = 4.0 * std::max(c.z(), params_.min_height);
  double x0 = c.x(), x1 = c.x(), y0 = c.y(), y1 = c.y();
  for (double u : {0.0, 0.5, 1.0}) {
    for (double v : {0.0, 0.5, 1.0}) {
      const Eigen::Vector3d d_E = T_E_C.linear() * footprint_.ray(u * footprint_.width, v * footprint_.height);
      Eigen::Vector3d g;
      if (d_E.z() < -1e-9 && (-c.z() / d_E.z()) * std::hypot(d_E.x(), d_E.y()) < max_range) {
        g = c - c.z() / d_E.z() * d_E;
      } else {
        const double h = std::hypot(d_E.x(), d_E.y());
        g = h > 0.0 ? Eigen::Vector3d(c + max_range * Eigen::Vector3d(d_E.x(), d_E.y(), 0.0) / h) : c;
      }
      x0 = std::min(x0, g.x()); x1 = std::max(x1, g.x());
      y0 = std::min(y0, g.y()); y1 = std::max(y1, g.y());
    }
  }
  struct Candidate {
    double priority;
    std::uint64_t id;
    Eigen::Vector3d p_E;
  };
  std::vector<Candidate> candidates;
  const long i0 = static_cast<long>(std::floor(x0 / cell)), i1 = static_cast<long>(std::floor(x1 / cell));
  const long j0 = static_cast<long>(std::floor(y0 / cell)), j1 = static_cast<long>(std::floor(y1 / cell));
  for (long i = i0; i <= i1; ++i) {
    for (long j = j0; j <= j1; ++j) {
      const std::uint64_t h = mix(mix(params_.seed ^ static_cast<std::uint64_t>(i)) ^ static_cast<std::uint64_t>(j));
      const Eigen::Vector3d p_E((i + unitOf(mix(h))) * cell, (j + unitOf(mix(h + 1))) * cell, 0.0);
      if (!footprint_.sees(T_C_E * p_E)) continue;
      const double q = quality_(p_E.x(), p_E.y());
      if (!(q >= params_.map_point_quality)) continue;
      // New map, new ids: the map epoch in the high bits.
      const std::uint64_t id = (static_cast<std::uint64_t>(reset_count_) << 48) | (h & 0xFFFFFFFFFFFFULL);
      candidates.push_back({unitOf(mix(h + 2)), id, p_E});
    }
  }
  // A stable random subset: the lowest priorities stay chosen as the view changes.
  const std::size_t keep = std::min<std::size_t>(candidates.size(), params_.max_map_points);
  std::partial_sort(candidates.begin(), candidates.begin() + keep, candidates.end(),
                    [](const Candidate& a, const Candidate& b) { return a.priority < b.priority; });
  candidates.resize(keep);

  const double f = 0.5 * (footprint_.fx + footprint_.fy);
  const double lambda = scale();
  const Eigen::Matrix3d R_VW = rotationVW();
  std::unordered_map<std::uint64_t, std::uint32_t> observations;
  out.map.reserve(keep);
  for (const Candidate& cand : candidates) {
    const auto old = map_->observations.find(cand.id);
    const std::uint32_t n = old == map_->observations.end() ? 1 : old->second + 1;
    observations[cand.id] = n;
    // Triangulation model (docs/vo_emulator.md): lateral sigma d sigma_px / f averaged over
    // n keyframes; along the ray d^2 sigma_px / (f B) with the baseline B = n b of n
    // keyframes spaced b = keyframe_distance d.
    const Eigen::Vector3d ray = cand.p_E - c;
    const double d = ray.norm();
    const Eigen::Vector3d r = ray / d;
    const double s1 = d * params_.pixel_sigma / f;
    const double s_perp = s1 / std::sqrt(static_cast<double>(n));
    const double s_par = s1 / (params_.keyframe_distance * n);
    const Eigen::Matrix3d cov_E =
        s_perp * s_perp * Eigen::Matrix3d::Identity() + (s_par * s_par - s_perp * s_perp) * r * r.transpose();
    VoMapPoint mp;
    mp.id = cand.id;
    mp.n_observations = n;
    mp.cov_V = lambda * lambda * R_VW * cov_E * R_VW.transpose();
    // The point's error is a fixed draw per id scaled by its covariance: it shrinks as the
    // point is observed more, as a converging depth filter does, and never flickers.
    const std::uint64_t e = mix(cand.id ^ 0xe770ULL);
    const Eigen::Vector3d z(normalOf(mix(e), mix(e + 1)), normalOf(mix(e + 2), mix(e + 3)),
                            normalOf(mix(e + 4), mix(e + 5)));
    mp.p_V = toVision(cand.p_E) + Eigen::LLT<Eigen::Matrix3d>(mp.cov_V).matrixL() * z;
    out.map.push_back(mp);
  }
  map_->observations = std::move(observations);
  ++map_->n_keyframes;
  map_->p_W_last_kf = c;
  map_->kf_height = c.z();
  out.keyframe = true;
}

VoOutput VoEmulator::processFrame(const VoFrameInput& input) {
  const std::string why = check(input);
  if (!why.empty()) throw std::invalid_argument("VoEmulator::processFrame: " + why);
  VoFrameInput in = input;
  if (in.frozen && last_live_T_E_S_) {
    in.T_E_S = *last_live_T_E_S_;
  } else {
    last_live_T_E_S_ = in.T_E_S;
  }
  const double dt = last_t_ ? in.t - *last_t_ : 0.0;
  last_t_ = in.t;
  ++frame_count_;

  VoOutput out;
  out.stamp = in.t;
  out.publish_time = in.t + params_.latency;
  out.processing_time = params_.latency;
  out.frame_count = frame_count_;

  const Eigen::Isometry3d T_E_C = in.T_E_S * T_S_C_;
  double depth = 0.0;
  double quality = viewQuality(T_E_C, &depth) * std::clamp(in.quality_factor, 0.0, 1.0);
  if (inDropout(in.t, dt)) quality = 0.0;
  if (map_) advanceDrift(dt);
  if (dt > params_.max_frame_gap) {
    // No images for a while: tracking failed right after the previous frame.
    if (stage_ == VoStage::kTracking) {
      stage_ = VoStage::kRelocalizing;
      reloc_since_ = in.t - dt;
    }
    init_good_frames_ = 0;
  }

  switch (stage_) {
    case VoStage::kPaused:
      break;
    case VoStage::kInitializing:
      // Needs texture on init_frames consecutive frames and parallax (thesis 5.4: movement).
      if (quality >= params_.quality_recover) {
        if (init_good_frames_ == 0) init_p_W_C0_ = T_E_C.translation();
        ++init_good_frames_;
        if (init_good_frames_ >= params_.init_frames &&
            (T_E_C.translation() - init_p_W_C0_).norm() >= params_.init_translation) {
          startTracking(in, T_E_C, depth, out);
        }
      } else {
        init_good_frames_ = 0;
      }
      break;
    case VoStage::kTracking:
      if (quality < params_.quality_lost || (map_->bad && map_->tracked_frames >= params_.bad_init_frames)) {
        stage_ = VoStage::kRelocalizing;
        reloc_since_ = in.t;
      }
      break;
    case VoStage::kRelocalizing:
      // Gives up after the timeout (thesis 5.2.1: > 0.5 s hardly recovers), else recovers into
      // the same `vision` frame; a faulty map never does.
      if (in.t - reloc_since_ >= params_.relocalize_timeout - kTimeTolerance) {
        stage_ = VoStage::kLost;
        lost_since_ = in.t;
      } else if (!map_->bad && quality >= params_.quality_recover) {
        stage_ = VoStage::kTracking;
      }
      break;
    case VoStage::kLost:
      if (params_.lost_auto_reset > 0.0 && in.t - lost_since_ >= params_.lost_auto_reset - kTimeTolerance) reset();
      break;
  }

  if (stage_ == VoStage::kTracking) {
    const bool first = map_->n_keyframes == 0;
    makePose(in, out);
    // The mean depth of the tracked points (SVO's frame scene depth), in VO units. Its noise is
    // a hash of the frame number: it leaves the pose noise stream as it was.
    const std::uint64_t h = mix(frame_count_ ^ 0xde97ULL ^ (params_.seed << 20));
    const double depth_noise = params_.scene_depth_rel_sigma * normalOf(mix(h), mix(h + 1));
    out.scene_depth = scale() * depth * std::max(0.0, 1.0 + depth_noise);
    const double moved = (T_E_C.translation() - map_->p_W_last_kf).norm();
    if (first || moved > params_.keyframe_distance * std::max(map_->kf_height, params_.min_height)) {
      makeMap(T_E_C, out);
    }
  }
  out.stage = stage_;
  out.tracking_quality = quality;
  out.n_tracked_features = static_cast<std::uint32_t>(std::lround(quality * params_.max_features));
  out.n_map_points = map_ ? static_cast<std::uint32_t>(map_->observations.size()) : 0;
  out.n_keyframes = map_ ? static_cast<std::uint32_t>(std::min(map_->n_keyframes, params_.max_keyframes)) : 0;
  out.reset_count = reset_count_;
  return out;
}

void VoEmulator::reset() {
  map_.reset();
  stage_ = VoStage::kInitializing;
  init_good_frames_ = 0;
  ++reset_count_;
}

void LatencyQueue::push(VoOutput out) {
  auto it = std::upper_bound(queue_.begin(), queue_.end(), out.publish_time,
                             [](double t, const VoOutput& o) { return t < o.publish_time; });
  queue_.insert(it, std::move(out));
}

std::vector<VoOutput> LatencyQueue::popDue(double now) {
  std::vector<VoOutput> due;
  // stamp + latency landing on a ground-truth stamp counts as due despite rounding.
  while (!queue_.empty() && queue_.front().publish_time <= now + kTimeTolerance) {
    due.push_back(std::move(queue_.front()));
    queue_.pop_front();
  }
  return due;
}

}  // namespace sim
}  // namespace monoquad
