#include "monoquad/vo/feature_alignment.h"

#include <cmath>
#include <cstdint>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "monoquad/vo/image_util.h"

namespace monoquad {
namespace vo {

namespace {

constexpr int kPatch = kAlignPatch;
constexpr int kBordered = kAlignBordered;
constexpr float kHalfBordered = 0.5f * kBordered;
// Offset [reference px] at which the warp is measured by finite differences.
constexpr double kWarpStep = 5.0;
// warpPatch's fixed point: positions with kFixedBits fractional bits, bilinear weights with
// kWeightBits (rounded), samples scaled back to DN by kSampleScale.
constexpr int kFixedBits = 16;
constexpr double kFixedOne = 1 << kFixedBits;
constexpr int kWeightBits = 8;
constexpr int kWeightShift = kFixedBits - kWeightBits;
constexpr int kWeightMask = (1 << kWeightBits) - 1;
constexpr int kWeightRound = 1 << (kWeightShift - 1);
constexpr float kSampleScale = 1.f / (1 << (2 * kWeightBits));
// Largest warp determinant kept on a level before moving a level up (SVO's choice: 3).
constexpr double kMaxDeterminant = 3.0;

}  // namespace

bool warpPatch(const cv::Mat& ref_img, const Eigen::Matrix2d& A_cur_ref, const Eigen::Vector2d& px_ref,
               int level_ref, int level, float* patch) {
  const Eigen::Matrix2d A_ref_cur = A_cur_ref.inverse();
  if (!A_ref_cur.allFinite()) return false;
  const double scale = std::ldexp(1.0, level);
  // Reference pixel of the first sample and the steps per current column and row.
  const Eigen::Vector2d step_c = A_ref_cur.col(0) * scale, step_r = A_ref_cur.col(1) * scale;
  const double first = 0.5 - kHalfBordered;
  const Eigen::Vector2d p00 = px_ref * std::ldexp(1.0, -level_ref) + (step_c + step_r) * first;
  // The warp is affine: every sample is inside the image when the four corner samples are.
  constexpr int kLast = kBordered - 1;
  for (const auto& [c, r] : {std::pair{0, 0}, std::pair{kLast, 0}, std::pair{0, kLast}, std::pair{kLast, kLast}}) {
    const Eigen::Vector2d p = p00 + step_c * c + step_r * r;
    if (!patchInside(ref_img, static_cast<float>(p.x()), static_cast<float>(p.y()), 0.f)) return false;
  }
  // Bilinear samples in fixed point (integer steps and weights, no float-to-int conversion per
  // sample): positions in 1/65536 px, weights rounded to 1/256 px.
  auto fixed = [](double x) { return static_cast<int>(std::lround(x * kFixedOne)); };
  const int dx = fixed(step_c.x()), dy = fixed(step_c.y());
  const std::size_t stride = ref_img.step;
  for (int r = 0; r < kBordered; ++r) {
    const Eigen::Vector2d p_row = p00 + step_r * r;
    int xf = fixed(p_row.x()) + kWeightRound, yf = fixed(p_row.y()) + kWeightRound;
    for (int c = 0; c < kBordered; ++c, xf += dx, yf += dy) {
      const int ax = (xf >> kWeightShift) & kWeightMask, ay = (yf >> kWeightShift) & kWeightMask;
      const std::uint8_t* p = ref_img.ptr<std::uint8_t>(yf >> kFixedBits) + (xf >> kFixedBits);
      const int top = (p[0] << kWeightBits) + ax * (p[1] - p[0]);
      const int bottom = (p[stride] << kWeightBits) + ax * (p[stride + 1] - p[stride]);
      patch[r * kBordered + c] = static_cast<float>((top << kWeightBits) + ay * (bottom - top)) * kSampleScale;
    }
  }
  return true;
}

Eigen::Matrix2d affineWarp(const Camera& camera, const Eigen::Isometry3d& T_cur_ref, const Eigen::Vector2d& px_ref,
                           const Eigen::Vector3d& f_ref, double distance, int level_ref,
                           const std::optional<Eigen::Vector3d>& n_ref) {
  const double h = kWarpStep * std::ldexp(1.0, level_ref);
  const Eigen::Vector3d p_ref = distance * f_ref;
  // The surface point seen along bearing f near f_ref.
  auto onSurface = [&](const Eigen::Vector3d& f) -> Eigen::Vector3d {
    if (n_ref) {
      const double denominator = n_ref->dot(f);
      if (std::abs(denominator) > 1e-6) return (n_ref->dot(p_ref) / denominator) * f;
    }
    return distance * f;
  };
  const auto centre = camera.project(T_cur_ref * p_ref);
  const auto du = camera.project(T_cur_ref * onSurface(camera.unproject(px_ref + Eigen::Vector2d(h, 0))));
  const auto dv = camera.project(T_cur_ref * onSurface(camera.unproject(px_ref + Eigen::Vector2d(0, h))));
  Eigen::Matrix2d A = Eigen::Matrix2d::Constant(std::nan(""));
  if (!centre || !du || !dv) return A;
  A.col(0) = (*du - *centre) / kWarpStep;
  A.col(1) = (*dv - *centre) / kWarpStep;
  return A;
}

int searchLevel(const Eigen::Matrix2d& A_cur_ref, int max_level) {
  double d = A_cur_ref.determinant();
  int level = 0;
  while (d > kMaxDeterminant && level < max_level) {
    d *= 0.25;
    ++level;
  }
  return level;
}

bool FeatureAligner::align(const cv::Mat& img, const float* patch_with_border, Eigen::Vector2d& px,
                           const std::optional<Eigen::Vector2d>& edge_dir) const {
  // Model I(px + o) = alpha T(o) + beta, inverse compositional: the residual's Jacobian is
  // [alpha grad T, -T, -1] (grad T along edge_dir for edgelets), so the normal matrix is built
  // from sums over the template once, scaled by the current alpha each iteration; an
  // iteration only samples the image and sums the residual products.
  constexpr int kArea = kPatch * kPatch;
  using PatchArray = Eigen::Array<float, kArea, 1>;
  PatchArray T, g0, g1;
  for (int r = 0; r < kPatch; ++r) {
    for (int c = 0; c < kPatch; ++c) {
      const float* p = patch_with_border + (r + 1) * kBordered + (c + 1);
      const int k = r * kPatch + c;
      T[k] = p[0];
      const float gx = 0.5f * (p[1] - p[-1]), gy = 0.5f * (p[kBordered] - p[-kBordered]);
      if (edge_dir) {
        g0[k] = static_cast<float>(gx * edge_dir->x() + gy * edge_dir->y());
        g1[k] = 0.f;
      } else {
        g0[k] = gx;
        g1[k] = gy;
      }
    }
  }
  // Template sums: g g^T, g T, g, T^2, T (Eigen's reductions: a plain float loop stays scalar,
  // the compiler may not reorder the additions).
  const float s00 = (g0 * g0).sum(), s01 = (g0 * g1).sum(), s11 = (g1 * g1).sum();
  const float s0T = (g0 * T).sum(), s1T = (g1 * T).sum(), s0 = g0.sum(), s1 = g1.sum();
  const float sTT = (T * T).sum(), sT = T.sum();
  const Eigen::Vector2d start = px;
  double alpha = 1.0, beta = 0.0;
  constexpr float kHalf = 0.5f * kPatch;
  PatchArray I;
  for (int it = 0; it < settings_.max_iterations; ++it) {
    const float u = static_cast<float>(px.x()), v = static_cast<float>(px.y());
    if (!patchInside(img, u, v, kHalf)) return false;
    interpolatePatch<kPatch, kPatch>(img, u - kHalf + 0.5f, v - kHalf + 0.5f, I.data());
    const PatchArray e = I - static_cast<float>(alpha) * T - static_cast<float>(beta);
    const float sse = (e * e).sum(), se0 = (e * g0).sum(), se1 = (e * g1).sum(), seT = (e * T).sum(), se = e.sum();
    Eigen::Vector2d d;
    if (edge_dir) {
      Eigen::Matrix3d H;
      H << alpha * alpha * s00, -alpha * s0T, -alpha * s0,  //
          -alpha * s0T, sTT, sT,                            //
          -alpha * s0, sT, kArea;
      const Eigen::LLT<Eigen::Matrix3d> llt(H);
      if (llt.info() != Eigen::Success) return false;
      const Eigen::Vector3d z = -llt.solve(Eigen::Vector3d(alpha * se0, -seT, -se));
      d = z[0] * *edge_dir;
      alpha += z[1];
      beta += z[2];
    } else {
      Eigen::Matrix4d H;
      H << alpha * alpha * s00, alpha * alpha * s01, -alpha * s0T, -alpha * s0,  //
          alpha * alpha * s01, alpha * alpha * s11, -alpha * s1T, -alpha * s1,   //
          -alpha * s0T, -alpha * s1T, sTT, sT,                                   //
          -alpha * s0, -alpha * s1, sT, kArea;
      const Eigen::LLT<Eigen::Matrix4d> llt(H);
      if (llt.info() != Eigen::Success) return false;
      const Eigen::Vector4d z = -llt.solve(Eigen::Vector4d(alpha * se0, alpha * se1, -seT, -se));
      d = z.head<2>();
      alpha += z[2];
      beta += z[3];
    }
    px += d;
    if ((px - start).norm() > settings_.max_shift) return false;
    if (d.norm() < settings_.min_step) return std::sqrt(sse / kArea) <= settings_.max_residual;
  }
  return false;
}

std::optional<Feature> FeatureAligner::findMatch(const Point& point, const Frame& cur, Eigen::Vector2d& px_cur) const {
  const auto ref_obs = point.closestObservation(cur.centre());
  if (!ref_obs) return std::nullopt;
  const Frame& ref = *ref_obs->first;
  const Feature& ref_feature = ref.features[ref_obs->second];
  const Eigen::Isometry3d T_cur_ref = cur.T_CV * ref.T_VC();
  const double distance = (ref.T_CV * point.p_V).norm();
  std::optional<Eigen::Vector3d> n_ref;
  if (settings_.floor_patches) n_ref = ref.T_CV.linear().col(2);
  const Eigen::Matrix2d A =
      affineWarp(cur.camera(), T_cur_ref, ref_feature.px, ref_feature.f, distance, ref_feature.level, n_ref);
  if (!A.allFinite()) return std::nullopt;
  const int max_level = static_cast<int>(cur.pyramid().size()) - 1;
  const int level = searchLevel(A, max_level);
  std::optional<Eigen::Vector2d> edge_dir;
  Eigen::Vector2d grad_cur = Eigen::Vector2d::Zero();
  if (ref_feature.type == FeatureType::kEdgelet) {
    // A gradient is a covector: it maps by A^-T.
    grad_cur = (A.inverse().transpose() * ref_feature.grad).normalized();
    edge_dir = grad_cur;
  }
  float patch[kBordered * kBordered];
  // A coarse level bounds the accuracy at its pixel size: the match ends on level 0 with the
  // level-0 reference patch (the same local warp, from level-0 reference pixels) wherever the
  // view keeps about the reference's scale. The prediction is usually good enough to start
  // there; the coarse level is the fallback (a wider basin).
  const Eigen::Matrix2d A0 = A * std::ldexp(1.0, -ref_feature.level);
  const bool on_level0 = (level > 0 || ref_feature.level > 0) && searchLevel(A0, max_level) == 0;
  auto alignLevel0 = [&](Eigen::Vector2d& px) {
    return warpPatch(ref.pyramid()[0], A0, ref_feature.px, 0, 0, patch) && align(cur.pyramid()[0], patch, px, edge_dir);
  };
  Eigen::Vector2d px0 = px_cur;
  if (on_level0 && alignLevel0(px0)) {
    px_cur = px0;
  } else {
    if (!warpPatch(ref.pyramid()[ref_feature.level], A, ref_feature.px, ref_feature.level, level, patch)) {
      return std::nullopt;
    }
    const double scale = std::ldexp(1.0, level);
    Eigen::Vector2d px_level = px_cur / scale;
    if (!align(cur.pyramid()[level], patch, px_level, edge_dir)) return std::nullopt;
    px_cur = px_level * scale;
    px0 = px_cur;
    if (on_level0 && alignLevel0(px0)) px_cur = px0;
  }
  if (!cur.camera().inImage(px_cur)) return std::nullopt;
  Feature f;
  f.type = ref_feature.type;
  f.px = px_cur;
  f.f = cur.camera().unproject(px_cur);
  f.level = level;
  f.grad = grad_cur;
  f.score = ref_feature.score;
  return f;
}

}  // namespace vo
}  // namespace monoquad
