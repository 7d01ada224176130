// The realistic camera profile (issue 13): boxes on the floor rendered by the ray-caster (tops
// show their texture at the right pixels, sides shaded, the floor elsewhere unchanged), the
// published camera's calibration error and time offset, config/camera_realistic.yaml.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "monoquad/common/params.h"
#include "monoquad/sim/camera_renderer.h"
#include "render_test_util.h"

using namespace monoquad::sim;
using monoquad::sim::testing::cleanSettings;
using monoquad::sim::testing::pinhole;
using monoquad::common::ParamError;
using monoquad::common::ParamReader;
using monoquad::common::YamlParamSource;

namespace {

const std::string kConfig = std::string(MONOQUAD_SOURCE_DIR) + "/config/";

// Looking straight down from p, optical x along world x (y_C = -y_E, z_C = -z_E).
Eigen::Isometry3d downward(const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  T.translation() = p;
  return T;
}

const std::string kRichFloor =
    "texture: {generate: {kind: rich, seed: 3, feature_size: 0.02}, metres_per_pixel: 0.005, size: [6, 6]}\n";

cv::Mat radiance(const CameraModel& cam, std::shared_ptr<const World> world, const Eigen::Isometry3d& T_E_C) {
  CameraRenderer r(cam, std::move(world), cleanSettings(), 1);
  cv::Mat acc(cam.height, cam.width, CV_32F, cv::Scalar(0));
  r.accumulateRadiance(T_E_C, acc);
  return acc;
}

// Whether the ray p + s d (s > 0) enters the box [lo, hi] (slab test, independent of the renderer's).
bool entersBox(const Eigen::Vector3d& p, const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t0 = 0, t1 = 1e9;
  for (int k = 0; k < 3; ++k) {
    double a = (lo(k) - p(k)) / d(k), b = (hi(k) - p(k)) / d(k);
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 <= t1;
}

}  // namespace

// A box top at height h seen from height H is the floor texture (shifted by texture_offset) seen
// from H - h: the same texel at every pixel, the same footprint, so the same radiance.
TEST(FloorBoxes, BoxTopShowsItsTextureAtTheRightPixels) {
  const auto boxed = World::parse(kRichFloor +
                                      "boxes:\n  - {centre: [0.3, 0.2], size: [0.6, 0.5], height: 0.25, "
                                      "texture_offset: [1.0, -0.7]}\n",
                                  ".");
  const auto plain = World::parse(kRichFloor, ".");
  ASSERT_EQ(boxed->boxes().size(), 1u);
  EXPECT_TRUE(plain->boxes().empty());
  const CameraModel cam = pinhole(200, 160, 150.0);
  const Eigen::Vector3d p(0.25, 0.1, 1.2);
  const cv::Mat with_box = radiance(cam, boxed, downward(p));
  const cv::Mat top_view = radiance(cam, plain, downward(p + Eigen::Vector3d(1.0, -0.7, -0.25)));
  const cv::Mat floor_view = radiance(cam, plain, downward(p));
  const FloorBox& b = boxed->boxes()[0];
  const Eigen::Vector3d lo(b.min().x(), b.min().y(), 0), hi(b.max().x(), b.max().y(), b.height);
  const Eigen::Matrix3d R = downward(p).linear();
  int top_pixels = 0, floor_pixels = 0, occluded_differ = 0, occluded = 0;
  float top_err = 0, floor_err = 0;
  double top_err_sum = 0;
  constexpr double kEdge = 0.01;  // [m] pixels this close to a box edge are left out
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d = R * cam.unproject(Eigen::Vector2d(u, v));
      const Eigen::Vector3d top = p + d * (b.height - p.z()) / d.z();
      const bool on_top = top.x() > lo.x() + kEdge && top.x() < hi.x() - kEdge && top.y() > lo.y() + kEdge &&
                          top.y() < hi.y() - kEdge;
      const Eigen::Vector3d margin(kEdge, kEdge, kEdge);
      if (on_top) {
        const float e = std::abs(with_box.at<float>(v, u) - top_view.at<float>(v, u));
        top_err = std::max(top_err, e);
        top_err_sum += e;
        ++top_pixels;
        ++occluded;
        occluded_differ += std::abs(with_box.at<float>(v, u) - floor_view.at<float>(v, u)) > 1.0f;
      } else if (!entersBox(p, d, lo - margin, hi + margin)) {
        floor_err = std::max(floor_err, std::abs(with_box.at<float>(v, u) - floor_view.at<float>(v, u)));
        ++floor_pixels;
      }
    }
  }
  EXPECT_GT(top_pixels, 2000);
  EXPECT_GT(floor_pixels, 10000);
  // [DN] the floor's pyramid level comes from a fast log2 (< 0.01 level off), the box's exactly
  EXPECT_LT(top_err_sum / top_pixels, 0.05);
  EXPECT_LT(top_err, 1.0);
  EXPECT_EQ(floor_err, 0.0);    // the floor is rendered as without boxes
  EXPECT_GT(occluded_differ, occluded * 9 / 10);  // and the box hides it
}

