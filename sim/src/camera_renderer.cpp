#include "monoquad/sim/camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

namespace monoquad {
namespace sim {

namespace {

using common::ParamError;
using common::Range;

// The per-pixel loops that vectorise: GCC if-converts the selects only without trapping math
// (std::sqrt would not vectorise without -fno-math-errno, which a pragma does not set: hence
// sqrtApprox).
#pragma GCC push_options
#pragma GCC optimize("no-trapping-math")

// log2 for the pyramid level: exponent from the float bits plus a quadratic fit of the
// mantissa (error < 0.01 level, continuous, so the level blends smoothly with height).
inline float fastLog2(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const float exponent = static_cast<float>(static_cast<int>(bits >> 23) - 127);
  std::uint32_t mbits = (bits & 0x007FFFFFu) | 0x3F800000u;
  float m;
  std::memcpy(&m, &mbits, sizeof m);
  const float f = m - 1.f;  // [0, 1)
  return exponent + f * (1.3465552f - 0.3465552f * f);
}

// sqrt(x) for x >= 0 as x * (1 / sqrt(x)): bit-trick inverse square root and two Newton steps,
// multiplications only (relative error < 1e-5; x = 0 gives 0).
inline float sqrtApprox(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = 0x5f3759dfu - (bits >> 1);
  float y;
  std::memcpy(&y, &bits, sizeof y);
  y = y * (1.5f - 0.5f * x * y * y);
  y = y * (1.5f - 0.5f * x * y * y);
  return x * y;
}

struct PlaneMap {
  float mu[3], mv[3], w[3];  // [u w, v w, w] = M b (see accumulateRadiance)
  float level_offset;
};

constexpr float kGrazing = -1e-4f;    // rays closer to horizontal see the far field as sky
constexpr float kOffTexture = -1e9f;  // a texel coordinate every pyramid level maps to the border

void mapBlock(const PlaneMap M, const float* __restrict x, const float* __restrict y,
              const float* __restrict z, const float* __restrict log2_footprint, std::size_t m,
              float* __restrict U, float* __restrict V, float* __restrict L) {
  for (std::size_t j = 0; j < m; ++j) {
    const float w = M.w[0] * x[j] + M.w[1] * y[j] + M.w[2] * z[j];
    const bool ground = w < kGrazing;
    const float w_ground = ground ? w : kGrazing;
    const float inv = 1.f / w_ground;
    const float u = (M.mu[0] * x[j] + M.mu[1] * y[j] + M.mu[2] * z[j]) * inv;
    U[j] = ground ? u : kOffTexture;
    V[j] = (M.mv[0] * x[j] + M.mv[1] * y[j] + M.mv[2] * z[j]) * inv;
    // Pyramid level from the pixel's ground footprint (accumulateRadiance).
    L[j] = log2_footprint[j] + M.level_offset - 1.5f * fastLog2(-w_ground);
  }
}

// Exposure of a run of pixels: signal s = clamp(R scale vignetting, 0, 255), plus noise of
// sigma(s) = sqrt(read^2 + shot s) from the bank, rounded (half up) to uint8.
void exposeBlock(const float* __restrict radiance, const float* __restrict vignetting,
                 const float* __restrict noise, std::size_t m, float scale, float read2, float shot,
                 std::uint8_t* __restrict out) {
  for (std::size_t j = 0; j < m; ++j) {
    float s = radiance[j] * scale * vignetting[j];
    s = s < 0.f ? 0.f : (s > 255.f ? 255.f : s);
    float v = s + sqrtApprox(read2 + shot * s) * noise[j] + 0.5f;
    v = v < 0.f ? 0.f : (v > 255.f ? 255.f : v);
    out[j] = static_cast<std::uint8_t>(v);
  }
}

#pragma GCC pop_options

// Box sides receive less light than the tops (light from above): the edges show.
constexpr float kSideShade = 0.7f;
constexpr float kShadowMargin = 2.f;  // [texels] around a box's floor shadow
constexpr int kTopFace = 2;           // axis of the face a ray hits: 0, 1 sides, 2 the top

struct BoxHit {
  double range = 0;  // [m] along the unit ray
  int axis = kTopFace;
  Eigen::Vector3d point;
};

// First hit of the ray p + s d (s > 0) on the box [min, max] x [0, height] (slab method).
std::optional<BoxHit> rayBox(const Eigen::Vector3d& p, const Eigen::Vector3d& d, const FloorBox& b) {
  const Eigen::Vector3d lo(b.min().x(), b.min().y(), 0.0), hi(b.max().x(), b.max().y(), b.height);
  double near = -std::numeric_limits<double>::infinity(), far = std::numeric_limits<double>::infinity();
  int axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (d(k) == 0.0) {
      if (p(k) < lo(k) || p(k) > hi(k)) return std::nullopt;
      continue;
    }
    double t1 = (lo(k) - p(k)) / d(k), t2 = (hi(k) - p(k)) / d(k);
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > near) {
      near = t1;
      axis = k;
    }
    far = std::min(far, t2);
  }
  if (axis < 0 || !(near > 0) || near > far) return std::nullopt;  // missed, or the camera is inside
  return BoxHit{near, axis, p + near * d};
}

}  // namespace

