// Static IMU log for the Allan-deviation check (scripts/allan_deviation.py): the IMU model
// with the default MPU6050-class parameters at rest, written as float64 rows
// [t, gyro xyz (rad/s), accel xyz (m/s^2)]. Prints the generation speed against a same-run
// baseline (the normal draws alone).
//   bench_sim_imu_log <out.bin> [seconds=3600] [seed=1]
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "monoquad/common/constants.h"
#include "monoquad/sim/imu_model.h"

using namespace monoquad;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <out.bin> [seconds=3600] [seed=1]\n", argv[0]);
    return 2;
  }
  const double seconds = argc > 2 ? std::stod(argv[2]) : 3600.0;
  const std::uint64_t seed = argc > 3 ? std::stoull(argv[3]) : 1;
  const sim::ImuParams params = sim::ImuParams::defaults();
  sim::ImuModel imu(params, seed);
  const long n = static_cast<long>(seconds * params.rate);
  std::vector<double> rows;
  rows.reserve(static_cast<std::size_t>(n) * 7);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / params.rate;
    const sim::ImuSample s = imu.measure(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, common::kGravity));
    rows.insert(rows.end(), {t, s.gyro.x(), s.gyro.y(), s.gyro.z(), s.accel.x(), s.accel.y(), s.accel.z()});
  }
  const double model = std::chrono::duration<double>(Clock::now() - t0).count();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  double sink = 0.0;
  const auto t1 = Clock::now();
  for (long k = 0; k < 12 * n; ++k) sink += normal(rng);
  const double draws = std::chrono::duration<double>(Clock::now() - t1).count();
  std::ofstream out(argv[1], std::ios::binary);
  out.write(reinterpret_cast<const char*>(rows.data()), static_cast<std::streamsize>(rows.size() * sizeof(double)));
  std::printf("bench_sim_imu_log: %ld samples (%.0f s at %d Hz) in %.3f s (%.0f ns/sample); baseline 12 normal "
              "draws/sample alone %.0f ns/sample%s\n",
              n, seconds, params.rate, model, 1e9 * model / n, 1e9 * draws / n, sink == 0.123 ? "!" : "");
  std::printf("configured: gyro N %.4g rad/s/sqrt(Hz) K %.4g rad/s^2/sqrt(Hz); accel N %.4g m/s^2/sqrt(Hz) K %.4g "
              "m/s^3/sqrt(Hz)\n",
              params.gyro.noise_density, params.gyro.bias_random_walk, params.accel.noise_density,
              params.accel.bias_random_walk);
  return out ? 0 : 1;
}