TEST(FloorBoxes, GreyTopAndShadedSide) {
  const std::string floor =
      "texture: {generate: {kind: checker}, metres_per_pixel: 0.01, size: [8, 8]}\n"
      "regions: [{rectangle: {min: [-4, -4], max: [4, 4]}, paint: uniform, grey: 50}]\n"
      "boxes: [{centre: [0, 0], size: [0.4, 0.4], height: 0.3, grey: 200}]\n";
  const auto world = World::parse(floor, ".");
  const CameraModel cam = pinhole(161, 121, 120.0);
  // Nadir above the box: the centre pixel sees the top, a corner the floor.
  const cv::Mat above = radiance(cam, world, downward({0, 0, 1.0}));
  EXPECT_NEAR(above.at<float>(60, 80), 200.f, 1e-3);
  EXPECT_NEAR(above.at<float>(2, 2), 50.f, 1e-3);
  // From x < x_min, the face x = -0.2 faces the camera: 0.7 of the grey.
  const Eigen::Vector3d p(-0.35, 0.0, 0.5);
  const Eigen::Isometry3d T = downward(p);
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.project(T.inverse() * Eigen::Vector3d(-0.2, 0.0, 0.15), px));
  const cv::Mat side = radiance(cam, world, T);
  EXPECT_NEAR(side.at<float>(static_cast<int>(std::round(px.y())), static_cast<int>(std::round(px.x()))), 140.f, 1e-3);
}

