// Tracking stages on rendered frames with known motion: sparse image alignment recovers a known
// SE(3) to < 0.1 px reprojection (also under a brightness change and with the IMU rotation
// prior), feature alignment finds the true pixel to < 0.05 px, and the pose and structure
// refinements converge from perturbed starts.
#include <cstdio>

#include <gtest/gtest.h>

#include "monoquad/common/random.h"
#include "monoquad/common/rotation.h"
#include <random>

#include "monoquad/vo/feature_alignment.h"
#include "monoquad/vo/map.h"
#include "monoquad/vo/pose_optimizer.h"
#include "monoquad/vo/sparse_image_align.h"
#include "vo_test_util.h"

using namespace monoquad::vo;

namespace {

std::shared_ptr<const Camera> camera() {
  static const auto cam = std::make_shared<const Camera>(test::defaultCamera());
  return cam;
}

// A frame rendered at T_WC, posed (V = world), with detected features on true ground points.
std::shared_ptr<Frame> mappedFrame(test::Scene& scene, const Eigen::Isometry3d& T_WC, double t = 0.0) {
  auto frame = std::make_shared<Frame>(camera(), scene.render(T_WC, t), t, 4);
  frame->T_CV = T_WC.inverse();
  FeatureDetector(DetectorSettings{}, 640, 480).detect(*frame);
  for (std::size_t i = 0; i < frame->features.size(); ++i) {
    attach(frame, i, std::make_shared<Point>(test::Scene::groundPoint(T_WC, frame->features[i].f)));
  }
  return frame;
}

// Mean and max reprojection difference [px] of the reference's points between two poses.
std::pair<double, double> reprojectionError(const Frame& ref, const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b) {
  double sum = 0, worst = 0;
  int n = 0;
  for (const Feature& f : ref.features) {
    const Eigen::Vector3d p = ref.T_CV * f.point->p_V;
    const auto a = ref.camera().project(T_a * p), b = ref.camera().project(T_b * p);
    if (!a || !b || !ref.camera().inImage(*b)) continue;
    const double d = (*a - *b).norm();
    sum += d;
    worst = std::max(worst, d);
    ++n;
  }
  return {sum / std::max(1, n), worst};
}

}  // namespace

TEST(SparseImageAlign, RecoversAKnownMotion) {
  test::Scene scene;
  const auto T_W_ref = test::downwardPose({0.1, 0.2, 1.1}, 0.04, -0.02, 0.5);
  const auto T_W_cur = test::downwardPose({0.13, 0.18, 1.08}, 0.055, -0.01, 0.52);
  const auto ref = mappedFrame(scene, T_W_ref);
  Frame cur(camera(), scene.render(T_W_cur, 0.025), 0.025, 4);
  const Eigen::Isometry3d T_true = T_W_cur.inverse() * T_W_ref;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // constant position: ~10 px off
  const auto start = reprojectionError(*ref, T, T_true);
  EXPECT_GT(start.first, 5.0);
  const AlignResult r = SparseImageAlign(AlignSettings{}).align(*ref, cur, T);
  const auto err = reprojectionError(*ref, T, T_true);
  std::printf("alignment: start %.2f px, result mean %.4f px, max %.4f px, %d iterations\n", start.first,
              err.first, err.second, r.iterations);
  EXPECT_LT(err.first, 0.1) << "max " << err.second << " start " << start.first;
  EXPECT_GT(r.n_features, 200);
  EXPECT_NEAR(r.alpha, 1.0, 0.02);
}

TEST(SparseImageAlign, FollowsABrightnessStepWithTheRotationPrior) {
  test::Scene scene;
  auto settings = test::Scene::defaultSettings();
  settings.gain = 1.4;  // the gravel world's x1.4 lighting step between two frames
  test::Scene bright(2, settings);
  const auto T_W_ref = test::downwardPose({-0.3, 0.1, 1.4}, -0.03, 0.05, -0.2);
  const auto T_W_cur = test::downwardPose({-0.27, 0.12, 1.42}, -0.01, 0.07, -0.17);
  const auto ref = mappedFrame(scene, T_W_ref);
  Frame cur(camera(), bright.render(T_W_cur, 0.025), 0.025, 4);
  const Eigen::Isometry3d T_true = T_W_cur.inverse() * T_W_ref;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = T_true.linear();  // the IMU's rotation as the start
  const AlignResult r = SparseImageAlign(AlignSettings{}).align(*ref, cur, T, T_true.linear());
  const auto err = reprojectionError(*ref, T, T_true);
  std::printf("alignment, x1.4 brightness: mean %.4f px, max %.4f px, alpha %.4f, beta %.2f\n", err.first,
              err.second, r.alpha, r.beta);
  EXPECT_LT(err.first, 0.1) << "max " << err.second;
  // 1 / 1.4 plus the share of the noise floor and the pixels the brighter image saturates
  // (0.743 from level 3 down, 0.748 from level 2).
  EXPECT_NEAR(r.alpha, 1 / 1.4, 0.04);
}

