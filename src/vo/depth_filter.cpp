#include "monoquad/vo/depth_filter.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "monoquad/vo/geometry.h"
#include "monoquad/vo/image_util.h"
#include "monoquad/vo/thread_time.h"

namespace monoquad {
namespace vo {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Initial sigma: the uniform range [0, rho_max] spans 6 sigma (SVO's choice).
constexpr double kInitialSigmaFraction = 1.0 / 6.0;
// The epipolar search covers mu -/+ this many sigma.
constexpr double kSearchSigmas = 2.0;
constexpr double kMinInverseDepth = 1e-6;
// Update times kept for takeUpdateTimes (bounded when nobody takes them).
constexpr std::size_t kKeptUpdateTimes = 256;

// The contents of a vector that another thread fills, leaving it empty.
template <typename T>
std::vector<T> takeAll(std::mutex& mutex, std::vector<T>& v) {
  std::lock_guard<std::mutex> lock(mutex);
  std::vector<T> out;
  out.swap(v);
  return out;
}

double normalPdf(double x, double mu, double sigma) {
  const double d = (x - mu) / sigma;
  return std::exp(-0.5 * d * d) / (sigma * std::sqrt(2 * kPi));
}

}  // namespace

SeedPosterior initialSeed(double depth_mean, double depth_min) {
  SeedPosterior s;
  s.mu = 1.0 / depth_mean;
  s.rho_max = 1.0 / depth_min;
  s.sigma2 = std::pow(s.rho_max * kInitialSigmaFraction, 2);
  return s;
}

void updateSeed(SeedPosterior& s, double x, double tau2) {
  const double norm_sigma = std::sqrt(s.sigma2 + tau2);
  if (!std::isfinite(norm_sigma)) return;
  const double s2 = 1.0 / (1.0 / s.sigma2 + 1.0 / tau2);
  const double m = s2 * (s.mu / s.sigma2 + x / tau2);
  double c1 = s.a / (s.a + s.b) * normalPdf(x, s.mu, norm_sigma);
  double c2 = s.b / (s.a + s.b) / s.rho_max;
  const double norm = c1 + c2;
  if (!(norm > 0)) return;
  c1 /= norm;
  c2 /= norm;
  const double ab1 = s.a + s.b + 1, ab2 = s.a + s.b + 2;
  const double f = c1 * (s.a + 1) / ab1 + c2 * s.a / ab1;
  const double e = c1 * (s.a + 1) * (s.a + 2) / (ab1 * ab2) + c2 * s.a * (s.a + 1) / (ab1 * ab2);
  const double mu_new = c1 * m + c2 * s.mu;
  s.sigma2 = c1 * (s2 + m * m) + c2 * (s.sigma2 + s.mu * s.mu) - mu_new * mu_new;
  s.mu = mu_new;
  s.a = (e - f) / (f - e / f);
  s.b = s.a * (1 - f) / f;
}

double inverseDepthSigma(const Eigen::Vector3d& t_ref_cur, const Eigen::Vector3d& f, double z, double angle_error) {
  // Triangle camera_ref - point - camera_cur: the depth that a bearing error of angle_error at
  // the current camera gives (SVO's computeTau), mapped to inverse depth.
  const double t_norm = t_ref_cur.norm();
  if (t_norm < 1e-12) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d a = f * z - t_ref_cur;
  const double alpha = std::acos(std::clamp(f.dot(t_ref_cur) / t_norm, -1.0, 1.0));
  const double beta = std::acos(std::clamp(a.dot(-t_ref_cur) / (a.norm() * t_norm), -1.0, 1.0));
  const double beta_plus = beta + angle_error;
  const double gamma = kPi - alpha - beta_plus;
  if (!(gamma > 0)) return std::numeric_limits<double>::infinity();
  const double z_plus = t_norm * std::sin(beta_plus) / std::sin(gamma);
  const double tau = z_plus - z;
  return 0.5 * (1.0 / std::max(z - tau, kMinInverseDepth) - 1.0 / (z + tau));
}

DepthFilter::DepthFilter(const DepthFilterSettings& settings, std::optional<FeatureDetector> detector)
    : settings_(settings), aligner_(FeatureAlignSettings{}), detector_(std::move(detector)) {}

DepthFilter::~DepthFilter() { stop(); }

void DepthFilter::start() {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  if (running_) return;
  running_ = true;
  stop_requested_ = false;
  thread_ = std::thread(&DepthFilter::run, this);
}

void DepthFilter::stop() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (!running_) return;
    stop_requested_ = true;
  }
  queue_cv_.notify_all();
  thread_.join();
  std::lock_guard<std::mutex> lock(queue_mutex_);
  running_ = false;
}

