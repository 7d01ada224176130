// Camera renderer: geometry (markers render where the camera model projects them), agreement
// with an independent OpenCV warp, texture pyramid without popping, exposure, gain,
// lighting, vignetting, auto exposure, noise statistics, motion blur, determinism, bad poses.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "monoquad/common/constants.h"
#include "monoquad/common/params.h"
#include "monoquad/common/rotation.h"
#include "monoquad/sim/camera_renderer.h"
#include "render_test_util.h"
#include "monoquad/common/random.h"
#include "monoquad/sim/texture.h"

using namespace monoquad::sim;
using monoquad::sim::testing::cleanSettings;
using monoquad::sim::testing::pinhole;
using monoquad::common::kDegToRad;

namespace {

CameraModel defaultCamera() {
  const auto src = monoquad::common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/camera.yaml");
  monoquad::common::ParamReader reader(src);
  return CameraModel::fromParams(reader);
}

// Looking straight down from (x, y, h) with yaw psi: optical z = -z_E, x_C = x_E rotated.
Eigen::Isometry3d downward(double x, double y, double h, double yaw = 0,
                           const Eigen::Matrix3d& tilt = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d R_down = Eigen::Vector3d(1, -1, -1).asDiagonal();
  T.linear() = tilt * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_down;
  T.translation() = Eigen::Vector3d(x, y, h);
  return T;
}

std::shared_ptr<const World> uniformWorld(double grey, double size_m = 40.0) {
  const int n = 400;
  return World::fromTexture(cv::Mat(n, n, CV_8U, cv::Scalar(grey)), size_m / n, {-size_m / 2, size_m / 2});
}

std::shared_ptr<const World> richWorld(double size_m = 16.0, double mpp = 0.005) {
  TextureSpec spec;
  spec.seed = 11;
  spec.metres_per_pixel = mpp;
  spec.width = spec.height = static_cast<int>(size_m / mpp);
  return World::fromTexture(generateTexture(spec), mpp, {-size_m / 2, size_m / 2});
}

double meanOf(const cv::Mat& img, const cv::Rect& roi) { return cv::mean(img(roi))[0]; }

}  // namespace

