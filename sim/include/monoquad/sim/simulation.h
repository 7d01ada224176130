// The simulator without ROS: dynamics, hand, scenario events and IMU on one sim clock, in
// physics steps. The quad_sim node, the benchmark and the determinism test all drive this.
// Event times are exact multiples of their periods (IMU k / imu_rate, camera j / frame_rate,
// button b / button_rate); a sample that falls inside a physics step is interpolated from the
// states at the step's ends (the forces are constant over a step).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>

#include "monoquad/common/airframe.h"
#include "monoquad/power/power_system.h"
#include "monoquad/sim/dynamics.h"
#include "monoquad/sim/imu_model.h"
#include "monoquad/sim/motor_model.h"
#include "monoquad/sim/powered_motors.h"
#include "monoquad/sim/scenario.h"
#include "monoquad/sim/trajectory.h"

namespace monoquad {
namespace sim {

struct SimulationParams {
  DynamicsParams dynamics;
  ImuParams imu = ImuParams::defaults();
  double camera_rate = 40.0;    // [Hz] frame times (the renderer's frame_rate)
  int button_rate = 50;         // [Hz] /button samples
  double command_timeout = 0.1; // [s] sim time a valid motor command stays in force
  double duration = 0.0;        // [s] > 0 overrides the scenario's
  // Power model (docs/power.md); none or Source::kIdeal: the rotors see the nominal bus.
  std::optional<power::PowerParams> power;
};

// True state of base_link at one instant.
struct TruthSample {
  double t = 0.0;
  Eigen::Vector3d p_ES = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ES = Eigen::Vector3d::Zero();     // world axes
  Eigen::Quaterniond q_ES = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_S = Eigen::Vector3d::Zero();  // body rates
  Eigen::Vector3d f_S = Eigen::Vector3d::Zero();      // specific force, body axes
};

// What happened during one physics step.
struct StepEvents {
  std::optional<ImuSample> imu;      // measurement, imu axes, with the IMU faults (NaN, bias, noise)
  double imu_stamp = 0.0;            // its published stamp: imu->t plus the stamp faults (jitter, jump)
  bool imu_stalled = false;          // imu_stall: the sample is not to be sent
  TruthSample imu_truth;             // truth at imu->t (valid with imu)
  std::optional<double> camera_time; // a camera frame is due at this time (not blacked out or dropped)
  CameraFaults camera_faults;        // of that frame
  std::optional<bool> button;        // /button sample
  std::optional<ContactEvent> contact;
  bool released = false;             // the hand let go in this step
};

class Simulation {
 public:
  // Throws ScenarioError / TrajectoryError / common::AirframeError on bad input.
  Simulation(const common::Airframe& airframe, const Scenario& scenario, const SimulationParams& params,
             std::uint64_t seed);

  // Advances one physics step; the returned events stay valid until the next call.
  const StepEvents& step();
  bool finished() const { return time() >= duration_ - 1e-12; }
  double time() const { return dynamics_.time(); }
  double duration() const { return duration_; }

  // Motor command from the controller, applied from the next step on.
  MotorCommandGate::Result submitCommand(const RotorArray& delta, bool armed);
  std::uint64_t commandTimeouts() const { return gate_.timeouts(); }

  // Truth at time t within the last history_span seconds (clamped to it).
  TruthSample truthAt(double t) const;
  bool held() const { return held_; }
  const QuadDynamics& dynamics() const { return dynamics_; }
  const ImuModel& imu() const { return imu_; }
  const Scenario& scenario() const { return scenario_; }
  // The power model's state after the last step; nullptr without one.
  const power::PowerState* powerState() const { return power_ ? &power_->system().state() : nullptr; }
  const power::PowerSystem* powerSystem() const { return power_ ? &power_->system() : nullptr; }
  static constexpr double kHistorySpan = 0.5;  // [s] kept for camera sub-frames

 private:
  TruthSample handTruth(double t) const;
  bool handCanLetGo() const;  // the rotors carry scenario.release_min_thrust of the weight
  TruthSample interpolate(const TruthSample& a, const TruthSample& b, double t) const;
  TruthSample currentTruth() const;
  // Advances the power model over the coming step and returns the command the rotors see.
  RotorArray poweredCommand(const RotorArray& delta, double t0, double dt);

  common::Airframe airframe_;
  Scenario scenario_;
  SimulationParams params_;
  QuadDynamics dynamics_;
  ImuModel imu_;
  std::unique_ptr<Trajectory> hand_;
  MotorCommandGate gate_;
  double duration_;
  double release_time_;
  bool held_;
  std::uint64_t next_imu_ = 0, next_camera_ = 0, next_button_ = 0;
  std::deque<TruthSample> history_;  // end-of-step truth, oldest first
  StepEvents events_;
  std::optional<PoweredMotors> power_;
  std::optional<power::TetherMechanics> tether_;
  std::size_t next_converter_reset_ = 0;
};

}  // namespace sim
}  // namespace monoquad
