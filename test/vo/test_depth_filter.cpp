// Depth filter: the Gaussian x Beta posterior converges on a known inverse depth through 30 %
// outliers and gives up on pure outliers; on rendered frames, seeds of a keyframe converge
// on the floor's true depths; the mapping thread delivers the same kind of points.
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "monoquad/vo/depth_filter.h"
#include "vo_test_util.h"

using namespace monoquad::vo;

TEST(DepthFilter, ConvergesThroughOutliers) {
  std::mt19937 rng(7);
  const double rho_true = 1.0 / 1.3, tau = 0.02;
  SeedPosterior s = initialSeed(1.0, 0.5);
  std::normal_distribution<double> N(0, tau);
  std::uniform_real_distribution<double> U(0, s.rho_max);
  std::bernoulli_distribution inlier(0.7);
  for (int i = 0; i < 60; ++i) updateSeed(s, inlier(rng) ? rho_true + N(rng) : U(rng), tau * tau);
  EXPECT_NEAR(s.mu, rho_true, 3 * std::sqrt(s.sigma2));
  EXPECT_LT(std::sqrt(s.sigma2), tau / 3);
  EXPECT_NEAR(s.a / (s.a + s.b), 0.7, 0.15);
}

TEST(DepthFilter, RejectsPureOutliers) {
  std::mt19937 rng(8);
  SeedPosterior s = initialSeed(1.0, 0.5);
  std::uniform_real_distribution<double> U(0, s.rho_max);
  for (int i = 0; i < 40; ++i) updateSeed(s, U(rng), 0.02 * 0.02);
  EXPECT_LT(s.a / (s.a + s.b), 0.3);  // below DepthFilterSettings::min_inlier_ratio: dropped
}

TEST(DepthFilter, TauShrinksWithBaseline) {
  const Eigen::Vector3d f = Eigen::Vector3d(0.1, 0.05, 1).normalized();
  const double small = inverseDepthSigma({0.02, 0, 0}, f, 1.2, 0.003);
  const double large = inverseDepthSigma({0.2, 0, 0}, f, 1.2, 0.003);
  EXPECT_GT(small, 5 * large);
  EXPECT_GT(large, 0);
}

namespace {

// A keyframe at 1.2 m and 30 frames moving 1.3 cm each: converged points against the floor.
void runOnFrames(bool threaded) {
  test::Scene scene;
  auto cam = std::make_shared<const Camera>(test::defaultCamera());
  const auto T_W_kf = test::downwardPose({0.0, 0.0, 1.2}, 0.02, -0.01, 0.2);
  auto kf = std::make_shared<Frame>(cam, scene.render(T_W_kf), 0.0, 4);
  kf->T_CV = T_W_kf.inverse();
  FeatureDetector(DetectorSettings{}, 640, 480).detect(*kf);
  DepthFilter filter{DepthFilterSettings{}};
  if (threaded) filter.start();
  filter.addKeyframe(kf, 1.3, 0.6);
  std::vector<std::shared_ptr<Frame>> frames;
  for (int i = 1; i <= 30; ++i) {
    const double t = i / 40.0;
    const auto T_WC = test::downwardPose({0.012 * i, 0.004 * i, 1.2 - 0.003 * i}, 0.02 + 0.002 * i, -0.01, 0.2 + 0.003 * i);
    auto frame = std::make_shared<Frame>(cam, scene.render(T_WC, t), t, 4);
    frame->T_CV = T_WC.inverse();
    filter.addFrame(frame);
    frames.push_back(frame);
    if (threaded) std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  filter.stop();
  const auto points = filter.takeConverged();
  int good = 0;
  double sum2 = 0;
  for (const ConvergedPoint& c : points) {
    const Eigen::Vector3d truth = test::Scene::groundPoint(T_W_kf, c.feature.f);
    const double depth = (truth - T_W_kf.translation()).norm();
    const double err = (c.point->p_V - truth).norm() / depth;
    sum2 += err * err;
    good += err < 0.02;
    EXPECT_GT(c.point->cov.trace(), 0.0);
  }
  std::printf("depth filter (%s): %zu of %zu seeds converged, %d within 2 %% of the depth, rms %.4f, dropped %llu frames\n",
              threaded ? "thread" : "inline", points.size(), kf->features.size(), good, std::sqrt(sum2 / points.size()),
              static_cast<unsigned long long>(filter.droppedFrames()));
  EXPECT_GT(points.size(), kf->features.size() / 2);
  EXPECT_GT(good, 0.95 * points.size());
}

}  // namespace

TEST(DepthFilter, SeedsConvergeOnTheFloorInline) { runOnFrames(false); }
TEST(DepthFilter, SeedsConvergeOnTheFloorInTheMappingThread) { runOnFrames(true); }
