// Memory of the semi-direct VO over a long run (issue 13: flat after the first minute) without
// ROS: renders a scenario's trajectory for `duration` seconds (past the scenario's own end the
// trajectory goes on) and prints, every `interval` seconds of sim time, the process's resident
// memory, the heap in use and what the VO holds (MapSizes), with the tracked share of the
// interval; at the end the slopes after the first minute.
//   bench_vo_memory [scenario.yaml] [duration s] [interval s] [threaded 0/1] [camera.yaml] [vo.yaml]
// Defaults: the hand-held estimation scenario, 600 s, 30 s, inline depth filter (what the node
// runs in the simulator's lockstep), config/camera.yaml, config/vo.yaml. LOST resets the VO,
// as the fuser's vo/reset does in the loop.
#include <malloc.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vo_bench_scene.h"

using namespace monoquad;

namespace {

// [MB] a /proc/self/status field given in kB.
double procStatusMb(const std::string& field) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stod(line.substr(field.size() + 1)) / 1024.0;
  }
  return 0.0;
}

// Least-squares slope of y over x, per 60 units of x.
double slopePerMinute(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() < 2) return 0.0;
  Eigen::MatrixXd A(x.size(), 2);
  Eigen::VectorXd b(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    A(i, 0) = x[i];
    A(i, 1) = 1.0;
    b(i) = y[i];
  }
  return 60.0 * A.colPivHouseholderQr().solve(b)(0);
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const std::string root = vo::bench::sourceRoot();
  const std::string scenario_path = argc > 1 ? argv[1] : root + "/config/sim_scenarios/estimation_handheld.yaml";
  const double duration = argc > 2 ? std::stod(argv[2]) : 600.0;
  const double interval = argc > 3 ? std::stod(argv[3]) : 30.0;
  const bool threaded = argc > 4 ? std::stoi(argv[4]) != 0 : false;
  const std::string camera_path = argc > 5 ? argv[5] : root + "/config/camera.yaml";
  const std::string vo_path = argc > 6 ? argv[6] : root + "/config/vo.yaml";
  constexpr double kSkip = 60.0;  // [s] start-up excluded from the slopes

  vo::bench::BenchScene scene(scenario_path, camera_path, vo_path);
  scene.settings.mapping_thread = threaded;
  vo::Odometry odometry(*scene.camera, scene.settings);
  std::printf("bench_vo_memory: %s, %.0f s at %.0f Hz, %s mapping; max_keyframes %zu\n", scenario_path.c_str(),
              duration, scene.render_settings.frame_rate, threaded ? "threaded" : "inline",
              scene.settings.max_keyframes);
  std::printf("%7s %8s %9s %7s %6s %7s %7s %7s %6s %6s %8s %6s\n", "t [s]", "RSS [MB]", "heap [MB]", "kf", "points",
              "obs", "kf_feat", "seeds", "s_kf", "resets", "tracked%", "lost");

  const double dt = 1.0 / scene.render_settings.frame_rate;
  std::vector<double> t_after, rss_after, heap_after;
  double next_report = interval, rss_at_skip = 0, peak = 0;
  int frames = 0, tracked = 0, after_init = 0, lost = 0;
  bool initialised = false;
  cv::Mat image;
  Eigen::Isometry3d T_ES;
  for (int i = 0;; ++i) {
    const double t = i * dt;
    if (t > duration + 1e-9) break;
    scene.render(t, image, T_ES);
    const vo::FrameResult r = odometry.process(image, scene.stamp(t), scene.imuOrientation(t));
    ++frames;
    initialised |= r.T_VS.has_value();
    if (initialised) {
      ++after_init;
      tracked += r.T_VS.has_value();
    }
    if (r.stage == vo::Stage::kLost) {
      ++lost;
      odometry.reset();
    }
    if (t + 1e-9 < next_report) continue;
    next_report += interval;
    const double rss = procStatusMb("VmRSS");
    const struct mallinfo2 mi = mallinfo2();
    const double heap = static_cast<double>(mi.uordblks + mi.hblkhd) / (1024.0 * 1024.0);
    const vo::MapSizes m = odometry.sizes();
    peak = std::max(peak, rss);
    std::printf("%7.0f %8.1f %9.1f %7zu %6zu %7zu %7zu %7zu %6zu %6u %8.1f %6d\n", t, rss, heap, m.keyframes, m.points,
                m.observations, m.keyframe_features, m.seeds, m.seed_keyframes, r.reset_count,
                after_init ? 100.0 * tracked / after_init : 0.0, lost);
    std::fflush(stdout);
    after_init = tracked = 0;
    if (t + 1e-9 >= kSkip) {
      if (t_after.empty()) rss_at_skip = rss;
      t_after.push_back(t);
      rss_after.push_back(rss);
      heap_after.push_back(heap);
    }
  }
  std::printf("RSS after %.0f s %.1f MB, at the end %.1f MB, peak %.1f MB sampled (VmHWM %.1f MB)\n", kSkip,
              rss_at_skip, rss_after.empty() ? 0.0 : rss_after.back(), peak, procStatusMb("VmHWM"));
  std::printf("slope after %.0f s: RSS %+.3f MB/min, heap in use %+.3f MB/min; %d frames, LOST %d\n", kSkip,
              slopePerMinute(t_after, rss_after), slopePerMinute(t_after, heap_after), frames, lost);
  return 0;
}