// The floor region whose rays from camera position p can hit box b: its base and its top's
// corners projected from p onto z = 0, as a texel rectangle around the floor hit (U, V).
std::vector<CameraRenderer::BoxShadow> CameraRenderer::boxShadows(const Eigen::Vector3d& p) const {
  std::vector<BoxShadow> out;
  const double mpp = world_->metresPerPixel();
  const Eigen::Vector2d tl = world_->topLeft();
  for (const FloorBox& b : world_->boxes()) {
    BoxShadow s;
    s.box = &b;
    if (b.height >= p.z()) {  // level with the camera: any ray may hit it
      s.any_ray = true;
      out.push_back(s);
      continue;
    }
    Eigen::Vector2d lo = b.min(), hi = b.max();
    const double stretch = p.z() / (p.z() - b.height);
    for (const Eigen::Vector2d& c : {b.min(), b.max(), Eigen::Vector2d(b.min().x(), b.max().y()),
                                     Eigen::Vector2d(b.max().x(), b.min().y())}) {
      const Eigen::Vector2d shadow = p.head<2>() + (c - p.head<2>()) * stretch;
      lo = lo.cwiseMin(shadow);
      hi = hi.cwiseMax(shadow);
    }
    s.u_min = static_cast<float>((lo.x() - tl.x()) / mpp - 0.5) - kShadowMargin;
    s.u_max = static_cast<float>((hi.x() - tl.x()) / mpp - 0.5) + kShadowMargin;
    s.v_min = static_cast<float>((tl.y() - hi.y()) / mpp - 0.5) - kShadowMargin;
    s.v_max = static_cast<float>((tl.y() - lo.y()) / mpp - 0.5) + kShadowMargin;
    out.push_back(s);
  }
  return out;
}

// Radiance of pixel `pixel` (ray p + s d) if it sees a box: the nearest box surface, its
// texture at the shifted point (or its grey), the pyramid level from the footprint
// 0.5 log2(solid angle) + log2(range / mpp) - 0.5 log2(cos incidence), sides shaded.
std::optional<float> CameraRenderer::boxRadiance(const std::vector<BoxShadow>& shadows, const Eigen::Vector3d& p,
                                                 const Eigen::Matrix3d& R, std::size_t pixel, float U,
                                                 float V) const {
  std::optional<BoxHit> nearest;
  const FloorBox* box = nullptr;
  for (const BoxShadow& s : shadows) {
    if (!s.any_ray && !(U >= s.u_min && U <= s.u_max && V >= s.v_min && V <= s.v_max)) continue;
    const Eigen::Vector3d d = R * Eigen::Vector3d(bearing_x_[pixel], bearing_y_[pixel], bearing_z_[pixel]);
    const std::optional<BoxHit> hit = rayBox(p, d, *s.box);
    if (hit && (!nearest || hit->range < nearest->range)) {
      nearest = hit;
      box = s.box;
    }
  }
  if (!nearest) return std::nullopt;
  const float shade = nearest->axis == kTopFace ? 1.f : kSideShade;
  if (box->grey) return shade * static_cast<float>(*box->grey);
  const Eigen::Vector3d& q = nearest->point;
  const Eigen::Vector2d surface = nearest->axis == kTopFace ? q.head<2>()
                                  : nearest->axis == 0     ? Eigen::Vector2d(q.y(), q.z())
                                                           : Eigen::Vector2d(q.x(), q.z());
  const Eigen::Vector2d texel = world_->toTexture(surface.x() + box->texture_offset.x(),
                                                  surface.y() + box->texture_offset.y());
  const Eigen::Vector3d d = R * Eigen::Vector3d(bearing_x_[pixel], bearing_y_[pixel], bearing_z_[pixel]);
  const double incidence = std::max(1e-6, std::abs(d(nearest->axis)));
  const float level = static_cast<float>(log2_footprint_[pixel] + std::log2(nearest->range / world_->metresPerPixel()) -
                                         0.5 * std::log2(incidence) + settings_.lod_bias);
  const float u = static_cast<float>(texel.x()), v = static_cast<float>(texel.y());
  const float blend = static_cast<float>(settings_.level_blend);
  return shade * (blend > 0.f ? pyramid_.sampleBlended(u, v, level, blend) : pyramid_.sampleNearest(u, v, level));
}

