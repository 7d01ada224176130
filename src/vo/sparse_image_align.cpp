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

using Vector8d = Eigen::Matrix<double, kParams, 1>;
using Matrix8d = Eigen::Matrix<double, kParams, kParams>;

struct RefPatch {
  Eigen::Vector3d p_ref;                              // point in the reference camera
  float intensity[kPatchArea];                        // reference patch
  Eigen::Matrix<double, kPatchArea, 6> J;             // d I_ref / d twist per pixel
};

// Reference patches and their Jacobians on one level.
std::vector<RefPatch> referencePatches(const Frame& ref, int level) {
  const cv::Mat& img = ref.pyramid()[level];
  const double scale = std::ldexp(1.0, -level);
  std::vector<RefPatch> patches;
  patches.reserve(ref.features.size());
  for (const Feature& f : ref.features) {
    if (!f.point) continue;
    const float u = static_cast<float>(f.px.x() * scale), v = static_cast<float>(f.px.y() * scale);
    if (!patchInside(img, u, v, kBorder)) continue;
    RefPatch patch;
    // Along the measured bearing, at the point's distance: the patch sits on the feature.
    patch.p_ref = f.f * (ref.T_CV * f.point->p_V).norm();
    Eigen::Matrix<double, 2, 6> J_px;
    J_px.leftCols<3>() = ref.camera().projectJacobian(patch.p_ref) * scale;
    J_px.rightCols<3>() = -J_px.leftCols<3>() * common::skew(patch.p_ref);
    int k = 0;
    for (int r = 0; r < kPatch; ++r) {
      for (int c = 0; c < kPatch; ++c, ++k) {
        const float x = u + c - kPatchHalf + 0.5f, y = v + r - kPatchHalf + 0.5f;
        patch.intensity[k] = interpolate(img, x, y);
        const double gx = 0.5 * (interpolate(img, x + 1, y) - interpolate(img, x - 1, y));
        const double gy = 0.5 * (interpolate(img, x, y + 1) - interpolate(img, x, y - 1));
        patch.J.row(k) = gx * J_px.row(0) + gy * J_px.row(1);
      }
    }
    patches.push_back(patch);
  }
  return patches;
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
  out.e.clear();
  out.i_cur.clear();
  out.patch.clear();
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const auto px = cur.camera().project(T * patches[i].p_ref);
    if (!px) continue;
    const float u = static_cast<float>(px->x() * scale), v = static_cast<float>(px->y() * scale);
    if (!patchInside(img, u, v, kBorder)) continue;
    out.patch.push_back(static_cast<int>(i));
    int k = 0;
    for (int r = 0; r < kPatch; ++r) {
      for (int c = 0; c < kPatch; ++c, ++k) {
        const float I = interpolate(img, u + c - kPatchHalf + 0.5f, v + r - kPatchHalf + 0.5f);
        out.i_cur.push_back(I);
        out.e.push_back(static_cast<float>(alpha * I + beta) - patches[i].intensity[k]);
      }
    }
  }
}

double huberCost(const std::vector<float>& e, double sigma) {
  double cost = 0;
  constexpr double k = 1.345;
  for (float r : e) {
    const double a = std::abs(r) / sigma;
    cost += a <= k ? 0.5 * a * a : k * (a - 0.5 * k);
  }
  return cost / std::max<std::size_t>(1, e.size());
}

}  // namespace

AlignResult SparseImageAlign::align(const Frame& ref, const Frame& cur, Eigen::Isometry3d& T_cur_ref,
                                    const std::optional<Eigen::Matrix3d>& R_cur_ref_prior) const {
  AlignResult result;
  double alpha = 1.0, beta = 0.0;
  const int n_params = settings_.estimate_brightness ? kParams : 6;
  Residuals res, res_new;  // current and trial, buffers reused
  std::vector<double> abs_e;
  const int top = std::min<int>(settings_.max_level, static_cast<int>(ref.pyramid().size()) - 1);
  for (int level = top; level >= settings_.min_level; --level) {
    const std::vector<RefPatch> patches = referencePatches(ref, level);
    if (patches.empty()) continue;
    computeResiduals(patches, cur, level, T_cur_ref, alpha, beta, res);
    abs_e.assign(res.e.begin(), res.e.end());
    for (double& a : abs_e) a = std::abs(a);
    // The scale of this level's residuals fixes the weights and the cost it is judged by.
    const double sigma = std::max(1.0, robustSigma(abs_e));
    double cost = huberCost(res.e, sigma);
    // Inverse compositional: the geometric block of the normal equations depends only on the
    // reference (and the weights, taken from this level's first residuals), so it is built
    // once per level; each iteration only adds the brightness terms and the gradient.
    Matrix6d H_geo = Matrix6d::Zero();
    {
      Vector6d jrow;
      for (std::size_t j = 0; j < res.patch.size(); ++j) {
        const RefPatch& patch = patches[res.patch[j]];
        for (int k = 0; k < kPatchArea; ++k) {
          jrow = patch.J.row(k).transpose();
          H_geo.selfadjointView<Eigen::Upper>().rankUpdate(jrow, huberWeight(res.e[j * kPatchArea + k], sigma));
        }
      }
      H_geo.triangularView<Eigen::StrictlyLower>() = H_geo.triangularView<Eigen::StrictlyUpper>().transpose();
    }
    for (int it = 0; it < settings_.max_iterations && !res.patch.empty(); ++it) {
      Matrix8d H = Matrix8d::Zero();
      Vector8d b = Vector8d::Zero();
      Vector6d h_alpha = Vector6d::Zero(), h_beta = Vector6d::Zero();
      double s_ii = 0, s_i = 0, s_w = 0;
      for (std::size_t j = 0; j < res.patch.size(); ++j) {
        const RefPatch& patch = patches[res.patch[j]];
        for (int k = 0; k < kPatchArea; ++k) {
          const std::size_t idx = j * kPatchArea + k;
          const double e = res.e[idx], I = res.i_cur[idx];
          const double w = huberWeight(e, sigma);
          const double we = w * e, wI = w * I;
          b.head<6>() += we * patch.J.row(k).transpose();
          b[6] -= we * I;
          b[7] -= we;
          h_alpha -= wI * patch.J.row(k).transpose();
          h_beta -= w * patch.J.row(k).transpose();
          s_ii += wI * I;
          s_i += wI;
          s_w += w;
        }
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
      if (z.head<6>().norm() < settings_.min_step) break;
    }
    result.n_features = static_cast<int>(res.patch.size());
    abs_e.assign(res.e.begin(), res.e.end());
    for (double& x : abs_e) x = std::abs(x);
    result.residual_sigma = robustSigma(abs_e);
  }
  result.alpha = alpha;
  result.beta = beta;
  return result;
}

}  // namespace vo
}  // namespace monoquad
