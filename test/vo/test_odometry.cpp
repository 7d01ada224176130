// The whole VO on rendered frames of a hand-held figure-8 (inline mapping, deterministic):
// initialises within a second of motion, `vision` starts aligned with the IMU orientation
// (thesis 5.2.2) with 1 VO unit = the scene depth, tracks every frame after that, and its
// trajectory matches the truth after a similarity fit; reset starts a new map; what it holds
// stays bounded by map/max_keyframes.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "monoquad/common/airframe.h"
#include "monoquad/sim/trajectory.h"
#include "monoquad/vo/odometry.h"
#include "vo_test_util.h"

using namespace monoquad;
using namespace monoquad::vo;

namespace {

// A hand-held figure-8 at 1.2 m over the rendered floor, frames at 40 Hz, inline mapping.
struct FigureEight {
  FigureEight() {
    const std::string root = MONOQUAD_SOURCE_DIR;
    airframe = common::loadAirframe(root + "/config/airframe.urdf", root + "/config/propulsion.yaml");
    spec.type = "figure8";
    spec.origin = Eigen::Vector3d(0.0, 0.0, 1.2);
    spec.size = 0.5;
    spec.height = 0.15;
    spec.period = 8.0;
    spec.rest = 0.5;
    spec.ramp = 1.0;
    trajectory = sim::makeTrajectory(spec);
    settings.T_SC = airframe.T_S_camera;
    settings.mapping_thread = false;
  }
  static double stamp(int frame) { return frame / 40.0; }
  // Frame `i` through the VO; the true state in `s`.
  FrameResult process(Odometry& vo, int i, sim::KinematicState& s) {
    const double t = stamp(i);
    s = trajectory->at(t);
    Eigen::Isometry3d T_ES = Eigen::Isometry3d::Identity();
    T_ES.linear() = s.q_ES.toRotationMatrix();
    T_ES.translation() = s.p_ES;
    return vo.process(scene.render(T_ES * airframe.T_S_camera, t), t, s.q_ES);
  }

  common::Airframe airframe;
  sim::TrajectorySpec spec;
  std::unique_ptr<sim::Trajectory> trajectory;
  test::Scene scene;
  OdometrySettings settings;
};

}  // namespace

TEST(Odometry, TracksAHandHeldFigureEight) {
  FigureEight run;
  const sim::TrajectorySpec& spec = run.spec;
  Odometry vo(test::defaultCamera(), run.settings);

  double first_pose = -1;
  int after_init = 0, tracked = 0;
  std::vector<Eigen::Vector3d> est, truth;
  for (int i = 0; i < 200; ++i) {
    const double t = FigureEight::stamp(i);
    sim::KinematicState s;
    const FrameResult r = run.process(vo, i, s);
    if (first_pose >= 0) {
      ++after_init;
      tracked += r.T_VS.has_value();
    }
    if (!r.T_VS) {
      EXPECT_NE(r.stage, Stage::kTracking);
      continue;
    }
    EXPECT_EQ(r.stage, Stage::kTracking);
    if (first_pose < 0) {
      first_pose = t;
      // The map's unit is the scene depth at initialisation, and V is the IMU's E.
      EXPECT_NEAR(r.scene_depth, 1.0, 0.02);
      const Eigen::AngleAxisd d(s.q_ES.toRotationMatrix().transpose() * r.T_VS->linear());
      EXPECT_LT(d.angle() * 180 / M_PI, 0.5);
      EXPECT_GT(r.covariance.diagonal().minCoeff(), 0.0);
    }
    est.push_back(r.T_VS->translation());
    truth.push_back(s.p_ES);
  }
  ASSERT_GE(first_pose, 0.0) << "never initialised";
  EXPECT_LT(first_pose - spec.rest, 1.0);
  EXPECT_EQ(tracked, after_init);

  Eigen::Matrix3Xd src(3, est.size()), dst(3, est.size());
  double path = 0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    src.col(k) = est[k];
    dst.col(k) = truth[k];
    if (k) path += (truth[k] - truth[k - 1]).norm();
  }
  const Eigen::Matrix4d S = Eigen::umeyama(src, dst, true);
  double sse = 0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    sse += (S.block<3, 3>(0, 0) * src.col(k) + S.block<3, 1>(0, 3) - dst.col(k)).squaredNorm();
  }
  const double ate = std::sqrt(sse / est.size());
  std::printf("odometry: first pose %.2f s after the motion started, %d of %d frames tracked, ATE %.2f mm over %.2f m (%.3f %%)\n",
              first_pose - spec.rest, tracked, after_init, 1e3 * ate, path, 100 * ate / path);
  EXPECT_LT(ate, 0.002 * path);

  vo.reset();
  EXPECT_EQ(vo.stage(), Stage::kInitializing);
  sim::KinematicState s;
  const FrameResult r = run.process(vo, 200, s);
  EXPECT_EQ(r.stage, Stage::kInitializing);
  EXPECT_EQ(r.reset_count, 1u);
  EXPECT_FALSE(r.T_VS);
}