RenderSettings RenderSettings::fromParams(common::ParamReader& r) {
  RenderSettings s;
  s.frame_rate = r.getDouble("render/frame_rate", s.frame_rate, Range::closed(1.0, 200.0));
  s.exposure_time = r.getDouble("render/exposure_time", s.exposure_time, Range::closed(1e-5, 0.1));
  s.subframes = r.getInt("render/subframes", s.subframes, Range::closed(1, 32));
  if (s.exposure_time * s.frame_rate > 1.0) {
    throw ParamError(r.prefix() + "/render/exposure_time: longer than the frame period");
  }
  s.gain = r.getDouble("render/gain", s.gain, Range::closed(0.01, 100.0));
  s.gain_steps = r.getDoubleList("render/gain_steps", s.gain_steps);
  if (s.gain_steps.size() % 2 != 0) {
    throw ParamError(r.prefix() + "/render/gain_steps: must be pairs [t0, g0, t1, g1, ...]");
  }
  for (std::size_t i = 0; i < s.gain_steps.size(); i += 2) {
    if (i > 0 && !(s.gain_steps[i] > s.gain_steps[i - 2])) {
      throw ParamError(r.prefix() + "/render/gain_steps: times must increase");
    }
    if (!(s.gain_steps[i + 1] > 0)) throw ParamError(r.prefix() + "/render/gain_steps: gains must be positive");
  }
  s.auto_exposure = r.getBool("render/auto_exposure", s.auto_exposure);
  s.ae_target = r.getDouble("render/ae_target", s.ae_target, Range::closed(1.0, 254.0));
  s.ae_time_constant = r.getDouble("render/ae_time_constant", s.ae_time_constant, Range::positive());
  s.ae_min_scale = r.getDouble("render/ae_min_scale", s.ae_min_scale, Range::closed(1e-3, 1.0));
  s.ae_max_scale = r.getDouble("render/ae_max_scale", s.ae_max_scale, Range::closed(1.0, 1e3));
  s.vignetting_exponent = r.getDouble("render/vignetting_exponent", s.vignetting_exponent, Range::closed(0.0, 8.0));
  s.read_noise = r.getDouble("render/read_noise", s.read_noise, Range::closed(0.0, 50.0));
  s.shot_noise = r.getDouble("render/shot_noise", s.shot_noise, Range::closed(0.0, 10.0));
  s.noise_bank_frames = r.getInt("render/noise_bank_frames", s.noise_bank_frames, Range::closed(1, 64));
  s.sky_grey = r.getDouble("render/sky_grey", s.sky_grey, Range::closed(0.0, 255.0));
  s.lod_bias = r.getDouble("render/lod_bias", s.lod_bias, Range::closed(-4.0, 4.0));
  s.level_blend = r.getDouble("render/level_blend", s.level_blend, Range::closed(0.0, 1.0));
  s.line_time = r.getDouble("render/line_time", s.line_time, Range::closed(0.0, 1e-3));
  return s;
}