TEST(Render, MarkersRenderWhereTheCameraModelProjectsThem) {
  // Gaussian dots (sigma 3 texels, pitch 60 texels) on a uniform background equal to the sky
  // grey; per pose the texel size follows the height so each dot spans 1 to 2 px in the image.
  TextureSpec spec;
  spec.kind = "markers";
  spec.metres_per_pixel = 1.0;  // texel units; the world scale is set per pose
  spec.feature_size = 60;
  spec.marker_sigma = 3;
  spec.width = spec.height = 2520;
  const cv::Mat tex = generateTexture(spec);
  const std::vector<cv::Point2d> centres = markerCentres(spec);
  const CameraModel cam = defaultCamera();
  RenderSettings settings = cleanSettings();
  settings.sky_grey = 40;  // the marker background, so the texture's edge is invisible

  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(0, 1);
  double worst = 0, sum2 = 0;
  int checked = 0;
  for (int pose = 0; pose < 24; ++pose) {
    const double h = 0.5 + 4.5 * U(rng);
    const double tilt_deg = 30 * std::sqrt(U(rng));
    const double axis_dir = 2 * M_PI * U(rng);
    const Eigen::Matrix3d tilt =
        Eigen::AngleAxisd(tilt_deg * kDegToRad, Eigen::Vector3d(std::cos(axis_dir), std::sin(axis_dir), 0))
            .toRotationMatrix();
    // Image dot sigma about 1.0 to 2.0 px at the nadir.
    const double sigma_px = 1.0 + U(rng);
    const double mpp = sigma_px * h / cam.fx / spec.marker_sigma;
    const double half = 0.5 * spec.width * mpp;
    const auto world = World::fromTexture(tex, mpp, {-half, half});
    const Eigen::Vector3d u = monoquad::common::randomVector3(U, rng);  // x, y, yaw
    const Eigen::Isometry3d T_E_C = downward((u.x() - 0.5) * 0.3 * h, (u.y() - 0.5) * 0.3 * h, h, 2 * M_PI * u.z(), tilt);
    CameraRenderer renderer(cam, world, settings, 7);
    cv::Mat img;
    renderer.render({T_E_C}, 0.0, img);

    const Eigen::Isometry3d T_C_E = T_E_C.inverse();
    int checked_here = 0;
    for (const cv::Point2d& c : centres) {
      const Eigen::Vector3d p_E(-half + (c.x + 0.5) * mpp, half - (c.y + 0.5) * mpp, 0.0);
      Eigen::Vector2d px;
      if (!cam.project(T_C_E * p_E, px)) continue;
      // Image size of the dot from the projection of points one sigma away.
      Eigen::Vector2d px_x, px_y;
      const double s_w = spec.marker_sigma * mpp;
      if (!cam.project(T_C_E * (p_E + Eigen::Vector3d(s_w, 0, 0)), px_x) ||
          !cam.project(T_C_E * (p_E + Eigen::Vector3d(0, s_w, 0)), px_y)) {
        continue;
      }
      const double s_img = std::max((px_x - px).norm(), (px_y - px).norm());
      const double s_min = std::min((px_x - px).norm(), (px_y - px).norm());
      if (s_min < 0.7 || s_img > 4 || s_img > 2.5 * s_min) continue;  // too small or too oblique
      const int r = static_cast<int>(std::ceil(4 * s_img)) + 1;
      const int u0 = static_cast<int>(std::lround(px.x())), v0 = static_cast<int>(std::lround(px.y()));
      if (u0 - r < 0 || v0 - r < 0 || u0 + r >= cam.width || v0 + r >= cam.height) continue;
      double m = 0, mu = 0, mv = 0;
      for (int v = v0 - r; v <= v0 + r; ++v) {
        for (int u = u0 - r; u <= u0 + r; ++u) {
          if ((u - u0) * (u - u0) + (v - v0) * (v - v0) > r * r) continue;
          const double wgt = std::max(0.0, img.at<std::uint8_t>(v, u) - 40.0);
          m += wgt;
          mu += wgt * u;
          mv += wgt * v;
        }
      }
      ASSERT_GT(m, 0) << "no dot at " << px.transpose();
      const double err = (Eigen::Vector2d(mu / m, mv / m) - px).norm();
      worst = std::max(worst, err);
      sum2 += err * err;
      ++checked;
      ++checked_here;
    }
    EXPECT_GE(checked_here, 10) << "pose " << pose << " h " << h;
  }
  const double rms = std::sqrt(sum2 / checked);
  std::printf("marker centroid vs projection: %d markers, rms %.3f px, max %.3f px\n", checked, rms, worst);
  EXPECT_LT(worst, 0.3);
  EXPECT_LT(rms, 0.1);
}

