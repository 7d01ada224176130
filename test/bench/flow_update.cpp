// Benchmark of the flow update (issue 17: <= 1 ms per update at 100 Hz on one core).
// Prints the median cost of OpticalFlow::update (pyramid, gyro-predicted grid, Lucas-Kanade,
// derotation, scaling) on 64 x 64 frames rendered by the simulator's flow camera at 1.5 m,
// 0.4 m/s, rotating, against a same-run baseline: the plain OpenCV recipe on the whole image,
// goodFeaturesToTrack + calcOpticalFlowPyrLK with its defaults (21 x 21 patch, 3 levels,
// pyramids rebuilt from the images on every call), alternating the two per frame.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "../flow/flow_test_scene.h"

using namespace monoquad;
using namespace monoquad::flow;
using Clock = std::chrono::steady_clock;

namespace {

double medianMs(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a;
  f >> a;
  return a;
}

}  // namespace

int main() {
  constexpr int kFrames = 200, kRepeats = 10;
  constexpr double kRate = 100.0;
  test::Motion m;
  m.v_E = Eigen::Vector3d(0.4, -0.2, 0.0);
  m.omega_S = Eigen::Vector3d(0.5, -0.4, 0.1);
  test::FlowScene scene;
  std::vector<cv::Mat> frames;
  for (int k = 0; k < kFrames; ++k) frames.push_back(scene.render(m, k / kRate));

  std::vector<double> ours, baseline;
  double sink = 0.0;
  for (int rep = 0; rep < kRepeats; ++rep) {
    OpticalFlow flow(test::flowParams());
    for (int k = 0; k < kFrames; ++k) {
      const double t = rep * 10.0 + k / kRate;
      const auto t0 = Clock::now();
      const FlowResult r = flow.update(frames[k], t, m.omega_S, 1.5);
      const auto t1 = Clock::now();
      if (r.v_S) sink += r.v_S->x();
      if (k == 0) continue;
      ours.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());

      const auto b0 = Clock::now();
      std::vector<cv::Point2f> p0, p1;
      cv::goodFeaturesToTrack(frames[k - 1], p0, 36, 0.01, 5);
      std::vector<unsigned char> status;
      std::vector<float> err;
      if (!p0.empty()) cv::calcOpticalFlowPyrLK(frames[k - 1], frames[k], p0, p1, status, err);
      const auto b1 = Clock::now();
      for (std::size_t i = 0; i < p1.size(); ++i) sink += status[i] ? p1[i].x - p0[i].x : 0.0;
      baseline.push_back(std::chrono::duration<double, std::milli>(b1 - b0).count());
    }
  }
  const double a = medianMs(ours), b = medianMs(baseline);
  std::printf("flow update (64x64 frame, 48 px window, 36 points, 2 levels): median %.4f ms\n", a);
  std::printf("baseline goodFeaturesToTrack + calcOpticalFlowPyrLK defaults on the frame: median %.4f ms\n", b);
  std::printf("ratio %.3f   (%d updates each, load average %s, checksum %.3f)\n", a / b,
              static_cast<int>(ours.size()), loadAverage().c_str(), sink);
  return 0;
}