CameraRenderer::CameraRenderer(const CameraModel& camera, std::shared_ptr<const World> world,
                               const RenderSettings& settings, uint64_t seed)
    : camera_(camera), world_(std::move(world)), settings_(settings), rng_(seed) {
  if (!world_) throw std::invalid_argument("CameraRenderer: no world");
  camera_.validate();
  pyramid_ = TexturePyramid(world_->texture(), static_cast<float>(settings_.sky_grey));
  const int W = camera_.width, H = camera_.height;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  bearing_x_.resize(n);
  bearing_y_.resize(n);
  bearing_z_.resize(n);
  log2_footprint_.resize(n);
  vignetting_.resize(n);
  std::vector<Eigen::Vector3d> b(n);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) b[v * W + u] = camera_.unproject(Eigen::Vector2d(u, v));
  }
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * W + u;
      // Solid angle of the pixel from the bearing differences to its neighbours.
      const int u0 = std::max(0, u - 1), u1 = std::min(W - 1, u + 1);
      const int v0 = std::max(0, v - 1), v1 = std::min(H - 1, v + 1);
      const Eigen::Vector3d du = (b[v * W + u1] - b[v * W + u0]) / (u1 - u0);
      const Eigen::Vector3d dv = (b[v1 * W + u] - b[v0 * W + u]) / (v1 - v0);
      const double solid_angle = du.cross(dv).norm();
      bearing_x_[p] = static_cast<float>(b[p].x());
      bearing_y_[p] = static_cast<float>(b[p].y());
      bearing_z_[p] = static_cast<float>(b[p].z());
      log2_footprint_[p] = static_cast<float>(0.5 * std::log2(solid_angle));
      vignetting_[p] = static_cast<float>(std::pow(std::max(0.0, b[p].z()), settings_.vignetting_exponent));
    }
  }
  // Noise bank: `noise_bank_frames` frames of unit Gaussian samples plus one frame more, so
  // any start offset in the first part reads a whole frame without wrapping.
  noise_bank_.resize(n * (settings_.noise_bank_frames + 1));
  cv::Mat bank(1, static_cast<int>(noise_bank_.size()), CV_32F, noise_bank_.data());
  cv::RNG noise_rng(seed ^ 0x9E3779B97F4A7C15ull);  // a stream apart from the offsets' (rng_)
  noise_rng.fill(bank, cv::RNG::NORMAL, 0.0, 1.0);
  accumulator_.create(H, W, CV_32F);
}

CameraFaults CameraRenderer::faultsAt(double t) const { return faults_ ? faults_->camera(t, 0) : CameraFaults{}; }

std::vector<double> CameraRenderer::subframeTimes(double t) const {
  const CameraFaults faults = faultsAt(t);
  int n = settings_.subframes;
  if (settings_.line_time > 0) {
    // Rolling shutter: poses from the first to the last row's exposure centre (t is the
    // middle row's), at least the two ends; rows interpolate between them.
    const int k = std::max(n, 2);
    const double half = 0.5 * (camera_.height - 1) * settings_.line_time;
    std::vector<double> times(k);
    for (int i = 0; i < k; ++i) times[i] = t - half + 2.0 * half * i / (k - 1);
    return times;
  }
  double exposure = settings_.exposure_time * exposure_scale_ * faults.exposure_gain;
  if (faults.blur_exposure > 0.0) {  // a motion-blur burst: a long exposure, poses spread over it
    exposure = faults.blur_exposure;
    n = std::max(n, kBlurSubframes);
  }
  std::vector<double> times(n);
  for (int i = 0; i < n; ++i) times[i] = n == 1 ? t : t - 0.5 * exposure + (i + 0.5) * exposure / n;
  return times;
}

double CameraRenderer::gainAt(double t) const {
  double g = settings_.gain;
  for (std::size_t i = 0; i + 1 < settings_.gain_steps.size(); i += 2) {
    if (t >= settings_.gain_steps[i]) g = settings_.gain_steps[i + 1];
  }
  return g;
}

void CameraRenderer::accumulateRadiance(const Eigen::Isometry3d& T_E_C, cv::Mat& acc) const {
  accumulateRows(T_E_C, 0, camera_.height, acc);
}