TEST(Odometry, ShippedParametersLoadAndBadOnesNameThemselves) {
  const auto src = common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/vo.yaml");
  common::ParamReader reader(src);
  const OdometrySettings s = OdometrySettings::fromParams(reader);
  const OdometrySettings defaults;
  EXPECT_EQ(s.max_features, defaults.max_features);
  EXPECT_NEAR(s.align.rotation_prior_sigma, defaults.align.rotation_prior_sigma, 1e-12);
  EXPECT_EQ(s.init.min_disparity, defaults.init.min_disparity);
  EXPECT_EQ(s.max_keyframes, defaults.max_keyframes);
  for (const auto& [yaml, name] : {std::make_pair("tracking: {min_features: 500, max_features: 100}", "min_features"),
                                   std::make_pair("map: {max_keyframes: 1}", "map/max_keyframes")}) {
    const auto bad = common::YamlParamSource::fromString(yaml);
    common::ParamReader bad_reader(bad);
    try {
      OdometrySettings::fromParams(bad_reader);
      ADD_FAILURE() << "accepted " << yaml;
    } catch (const common::ParamError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

// The map is bounded by max_keyframes whatever the run length: a keyframe the map drops is
// freed (its seeds do not keep it, its pyramid with it), and the seeds, points, observations
// and keyframe features stay within what the kept keyframes can hold.
TEST(Odometry, HoldsNoMoreThanItsKeyframes) {
  FigureEight run;
  run.settings.max_keyframes = 4;  // many keyframes dropped within the 5 s
  Odometry vo(test::defaultCamera(), run.settings);
  const Camera camera = test::defaultCamera();
  const std::size_t cells = FeatureDetector(run.settings.detector, camera.width(), camera.height()).cellCount();
  std::vector<std::weak_ptr<Frame>> keyframes;  // every keyframe the map ever had
  std::size_t max_seeds = 0;
  for (int i = 0; i < 200; ++i) {
    sim::KinematicState s;
    const FrameResult r = run.process(vo, i, s);
    ASSERT_NE(r.stage, Stage::kLost);
    for (const auto& kf : vo.map().keyframes()) {
      const bool known = std::any_of(keyframes.begin(), keyframes.end(),
                                     [&](const std::weak_ptr<Frame>& w) { return w.lock() == kf; });
      if (!known) keyframes.push_back(kf);
    }
    const MapSizes m = vo.sizes();
    ASSERT_LE(m.keyframes, run.settings.max_keyframes);
    ASSERT_LE(m.seed_keyframes, m.keyframes) << "seeds of dropped keyframes at frame " << i;
    ASSERT_LE(m.seeds, m.keyframes * cells);
    ASSERT_LE(m.keyframe_features, m.keyframes * (cells + run.settings.max_features));
    ASSERT_LE(m.points, m.keyframe_features);
    ASSERT_LE(m.observations, m.points * m.keyframes);
    max_seeds = std::max(max_seeds, m.seeds);
  }
  const auto alive = std::count_if(keyframes.begin(), keyframes.end(), [](const auto& w) { return !w.expired(); });
  std::printf("odometry: %zu keyframes made, %td alive (max_keyframes %zu), at most %zu seeds\n", keyframes.size(),
              alive, run.settings.max_keyframes, max_seeds);
  EXPECT_GT(keyframes.size(), 2 * run.settings.max_keyframes);
  EXPECT_LE(static_cast<std::size_t>(alive), run.settings.max_keyframes);
  EXPECT_GT(max_seeds, 0u);
}
