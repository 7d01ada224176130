// bench_sim_vo_emulator: cost of one VO emulator frame (status + pose, and keyframes with the
// map) on a World built from a generated texture, against the same-run baseline of rendering
// one 640 x 480 frame by a bilinear warpPerspective (what the emulator saves the simulator
// when camera rendering is off). The emulator must keep up with 40 to 80 Hz lockstep.
//
//   bench_sim_vo_emulator [frames (default 20000)]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "monoquad/common/rotation.h"
#include "monoquad/sim/vo_emulator.h"
#include "monoquad/sim/world.h"

using namespace monoquad;
using Clock = std::chrono::steady_clock;

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

Eigen::Isometry3d handheld(double t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0.8 * std::sin(0.5 * t), 0.6 * std::sin(0.35 * t + 1.0), 1.2 + 0.6 * std::sin(0.3 * t);
  T.linear() = common::fromRollPitchYaw(0.15 * std::sin(0.9 * t), 0.15 * std::sin(0.6 * t), 0.5 * std::sin(0.2 * t));
  return T;
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::max(100, std::atoi(argv[1])) : 20000;
  // A 20 x 20 m floor of random texture at 5 mm per texel.
  cv::Mat texture(4000, 4000, CV_8UC1);
  cv::RNG rng(1);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(texture, texture, cv::Size(5, 5), 1.5);
  const auto world = sim::World::fromTexture(texture, 0.005, Eigen::Vector2d(-10.0, 10.0));

  Eigen::Isometry3d T_S_C = Eigen::Isometry3d::Identity();
  T_S_C.linear() = common::fromRollPitchYaw(common::kPi, 0.0, -common::kPi / 2.0);
  T_S_C.translation() << 0.0, 0.0, -0.03;
  sim::VoEmulatorParams params;  // defaults of config/vo_emulator.yaml
  sim::VoEmulator emu(params, T_S_C, [&](double x, double y) { return world->featureQuality(x, y); },
                      sim::Footprint());

  std::vector<double> plain_us, keyframe_us;
  int tracked = 0;
  std::size_t points = 0;
  for (int k = 0; k < frames; ++k) {
    sim::VoFrameInput in;
    in.t = k / 40.0;
    in.T_E_S = handheld(in.t);
    in.q_ES_given = common::rotationToQuat(in.T_E_S.linear());
    const auto t0 = Clock::now();
    const sim::VoOutput out = emu.processFrame(in);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    (out.keyframe ? keyframe_us : plain_us).push_back(us);
    tracked += out.has_pose;
    points += out.map.size();
  }

  // Baseline: one bilinear 640 x 480 render from the texture.
  cv::Mat image(480, 640, CV_8UC1);
  const cv::Matx33d H(2.0, 0.1, 500.0, -0.1, 2.0, 700.0, 0.0, 0.0, 1.0);
  std::vector<double> render_us;
  for (int k = 0; k < 200; ++k) {
    const auto t0 = Clock::now();
    cv::warpPerspective(texture, image, H, image.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
    render_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }

  std::vector<double> all = plain_us;
  all.insert(all.end(), keyframe_us.begin(), keyframe_us.end());
  double total = 0.0;
  for (double v : all) total += v;
  const double mean_us = total / all.size();
  const double render_med = percentile(render_us, 0.5);
  std::printf("frames: %d (tracked %d, keyframes %zu, mean map points per keyframe %.0f)\n", frames, tracked,
              keyframe_us.size(), keyframe_us.empty() ? 0.0 : double(points) / keyframe_us.size());
  std::printf("frame (no keyframe): median %.2f us, p99 %.2f us\n", percentile(plain_us, 0.5),
              percentile(plain_us, 0.99));
  std::printf("keyframe (with map): median %.2f us, p99 %.2f us, max %.2f us\n", percentile(keyframe_us, 0.5),
              percentile(keyframe_us, 0.99), percentile(keyframe_us, 1.0));
  std::printf("mean per frame: %.2f us = %.4f%% of one core at 80 Hz\n", mean_us, mean_us * 80.0 / 1e4);
  std::printf("baseline render 640x480 warpPerspective: median %.1f us; emulator mean / render = %.4f\n",
              render_med, mean_us / render_med);
  return 0;
}
