// IMU faults the fuser must ride through in hover (issue 15's fault matrix): a step of the
// accelerometer bias, and the slow tilt error a gyro bias step leaves in the attitude filter's
// q_ES. Both look to the filter like an acceleration bias that jumps; the VO stays good.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../support/fusion_sim_data.h"

using namespace monoquad;
using namespace monoquad::fusion;
using namespace monoquad::fusion::testing;

namespace {

constexpr double kStepAt = 14.0;  // [s] in the hover (excitation until 8 s, settled by 10 s)

struct FaultRun {
  bool stayed_healthy = true;
  double max_p_err = 0.0;       // [m] after the step
  double final_bias_err = 0.0;  // [m/s^2] |b - b_true| at the end, horizontal
};

// Accelerometer bias step accel_step_S in the body frame, and/or a tilt error of q_ES about
// tilt_axis_E that grows like the attitude filter's after a gyro bias step (to tilt_max [rad]
// over tilt_rise s) and then decays with its gravity step (time constant tilt_decay s).
FaultRun runFault(const Eigen::Vector3d& accel_step_S, double tilt_max, double tilt_rise, double tilt_decay,
                  unsigned seed) {
  SimConfig c;
  c.seed = seed;
  c.trajectory.seed = seed;
  c.duration = 30.0;
  c.settle_from = 8.0;
  SimData data = generate(c);
  const Eigen::Vector3d tilt_axis_E(1.0, -0.5, 0.0);
  for (auto& e : data.events) {
    if (e.kind != Event::kImu || e.imu.t < kStepAt) continue;
    e.imu.accel_S += accel_step_S;
    const double s = e.imu.t - kStepAt;
    const double tilt = s < tilt_rise ? tilt_max * s / tilt_rise : tilt_max * std::exp(-(s - tilt_rise) / tilt_decay);
    if (tilt > 0.0) {
      e.imu.q_ES = Eigen::Quaterniond(common::expSO3(tilt * tilt_axis_E.normalized()) *
                                      e.imu.q_ES.toRotationMatrix());
    }
  }
  PositionFuser fuser;
  FaultRun res;
  run(fuser, data, [&](const Record& r) {
    if (r.t < kStepAt) return;
    if (r.phase != Phase::Healthy) res.stayed_healthy = false;
    if (r.valid) res.max_p_err = std::max(res.max_p_err, r.p_err.norm());
  });
  return res;
}

}  // namespace

// 0.3 m/s^2 (the fault matrix' step: 0.2, -0.1, 0.2) and 0.5 m/s^2 steps of the accelerometer
// bias, over four seeds of the hand-held excitation and noise.
TEST(ImuFault, AccelBiasStepInHoverKeepsHealthy) {
  for (const double size : {1.0, 5.0 / 3.0}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const Eigen::Vector3d step = size * Eigen::Vector3d(0.2, -0.1, 0.2);
      const FaultRun r = runFault(step, 0.0, 1.0, 1.0, seed);
      std::printf("accel bias step %.2f m/s^2, seed %u: healthy throughout %d, max position error %.3f m\n",
                  step.norm(), seed, r.stayed_healthy, r.max_p_err);
      EXPECT_TRUE(r.stayed_healthy);
      EXPECT_LT(r.max_p_err, 0.15);
    }
  }
}

// The attitude filter after a 0.022 rad/s gyro bias step (the fault matrix' 0.02, -0.01, 0.01):
// its VO-rate bias gain takes the step out in about 2 s, the tilt error it leaves (about 2 deg)
// decays with the gravity step's 29 s. 2 and 4 deg, four seeds.
TEST(ImuFault, TiltErrorOfAGyroBiasStepKeepsHealthy) {
  for (const double tilt_deg : {2.0, 4.0}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const FaultRun r = runFault(Eigen::Vector3d::Zero(), tilt_deg * common::kPi / 180.0, 2.0, 29.0, seed);
      std::printf("tilt error %.0f deg in 2 s, seed %u: healthy throughout %d, max position error %.3f m\n",
                  tilt_deg, seed, r.stayed_healthy, r.max_p_err);
      EXPECT_TRUE(r.stayed_healthy);
      EXPECT_LT(r.max_p_err, 0.15);
    }
  }
}
