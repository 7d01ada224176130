// Benchmark of the position filter (issue 5: a full predict + update <= 5 us median).
// Prints the median cost of: predict + accelerometer update (the 400 Hz step), the vision
// update, and a whole VO measurement in the fuser (roll back to the image stamp, update,
// re-propagate the newer IMU samples), against a same-run baseline: the textbook dense
// forms A P A^T + Q and (I - K H) P (I - K H)^T + K R K^T with 13x13 products.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "../support/fusion_sim_data.h"
#include "monoquad/common/random.h"

using namespace monoquad;
using namespace monoquad::fusion;
using Clock = std::chrono::steady_clock;

namespace {

double medianUs(std::vector<double>& v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Textbook dense step, the baseline.
struct DenseKf {
  StateVec x;
  StateCov P;
  void predict(double dt, const KfNoise& n) {
    StateCov A = StateCov::Identity();
    StateCov Q = StateCov::Zero();
    const double q = n.sigma_a * n.sigma_a;
    for (int i = 0; i < 3; ++i) {
      A(kP + i, kV + i) = dt;
      A(kP + i, kA + i) = 0.5 * dt * dt;
      A(kV + i, kA + i) = dt;
      Q(kA + i, kA + i) = q * dt;
      Q(kB + i, kB + i) = n.sigma_b * n.sigma_b * dt;
    }
    Q(kS, kS) = n.sigma_s * n.sigma_s * dt;
    x = A * x;
    P = A * P * A.transpose() + Q;
  }
  void update(const Eigen::Vector3d& y, const MeasJacobian& H, const Eigen::Matrix3d& R) {
    const Eigen::Matrix3d S = H * P * H.transpose() + R;
    const Eigen::Matrix<double, kStateDim, 3> K = P * H.transpose() * S.inverse();
    x += K * y;
    const StateCov M = StateCov::Identity() - K * H;
    P = M * P * M.transpose() + K * R * K.transpose();
  }
};

}  // namespace

int main() {
  const int kIter = 200000;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  KfNoise noise;
  StateVec x0 = StateVec::Zero();
  x0[kS] = 1.0 / 1.26;
  StateCov P0 = StateCov::Identity() * 0.01;
  ScaleKf kf(noise);
  kf.reset(x0, P0);
  DenseKf dense{x0, P0};
  const Eigen::Matrix3d R_ES = common::fromRollPitchYaw(0.1, -0.2, 0.3);
  const Eigen::Matrix3d R_as = noise.sigma_as * noise.sigma_as * Eigen::Matrix3d::Identity();
  std::vector<Eigen::Vector3d> z(1024);
  for (auto& v : z) v = common::randomVector3(n01, rng) * 0.1;

  std::vector<double> t_step(kIter), t_dense(kIter), t_vision(kIter / 10), t_vision_dense(kIter / 10);
  double sink = 0.0;
  for (int i = 0; i < kIter; ++i) {
    const Eigen::Vector3d& zi = z[i & 1023];
    auto t0 = Clock::now();
    kf.predict(0.0025);
    kf.updateAccel(zi, R_ES);
    auto t1 = Clock::now();
    dense.predict(0.0025, noise);
    dense.update(zi - (dense.x.segment<3>(kA) + R_ES * dense.x.segment<3>(kB)), ScaleKf::accelJacobian(R_ES), R_as);
    auto t2 = Clock::now();
    t_step[i] = std::chrono::duration<double, std::micro>(t1 - t0).count();
    t_dense[i] = std::chrono::duration<double, std::micro>(t2 - t1).count();
    if (i % 10 == 0) {
      const Eigen::Vector3d zv = ScaleKf::visionModel(kf.x()) + 0.005 * zi;
      auto t3 = Clock::now();
      kf.updateVision(zv, 0.0);
      auto t4 = Clock::now();
      const Eigen::Matrix3d Rv = std::pow(noise.sigma_vs * dense.x[kS], 2) * Eigen::Matrix3d::Identity();
      dense.update(dense.x[kS] * zv - dense.x.segment<3>(kP), ScaleKf::visionJacobian(zv), Rv);
      auto t5 = Clock::now();
      t_vision[i / 10] = std::chrono::duration<double, std::micro>(t4 - t3).count();
      t_vision_dense[i / 10] = std::chrono::duration<double, std::micro>(t5 - t4).count();
    }
    sink += kf.x()[0] + dense.x[0];
  }

  // A whole VO measurement in the fuser (20 ms latency: 8 IMU samples re-propagated).
  testing::SimConfig c;
  c.duration = 20.0;
  const testing::SimData data = testing::generate(c);
  PositionFuser fuser;
  std::vector<double> t_vo, t_imu;
  for (const auto& e : data.events) {
    auto t0 = Clock::now();
    testing::feed(fuser, e);
    auto t1 = Clock::now();
    if (!fuser.running()) continue;
    const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    if (e.kind == testing::Event::kVo) t_vo.push_back(us);
    if (e.kind == testing::Event::kImu) t_imu.push_back(us);
  }

  const double step = medianUs(t_step), step_dense = medianUs(t_dense);
  const double vis = medianUs(t_vision), vis_dense = medianUs(t_vision_dense);
  std::printf("bench_fusion_predict_update (median over %d iterations)\n", kIter);
  std::printf("  predict + accel update : %.3f us   (dense baseline %.3f us, ratio %.2f)   target <= 5 us\n",
              step, step_dense, step / step_dense);
  std::printf("  vision update          : %.3f us   (dense baseline %.3f us, ratio %.2f)\n", vis, vis_dense,
              vis / vis_dense);
  std::printf("  predict + accel + vision per 400 Hz step, all updates: %.3f us\n", step + vis);
  std::printf("  fuser IMU sample       : %.3f us   fuser VO measurement (roll back + re-propagate): %.3f us\n",
              medianUs(t_imu), medianUs(t_vo));
  std::printf("  %s\n", step + vis <= 5.0 ? "PASS: predict + update <= 5 us" : "FAIL: predict + update > 5 us");
  return sink == 12345.678 ? 1 : 0;  // keeps the work observable
}