namespace {

// Mean error [px] of feature alignment from predictions 0.7 px off (per axis), between a
// reference keyframe and a view of the next keyframe's size of change (10 cm lateral, 6 cm
// lower, 7 deg), corners only; `found` and `tried` out.
double featureAlignmentError(bool noise, int& found, int& tried, bool floor_patches = true) {
  auto settings = test::Scene::defaultSettings();
  if (!noise) settings.read_noise = settings.shot_noise = 0;
  test::Scene scene(1, settings);
  const auto T_W_ref = test::downwardPose({0.0, 0.0, 1.2}, 0.02, 0.03, 0.1);
  const auto T_W_cur = test::downwardPose({0.1, -0.03, 1.14}, 0.06, -0.02, 0.2);
  const auto ref = mappedFrame(scene, T_W_ref);
  Frame cur(camera(), scene.render(T_W_cur, 0.5), 0.5, 4);
  cur.T_CV = T_W_cur.inverse();
  FeatureAlignSettings align_settings;
  align_settings.floor_patches = floor_patches;
  FeatureAligner aligner(align_settings);
  std::mt19937 rng(4);
  std::normal_distribution<double> N(0, 0.7);
  double sum = 0, worst = 0;
  found = tried = 0;
  for (const Feature& f : ref->features) {
    const auto px_true = cur.visible(f.point->p_V, 12);
    if (!px_true || f.type != FeatureType::kCorner) continue;
    ++tried;
    Eigen::Vector2d px = *px_true + monoquad::common::randomVector<2>(N, rng);
    const auto match = aligner.findMatch(*f.point, cur, px);
    if (!match) continue;
    ++found;
    const double e = (match->px - *px_true).norm();
    sum += e;
    worst = std::max(worst, e);
  }
  std::printf("feature alignment (%s, %s patches): %d of %d found, mean error %.4f px, max %.4f px\n",
              noise ? "sensor noise" : "noise-free", floor_patches ? "floor" : "sphere", found, tried, sum / found, worst);
  return sum / std::max(1, found);
}

}  // namespace

TEST(FeatureAligner, FindsTheTruePixelToAFewHundredthsOfAPixel) {
  // The algorithm's own error on noise-free renders; the sensor noise (2.7 DN at mid grey in
  // both images) adds its floor on an 8 x 8 patch of this floor, soft at 1.2 m (its 5 mm
  // texels are magnified).
  int found, tried;
  EXPECT_LT(featureAlignmentError(false, found, tried), 0.05);
  EXPECT_GT(found, 0.95 * tried);
  EXPECT_LT(featureAlignmentError(true, found, tried), 0.15);
  EXPECT_GT(found, 0.95 * tried);
  // Floor-normal patches beat SVO's fronto-parallel sphere.
  EXPECT_LT(featureAlignmentError(false, found, tried), featureAlignmentError(false, found, tried, false));
}

TEST(FeatureAligner, EdgeletsMoveAlongTheirGradient) {
  test::Scene scene;
  const auto T_W_ref = test::downwardPose({0.0, 0.0, 1.2});
  const auto T_W_cur = test::downwardPose({0.05, 0.02, 1.18}, 0.02, 0.0, 0.05);
  auto ref = std::make_shared<Frame>(camera(), scene.render(T_W_ref), 0.0, 4);
  ref->T_CV = T_W_ref.inverse();
  DetectorSettings only_edgelets;
  only_edgelets.min_corner_score = 1e9;
  FeatureDetector(only_edgelets, 640, 480).detect(*ref);
  for (std::size_t i = 0; i < ref->features.size(); ++i) {
    attach(ref, i, std::make_shared<Point>(test::Scene::groundPoint(T_W_ref, ref->features[i].f)));
  }
  Frame cur(camera(), scene.render(T_W_cur, 0.1), 0.1, 4);
  cur.T_CV = T_W_cur.inverse();
  FeatureAligner aligner(FeatureAlignSettings{});
  double sum = 0;
  int found = 0;
  for (const Feature& f : ref->features) {
    ASSERT_EQ(f.type, FeatureType::kEdgelet);
    const auto px_true = cur.visible(f.point->p_V, 12);
    if (!px_true) continue;
    Eigen::Vector2d px = *px_true + 0.8 * f.grad;  // off along the gradient
    const auto match = aligner.findMatch(*f.point, cur, px);
    if (!match) continue;
    ++found;
    sum += std::abs(match->grad.dot(match->px - *px_true));
  }
  ASSERT_GT(found, 100);
  EXPECT_LT(sum / found, 0.1);
}

