// Camera model: the default config, projection/unprojection round trips for both lens models,
// the one-to-one guard and parameter errors.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "monoquad/common/constants.h"
#include "monoquad/common/params.h"
#include "monoquad/sim/camera_model.h"

using monoquad::common::ParamError;
using monoquad::common::ParamReader;
using monoquad::common::YamlParamSource;
using monoquad::sim::CameraModel;

namespace {

CameraModel defaultCamera() {
  const YamlParamSource src = YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/camera.yaml");
  ParamReader reader(src);
  return CameraModel::fromParams(reader);
}

CameraModel fromYaml(const std::string& text) {
  const YamlParamSource src = YamlParamSource::fromString(text);
  ParamReader reader(src, "camera");
  return CameraModel::fromParams(reader);
}

CameraModel plumbBob() {
  return fromYaml(
      "camera: {width: 752, height: 480, distortion_model: plumb_bob,"
      " K: [330, 0, 377.1, 0, 331, 238.4, 0, 0, 1], D: [-0.25, 0.06, 0.0006, -0.0004, 0.0]}");
}

// A barrel polynomial that folds back at 64 deg, beyond this small image's corners.
CameraModel foldingLens() {
  return fromYaml(
      "camera: {width: 320, height: 240, distortion_model: plumb_bob,"
      " K: [270, 0, 160, 0, 270, 120, 0, 0, 1], D: [-0.28, 0.075, 0, 0, -0.008]}");
}

// Round trip over the whole image: unproject every 7th pixel and project back.
void expectRoundTrip(const CameraModel& c, double tol_px) {
  double worst = 0;
  for (int v = 0; v < c.height; v += 7) {
    for (int u = 0; u < c.width; u += 7) {
      const Eigen::Vector2d px(u, v);
      const Eigen::Vector3d b = c.unproject(px);
      ASSERT_NEAR(b.norm(), 1.0, 1e-12);
      Eigen::Vector2d back;
      ASSERT_TRUE(c.project(2.7 * b, back)) << "pixel " << u << ", " << v;
      worst = std::max(worst, (back - px).norm());
    }
  }
  EXPECT_LT(worst, tol_px);
}

}  // namespace

TEST(CameraModel, DefaultConfigIsWideAngleFisheye) {
  const CameraModel c = defaultCamera();
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.distortion_model, "equidistant");
  const double hfov_deg = c.horizontalFov() * monoquad::common::kRadToDeg;
  EXPECT_GT(hfov_deg, 90.0);
  EXPECT_LT(hfov_deg, 110.0);
}

TEST(CameraModel, EquidistantRoundTrip) { expectRoundTrip(defaultCamera(), 1e-9); }

TEST(CameraModel, PlumbBobRoundTrip) {
  const CameraModel c = plumbBob();
  EXPECT_GT(c.horizontalFov() * monoquad::common::kRadToDeg, 90.0);
  expectRoundTrip(c, 1e-8);
}

TEST(CameraModel, ProjectMatchesDistortionFormulas) {
  // Hand-evaluated ROS/OpenCV formulas for one point, both models.
  const Eigen::Vector3d p(0.3, -0.2, 1.1);
  const double x = p.x() / p.z(), y = p.y() / p.z(), r2 = x * x + y * y;
  {
    const CameraModel c = plumbBob();
    const auto& D = c.D;
    const double radial = 1 + D[0] * r2 + D[1] * r2 * r2 + D[4] * r2 * r2 * r2;
    const double xd = x * radial + 2 * D[2] * x * y + D[3] * (r2 + 2 * x * x);
    const double yd = y * radial + D[2] * (r2 + 2 * y * y) + 2 * D[3] * x * y;
    Eigen::Vector2d px;
    ASSERT_TRUE(c.project(p, px));
    EXPECT_NEAR(px.x(), c.fx * xd + c.cx, 1e-9);
    EXPECT_NEAR(px.y(), c.fy * yd + c.cy, 1e-9);
  }
  {
    const CameraModel c = defaultCamera();
    const auto& k = c.D;
    const double th = std::atan(std::sqrt(r2));
    const double thd = th * (1 + k[0] * th * th + k[1] * std::pow(th, 4) + k[2] * std::pow(th, 6) + k[3] * std::pow(th, 8));
    Eigen::Vector2d px;
    ASSERT_TRUE(c.project(p, px));
    EXPECT_NEAR(px.x(), c.fx * thd / std::sqrt(r2) * x + c.cx, 1e-9);
    EXPECT_NEAR(px.y(), c.fy * thd / std::sqrt(r2) * y + c.cy, 1e-9);
  }
}

