// Camera models: projection / unprojection round trips over the whole image, the projection
// Jacobian against central differences, the field limits, and CameraInfo validation.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "monoquad/common/random.h"
#include "monoquad/vo/camera.h"
#include "vo_test_util.h"

using namespace monoquad::vo;

namespace {

CameraInfo plumbBobInfo() {
  CameraInfo info;
  info.width = 640;
  info.height = 480;
  info.K = {420.0, 0, 318.2, 0, 421.5, 242.7, 0, 0, 1};
  info.distortion_model = "plumb_bob";
  info.D = {-0.28, 0.09, 0.0012, -0.0008, -0.012};
  return info;
}

void checkRoundTrip(const Camera& cam) {
  double worst_px = 0;
  for (int v = 0; v < cam.height(); v += 7) {
    for (int u = 0; u < cam.width(); u += 7) {
      const Eigen::Vector2d px(u, v);
      const Eigen::Vector3d f = cam.unproject(px);
      ASSERT_NEAR(f.norm(), 1.0, 1e-12);
      const auto back = cam.project(f * 2.7);
      ASSERT_TRUE(back) << u << " " << v;
      worst_px = std::max(worst_px, (*back - px).norm());
    }
  }
  EXPECT_LT(worst_px, 1e-8);
}

void checkJacobian(const Camera& cam) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  double worst = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d px = monoquad::common::randomVector<2>(U, rng).cwiseProduct(
        Eigen::Vector2d(cam.width() - 1, cam.height() - 1));
    const Eigen::Vector3d p = cam.unproject(px) * (0.3 + 4 * U(rng));
    const Eigen::Matrix<double, 2, 3> J = cam.projectJacobian(p);
    Eigen::Matrix<double, 2, 3> Jn;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp[k] = h;
      Jn.col(k) = (*cam.project(p + dp) - *cam.project(p - dp)) / (2 * h);
    }
    worst = std::max(worst, (J - Jn).norm() / Jn.norm());
  }
  EXPECT_LT(worst, 1e-6);
}

}  // namespace

TEST(Camera, EquidistantRoundTripOverTheWholeImage) { checkRoundTrip(test::defaultCamera()); }
TEST(Camera, PlumbBobRoundTripOverTheWholeImage) { checkRoundTrip(Camera::fromInfo(plumbBobInfo())); }
TEST(Camera, EquidistantJacobianMatchesNumericalDifferences) { checkJacobian(test::defaultCamera()); }
TEST(Camera, PlumbBobJacobianMatchesNumericalDifferences) { checkJacobian(Camera::fromInfo(plumbBobInfo())); }

TEST(Camera, JacobianOnTheOpticalAxis) {
  const Camera cam = test::defaultCamera();
  const Eigen::Vector3d p(0, 0, 2.0);
  const Eigen::Matrix<double, 2, 3> J = cam.projectJacobian(p);
  EXPECT_NEAR(J(0, 0), cam.fx() / 2.0, 1e-9);
  EXPECT_NEAR(J(1, 1), cam.fy() / 2.0, 1e-9);
  EXPECT_NEAR(J(0, 2), 0.0, 1e-12);
}

TEST(Camera, FisheyeSeesWideAndRefusesBehind) {
  const Camera cam = test::defaultCamera();
  // The default lens: ~100 deg across the centre row.
  const double half_fov = std::acos(cam.unproject({-0.5, cam.cy()}).z());
  EXPECT_GT(2 * half_fov * 180 / M_PI, 95.0);
  EXPECT_FALSE(cam.project({0, 0, -1}));
  EXPECT_FALSE(cam.project({1, 0, 0}));
  // Points beyond the image but within the lens model project outside the image.
  const auto far = cam.project({std::tan(80 * M_PI / 180), 0, 1});
  ASSERT_TRUE(far);
  EXPECT_FALSE(cam.inImage(*far));
}

TEST(Camera, MatchesTheSimulatorModel) {
  // The VO and the renderer agree on every pixel of the default camera.
  const auto sim_cam = test::defaultSimCamera();
  const Camera cam = Camera::fromInfo(test::toInfo(sim_cam));
  double worst = 0;
  for (int v = 0; v < cam.height(); v += 13) {
    for (int u = 0; u < cam.width(); u += 13) {
      worst = std::max(worst, (cam.unproject({u, v}) - sim_cam.unproject({u, v})).norm());
    }
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(Camera, RejectsBadCameraInfoNamingTheField) {
  auto expectField = [](CameraInfo info, const std::string& field) {
    try {
      Camera::fromInfo(info);
      ADD_FAILURE() << "accepted, expected an error on " << field;
    } catch (const CameraError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + field + "'"), std::string::npos) << e.what();
    }
  };
  CameraInfo info = plumbBobInfo();
  info.K[0] = std::nan("");
  expectField(info, "K");
  info = plumbBobInfo();
  info.K[4] = -1;
  expectField(info, "K");
  info = plumbBobInfo();
  info.D.pop_back();
  expectField(info, "D");
  info = plumbBobInfo();
  info.distortion_model = "rational_polynomial";
  expectField(info, "distortion_model");
  info = plumbBobInfo();
  info.width = 0;
  expectField(info, "width/height");
  info = plumbBobInfo();
  info.D[0] = -2.0;  // folds back inside the image
  expectField(info, "D");
}