TEST(PoseOptimizer, ConvergesFromAPerturbedPoseAndDropsOutliers) {
  test::Scene scene;
  const auto T_WC = test::downwardPose({0.3, 0.1, 1.3}, 0.05, 0.02, 1.0);
  auto frame = mappedFrame(scene, T_WC);
  // Exact measurements with 0.3 px noise and 5 % gross outliers.
  std::mt19937 rng(2);
  std::normal_distribution<double> N(0, 0.3);
  int outliers = 0;
  for (std::size_t i = 0; i < frame->features.size(); ++i) {
    Feature& f = frame->features[i];
    f.px = *frame->camera().project(frame->T_CV * f.point->p_V) + monoquad::common::randomVector<2>(N, rng);
    if (i % 20 == 0) {
      f.px += Eigen::Vector2d(15, -9);
      ++outliers;
    }
  }
  Vector6d xi;
  xi << 0.02, -0.03, 0.01, 0.01, -0.02, 0.015;
  frame->T_CV = expSE3(xi) * T_WC.inverse();
  const PoseRefinement r = refinePose(*frame, PoseOptimizerSettings{});
  const Eigen::Isometry3d dT = frame->T_CV * T_WC;
  EXPECT_LT(dT.translation().norm(), 1e-3);
  EXPECT_LT(monoquad::common::logSO3(dT.linear()).norm(), 1e-3);  // 0.06 deg: the noise level with 0.3 px
  EXPECT_EQ(r.n_outliers, outliers);
  EXPECT_NEAR(r.sigma, 0.3, 0.08);
  // The covariance says what the error is, roughly (diagonal positive, position sub-mm).
  EXPECT_GT(r.covariance.diagonal().minCoeff(), 0.0);
  EXPECT_LT(std::sqrt(r.covariance(0, 0)), 1e-3);
}

TEST(PoseOptimizer, StructureOnlyRefinementConvergesOverKeyframes) {
  test::Scene scene;
  auto cam = camera();
  const Eigen::Vector3d p_true(0.1, -0.2, 0.0);
  auto point = std::make_shared<Point>(p_true + Eigen::Vector3d(0.03, -0.02, 0.05));
  std::vector<std::shared_ptr<Frame>> frames;
  for (int i = 0; i < 3; ++i) {
    auto f = std::make_shared<Frame>(cam, cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), i, 1);
    const auto T_WC = test::downwardPose({0.1 * i, 0.05 * i, 1.0 + 0.1 * i});
    f->T_CV = T_WC.inverse();
    Feature feat;
    feat.px = *cam->project(f->T_CV * p_true);
    feat.f = cam->unproject(feat.px);
    f->features.push_back(feat);
    attach(f, 0, point);
    frames.push_back(f);
  }
  refinePoint(*point, 10, 0.5);
  EXPECT_LT((point->p_V - p_true).norm(), 1e-6);
  EXPECT_GT(point->cov.trace(), 0.0);
}

TEST(PoseOptimizer, StructureRefinementKeepsAPreciseDepthPriorAtSmallParallax) {
  // Two views 1 cm apart at 1 m (the initialisation's few pixels of parallax), one observation
  // off by 0.3 px in both directions (so also along the epipolar line): the views alone move
  // the point along its ray by centimetres; with the floor plane's depth (1 %) as its prior it
  // stays within that prior.
  auto cam = camera();
  const Eigen::Vector3d p_true(0.1, -0.2, 0.0);
  auto refined = [&](bool with_prior) {
    auto point = std::make_shared<Point>(p_true);
    std::vector<std::shared_ptr<Frame>> frames;
    for (int i = 0; i < 2; ++i) {
      auto f = std::make_shared<Frame>(cam, cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), i, 1);
      f->T_CV = test::downwardPose({0.01 * i, 0.0, 1.0}).inverse();
      Feature feat;
      feat.px = *cam->project(f->T_CV * p_true) + Eigen::Vector2d(0.3 * i, 0.3 * i);
      feat.f = cam->unproject(feat.px);
      f->features.push_back(feat);
      attach(f, 0, point);
      frames.push_back(f);
    }
    if (with_prior) {
      const Eigen::Vector3d f0 = frames[0]->T_VC().linear() * frames[0]->features[0].f;
      const double z = (frames[0]->T_CV * p_true).norm();
      point->setPrior(rayCovariance(f0, z * cam->pixelAngle(), 0.01 * z));
    }
    refinePoint(*point, 10, 0.5);
    return (point->p_V - p_true).norm();
  };
  EXPECT_GT(refined(false), 0.02);
  EXPECT_LT(refined(true), 0.01);
}
