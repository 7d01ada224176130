// The cascaded controller of thesis figure 3.5 with the flight state machine, the estimate
// health logic of thesis 5.2 and the hand launch of 5.4, as one object the controller node
// (or a test plant) drives: inputs arrive as they come, step() runs once per IMU sample.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "monoquad/common/airframe.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/common/low_pass.h"
#include "monoquad/common/params.h"
#include "monoquad/common/rotation.h"
#include "monoquad/common/stamp_guard.h"
#include "monoquad/control/acceleration_controller.h"
#include "monoquad/control/attitude_controller.h"
#include "monoquad/control/estimate_predictor.h"
#include "monoquad/control/mixer.h"
#include "monoquad/control/position_controller.h"
#include "monoquad/control/power_guard.h"
#include "monoquad/control/state_machine.h"

namespace monoquad {
namespace control {

struct ControllerParams {
  AttitudeGains attitude;
  double rate_filter_hz = 15.0;   // low-pass of Omega* (3.32)
  double max_rate_des = 4.0;      // [rad/s] bound of Omega*
  PositionGains position;
  double accel_filter_hz = 20.0;  // low-pass of the measured acceleration fed back by k'_a
  double thrust_limit_fraction = 0.8;  // the 80 % of thesis 3.4.2
  double max_tilt = 0.6;          // [rad]
  double min_accel_z = -5.0;      // [m/s^2]
  // Setpoint bounds (world, relative to the current origin) and speed limits.
  Eigen::Vector3d volume_min{-10.0, -10.0, -0.8};
  Eigen::Vector3d volume_max{10.0, 10.0, 3.0};
  double max_speed = 2.0;         // [m/s] |v*|
  double max_accel = 4.0;         // [m/s^2] |a*| feed-forward
  double setpoint_timeout = 0.5;  // [s] without /setpoint: back to POSITION_HOLD
  // Estimate.
  double odom_timeout = 0.1;      // [s] /odom older than this counts as lost
  bool delay_compensation = true; // predict /odom from its stamp to the IMU stamp
  double max_prediction = 0.1;    // [s] longest such prediction
  double fault_holdoff = 0.5;     // [s] the estimate counts as lost this long after a NaN odom or fusion state
  // IMU failsafe (docs/control.md "IMU failsafe"): no valid IMU sample for this long (bad
  // samples, samples the attitude filter marked, or none at all) switches the motors off in
  // every state; shorter gaps repeat the last command.
  double imu_timeout = 0.025;     // [s] 10 samples at 400 Hz
  // Open-loop hover (5.2.3) and landing: velocity dead-reckoned from the IMU, leaking.
  double dead_reckoning_leak_time = 2.0;  // [s]
  double open_loop_velocity_gain = 1.0;   // [1/s] damping on the dead-reckoned velocity
  // Parallax for the VO's re-initialisation: a monocular VO builds a new map only once the
  // camera has moved (SVO, thesis 5.4: the hand wiggle at launch), and a still hover gives it
  // none. In OPEN_LOOP_HOVER the vehicle sways along world x by x(tau) = A (1 - cos(2 pi f tau)),
  // tau the time in the state; A = 0 holds still.
  double open_loop_parallax_amplitude = 0.0;  // [m]
  double open_loop_parallax_frequency = 0.5;  // [Hz]
  double landing_speed = 0.3;             // [m/s] descent rate
  double landing_rate_integral = 2.0;     // [1/s^2] integral on the descent-rate error
  double landing_leak_time = 3.0;         // [s] vertical leak of the dead-reckoned velocity
  double touchdown_accel_margin = 1.0;    // [m/s^2] measured minus thrust-predicted a_z
  double touchdown_time = 0.4;            // [s] the margin held this long = on the ground
  double landing_min_time = 1.0;          // [s] no touchdown before this long in LANDING
  double spin_up_time = 0.3;              // [s] thrust ramp at the start of LAUNCH
  StateMachineParams state_machine;
  PowerGuardParams power;
};

// Reads every parameter (names as in config/controller.yaml) with its range; throws
// common::ParamError naming a bad one.
ControllerParams loadControllerParams(common::ParamReader& reader);

struct ImuSample {
  double t = 0.0;
  common::Quat q_ES = common::quatIdentity();        // attitude filter output
  Eigen::Vector3d omega_S = Eigen::Vector3d::Zero();  // bias-corrected gyro [rad/s]
  Eigen::Vector3d accel_S = Eigen::Vector3d::Zero();  // specific force [m/s^2]
  // false: no new measurement (the attitude filter marks a rejected raw sample with
  // orientation_covariance[0] = -1 and repeats its last values): counts as a bad sample.
  bool valid = true;
};

struct Odometry {
  double t = 0.0;                                     // stamp of the estimate
  Eigen::Vector3d p_ES = Eigen::Vector3d::Zero();
  common::Quat q_ES = common::quatIdentity();
  Eigen::Vector3d v_S = Eigen::Vector3d::Zero();      // velocity in base_link (nav_msgs twist)
};

struct SetpointInput {
  double t = 0.0;  // stamp: setpoints stamped before the latest origin reset are shifted
  PositionSetpoint setpoint;
};

struct FusionInput {
  bool healthy = false;
  // The estimate is held on optical flow while the VO builds a new map (docs/flow.md): the
  // position loop sways as in OPEN_LOOP_HOVER, for the VO's parallax.
  bool parallax_wanted = false;
  std::uint32_t origin_reset_count = 0;
  Eigen::Vector3d accel_bias_S = Eigen::Vector3d::Zero();
};

struct MotorOutput {
  double t = 0.0;
  std::array<float, 4> delta{{0.f, 0.f, 0.f, 0.f}};
  bool armed = false;
};

struct ControllerDebugInfo {
  Eigen::Vector3d accel_des_E = Eigen::Vector3d::Zero();
  double thrust_des = 0.0;
  Eigen::Matrix3d R_ES_des = Eigen::Matrix3d::Identity();
  Eigen::Vector3d e_R = Eigen::Vector3d::Zero();
  Eigen::Vector3d e_Omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment_des = Eigen::Vector3d::Zero();
  double beta = 1.0;
};

struct ControllerStatusInfo {
  FlightState state = FlightState::kDisarmed;
  LedPattern led = LedPattern::kOff;
  bool estimate_healthy = false;
  bool attitude_loop = false;      // the inner loop ran on this IMU sample (motors on, sample valid)
  bool acceleration_loop = false;  // ... and the thrust is the acceleration loop's (not the spin-up ramp)
  bool position_loop = false;      // the position loop is closed on the estimate
  Eigen::Vector3d position_error_E = Eigen::Vector3d::Zero();
  Eigen::Vector3d setpoint_E = Eigen::Vector3d::Zero();  // p* in use
  std::uint32_t rejected_inputs = 0;
  std::uint32_t clamped_setpoints = 0;
  std::uint32_t origin_resets = 0;  // origin resets followed
  bool imu_failsafe = false;        // no valid IMU for imu_timeout: motors off
  std::uint32_t imu_failsafes = 0;  // times the IMU failsafe cut the motors
};

class FlightController {
 public:
  FlightController(const ControllerParams& params, const common::Airframe& airframe);

