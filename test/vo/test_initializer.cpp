// Initialisation over the rendered floor: recovers the known plane (the floor) and motion,
// scales the map to a median depth of 1, takes the prior's orientation at the origin, waits
// for parallax, and refuses a floor that is not level with the given gravity.
#include <cstdio>

#include <gtest/gtest.h>

#include "monoquad/common/rotation.h"
#include "monoquad/vo/geometry.h"
#include "monoquad/vo/initializer.h"
#include "vo_test_util.h"

using namespace monoquad::vo;

namespace {

struct InitRun {
  Initializer::Status status = Initializer::Status::kTracking;
  std::shared_ptr<Frame> last;
  int frames = 0;
  std::vector<Eigen::Isometry3d> truth;  // T_WC per frame
};

// Camera 1.2 m up, moving along +x (world) at `speed` with a hand-like attitude wiggle (and a
// position wiggle unless speed is 0: then the camera only rotates), 40 Hz; the prior
// orientation is the true one, rotated by `prior_error` (world frame).
InitRun runInit(Initializer& init, int max_frames, const Eigen::Matrix3d& prior_error = Eigen::Matrix3d::Identity(),
            double speed = 0.15) {
  test::Scene scene;
  auto cam = std::make_shared<const Camera>(test::defaultCamera());
  InitRun run;
  for (int i = 0; i < max_frames; ++i) {
    const double t = i / 40.0;
    const double wiggle = speed > 0 ? 1.0 : 0.0;
    const auto T_WC = test::downwardPose({speed * t, wiggle * 0.02 * std::sin(3 * t), 1.2 + wiggle * 0.03 * std::sin(2 * t)},
                                         0.05 * std::sin(4 * t), 0.04 * std::sin(5 * t + 1), 0.3 + 0.05 * t);
    run.truth.push_back(T_WC);
    auto frame = std::make_shared<Frame>(cam, scene.render(T_WC, t), t, 4);
    Eigen::Isometry3d prior = Eigen::Isometry3d::Identity();
    prior.linear() = prior_error * T_WC.linear();
    run.status = init.addFrame(frame, prior);
    run.last = frame;
    run.frames = i + 1;
    if (run.status == Initializer::Status::kSuccess || run.status == Initializer::Status::kFailed) break;
  }
  return run;
}

// The reference at the prior's orientation and the origin, the map's scale, the motion
// (translation within max_translation_error of its length) and the floor (points' RMS height
// within max_plane_rms, each within max_plane_error, of the camera's height).
void expectFloorAndMotion(const Initializer& init, const InitRun& run, double max_translation_error,
                          double max_plane_rms, double max_plane_error) {
  const auto& ref = init.reference();
  const Eigen::Isometry3d T_W_C1 = run.truth.front(), T_W_C2 = run.truth.back();
  // The reference takes the prior orientation at the origin.
  EXPECT_LT((ref->T_VC().linear() - T_W_C1.linear()).norm(), 1e-12);
  EXPECT_LT(ref->centre().norm(), 1e-12);

  // Scale: median depth of the current frame's points is 1 VO unit.
  std::vector<double> depth_vo, depth_true;
  const Eigen::Isometry3d T_VC2 = run.last->T_VC();
  for (const Feature& f : run.last->features) {
    ASSERT_TRUE(f.point);
    depth_vo.push_back((run.last->T_CV * f.point->p_V).z());
    depth_true.push_back((T_W_C2.inverse() * test::Scene::groundPoint(T_W_C2, f.f)).z());
  }
  ASSERT_GT(depth_vo.size(), 100u);
  std::nth_element(depth_vo.begin(), depth_vo.begin() + depth_vo.size() / 2, depth_vo.end());
  EXPECT_NEAR(depth_vo[depth_vo.size() / 2], 1.0, 1e-9);
  std::nth_element(depth_true.begin(), depth_true.begin() + depth_true.size() / 2, depth_true.end());
  const double metres_per_unit = depth_true[depth_true.size() / 2];

  // Motion: rotation and translation against the truth.
  const Eigen::Matrix3d R_12_true = T_W_C1.linear().transpose() * T_W_C2.linear();
  const Eigen::Matrix3d R_12 = ref->T_CV.linear() * T_VC2.linear();
  EXPECT_LT(monoquad::common::logSO3(R_12_true.transpose() * R_12).norm() * 180 / M_PI, 0.2);
  const Eigen::Vector3d dp_true = (T_W_C2.translation() - T_W_C1.translation()) / metres_per_unit;
  const Eigen::Vector3d dp = T_VC2.translation();  // V has world axes at the origin of C1
  EXPECT_LT((dp - dp_true).norm(), max_translation_error * dp_true.norm())
      << dp.transpose() << " vs " << dp_true.transpose();

  // Plane: the points lie on the floor (z = 0 in the world).
  double worst = 0, sum2 = 0;
  for (const Feature& f : run.last->features) {
    const Eigen::Vector3d p_W = T_W_C1.translation() + metres_per_unit * f.point->p_V;
    worst = std::max(worst, std::abs(p_W.z()));
    sum2 += p_W.z() * p_W.z();
  }
  const double height = T_W_C1.translation().z();
  const double plane_rms = std::sqrt(sum2 / run.last->features.size());
  std::printf("after %d frames: translation error %.2f %% of %.3f, floor RMS %.3f %% (largest %.3f %%) of the height\n",
              run.frames, 100 * (dp - dp_true).norm() / dp_true.norm(), dp_true.norm(), 100 * plane_rms / height,
              100 * worst / height);
  EXPECT_LT(plane_rms, max_plane_rms * height);
  EXPECT_LT(worst, max_plane_error * height);
  // Both frames observe every point.
  for (const Feature& f : run.last->features) EXPECT_EQ(f.point->observations.size(), 2u);
}

}  // namespace

