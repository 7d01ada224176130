// Benchmark of the synthetic camera (issue 3 target: <= 5 ms per 640 x 480 frame including
// noise and exposure, on one core). Prints ms per frame for each stage and the ratio to a
// plain cv::warpPerspective of the same texture in the same run (the same work a pinhole
// renderer would do, without distortion, pyramid, exposure or noise).
//   bench_sim_render [world.yaml] [camera.yaml] [frames]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "monoquad/common/params.h"
#include "monoquad/sim/camera_renderer.h"

using namespace monoquad::sim;
using Clock = std::chrono::steady_clock;

namespace {

double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// A hand-held-like sequence around 1 m height: drifting position, tilts up to ~20 deg.
std::vector<Eigen::Isometry3d> poses(int n, double height) {
  std::vector<Eigen::Isometry3d> out;
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0, 1);
  for (int i = 0; i < n; ++i) {
    const double t = i / 40.0;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const Eigen::Matrix3d R_down = Eigen::Vector3d(1, -1, -1).asDiagonal();
    const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(0.3 * std::sin(1.3 * t), Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(0.25 * std::sin(0.9 * t + 1), Eigen::Vector3d::UnitY()))
                                     .toRotationMatrix();
    T.linear() = tilt * Eigen::AngleAxisd(0.4 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_down;
    T.translation() = Eigen::Vector3d(std::sin(0.5 * t), std::cos(0.4 * t), height + 0.2 * std::sin(t) + 0.01 * N(rng));
    out.push_back(T);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  // The package root, from this file's path (test/bench/sim_render.cpp).
  std::string root = __FILE__;
  root = root.substr(0, root.rfind("/test/bench/"));
  const std::string world_path = argc > 1 ? argv[1] : root + "/config/worlds/default.yaml";
  const std::string camera_path = argc > 2 ? argv[2] : root + "/config/camera.yaml";
  const int frames = argc > 3 ? std::stoi(argv[3]) : 200;

  auto t0 = Clock::now();
  const auto world = World::load(world_path);
  const double load_ms = msSince(t0);
  const auto src = monoquad::common::YamlParamSource::fromFile(camera_path);
  monoquad::common::ParamReader reader(src);
  const CameraModel camera = CameraModel::fromParams(reader);
  RenderSettings settings = RenderSettings::fromParams(reader);
  t0 = Clock::now();
  CameraRenderer renderer(camera, world, settings, 1);
  const double setup_ms = msSince(t0);
  RenderSettings nearest_settings = settings, trilinear_settings = settings;
  nearest_settings.level_blend = 0.0;
  trilinear_settings.level_blend = 1.0;
  RenderSettings rolling_settings = settings;
  rolling_settings.line_time = 30e-6;
  rolling_settings.subframes = 3;
  CameraRenderer nearest(camera, world, nearest_settings, 1), trilinear(camera, world, trilinear_settings, 1);
  CameraRenderer rolling(camera, world, rolling_settings, 1);
  std::printf("bench_sim_render: %d x %d %s camera, world %s (%d x %d texels), %d frames, 1 thread,\n"
              "  median thread CPU time per frame\n",
              camera.width, camera.height, camera.distortion_model.c_str(), world_path.c_str(),
              world->texture().cols, world->texture().rows, frames);
  std::printf("  world load %.0f ms, renderer setup (bearing table, pyramid, noise bank) %.0f ms\n", load_ms, setup_ms);

  for (double height : {1.0, 3.0}) {
    const std::vector<Eigen::Isometry3d> T = poses(frames, height);
    cv::Mat acc(camera.height, camera.width, CV_32F), image;
    double checksum = 0;

    // Baseline: a plain bilinear warpPerspective of the texture (level 0) to the same size.
    const double mpp = world->metresPerPixel();
    const double f = camera.fx;

    // Median of the per-frame thread CPU times: robust to the other processes sharing the cores.
    auto timeStage = [&](auto&& body) {
      std::vector<double> ms(frames);
      for (int i = 0; i < frames; ++i) {
        const double start = threadCpuMs();
        body(i);
        ms[i] = threadCpuMs() - start;
      }
      std::nth_element(ms.begin(), ms.begin() + frames / 2, ms.end());
      return ms[frames / 2];
    };
    const double warp_ms = timeStage([&](int i) {
      // Texel <- image homography of a pinhole camera at the pose's height, looking down.
      const double s = T[i].translation().z() / f / mpp;
      const Eigen::Vector2d c = world->toTexture(T[i].translation().x(), T[i].translation().y());
      cv::Matx33d H(s, 0.1 * s, c.x() - s * camera.cx, -0.1 * s, s, c.y() - s * camera.cy, 1e-5, 2e-5, 1.0);
      cv::warpPerspective(world->texture(), image, H, cv::Size(camera.width, camera.height),
                          cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, cv::Scalar(128));
      checksum += image.at<std::uint8_t>(i % camera.height, i % camera.width);
    });
    // Fresh Gaussian noise per frame (what the noise bank avoids).
    cv::Mat noise(camera.height, camera.width, CV_32F);
    const double randn_ms = timeStage([&](int i) {
      cv::randn(noise, 0.0, 1.0);
      checksum += noise.at<float>(0, 0);
    });
    const double tri_ms = timeStage([&](int i) {
      acc.setTo(0.f);
      trilinear.accumulateRadiance(T[i], acc);
    });
    const double blend_ms = timeStage([&](int i) {
      acc.setTo(0.f);
      renderer.accumulateRadiance(T[i], acc);
    });
    const double near_ms = timeStage([&](int i) {
      acc.setTo(0.f);
      nearest.accumulateRadiance(T[i], acc);
    });
    const double expose_ms = timeStage([&](int i) { renderer.expose(acc, 1, i / 40.0, image); });
    const double render1_ms = timeStage([&](int i) { renderer.render({T[i]}, i / 40.0, image); });
    const int blur_n = 4;
    const double render_blur_ms = timeStage([&](int i) {
      std::vector<Eigen::Isometry3d> sub(blur_n, T[i]);
      for (int k = 0; k < blur_n; ++k) sub[k].translation().x() += 0.002 * k;
      renderer.render(sub, i / 40.0, image);
    });
    const double rolling_ms = timeStage([&](int i) {
      std::vector<Eigen::Isometry3d> sub(3, T[i]);
      for (int k = 0; k < 3; ++k) sub[k].translation().x() += 0.01 * k;
      rolling.render(sub, i / 40.0, image);
    });
    checksum += cv::sum(image)[0];

    std::printf("height %.0f m:\n", height);
    std::printf("  baseline cv::warpPerspective bilinear        %6.2f ms/frame  (ratio 1.00)\n", warp_ms);
    std::printf("  baseline cv::randn fresh noise               %6.2f ms/frame  (%.2f)\n", randn_ms, randn_ms / warp_ms);
    std::printf("  radiance, full trilinear (one pose)          %6.2f ms/frame  (%.2f)\n", tri_ms, tri_ms / warp_ms);
    std::printf("  radiance, level blend %.2f (config, one pose)%6.2f ms/frame  (%.2f)\n", settings.level_blend, blend_ms, blend_ms / warp_ms);
    std::printf("  radiance, nearest pyramid level (one pose)   %6.2f ms/frame  (%.2f)\n", near_ms, near_ms / warp_ms);
    std::printf("  exposure+gain+vignetting+noise bank+uint8    %6.2f ms/frame  (%.2f)\n", expose_ms, expose_ms / warp_ms);
    std::printf("  render(), 1 sub-frame (target <= 5 ms)       %6.2f ms/frame  (%.2f)  %s\n", render1_ms,
                render1_ms / warp_ms, render1_ms <= 5.0 ? "OK" : "OVER");
    std::printf("  render(), %d sub-frames (motion blur)         %6.2f ms/frame  (%.2f)\n", blur_n, render_blur_ms,
                render_blur_ms / warp_ms);
    std::printf("  render(), rolling shutter (3 poses, per row) %6.2f ms/frame  (%.2f)\n", rolling_ms, rolling_ms / warp_ms);
    std::printf("  (checksum %.0f)\n", checksum);
  }
  return 0;
}