void CameraRenderer::accumulateRows(const Eigen::Isometry3d& T_E_C, int row_begin, int row_end, cv::Mat& acc) const {
  CV_Assert(acc.type() == CV_32F && acc.rows == camera_.height && acc.cols == camera_.width && acc.isContinuous());
  const std::size_t first = static_cast<std::size_t>(row_begin) * camera_.width;
  float* out = acc.ptr<float>(0) + first;
  const std::size_t n = static_cast<std::size_t>(row_end - row_begin) * camera_.width;
  const float sky = static_cast<float>(settings_.sky_grey);
  const Eigen::Matrix3d R = T_E_C.rotation();
  const Eigen::Vector3d p = T_E_C.translation();
  if (!(p.z() > 0)) {  // at or under the floor: nothing of the texture is visible
    for (std::size_t i = 0; i < n; ++i) out[i] += sky;
    return;
  }
  // Plane-induced map from the camera bearing b to texture coordinates (exact for any lens,
  // since b comes from the bearing table): the ray p + s R b meets z = 0 at
  // x = (p_x w - p_z (R b)_x) / w with w = (R b)_z, and texel u = (x - x_min) / mpp - 0.5,
  // v = (y_max - y) / mpp - 0.5. So [u w, v w, w] = M b with M a 3x3 matrix per pose.
  const double mpp = world_->metresPerPixel();
  const Eigen::Vector2d tl = world_->topLeft();
  const Eigen::RowVector3d r0 = p.x() * R.row(2) - p.z() * R.row(0);
  const Eigen::RowVector3d r1 = p.y() * R.row(2) - p.z() * R.row(1);
  const Eigen::RowVector3d r2 = R.row(2);
  const Eigen::RowVector3d mu = (r0 - (tl.x() + 0.5 * mpp) * r2) / mpp;
  const Eigen::RowVector3d mv = ((tl.y() - 0.5 * mpp) * r2 - r1) / mpp;
  PlaneMap M;
  for (int k = 0; k < 3; ++k) {
    M.mu[k] = static_cast<float>(mu(k));
    M.mv[k] = static_cast<float>(mv(k));
    M.w[k] = static_cast<float>(r2(k));
  }
  // Pyramid level from the pixel's ground footprint: area = solid angle * p_z^2 / |w|^3,
  // so level = 0.5 log2(solid angle) + log2(p_z / mpp) - 1.5 log2|w|.
  M.level_offset = static_cast<float>(std::log2(p.z() / mpp) + settings_.lod_bias);
  const float blend = static_cast<float>(settings_.level_blend);
  // Boxes on the floor: rays landing in a box's floor shadow are tested against it exactly.
  const std::vector<BoxShadow> shadows = boxShadows(p);
  std::vector<BoxShadow> in_block;
  // Per block: the geometry (vectorised), then the texture reads.
  constexpr std::size_t kBlock = 256;
  float U[kBlock], V[kBlock], L[kBlock];
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t m = std::min(kBlock, n - start);
    const std::size_t p0 = first + start;
    mapBlock(M, bearing_x_.data() + p0, bearing_y_.data() + p0, bearing_z_.data() + p0,
             log2_footprint_.data() + p0, m, U, V, L);
    float* o = out + start;
    // The boxes whose shadow overlaps this block's floor hits (the sky rays' U is kOffTexture).
    in_block.clear();
    if (!shadows.empty()) {
      float u_lo = std::numeric_limits<float>::infinity(), u_hi = -u_lo, v_lo = u_lo, v_hi = -u_lo;
      for (std::size_t j = 0; j < m; ++j) {
        if (U[j] == kOffTexture) continue;
        u_lo = std::min(u_lo, U[j]);
        u_hi = std::max(u_hi, U[j]);
        v_lo = std::min(v_lo, V[j]);
        v_hi = std::max(v_hi, V[j]);
      }
      for (const BoxShadow& s : shadows) {
        if (s.any_ray || !(s.u_max < u_lo || s.u_min > u_hi || s.v_max < v_lo || s.v_min > v_hi)) {
          in_block.push_back(s);
        }
      }
    }
    if (!in_block.empty()) {
      for (std::size_t j = 0; j < m; ++j) {
        const std::optional<float> box = boxRadiance(in_block, p, R, p0 + j, U[j], V[j]);
        if (box) {
          o[j] += *box;
        } else {
          o[j] += blend > 0.f ? pyramid_.sampleBlended(U[j], V[j], L[j], blend) : pyramid_.sampleNearest(U[j], V[j], L[j]);
        }
      }
    } else if (blend > 0.f) {
      for (std::size_t j = 0; j < m; ++j) o[j] += pyramid_.sampleBlended(U[j], V[j], L[j], blend);
    } else {
      for (std::size_t j = 0; j < m; ++j) o[j] += pyramid_.sampleNearest(U[j], V[j], L[j]);
    }
  }
}