void DepthFilter::addKeyframe(const std::shared_ptr<Frame>& keyframe, double depth_mean, double depth_min) {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (running_) {
      queue_.push_back(keyframeJob(keyframe, depth_mean, depth_min));
      queue_cv_.notify_one();
      return;
    }
  }
  processKeyframe(keyframe, depth_mean, depth_min);
}

DepthFilter::Job DepthFilter::keyframeJob(const std::shared_ptr<Frame>& keyframe, double depth_mean,
                                          double depth_min) const {
  Job job{keyframe, true, depth_mean, depth_min, {}};
  // Read in the caller's (the tracker's) thread: only it writes keyframe features.
  if (detector_) {
    job.occupied.reserve(keyframe->features.size());
    for (const Feature& f : keyframe->features) job.occupied.push_back(f.px);
  }
  return job;
}

void DepthFilter::addFrame(const std::shared_ptr<Frame>& frame) {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (running_) {
      std::size_t plain = 0;
      for (const Job& j : queue_) plain += !j.keyframe;
      if (plain >= settings_.max_queued) {
        const auto oldest = std::find_if(queue_.begin(), queue_.end(), [](const Job& j) { return !j.keyframe; });
        queue_.erase(oldest);
        ++dropped_frames_;
      }
      queue_.push_back({frame, false, 0, 0, {}});
      queue_cv_.notify_one();
      return;
    }
  }
  processFrame(*frame);
}

void DepthFilter::reset() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.clear();
  }
  std::lock_guard<std::mutex> lock(seeds_mutex_);
  seeds_.clear();
  converged_.clear();
  ++epoch_;
}

void DepthFilter::run() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait(lock, [&] { return stop_requested_ || !queue_.empty(); });
      if (stop_requested_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    handle(job);
  }
}

void DepthFilter::handle(const Job& job) {
  if (job.keyframe) {
    seedKeyframe(job);
  } else {
    processFrame(*job.frame);
  }
}

std::uint64_t DepthFilter::droppedFrames() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return dropped_frames_;
}

void DepthFilter::processKeyframe(const std::shared_ptr<Frame>& keyframe, double depth_mean, double depth_min) {
  seedKeyframe(keyframeJob(keyframe, depth_mean, depth_min));
}

void DepthFilter::seedKeyframe(const Job& job) {
  const double start = threadCpuSeconds();
  std::uint64_t epoch;
  {
    std::lock_guard<std::mutex> lock(seeds_mutex_);
    epoch = epoch_;
  }
  const Frame& keyframe = *job.frame;
  // Older seeds first see the keyframe as a measurement.
  update(keyframe);
  DepthFilterUpdate cost;
  cost.keyframe = true;
  std::vector<Seed> fresh;
  auto addSeed = [&](const Feature& f, std::optional<std::size_t> index) {
    Seed& seed = fresh.emplace_back();
    seed.keyframe = job.frame;
    seed.feature = index;
    seed.ref = f;
    seed.ref.point.reset();
    seed.posterior = initialSeed(job.depth_mean, job.depth_min);
  };
  if (detector_) {
    const double t = threadCpuSeconds();
    for (const Feature& f : detector_->detect(keyframe, job.occupied)) addSeed(f, std::nullopt);
    cost.detection = threadCpuSeconds() - t;
  } else {
    for (std::size_t i = 0; i < keyframe.features.size(); ++i) {
      if (!keyframe.features[i].point) addSeed(keyframe.features[i], i);
    }
  }
  std::lock_guard<std::mutex> lock(seeds_mutex_);
  if (epoch == epoch_) {  // else a reset() came meanwhile: the keyframe belongs to the old map
    seeds_.insert(seeds_.end(), std::make_move_iterator(fresh.begin()), std::make_move_iterator(fresh.end()));
  }
  cost.total = threadCpuSeconds() - start;
  if (update_times_.size() < kKeptUpdateTimes) update_times_.push_back(cost);
}

