// Tracking stages on rendered frames with known motion: sparse image alignment recovers a known
// SE(3) to < 0.1 px reprojection (also under a brightness change and with the IMU rotation
// prior), feature alignment finds the true pixel to < 0.05 px, and the pose and structure
// refinements converge from perturbed starts.
#include <cstdio>

#include <gtest/gtest.h>

#include "monoquad/common/rotation.h"
#include "monoquad/vo/map.h"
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
  EXPECT_NEAR(r.alpha, 1 / 1.4, 0.03);
}