void CameraRenderer::expose(const cv::Mat& acc, int n_subframes, double t, cv::Mat& image) {
  CV_Assert(acc.type() == CV_32F && acc.rows == camera_.height && acc.cols == camera_.width && acc.isContinuous());
  image.create(camera_.height, camera_.width, CV_8UC1);
  const std::size_t n = acc.total();
  const float scale = static_cast<float>(exposure_scale_ * faultsAt(t).exposure_gain * gainAt(t) *
                                         world_->lightingGain(t) / std::max(1, n_subframes));
  const std::size_t bank_frames = static_cast<std::size_t>(settings_.noise_bank_frames);
  const float* noise = noise_bank_.data() + rng_() % (bank_frames * n);
  exposeBlock(acc.ptr<float>(0), vignetting_.data(), noise, n, scale,
              static_cast<float>(settings_.read_noise * settings_.read_noise),
              static_cast<float>(settings_.shot_noise), image.ptr<std::uint8_t>(0));
  // Slow auto exposure toward the target mean of the image, a first-order step per frame.
  if (settings_.auto_exposure) {
    const double dt = exposed_once_ ? t - last_expose_t_ : 1.0 / settings_.frame_rate;
    if (dt > 0) {
      const double mean = std::max(1.0, cv::mean(image)[0]);
      const double k = std::min(1.0, dt / settings_.ae_time_constant);
      exposure_scale_ = std::clamp(exposure_scale_ * std::pow(settings_.ae_target / mean, k),
                                   settings_.ae_min_scale, settings_.ae_max_scale);
    }
  }
  exposed_once_ = true;
  last_expose_t_ = t;
}

Eigen::Isometry3d CameraRenderer::interpolatePose(const std::vector<Eigen::Isometry3d>& T_E_C,
                                                  const std::vector<double>& times, double t) {
  std::size_t i = 0;
  while (i + 2 < times.size() && t > times[i + 1]) ++i;
  const double s = std::clamp((t - times[i]) / (times[i + 1] - times[i]), 0.0, 1.0);
  const Eigen::Quaterniond q0(T_E_C[i].linear()), q1(T_E_C[i + 1].linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q0.slerp(s, q1).toRotationMatrix();
  T.translation() = (1 - s) * T_E_C[i].translation() + s * T_E_C[i + 1].translation();
  return T;
}

void CameraRenderer::render(const std::vector<Eigen::Isometry3d>& T_W_C_subframes, double t, cv::Mat& image) {
  accumulator_.setTo(0.f);
  std::vector<Eigen::Isometry3d> valid;
  for (const Eigen::Isometry3d& T : T_W_C_subframes) {
    if (T.matrix().allFinite()) {
      valid.push_back(T);
    } else {
      ++skipped_poses_;
    }
  }
  int used = static_cast<int>(valid.size());
  const std::vector<double> times = subframeTimes(t);
  if (settings_.line_time > 0 && valid.size() == times.size()) {
    // Rolling shutter: each row exposed at its own time, its pose interpolated.
    for (int r = 0; r < camera_.height; ++r) {
      const double t_row = t + (r - 0.5 * (camera_.height - 1)) * settings_.line_time;
      accumulateRows(interpolatePose(valid, times, t_row), r, r + 1, accumulator_);
    }
    used = 1;
  } else {
    // Global shutter (or a rolling-shutter frame missing poses: rendered at the poses given).
    for (const Eigen::Isometry3d& T : valid) accumulateRadiance(T, accumulator_);
  }
  if (used == 0) accumulator_.setTo(static_cast<float>(settings_.sky_grey));
  expose(accumulator_, std::max(used, 1), t, image);
}

}  // namespace sim
}  // namespace monoquad
