// The whole VO on rendered frames of a hand-held figure-8 (inline mapping, deterministic):
// initialises within a second of motion, `vision` starts aligned with the IMU orientation
// (thesis 5.2.2) with 1 VO unit = the scene depth, tracks every frame after that, and its
// trajectory matches the truth after a similarity fit; reset starts a new map.
#include <cstdio>

#include <gtest/gtest.h>

#include "monoquad/common/airframe.h"
#include "monoquad/sim/trajectory.h"
#include "monoquad/vo/odometry.h"
#include "vo_test_util.h"

using namespace monoquad;
using namespace monoquad::vo;

TEST(Odometry, TracksAHandHeldFigureEight) {
  const std::string root = MONOQUAD_SOURCE_DIR;
  const auto airframe = common::loadAirframe(root + "/config/airframe.urdf", root + "/config/propulsion.yaml");
  sim::TrajectorySpec spec;
  spec.type = "figure8";
  spec.origin = Eigen::Vector3d(0.0, 0.0, 1.2);
  spec.size = 0.5;
  spec.height = 0.15;
  spec.period = 8.0;
  spec.rest = 0.5;
  spec.ramp = 1.0;
  const auto trajectory = sim::makeTrajectory(spec);
  test::Scene scene;
  OdometrySettings settings;
  settings.T_SC = airframe.T_S_camera;
  settings.mapping_thread = false;
  Odometry vo(test::defaultCamera(), settings);

  double first_pose = -1;
  int after_init = 0, tracked = 0;
  std::vector<Eigen::Vector3d> est, truth;
  for (int i = 0; i < 200; ++i) {
    const double t = i / 40.0;
    const sim::KinematicState s = trajectory->at(t);
    Eigen::Isometry3d T_ES = Eigen::Isometry3d::Identity();
    T_ES.linear() = s.q_ES.toRotationMatrix();
    T_ES.translation() = s.p_ES;
    const FrameResult r = vo.process(scene.render(T_ES * airframe.T_S_camera, t), t, s.q_ES);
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
  const sim::KinematicState s = trajectory->at(5.0);
  Eigen::Isometry3d T_ES = Eigen::Isometry3d::Identity();
  T_ES.linear() = s.q_ES.toRotationMatrix();
  T_ES.translation() = s.p_ES;
  const FrameResult r = vo.process(scene.render(T_ES * airframe.T_S_camera, 5.0), 5.0, s.q_ES);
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
  const auto bad = common::YamlParamSource::fromString("tracking: {min_features: 500, max_features: 100}");
  common::ParamReader bad_reader(bad);
  try {
    OdometrySettings::fromParams(bad_reader);
    ADD_FAILURE() << "accepted";
  } catch (const common::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("min_features"), std::string::npos) << e.what();
  }
}