TEST(FloorBoxes, BadBoxesNameTheField) {
  auto error = [](const std::string& boxes) {
    try {
      World::parse(kRichFloor + boxes, ".", "w.yaml");
    } catch (const WorldError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("boxes: [{centre: [0, 0], size: [1, 1]}]").find("'boxes[0]/height': missing"), std::string::npos);
  EXPECT_NE(error("boxes: [{centre: [0, 0], size: [1, -1], height: 0.1}]").find("'boxes[0]/size'"), std::string::npos);
  EXPECT_NE(error("boxes: [{centre: [0, 0], size: [1, 1], height: 0.1, grey: 300}]").find("'boxes[0]/grey'"),
            std::string::npos);
  EXPECT_NE(error("boxes: {centre: [0, 0]}").find("'boxes': must be a list"), std::string::npos);
}

TEST(FloorBoxes, ShippedDefaultWorldsHaveNone) {
  for (const char* w : {"default", "gravel", "low_contrast"}) {
    EXPECT_TRUE(World::load(kConfig + "worlds/" + w + ".yaml")->boxes().empty()) << w;
  }
  const auto boxes = World::load(kConfig + "worlds/default_boxes.yaml");
  ASSERT_FALSE(boxes->boxes().empty());
  for (const FloorBox& b : boxes->boxes()) {
    EXPECT_GE(b.height, 0.1);
    EXPECT_LE(b.height, 0.3);
  }
}

// camera.yaml publishes the lens exactly, stamped at the middle of the exposure.
TEST(PublishedCamera, DefaultIsIdeal) {
  const auto src = YamlParamSource::fromFile(kConfig + "camera.yaml");
  ParamReader reader(src);
  const CameraModel truth = CameraModel::fromParams(reader);
  const PublishedCamera pub = PublishedCamera::fromParams(reader, truth);
  EXPECT_EQ(pub.info.fx, truth.fx);
  EXPECT_EQ(pub.info.fy, truth.fy);
  EXPECT_EQ(pub.info.D, truth.D);
  EXPECT_EQ(pub.time_offset, 0.0);
  EXPECT_EQ(pub.stamp(12.345), 12.345);
}

// camera_realistic.yaml: the same lens, camera_info off by 1 % in focal length and the D offsets,
// stamps 5 ms late; 8 ms exposure over 4 sub-frames, auto exposure.
TEST(PublishedCamera, RealisticProfileIsOffByTheConfiguredError) {
  const auto ideal_src = YamlParamSource::fromFile(kConfig + "camera.yaml");
  ParamReader ideal_reader(ideal_src);
  const CameraModel ideal = CameraModel::fromParams(ideal_reader);
  const auto src = YamlParamSource::fromFile(kConfig + "camera_realistic.yaml");
  ParamReader reader(src);
  const CameraModel truth = CameraModel::fromParams(reader);
  EXPECT_EQ(truth.fx, ideal.fx);
  EXPECT_EQ(truth.D, ideal.D);
  const PublishedCamera pub = PublishedCamera::fromParams(reader, truth);
  EXPECT_DOUBLE_EQ(pub.info.fx, 1.01 * truth.fx);
  EXPECT_DOUBLE_EQ(pub.info.fy, 1.01 * truth.fy);
  EXPECT_EQ(pub.info.cx, truth.cx);
  const std::vector<double> offset = {0.003, -0.001, 0.0, 0.0};
  ASSERT_EQ(pub.info.D.size(), truth.D.size());
  for (std::size_t i = 0; i < offset.size(); ++i) EXPECT_DOUBLE_EQ(pub.info.D[i], truth.D[i] + offset[i]);
  // The frame exposed around t is stamped t + 5 ms; the renderer still exposes around t.
  EXPECT_DOUBLE_EQ(pub.stamp(10.0), 10.005);
  const RenderSettings s = RenderSettings::fromParams(reader);
  EXPECT_EQ(s.exposure_time, 0.008);
  EXPECT_GE(s.subframes, 4);
  EXPECT_TRUE(s.auto_exposure);
  // The calibration error seen in pixels: a corner bearing lands some pixels away.
  const Eigen::Vector3d corner_ray = truth.unproject(Eigen::Vector2d(5, 5));
  Eigen::Vector2d px;
  ASSERT_TRUE(pub.info.project(corner_ray, px));
  const double err = (px - Eigen::Vector2d(5, 5)).norm();
  EXPECT_GT(err, 3.0);
  EXPECT_LT(err, 8.0);
}

TEST(PublishedCamera, BadErrorsNameTheParameter) {
  const CameraModel truth = pinhole(64, 48, 50.0);
  auto error = [&](const std::string& yaml) {
    const auto src = YamlParamSource::fromString(yaml);
    ParamReader reader(src, "camera");
    try {
      PublishedCamera::fromParams(reader, truth);
    } catch (const ParamError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("camera: {calibration_error: {D_offset: [0.1, 0.2]}}").find("calibration_error/D_offset"),
            std::string::npos);
  EXPECT_NE(error("camera: {calibration_error: {focal_scale: 1.5}}").find("calibration_error/focal_scale"),
            std::string::npos);
  EXPECT_NE(error("camera: {time_offset: 0.2}").find("time_offset"), std::string::npos);
  EXPECT_EQ(error("camera: {time_offset: -0.005}"), "no error");
}