TEST(Initializer, RecoversTheFloorAndTheMotion) {
  Initializer init(InitSettings{}, DetectorSettings{});
  const InitRun run = runInit(init, 80);
  ASSERT_EQ(run.status, Initializer::Status::kSuccess);
  EXPECT_GT(run.frames, 2);
  // Motion within 3 %; the floor within 0.5 % RMS, 2 % each, of the height.
  expectFloorAndMotion(init, run, 0.03, 0.005, 0.02);
}

TEST(Initializer, RecoversTheFloorAndTheMotionFromLittleParallax) {
  // A third of the default disparity: the homography alone is noisy there; the IMU's rotation
  // and gravity's normal keep the motion and the floor as good.
  InitSettings settings;
  settings.min_disparity = 4.0;
  Initializer init(settings, DetectorSettings{});
  const InitRun run = runInit(init, 80);
  ASSERT_EQ(run.status, Initializer::Status::kSuccess);
  // The homography's own solution: 1.2 % and 0.38 % RMS (1.1 % largest); with the IMU's
  // rotation and gravity 0.25 % and 0.005 %.
  expectFloorAndMotion(init, run, 0.005, 0.0005, 0.001);
}

TEST(Initializer, WaitsForParallax) {
  Initializer init(InitSettings{}, DetectorSettings{});
  const InitRun run = runInit(init, 12, Eigen::Matrix3d::Identity(), 0.0);
  EXPECT_EQ(run.status, Initializer::Status::kTracking);
  EXPECT_LT(init.lastDisparity(), 3.0);  // rotation-only motion: the IMU prior removes it
}

TEST(Initializer, RefusesAFloorNotLevelWithGravity) {
  // Gravity off by 25 deg (the floor would be a slope): no solution, restarted.
  Initializer init(InitSettings{}, DetectorSettings{});
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(25 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const InitRun run = runInit(init, 80, tilt);
  EXPECT_EQ(run.status, Initializer::Status::kFailed);
  EXPECT_EQ(init.reference(), run.last);
}
