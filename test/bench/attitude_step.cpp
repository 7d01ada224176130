// bench_attitude_step: median cost of one attitude filter step (IMU sample, with a VO sample
// every 10th), against a plain gyro-integration step (4.1), (4.14) in the same run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "../attitude/imu_simulation.h"
#include "monoquad/attitude/attitude_filter.h"
#include "monoquad/attitude/field_objectives.h"

using namespace monoquad;
using namespace monoquad::attitude;
using namespace monoquad::attitude::testing;

namespace {

constexpr int kBatch = 1000;

template <typename Step>
double medianNsPerStep(const std::vector<ImuSample>& imu, Step step) {
  std::vector<double> batches;
  for (std::size_t k = 0; k + kBatch <= imu.size(); k += kBatch) {
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = k; i < k + kBatch; ++i) step(i);
    const auto t1 = std::chrono::steady_clock::now();
    batches.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / kBatch);
  }
  std::nth_element(batches.begin(), batches.begin() + batches.size() / 2, batches.end());
  return batches[batches.size() / 2];
}

}  // namespace

int main() {
  const TrajectoryPtr tr = handheld(7);
  const auto imu = simulateImu(*tr, 120.0);
  const auto vo = simulateVo(*tr, 120.0);

  Quat q = imu.front().q_ES_true;
  const double baseline = medianNsPerStep(imu, [&](std::size_t i) {
    if (i == 0) return;
    q = common::quatNormalized(q + gyroDerivative(q, imu[i].gyro_S) * (imu[i].t - imu[i - 1].t));
  });

  AttitudeFilter f(AttitudeParams{});
  std::size_t j = 0;
  const double filter = medianNsPerStep(imu, [&](std::size_t i) {
    while (j < vo.size() && vo[j].t_arrival <= imu[i].t) {
      f.addVision(vo[j].t_stamp, vo[j].q_VS);
      ++j;
    }
    f.addImu(imu[i].t, imu[i].gyro_S, imu[i].accel_S);
  });

  std::printf("attitude filter step: median %.0f ns/step (%zu IMU samples, %llu vision updates)\n",
              filter, imu.size(), static_cast<unsigned long long>(f.visionUpdates()));
  std::printf("baseline gyro integration: median %.0f ns/step\n", baseline);
  std::printf("ratio filter/baseline: %.1f; target <= 1000 ns/step: %s\n", filter / baseline,
              filter <= 1000.0 ? "met" : "NOT met");
  std::printf("(checksum %.6f)\n", q[0] + f.q_ES()[0]);
  return 0;
}
