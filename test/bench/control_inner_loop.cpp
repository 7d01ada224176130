// Inner-loop cost of the controller: FlightController::step (state machine, position,
// acceleration and attitude loops, mixing) in POSITION_HOLD, and the attitude stage alone,
// against a same-run baseline: a textbook quaternion-error PD with plain matrix-inverse mixing.
// Prints median ns per step over batches. Target (issue 6): <= 2 us per inner-loop step.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "monoquad/common/airframe.h"
#include "monoquad/common/constants.h"
#include "monoquad/common/params.h"
#include "monoquad/control/flight_controller.h"

using namespace monoquad;
using namespace monoquad::control;
using Clock = std::chrono::steady_clock;

namespace {

volatile double g_sink = 0.0;

template <typename F>
double medianNsPerStep(F&& f, int batches = 31, int steps = 20000) {
  std::vector<double> per_step;
  for (int b = 0; b < batches; ++b) {
    const auto t0 = Clock::now();
    for (int i = 0; i < steps; ++i) f(i);
    const auto t1 = Clock::now();
    per_step.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / steps);
  }
  std::nth_element(per_step.begin(), per_step.begin() + batches / 2, per_step.end());
  return per_step[batches / 2];
}

}  // namespace

int main() {
  // The package root from this file's path (test/bench/ below it): config/ holds the airframe.
  const std::string self = __FILE__;
  const std::string root = self.substr(0, self.rfind("/test/bench/"));
  const common::Airframe af = common::loadAirframe(root + "/config/airframe.urdf", root + "/config/propulsion.yaml");
  auto src = common::YamlParamSource::fromFile(root + "/config/controller.yaml");
  common::ParamReader reader(src);
  const ControllerParams params = loadControllerParams(reader);

  // Flying controller: healthy estimate, launched and holding.
  FlightController ctrl(params, af);
  FusionInput fusion;
  fusion.healthy = true;
  ctrl.setFusion(fusion);
  double t = 0.0;
  auto imuAt = [&](double time, int i) {
    ImuSample s;
    s.t = time;
    const double w = 1e-3 * (i % 7);
    s.q_ES = common::rotationToQuat(common::fromRollPitchYaw(0.02 + w, -0.01, 0.3));
    s.omega_S = Eigen::Vector3d(0.01 * w, -0.02, 0.005);
    s.accel_S = Eigen::Vector3d(0.1, -0.05, common::kGravity);
    return s;
  };
  auto odomAt = [&](double time) {
    Odometry o;
    o.t = time;
    o.p_ES = Eigen::Vector3d(0.01, -0.02, 0.005);
    return o;
  };
  bool button = false;
  for (int i = 0; i < 2000; ++i) {
    t += 0.0025;
    ctrl.setOdometry(odomAt(t - 0.02));
    button = i > 100 && i < 180;
    ctrl.setButton(button);
    ctrl.step(imuAt(t, i));
  }
  if (ctrl.state() != FlightState::kPositionHold) {
    std::printf("bench setup failed: state %s\n", stateName(ctrl.state()));
    return 1;
  }

  const double full_ns = medianNsPerStep([&](int i) {
    t += 0.0025;
    if (i % 4 == 0) ctrl.setOdometry(odomAt(t - 0.02));  // /odom at 100 Hz, 20 ms old
    g_sink += ctrl.step(imuAt(t, i)).delta[0];
  });

  const MotorMixer mixer(af);
  DesiredRateFilter rate;
  rate.configure(params.rate_filter_hz, params.max_rate_des);
  const Eigen::Matrix3d R_des = common::fromRollPitchYaw(0.03, -0.02, 0.31);
  double ta = 0.0;
  const double attitude_ns = medianNsPerStep([&](int i) {
    ta += 0.0025;
    const Eigen::Matrix3d R = common::fromRollPitchYaw(0.02 + 1e-4 * (i % 5), -0.01, 0.3);
    const Eigen::Vector3d w(0.01, -0.02, 0.005);
    const Eigen::Vector3d w_des = rate.update(ta, R_des);
    const Eigen::Vector3d M = desiredMoment(params.attitude, af.J_S, attitudeError(R, R_des),
                                            rateError(R, R_des, w, w_des), w);
    g_sink += mixer.mix(M, 6.0).delta[0];
  });

  // Baseline: quaternion-error PD, moments through the inverse of the mixer, no saturation.
  const Eigen::Matrix4d inv = af.mixer().inverse();
  const Eigen::Quaterniond q_des(R_des);
  const double baseline_ns = medianNsPerStep([&](int i) {
    const Eigen::Quaterniond q(common::fromRollPitchYaw(0.02 + 1e-4 * (i % 5), -0.01, 0.3));
    const Eigen::Quaterniond e = q_des.conjugate() * q;
    const Eigen::Vector3d M = -0.3 * e.vec() * (e.w() < 0 ? -1.0 : 1.0) - 0.04 * Eigen::Vector3d(0.01, -0.02, 0.005);
    Eigen::Vector4d wrench;
    wrench << M, 6.0;
    const Eigen::Vector4d T = inv * wrench;
    g_sink += std::sqrt(std::max(T[0], 0.0) / af.propulsion.c_T) + af.propulsion.c_o;
  });

  std::printf("control inner loop (median of 31 batches x 20000 steps)\n");
  std::printf("  FlightController::step (POSITION_HOLD, full cascade): %8.1f ns/step  ratio to baseline %.2f\n",
              full_ns, full_ns / baseline_ns);
  std::printf("  attitude stage (e_R, e_Omega, Omega*, M*, mixing):    %8.1f ns/step  ratio to baseline %.2f\n",
              attitude_ns, attitude_ns / baseline_ns);
  std::printf("  baseline (quaternion PD + inverse mixer):            %8.1f ns/step\n", baseline_ns);
  std::printf("  target: <= 2000 ns/step for the inner loop: %s\n", full_ns <= 2000.0 ? "met" : "NOT met");
  return 0;
}