TEST(CameraModel, RandomPointsRoundTrip) {
  const CameraModel c = defaultCamera();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(0, 0.8), phi(-M_PI, M_PI), depth(0.2, 20);
  int inside = 0;
  for (int i = 0; i < 2000; ++i) {
    const double a = ang(rng), f = phi(rng);
    const Eigen::Vector3d dir(std::sin(a) * std::cos(f), std::sin(a) * std::sin(f), std::cos(a));
    Eigen::Vector2d px;
    if (!c.project(depth(rng) * dir, px)) continue;
    ++inside;
    EXPECT_LT((c.unproject(px) - dir).norm(), 1e-10);
  }
  EXPECT_GT(inside, 1000);
}

TEST(CameraModel, RejectsBehindOutsideAndBeyondTheFold) {
  const CameraModel c = plumbBob();
  Eigen::Vector2d px;
  EXPECT_FALSE(c.project({0, 0, -1}, px));
  EXPECT_FALSE(c.project({0, 0, 0}, px));
  EXPECT_FALSE(c.project({std::nan(""), 0, 1}, px));
  EXPECT_FALSE(c.project({5, 0, 1}, px));  // 79 deg off axis: outside the image
  EXPECT_TRUE(c.project({0, 0, 1}, px));
  EXPECT_NEAR(px.x(), c.cx, 1e-12);
  // Past the fold of a polynomial lens the distorted radius shrinks again: a point far
  // outside the view must not land inside the image.
  const CameraModel f = foldingLens();
  EXPECT_LT(f.max_angle, 65 * monoquad::common::kDegToRad);
  const double r = 2.55;  // 68.6 deg off axis
  const double rd = r * (1 + f.D[0] * r * r + f.D[1] * std::pow(r, 4) + f.D[4] * std::pow(r, 6));
  ASSERT_LT(std::abs(f.fx * rd), f.width / 2.0);  // the raw formula would put it in the image
  EXPECT_FALSE(f.project({r, 0, 1}, px));
  expectRoundTrip(f, 1e-8);
}

TEST(CameraModel, BadParametersNameTheField) {
  auto expectError = [](const std::string& yaml, const std::string& field) {
    try {
      fromYaml(yaml);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const ParamError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expectError("camera: {K: [300, 0, 320, 0, 300, 240, 0, 0]}", "camera/K");
  expectError("camera: {K: [300, 1, 320, 0, 300, 240, 0, 0, 1]}", "camera/K");
  expectError("camera: {K: [-300, 0, 320, 0, 300, 240, 0, 0, 1]}", "camera/K");
  expectError("camera: {distortion_model: rational_polynomial}", "camera/distortion_model");
  expectError("camera: {distortion_model: plumb_bob, D: [0, 0, 0, 0]}", "camera/D");
  expectError("camera: {D: [0.1, .nan, 0, 0]}", "camera/D");
  expectError("camera: {width: 0}", "camera/width");
  // A barrel distortion so strong the image corners are past the fold.
  expectError("camera: {distortion_model: plumb_bob, K: [150, 0, 320, 0, 150, 240, 0, 0, 1], D: [-0.4, 0, 0, 0, 0]}",
              "camera/D");
}