  // Retuning at run time (dynamic_reconfigure): gains only, state kept.
  void setGains(const AttitudeGains& attitude, const PositionGains& position);
  const ControllerParams& params() const { return params_; }

  // Each input returns false when it was rejected (malformed); the reason is counted in
  // rejects() and the first of each kind is to be logged by the caller.
  bool setOdometry(const Odometry& odom);
  bool setSetpoint(const SetpointInput& sp);
  bool setFusion(const FusionInput& fusion);
  // power/state: bus voltage for the thrust compensation, low battery and tether supply.
  bool setPower(const PowerInput& power);
  void setButton(bool pressed) { button_pressed_ = pressed; }
  bool buttonPressed() const { return button_pressed_; }  // the level last set
  // The arm service accepted a request (control/arming.h): the next step() takes it as one
  // short press of the button.
  void requestArm() { arm_requested_ = true; }
  // An input the caller refused (e.g. from a publisher not allowed, control/arming.h): counted
  // in rejects() and the status as the core's own rejects are, newRejectKind() set the first time.
  void refuseInput(const std::string& kind);

  // The inner loop, once per IMU sample: always returns a command for sample.t. A rejected
  // sample repeats the last safe command until no valid sample came for imu_timeout; then the
  // IMU failsafe switches the motors off and disarms.
  MotorOutput step(const ImuSample& imu);
  // The node's watchdog when no IMU sample arrives at all: t is the IMU time now (the latest
  // stamp plus the silence). Returns the command to send (motors off once imu_timeout passed).
  MotorOutput imuSilent(double t);