void DepthFilter::processFrame(const Frame& frame) {
  const double start = threadCpuSeconds();
  update(frame);
  std::lock_guard<std::mutex> lock(seeds_mutex_);
  if (update_times_.size() < kKeptUpdateTimes) update_times_.push_back({false, threadCpuSeconds() - start, 0.0});
}

void DepthFilter::update(const Frame& frame) {
  // The update runs on a copy so the tracker's takeConverged() never waits for it.
  std::vector<Seed> seeds;
  std::uint64_t epoch;
  {
    std::lock_guard<std::mutex> lock(seeds_mutex_);
    seeds.swap(seeds_);
    epoch = epoch_;
  }
  std::vector<Seed> kept;
  std::vector<ConvergedPoint> converged;
  kept.reserve(seeds.size());
  for (Seed& seed : seeds) {
    const std::shared_ptr<Frame> keyframe = seed.keyframe.lock();
    if (!keyframe) continue;  // the map dropped its keyframe
    if (keyframe.get() == &frame) {
      kept.push_back(std::move(seed));
      continue;
    }
    SeedPosterior& s = seed.posterior;
    const Eigen::Vector3d p_V = keyframe->T_VC() * (seed.ref.f / s.mu);
    if (!frame.visible(p_V, kAlignBordered)) {
      kept.push_back(std::move(seed));
      continue;
    }
    ++seed.frames;
    double tau = 0;
    const std::optional<double> x = measure(seed, *keyframe, frame, tau);
    if (x) {
      updateSeed(s, *x, tau * tau);
    } else {
      s.b += 1;  // no match: more likely an outlier
    }
    if (s.a / (s.a + s.b) < settings_.min_inlier_ratio || seed.frames > settings_.max_seed_frames) continue;
    if (std::sqrt(s.sigma2) < s.rho_max / settings_.convergence_ratio && s.mu > 0) {
      const double z = 1.0 / s.mu;
      const double sigma_z = std::sqrt(s.sigma2) / (s.mu * s.mu);
      const double sigma_perp = z * frame.camera().pixelAngle() * settings_.pixel_error;
      const Eigen::Vector3d& f = seed.ref.f;
      const Eigen::Isometry3d T_VC = keyframe->T_VC();
      auto point = std::make_shared<Point>(T_VC * (f * z));
      // No refinement prior: the seed's sigma covers its epipolar matches, not its keyframe's
      // pose error (as a prior it raised the rotation error: docs/vo.md, "Rotation error").
      point->cov = T_VC.linear() * rayCovariance(f, sigma_perp, sigma_z) * T_VC.linear().transpose();
      converged.push_back({keyframe, seed.feature, seed.ref, point});
      continue;
    }
    kept.push_back(std::move(seed));
  }
  std::lock_guard<std::mutex> lock(seeds_mutex_);
  if (epoch != epoch_) return;
  seeds_.insert(seeds_.end(), std::make_move_iterator(kept.begin()), std::make_move_iterator(kept.end()));
  converged_.insert(converged_.end(), converged.begin(), converged.end());
}

