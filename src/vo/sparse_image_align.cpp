#include "monoquad/vo/sparse_image_align.h"

#include <cmath>
#include <vector>

#include <Eigen/Cholesky>

#include "monoquad/common/rotation.h"
#include "monoquad/vo/image_util.h"
#include "monoquad/vo/map.h"

namespace monoquad {
namespace vo {

namespace {

constexpr int kPatch = 4;                      // 4 x 4 pixels per feature
constexpr int kPatchArea = kPatch * kPatch;
constexpr float kPatchHalf = 0.5f * kPatch;   // offsets -1.5 .. 1.5 around the point
constexpr int kParams = 8;                    // twist (6), alpha, beta
// Patches whose projected centre comes closer to the border than this are skipped [px].
constexpr float kBorder = kPatchHalf + 1.f;

// Brightness steps below which the gain and the bias have converged [1, DN].
constexpr double kMinGainStep = 1e-4;
constexpr double kMinBiasStep = 0.01;

using Vector8d = Eigen::Matrix<double, kParams, 1>;
using Matrix8d = Eigen::Matrix<double, kParams, kParams>;
using PatchArray = Eigen::Array<float, kPatchArea, 1>;
// d I_ref / d twist, a row per pixel: products with J^T are then row-major times column-major,
// which Eigen's lazy products vectorise along the 16 pixels.
using PatchJacobian = Eigen::Matrix<float, kPatchArea, 6>;

// huberWeight of every residual of a patch, as Eigen array operations: the branch and the
// division become vector blends and divisions.
PatchArray huberWeights(const PatchArray& e, float sigma) {
  const float ks = static_cast<float>(kHuberK) * sigma;
  const PatchArray a = e.abs();
  return (a <= ks).select(PatchArray::Ones(), ks / a);
}

struct RefPatch {
  Eigen::Vector3d p_ref;                              // point in the reference camera
  float intensity[kPatchArea];                        // reference patch
  PatchJacobian J;                                    // d I_ref / d twist per pixel
};

// Reference patches and their Jacobians on one level.
void referencePatches(const Frame& ref, int level, std::vector<RefPatch>& patches) {
  const cv::Mat& img = ref.pyramid()[level];
  const double scale = std::ldexp(1.0, -level);
  patches.clear();
  constexpr int kBordered = kPatch + 2;
  float with_border[kBordered * kBordered];
  for (const Feature& f : ref.features) {
    if (!f.point) continue;
    const float u = static_cast<float>(f.px.x() * scale), v = static_cast<float>(f.px.y() * scale);
    if (!patchInside(img, u, v, kBorder)) continue;
    RefPatch& patch = patches.emplace_back();
    // Along the measured bearing, at the point's distance: the patch sits on the feature.
    patch.p_ref = f.f * (ref.T_CV * f.point->p_V).norm();
    Eigen::Matrix<double, 2, 6> J_px;
    J_px.leftCols<3>() = ref.camera().projectJacobian(patch.p_ref) * scale;
    J_px.rightCols<3>() = -J_px.leftCols<3>() * common::skew(patch.p_ref);
    const Eigen::Matrix<float, 2, 6> J_pxf = J_px.cast<float>();
    // Pixel offsets -1.5 .. 1.5 around (u, v), with a one-pixel border for the gradient.
    interpolatePatch<kBordered, kBordered>(img, u - kPatchHalf - 0.5f, v - kPatchHalf - 0.5f, with_border);
    int k = 0;
    for (int r = 0; r < kPatch; ++r) {
      for (int c = 0; c < kPatch; ++c, ++k) {
        const float* p = with_border + (r + 1) * kBordered + c + 1;
        patch.intensity[k] = p[0];
        const float gx = 0.5f * (p[1] - p[-1]), gy = 0.5f * (p[kBordered] - p[-kBordered]);
        patch.J.row(k) = gx * J_pxf.row(0) + gy * J_pxf.row(1);
      }
    }
  }
}

struct Residuals {
  std::vector<float> e;        // alpha I_cur + beta - I_ref, kPatchArea per visible patch
  std::vector<float> i_cur;    // I_cur at each residual
  std::vector<int> patch;      // patch index of each block of kPatchArea
};

void computeResiduals(const std::vector<RefPatch>& patches, const Frame& cur, int level,
                      const Eigen::Isometry3d& T, double alpha, double beta, Residuals& out) {
  const cv::Mat& img = cur.pyramid()[level];
  const double scale = std::ldexp(1.0, -level);
  out.patch.clear();  // e and i_cur are only resized: no zero fill of the reused buffers
  const float a = static_cast<float>(alpha), b = static_cast<float>(beta);
  out.e.resize(patches.size() * kPatchArea);
  out.i_cur.resize(patches.size() * kPatchArea);
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const auto px = cur.camera().project(T * patches[i].p_ref);
    if (!px) continue;
    const float u = static_cast<float>(px->x() * scale), v = static_cast<float>(px->y() * scale);
    if (!patchInside(img, u, v, kBorder)) continue;
    const std::size_t offset = out.patch.size() * kPatchArea;
    out.patch.push_back(static_cast<int>(i));
    float* I = out.i_cur.data() + offset;
    float* e = out.e.data() + offset;
    interpolatePatch<kPatch, kPatch>(img, u - kPatchHalf + 0.5f, v - kPatchHalf + 0.5f, I);
    for (int k = 0; k < kPatchArea; ++k) e[k] = a * I[k] + b - patches[i].intensity[k];
  }
  out.e.resize(out.patch.size() * kPatchArea);
  out.i_cur.resize(out.patch.size() * kPatchArea);
}

// Robust scale of the residuals e (abs_e: a reused buffer).
double residualSigma(const std::vector<float>& e, std::vector<double>& abs_e) {
  abs_e.assign(e.begin(), e.end());
  for (double& a : abs_e) a = std::abs(a);
  return robustSigma(abs_e);
}

double huberCost(const std::vector<float>& e, double sigma) {
  constexpr float k = kHuberK;
  const float inv = static_cast<float>(1.0 / sigma);
  // Eigen's reduction: a plain float loop stays scalar (the additions may not be reordered).
  const auto a = Eigen::Map<const Eigen::ArrayXf>(e.data(), static_cast<Eigen::Index>(e.size())).abs() * inv;
  const double cost = (a <= k).select(0.5f * a * a, k * (a - 0.5f * k)).sum();
  return cost / std::max<std::size_t>(1, e.size());
}

}  // namespace

AlignResult SparseImageAlign::align(const Frame& ref, const Frame& cur, Eigen::Isometry3d& T_cur_ref,
                                    const std::optional<Eigen::Matrix3d>& R_cur_ref_prior) const {
  AlignResult result;
  double alpha = 1.0, beta = 0.0;
  const int n_params = settings_.estimate_brightness ? kParams : 6;
  Residuals res, res_new;  // current and trial, buffers reused
  std::vector<RefPatch> patches;
  std::vector<double> abs_e;
  const int top = std::min<int>(settings_.max_level, static_cast<int>(ref.pyramid().size()) - 1);
  for (int level = top; level >= settings_.min_level; --level) {
    referencePatches(ref, level, patches);
    if (patches.empty()) continue;
    computeResiduals(patches, cur, level, T_cur_ref, alpha, beta, res);
    // The scale of this level's residuals fixes the weights and the cost it is judged by.
    const double sigma = std::max(1.0, residualSigma(res.e, abs_e));
    const float sigma_f = static_cast<float>(sigma);
    double cost = huberCost(res.e, sigma);
    // Inverse compositional: the geometric block of the normal equations depends only on the
    // reference (and the weights, taken from this level's first residuals), so it is built
    // once per level; each iteration only adds the brightness terms and the gradient.
    Matrix6d H_geo = Matrix6d::Zero();
    for (std::size_t j = 0; j < res.patch.size(); ++j) {
      const RefPatch& patch = patches[res.patch[j]];
      const PatchArray w = huberWeights(Eigen::Map<const PatchArray>(res.e.data() + j * kPatchArea), sigma_f);
      const PatchJacobian Jw = w.matrix().asDiagonal() * patch.J;
      H_geo += Jw.transpose().lazyProduct(patch.J).cast<double>();
    }
    for (int it = 0; it < settings_.max_iterations && !res.patch.empty(); ++it) {
      Matrix8d H = Matrix8d::Zero();
      Vector8d b = Vector8d::Zero();
      Vector6d h_alpha = Vector6d::Zero(), h_beta = Vector6d::Zero();
      double s_ii = 0, s_i = 0, s_w = 0;
      for (std::size_t j = 0; j < res.patch.size(); ++j) {
        const RefPatch& patch = patches[res.patch[j]];
        const Eigen::Map<const PatchArray> e(res.e.data() + j * kPatchArea), I(res.i_cur.data() + j * kPatchArea);
        const PatchArray w = huberWeights(e, sigma_f);
        Eigen::Matrix<float, kPatchArea, 3> W;  // columns w e, w I, w
        W.col(0) = (w * e).matrix();
        W.col(1) = (w * I).matrix();
        W.col(2) = w.matrix();
        const Eigen::Matrix<float, 6, 3> JW = patch.J.transpose().lazyProduct(W);
        b.head<6>() += JW.col(0).cast<double>();
        h_alpha -= JW.col(1).cast<double>();
        h_beta -= JW.col(2).cast<double>();
        b[6] -= W.col(0).dot(I.matrix());
        b[7] -= W.col(0).sum();
        s_ii += W.col(1).dot(I.matrix());
        s_i += W.col(1).sum();
        s_w += W.col(2).sum();
      }
      H.topLeftCorner<6, 6>() = H_geo;
      H.block<6, 1>(0, 6) = h_alpha;
      H.block<1, 6>(6, 0) = h_alpha.transpose();
      H.block<6, 1>(0, 7) = h_beta;
      H.block<1, 6>(7, 0) = h_beta.transpose();
      H(6, 6) = s_ii;
      H(6, 7) = H(7, 6) = s_i;
      H(7, 7) = s_w;
      if (R_cur_ref_prior) {
        // Rotation prior on the update T exp(-xi): log(R exp(-w) R_p^T) ~ e0 - R w, weighted so
        // that one residual unit is sigma DN.
        const Eigen::Matrix3d& R = T_cur_ref.linear();
        const Eigen::Vector3d e0 = common::logSO3(R * R_cur_ref_prior->transpose());
        const double lambda = sigma * sigma / (settings_.rotation_prior_sigma * settings_.rotation_prior_sigma);
        H.block<3, 3>(3, 3) += lambda * Eigen::Matrix3d::Identity();
        b.segment<3>(3) += lambda * R.transpose() * e0;
      }
      Vector8d z = Vector8d::Zero();
      z.head(n_params) = H.topLeftCorner(n_params, n_params).ldlt().solve(b.head(n_params));
      if (!z.allFinite()) break;
      const Eigen::Isometry3d T_new = T_cur_ref * expSE3(z.head<6>()).inverse();
      const double alpha_new = alpha + z[6], beta_new = beta + z[7];
      computeResiduals(patches, cur, level, T_new, alpha_new, beta_new, res_new);
      const double cost_new = huberCost(res_new.e, sigma);
      ++result.iterations;
      if (res_new.patch.empty() || cost_new > cost) break;  // keep the better pose
      T_cur_ref = T_new;
      alpha = alpha_new;
      beta = beta_new;
      std::swap(res, res_new);
      cost = cost_new;
      // Converged when neither the pose nor the brightness moves any more.
      if (z.head<6>().norm() < settings_.min_step && std::abs(z[6]) < kMinGainStep && std::abs(z[7]) < kMinBiasStep) break;
    }
  }
  // From the residuals of the last level aligned (only the finest level's are reported).
  result.n_features = static_cast<int>(res.patch.size());
  result.residual_sigma = residualSigma(res.e, abs_e);
  result.alpha = alpha;
  result.beta = beta;
  return result;
}

}  // namespace vo
}  // namespace monoquad