  const ControllerStatusInfo& status() const { return status_; }
  const ControllerDebugInfo& debug() const { return debug_; }
  const common::RejectCounter& rejects() const { return rejects_; }
  // Kind rejected by the latest input call when it was the first of its kind (to log once),
  // else "".
  const std::string& newRejectKind() const { return new_reject_kind_; }
  FlightState state() const { return machine_.state(); }
  const PositionController& positionController() const { return position_; }
  const PowerGuard& power() const { return power_; }

 private:
  void reject(const std::string& kind);
  bool estimateHealthy(double t) const;
  void onTransition(double t, const Eigen::Matrix3d& R_ES);
  void followOriginReset(double t);
  MotorOutput idle(double t);
  MotorOutput withoutImu(double t);  // a rejected or missing sample at time t
  PositionSetpoint setpointAt(double t) const;  // the latest setpoint carried forward to t

  // The stages of step(), in order.
  static std::optional<std::string> imuValueFault(const ImuSample& imu);  // the reject kind
  Eigen::Vector3d worldAcceleration(const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& accel_S, double dt);
  void deadReckon(double dt, const Eigen::Vector3d& a_E, bool healthy);  // open-loop velocity
  bool touchdown(double t);
  void updateStatus(FlightState state, bool healthy);
  MotorOutput motorsOffOutput(double t);
  Eigen::Vector3d closedLoopAcceleration(double t, double dt, FlightState state);  // a* of the position loop
  Eigen::Vector3d openLoopAcceleration(double t, double dt, FlightState state);    // a* without position (5.2.3)
  MotorOutput innerLoop(double t, const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& omega_S,
                        const Eigen::Vector3d& a_des, FlightState state);

  ControllerParams params_;
  common::Airframe airframe_;
  MotorMixer mixer_;
  PositionController position_;
  DesiredRateFilter rate_filter_;
  FlightStateMachine machine_;
  PowerGuard power_;
  AccelerationLimits accel_limits_;
  double g_;

  // Latest inputs.
  Odometry odom_;
  bool have_odom_ = false;
  FusionInput fusion_;
  bool have_fusion_ = false;
  bool button_pressed_ = false;
  bool arm_requested_ = false;
  SetpointInput setpoint_;
  bool have_setpoint_ = false;
  std::optional<double> setpoint_received_at_;  // IMU time of the last accepted setpoint

  // Estimate predicted to the IMU time (5.2.4) and dead-reckoned velocity for open loop.
  EstimatePredictor predictor_;
  std::optional<double> t_imu_;  // stamp of the latest valid IMU sample
  Eigen::Vector3d v_dr_E_ = Eigen::Vector3d::Zero();
  common::LowPass<Eigen::Vector3d> accel_filter_;  // measured a_E for the k'_a feedback

  // Re-origin (thesis 5.2.2).
  std::uint32_t origin_count_ = 0;
  bool origin_pending_ = false;      // count changed, waiting for the new-frame /odom
  bool origin_continuous_ = false;   // the reset happened while the loop was closed
  Eigen::Vector3d origin_error_E_ = Eigen::Vector3d::Zero();  // p - p* kept across the reset
  Eigen::Vector3d origin_shift_E_ = Eigen::Vector3d::Zero();
  std::optional<double> origin_reset_t_;  // IMU time of the latest reset
  std::optional<double> parallax_since_;  // IMU time the closed-loop parallax sway began
  bool reanchor_ = false;            // hold the current position when the estimate returns

  // Setpoint of the position loop.
  PositionSetpoint hold_;
  bool limited_prev_ = false;
  std::optional<double> touchdown_since_;  // the touchdown signature holds since
  double landing_integral_ = 0.0;
  std::optional<double> fault_t_;  // time of the latest NaN odom or fusion state
  double thrust_cmd_prev_ = 0.0;
  Eigen::Vector3d z_b_prev_ = Eigen::Vector3d::UnitZ();
  MotorOutput last_safe_;
  bool imu_failsafe_ = false;

  common::RejectCounter rejects_;
  common::ForwardJumpGuard imu_jump_, odom_jump_;  // one far-future stamp must not lock a stream out
  std::string new_reject_kind_;
  ControllerStatusInfo status_;
  ControllerDebugInfo debug_;
};

}  // namespace control
}  // namespace monoquad