TEST(Render, NadirViewMatchesOpenCvWarp) {
  // Pinhole, looking straight down at 1.2 m: each image pixel covers ~0.9 texel, so level 0 is
  // used and the image must equal an independent bilinear warp of the texture.
  const auto world = richWorld(8.0);
  const CameraModel cam = pinhole(320, 240, 260);
  RenderSettings s = cleanSettings();
  s.lod_bias = -1.0;  // level 0 out to the corners too: this test is about geometry
  CameraRenderer renderer(cam, world, s, 1);
  const double h = 1.2;
  const Eigen::Isometry3d T = downward(0.31, -0.17, h, 0.4);
  cv::Mat img;
  renderer.render({T}, 0.0, img);
  // Image pixel -> ground -> texel: a homography H_tex_img.
  Eigen::Matrix3d K;
  K << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1;
  const double mpp = world->metresPerPixel();
  const Eigen::Vector2d tl = world->topLeft();
  Eigen::Matrix3d A;  // ground (x, y, 1) -> texel (u, v, 1)
  A << 1 / mpp, 0, -tl.x() / mpp - 0.5, 0, -1 / mpp, tl.y() / mpp - 0.5, 0, 0, 1;
  // Ground point = p + s R K^-1 x with s from z = 0: columns of [R K^-1] with p folded in.
  const Eigen::Matrix3d M = T.linear() * K.inverse();
  const Eigen::Vector3d p = T.translation();
  Eigen::Matrix3d G;  // [x w, y w, w] = G [u, v, 1]^T, w = (M x)_z
  G.row(0) = p.x() * M.row(2) - p.z() * M.row(0);
  G.row(1) = p.y() * M.row(2) - p.z() * M.row(1);
  G.row(2) = M.row(2);
  const Eigen::Matrix3d H = A * G;
  cv::Mat Hcv(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Hcv.at<double>(i, j) = H(i, j);
  cv::Mat ref;
  cv::warpPerspective(world->texture(), ref, Hcv, img.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
  cv::Mat diff;
  cv::absdiff(img, ref, diff);
  const cv::Rect inner(4, 4, cam.width - 8, cam.height - 8);
  EXPECT_LT(cv::mean(diff(inner))[0], 0.6);
  double max_diff;
  cv::minMaxLoc(diff(inner), nullptr, &max_diff);
  EXPECT_LE(max_diff, 3.0);
}

TEST(Render, NoPoppingWithHeight) {
  // Climbing 1 m -> 4 m in 1 % steps: the fine detail (Laplacian energy) must change smoothly.
  // Without the level blend the same sweep shows jumps at every level switch.
  const auto world = richWorld(24.0);
  const CameraModel cam = pinhole(240, 180, 200);
  auto worstJump = [&](double blend) {
    RenderSettings s = cleanSettings();
    s.level_blend = blend;
    CameraRenderer renderer(cam, world, s, 1);
    double prev = -1, worst = 0;
    for (double h = 1.0; h < 4.0; h *= 1.01) {
      cv::Mat img, lap;
      renderer.render({downward(0.2, 0.1, h, 0.3)}, 0.0, img);
      cv::Laplacian(img, lap, CV_32F);
      const double energy = cv::mean(lap.mul(lap))[0];
      if (prev > 0) worst = std::max(worst, std::abs(std::log(energy / prev)));
      prev = energy;
    }
    return worst;
  };
  const double trilinear = worstJump(1.0), blend = worstJump(RenderSettings().level_blend), popping = worstJump(0.0);
  std::printf("largest 1%% height step change of detail energy: trilinear %.3f, default blend %.3f, nearest level %.3f\n",
              trilinear, blend, popping);
  EXPECT_LT(trilinear, 0.1);
  EXPECT_LT(blend, 0.2);
  EXPECT_GT(popping, 5 * blend);
}

TEST(Render, SkyAndOffTextureAreNeutralGrey) {
  const CameraModel cam = defaultCamera();
  CameraRenderer renderer(cam, uniformWorld(60), cleanSettings(), 1);
  cv::Mat img;
  // Looking at the horizon (optical axis along world x, image up = world z).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1);
  renderer.render({T}, 0.0, img);
  EXPECT_NEAR(meanOf(img, cv::Rect(0, 0, cam.width, 100)), 128.0, 0.5);       // sky
  EXPECT_NEAR(meanOf(img, cv::Rect(300, 400, 40, 40)), 60.0, 0.5);           // floor below
  renderer.render({downward(30, 0, 1)}, 0.0, img);                            // off the texture
  EXPECT_NEAR(meanOf(img, cv::Rect(0, 0, cam.width, cam.height)), 128.0, 0.5);
}

TEST(Render, ExposureGainLightingAndVignetting) {
  const CameraModel cam = defaultCamera();
  auto world = World::parse(
      "texture: {generate: {kind: checker, contrast: 0.0}, metres_per_pixel: 0.05, size: [40, 40]}\n"
      "lighting: [{start: 2.0, end: 3.0, gain: 0.5}]\n",
      "/tmp");  // uniform 128
  RenderSettings s = cleanSettings();
  s.gain = 0.75;
  s.gain_steps = {5.0, 1.5};
  CameraRenderer renderer(cam, world, s, 1);
  cv::Mat img;
  const cv::Rect centre(300, 220, 40, 40);
  renderer.render({downward(0, 0, 1)}, 0.0, img);
  EXPECT_NEAR(meanOf(img, centre), 96.0, 0.6);
  renderer.render({downward(0, 0, 1)}, 2.5, img);
  EXPECT_NEAR(meanOf(img, centre), 48.0, 0.6);
  renderer.render({downward(0, 0, 1)}, 6.0, img);
  EXPECT_NEAR(meanOf(img, centre), 192.0, 0.6);

  RenderSettings v = cleanSettings();
  v.vignetting_exponent = 2.0;
  v.gain = 1.5;
  CameraRenderer vig(cam, world, v, 1);
  vig.render({downward(0, 0, 1)}, 0.0, img);
  const Eigen::Vector3d corner = cam.unproject({4, 4});
  EXPECT_NEAR(img.at<std::uint8_t>(4, 4), 192.0 * corner.z() * corner.z(), 1.0);
  EXPECT_NEAR(img.at<std::uint8_t>(241, 321), 192.0, 1.0);
}

TEST(Render, AutoExposureSettlesSlowlyWithinBounds) {
  const CameraModel cam = pinhole(160, 120, 100);
  RenderSettings s = cleanSettings();
  s.auto_exposure = true;
  s.ae_target = 120;
  s.ae_time_constant = 0.5;
  CameraRenderer renderer(cam, uniformWorld(40), s, 1);
  cv::Mat img;
  const double dt = 1.0 / s.frame_rate;
  double t = 0;
  renderer.render({downward(0, 0, 1)}, t, img);
  const double first = meanOf(img, cv::Rect(0, 0, 160, 120));
  EXPECT_NEAR(first, 40.0, 0.6);
  // After 0.1 s (0.2 time constants) it has moved only part of the way (slow).
  for (int i = 0; i < 4; ++i) renderer.render({downward(0, 0, 1)}, t += dt, img);
  EXPECT_GT(renderer.exposureScale(), 1.1);
  EXPECT_LT(renderer.exposureScale(), 1.6);
  for (int i = 0; i < 200; ++i) renderer.render({downward(0, 0, 1)}, t += dt, img);
  EXPECT_NEAR(meanOf(img, cv::Rect(0, 0, 160, 120)), 120.0, 1.5);
  // A scene too dark for the allowed range ends at the bound.
  RenderSettings b = s;
  b.ae_max_scale = 2.0;
  CameraRenderer bounded(cam, uniformWorld(10), b, 1);
  for (int i = 0; i < 200; ++i) bounded.render({downward(0, 0, 1)}, i * dt, img);
  EXPECT_DOUBLE_EQ(bounded.exposureScale(), 2.0);
}

TEST(Render, NoiseHasTheConfiguredStatisticsAndChangesEveryFrame) {
  const CameraModel cam = pinhole(320, 240, 200);
  RenderSettings s = cleanSettings();
  s.read_noise = 2.0;
  s.shot_noise = 0.05;
  CameraRenderer renderer(cam, uniformWorld(100), s, 3);
  cv::Mat a, b, a2;
  renderer.render({downward(0, 0, 1)}, 0.0, a);
  renderer.render({downward(0, 0, 1)}, 0.025, b);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  const double expected = std::sqrt(2.0 * 2.0 + 0.05 * 100);  // 3.0 DN
  EXPECT_NEAR(mean[0], 100.0, 0.1);
  EXPECT_NEAR(stddev[0], expected, 0.1 * expected);
  // Consecutive frames carry different noise (uncorrelated within a few percent).
  cv::Mat fa, fb;
  a.convertTo(fa, CV_32F, 1, -mean[0]);
  b.convertTo(fb, CV_32F, 1, -mean[0]);
  const double corr = fa.dot(fb) / std::sqrt(fa.dot(fa) * fb.dot(fb));
  EXPECT_LT(std::abs(corr), 0.05);
  // Same seed, same frames; another seed, other noise.
  CameraRenderer again(cam, uniformWorld(100), s, 3), other(cam, uniformWorld(100), s, 4);
  again.render({downward(0, 0, 1)}, 0.0, a2);
  EXPECT_EQ(cv::norm(a, a2, cv::NORM_INF), 0.0);
  other.render({downward(0, 0, 1)}, 0.0, a2);
  EXPECT_GT(cv::norm(a, a2, cv::NORM_INF), 0.0);
}

TEST(Render, MotionBlurAveragesSubframes) {
  const auto world = richWorld(8.0);
  const CameraModel cam = pinhole(240, 180, 200);
  RenderSettings s = cleanSettings();
  s.subframes = 8;
  s.exposure_time = 0.01;
  CameraRenderer renderer(cam, world, s, 1);
  const std::vector<double> times = renderer.subframeTimes(1.0);
  ASSERT_EQ(times.size(), 8u);
  EXPECT_NEAR(times.front(), 1.0 - 0.005 + 0.000625, 1e-12);
  EXPECT_NEAR(times.back() - times.front(), 0.01 * 7 / 8, 1e-12);
  // Moving along world x at 4 m/s at 1 m height: 4 cm in the exposure, 8 px of smear.
  std::vector<Eigen::Isometry3d> moving, still;
  for (double t : times) {
    moving.push_back(downward(4.0 * (t - 1.0), 0, 1.0));
    still.push_back(downward(0, 0, 1.0));
  }
  cv::Mat sharp, blurred, one;
  renderer.render(still, 1.0, sharp);
  renderer.render(moving, 1.0, blurred);
  RenderSettings s1 = cleanSettings();
  CameraRenderer single(cam, world, s1, 1);
  single.render({downward(0, 0, 1.0)}, 1.0, one);
  EXPECT_LE(cv::norm(sharp, one, cv::NORM_INF), 1.0);  // still: blur changes nothing
  auto gradEnergy = [](const cv::Mat& img, int dx, int dy) {
    cv::Mat g;
    cv::Sobel(img, g, CV_32F, dx, dy);
    return cv::mean(g.mul(g))[0];
  };
  // Smear along image x (world x): x-gradients drop a lot, y-gradients much less.
  const double ratio_x = gradEnergy(blurred, 1, 0) / gradEnergy(sharp, 1, 0);
  const double ratio_y = gradEnergy(blurred, 0, 1) / gradEnergy(sharp, 0, 1);
  std::printf("gradient energy blurred/sharp: along the motion %.2f, across %.2f\n", ratio_x, ratio_y);
  EXPECT_LT(ratio_x, 0.5);
  EXPECT_LT(ratio_x, 0.6 * ratio_y);
}

TEST(Render, NonFinitePosesAreSkipped) {
  const CameraModel cam = pinhole(160, 120, 100);
  CameraRenderer renderer(cam, uniformWorld(60), cleanSettings(), 1);
  Eigen::Isometry3d bad = downward(0, 0, 1);
  bad.translation().x() = std::nan("");
  cv::Mat img;
  renderer.render({bad, downward(0, 0, 1)}, 0.0, img);
  EXPECT_NEAR(meanOf(img, cv::Rect(0, 0, 160, 120)), 60.0, 0.5);
  EXPECT_EQ(renderer.skippedPoses(), 1u);
  renderer.render({bad}, 0.0, img);
  EXPECT_NEAR(meanOf(img, cv::Rect(0, 0, 160, 120)), 128.0, 0.5);
  renderer.render({}, 0.0, img);
  EXPECT_NEAR(meanOf(img, cv::Rect(0, 0, 160, 120)), 128.0, 0.5);
  renderer.render({downward(0, 0, -1)}, 0.0, img);  // under the floor
  EXPECT_NEAR(meanOf(img, cv::Rect(0, 0, 160, 120)), 128.0, 0.5);
}

TEST(Render, RollingShutterExposesEachRowAtItsOwnPose) {
  // Markers seen while moving at 2 m/s and yawing at 1 rad/s, 30 us per row (14 ms readout):
  // each dot must sit where the camera model projects it from the pose at its row's time.
  TextureSpec spec;
  spec.kind = "markers";
  spec.metres_per_pixel = 0.002;
  spec.feature_size = 0.12;
  spec.marker_sigma = 0.006;
  spec.width = spec.height = 2000;
  const auto world = World::fromTexture(generateTexture(spec), spec.metres_per_pixel, {-2.0, 2.0});
  const CameraModel cam = defaultCamera();
  RenderSettings s = cleanSettings();
  s.sky_grey = 40;
  s.line_time = 30e-6;
  s.subframes = 3;
  CameraRenderer renderer(cam, world, s, 1);
  auto pose = [](double t) { return downward(0.1 + 2.0 * t, -0.05, 1.2, 0.3 + 1.0 * t); };
  const double t_frame = 0.0;
  std::vector<Eigen::Isometry3d> poses;
  const std::vector<double> times = renderer.subframeTimes(t_frame);
  ASSERT_EQ(times.size(), 3u);
  EXPECT_NEAR(times.back() - times.front(), 479 * 30e-6, 1e-12);
  for (double t : times) poses.push_back(pose(t));
  cv::Mat img, global;
  renderer.render(poses, t_frame, img);
  CameraRenderer global_shutter(cam, world, cleanSettings(), 1);
  global_shutter.render({pose(t_frame)}, t_frame, global);

  int checked = 0;
  double worst = 0, worst_global = 0;
  for (const cv::Point2d& c : markerCentres(spec)) {
    const Eigen::Vector3d p_E(-2.0 + (c.x + 0.5) * spec.metres_per_pixel, 2.0 - (c.y + 0.5) * spec.metres_per_pixel, 0);
    Eigen::Vector2d px;
    if (!cam.project(pose(t_frame).inverse() * p_E, px)) continue;
    bool ok = true;
    for (int it = 0; it < 4 && ok; ++it) {  // fixed point: the row decides the time
      ok = cam.project(pose(t_frame + (px.y() - 0.5 * (cam.height - 1)) * s.line_time).inverse() * p_E, px);
    }
    const int u0 = static_cast<int>(std::lround(px.x())), v0 = static_cast<int>(std::lround(px.y())), r = 7;
    if (!ok || u0 - r < 0 || v0 - r < 0 || u0 + r >= cam.width || v0 + r >= cam.height) continue;
    if ((px - Eigen::Vector2d(cam.cx, cam.cy)).norm() > 200) continue;  // dots 1.5 to 2 px there
    auto centroid = [&](const cv::Mat& im) {
      double m = 0, mu = 0, mv = 0;
      for (int v = v0 - r; v <= v0 + r; ++v) {
        for (int u = u0 - r; u <= u0 + r; ++u) {
          if ((u - u0) * (u - u0) + (v - v0) * (v - v0) > r * r) continue;
          const double wgt = std::max(0.0, im.at<std::uint8_t>(v, u) - 40.0);
          m += wgt;
          mu += wgt * u;
          mv += wgt * v;
        }
      }
      return m > 0 ? Eigen::Vector2d(mu / m, mv / m) : Eigen::Vector2d(1e9, 1e9);
    };
    worst = std::max(worst, (centroid(img) - px).norm());
    worst_global = std::max(worst_global, (centroid(global) - px).norm());
    ++checked;
  }
  std::printf("rolling shutter: %d markers, max error %.3f px (a global-shutter render is off by up to %.1f px)\n",
              checked, worst, worst_global);
  EXPECT_GT(checked, 50);
  EXPECT_LT(worst, 0.3);
  EXPECT_GT(worst_global, 3.0);
}

TEST(Render, SettingsFromConfigAndBadValuesNameTheParameter) {
  const auto src = monoquad::common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/camera.yaml");
  monoquad::common::ParamReader reader(src);
  const RenderSettings s = RenderSettings::fromParams(reader);
  EXPECT_DOUBLE_EQ(s.frame_rate, 40.0);
  EXPECT_EQ(s.subframes, 1);
  EXPECT_DOUBLE_EQ(s.line_time, 0.0);
  auto expectError = [](const std::string& yaml, const std::string& name) {
    const auto bad = monoquad::common::YamlParamSource::fromString(yaml);
    monoquad::common::ParamReader r(bad, "camera");
    try {
      RenderSettings::fromParams(r);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const monoquad::common::ParamError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  expectError("camera: {render: {frame_rate: 0}}", "camera/render/frame_rate");
  expectError("camera: {render: {frame_rate: 80, exposure_time: 0.02}}", "camera/render/exposure_time");
  expectError("camera: {render: {gain_steps: [1.0, 2.0, 3.0]}}", "camera/render/gain_steps");
  expectError("camera: {render: {gain_steps: [2.0, 1.0, 1.0, 2.0]}}", "camera/render/gain_steps");
  expectError("camera: {render: {gain_steps: [1.0, -1.0]}}", "camera/render/gain_steps");
  expectError("camera: {render: {subframes: 0}}", "camera/render/subframes");
  expectError("camera: {render: {level_blend: 2}}", "camera/render/level_blend");
  expectError("camera: {render: {read_noise: .nan}}", "camera/render/read_noise");
  expectError("camera: {render: {auto_exposure: 3}}", "camera/render/auto_exposure");
}