std::optional<double> DepthFilter::measure(const Seed& seed, const Frame& kf, const Frame& frame, double& tau) const {
  const SeedPosterior& s = seed.posterior;
  const Eigen::Isometry3d T_cur_ref = frame.T_CV * kf.T_VC();
  const Feature& ref = seed.ref;
  const double sigma = std::sqrt(s.sigma2);
  const double rho_near = s.mu + kSearchSigmas * sigma;
  const double rho_far = std::max(s.mu - kSearchSigmas * sigma, kMinInverseDepth);
  const auto px_near = frame.camera().project(T_cur_ref * (ref.f / rho_near));
  const auto px_far = frame.camera().project(T_cur_ref * (ref.f / rho_far));
  if (!px_near || !px_far) return std::nullopt;

  const Eigen::Matrix2d A =
      affineWarp(frame.camera(), T_cur_ref, ref.px, ref.f, 1.0 / s.mu, ref.level, kf.T_CV.linear().col(2));
  if (!A.allFinite()) return std::nullopt;
  const int level = searchLevel(A, static_cast<int>(frame.pyramid().size()) - 1);
  float patch[kAlignBordered * kAlignBordered];
  if (!warpPatch(kf.pyramid()[ref.level], A, ref.px, ref.level, level, patch)) return std::nullopt;
  // Zero-mean template (inner 8 x 8).
  using PatchArray = Eigen::Array<float, kAlignPatch * kAlignPatch, 1>;
  PatchArray tmpl;
  for (int r = 0; r < kAlignPatch; ++r) {
    for (int c = 0; c < kAlignPatch; ++c) tmpl[r * kAlignPatch + c] = patch[(r + 1) * kAlignBordered + c + 1];
  }
  tmpl -= tmpl.mean();

  const cv::Mat& img = frame.pyramid()[level];
  const double scale = std::ldexp(1.0, -level);
  const double length = (*px_near - *px_far).norm() * scale;
  const int n = std::clamp(static_cast<int>(std::ceil(length / settings_.search_step)), 1, settings_.max_search_steps);
  double best_score = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best_px = Eigen::Vector2d::Zero();
  constexpr float kHalf = 0.5f * kAlignPatch;
  PatchArray vals;
  for (int i = 0; i <= n; ++i) {
    const double rho = rho_far + (rho_near - rho_far) * i / n;
    const auto px = frame.camera().project(T_cur_ref * (ref.f / rho));
    if (!px) continue;
    const float u = static_cast<float>(px->x() * scale), v = static_cast<float>(px->y() * scale);
    if (!patchInside(img, u, v, kHalf + 1)) continue;
    // One set of bilinear weights for the patch, sums as Eigen reductions (vectorised).
    interpolatePatch<kAlignPatch, kAlignPatch>(img, u - kHalf + 0.5f, v - kHalf + 0.5f, vals.data());
    const double ssd = (vals - vals.mean() - tmpl).square().sum();
    if (ssd < best_score) {
      best_score = ssd;
      best_px = Eigen::Vector2d(u, v);
    }
  }
  if (!(best_score < settings_.max_zmssd * kAlignPatch * kAlignPatch)) return std::nullopt;
  const Eigen::Vector2d dir = (*px_near - *px_far).normalized();
  Eigen::Vector2d px_level = best_px;
  if (!aligner_.align(img, patch, px_level, dir)) return std::nullopt;
  const Eigen::Vector3d f_cur = frame.camera().unproject(px_level / scale);
  const double z = triangulateDepth(T_cur_ref, ref.f, f_cur);
  if (!(z > 0)) return std::nullopt;
  tau = inverseDepthSigma(T_cur_ref.inverse().translation(), ref.f, z,
                          frame.camera().pixelAngle() * settings_.pixel_error * std::ldexp(1.0, level));
  if (!std::isfinite(tau)) return std::nullopt;
  return 1.0 / z;
}

std::vector<ConvergedPoint> DepthFilter::takeConverged() { return takeAll(seeds_mutex_, converged_); }

std::vector<DepthFilterUpdate> DepthFilter::takeUpdateTimes() { return takeAll(seeds_mutex_, update_times_); }

std::size_t DepthFilter::seedCount() const {
  std::lock_guard<std::mutex> lock(seeds_mutex_);
  return seeds_.size();
}

std::size_t DepthFilter::seedKeyframeCount() const {
  std::lock_guard<std::mutex> lock(seeds_mutex_);
  std::unordered_set<const Frame*> keyframes;
  for (const Seed& s : seeds_) {
    if (const auto kf = s.keyframe.lock()) keyframes.insert(kf.get());
  }
  return keyframes.size();
}

}  // namespace vo
}  // namespace monoquad
