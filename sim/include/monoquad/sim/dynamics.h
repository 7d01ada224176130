// Rigid-body dynamics of the quadrotor on Bullet (thesis 3.3): one btRigidBody with the mass
// and inertia of the URDF over a static ground plane, driven by the rotor model, drag, wind,
// ground effect and scripted pushes; or held kinematically by the scripted hand.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/common/airframe.h"
#include "monoquad/common/constants.h"
#include "monoquad/common/params.h"
#include "monoquad/sim/motor_model.h"
#include "monoquad/sim/trajectory.h"

namespace monoquad {
namespace sim {

struct DynamicsParams {
  int rate = 1000;  // physics steps per second [Hz]
  // Body-axis linear drag F_S = -diag(linear_drag) v_air_S [N/(m/s)].
  Eigen::Vector3d linear_drag = Eigen::Vector3d(0.05, 0.05, 0.10);
  // Rotor (induced) drag in the rotor plane: F_S = -rotor_drag T_total v_air_S,xy [1/(m/s)].
  double rotor_drag = 0.02;
  bool ground_effect = true;   // Cheeseman-Bennett thrust gain near the ground
  double rotor_radius = 0.0635;  // [m] for the ground effect
  Eigen::Vector3d collision_box = Eigen::Vector3d(0.18, 0.18, 0.05);  // [m], from the URDF
  double friction = 0.8;
  double restitution = 0.1;
  double crash_speed = 2.0;  // [m/s] contact faster than this along the normal is a crash
  double crash_tilt = 60.0 * common::kDegToRad;  // [rad] contact tilted more: crash

  // Reads rate, linear_drag, rotor_drag, ground_effect, rotor_radius, friction, restitution,
  // crash_speed, crash_tilt_deg. collision_box is not a parameter: see collisionBoxFromUrdf.
  static DynamicsParams fromParams(common::ParamReader& reader);
};

// Size [m] of the <box> collision geometry of base_link in the URDF; throws
// common::AirframeError when the file or the box is missing.
Eigen::Vector3d collisionBoxFromUrdf(const std::string& urdf_path);

// State of base_link in world at the end of the last step.
struct BodyState {
  Eigen::Vector3d p_ES = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ES = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ES = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_S = Eigen::Vector3d::Zero();  // body rates [rad/s]
  // Specific force (F_total - F_gravity) / m in body axes over the last step [m/s^2]: what an
  // ideal accelerometer at the CoM measures (+g on z at rest).
  Eigen::Vector3d f_S = Eigen::Vector3d::Zero();
  // Angular acceleration over the last step in body axes [rad/s^2] (lever-arm effects).
  Eigen::Vector3d alpha_S = Eigen::Vector3d::Zero();
};

struct ContactEvent {
  enum class Type { kLiftoff, kTouchdown, kCrash };
  Type type = Type::kTouchdown;
  double t = 0.0;             // [s]
  double impact_speed = 0.0;  // [m/s] along the contact normal when contact began
  double tilt = 0.0;          // [rad]
  Eigen::Vector3d p_ES = Eigen::Vector3d::Zero();
};

class QuadDynamics {
 public:
  // Throws common::AirframeError when the airframe is outside what the model supports
  // (inertia not diagonal, CoM away from the base_link origin).
  QuadDynamics(const common::Airframe& airframe, const DynamicsParams& params);
  ~QuadDynamics();
  QuadDynamics(const QuadDynamics&) = delete;
  QuadDynamics& operator=(const QuadDynamics&) = delete;

  double dt() const { return 1.0 / params_.rate; }
  const DynamicsParams& params() const { return params_; }
  const common::Airframe& airframe() const { return airframe_; }

  // Puts the body at a state (free) and the rotors at a steady command.
  void reset(const KinematicState& state, const RotorArray& delta = RotorArray{});

  void setCommand(const RotorArray& delta) { command_ = delta; }
  void setExternalForce(const Eigen::Vector3d& F_E) { F_push_E_ = F_E; }  // [N], at the CoM
  void setWind(const Eigen::Vector3d& v_wind_E) { v_wind_E_ = v_wind_E; }  // [m/s]
  // Factor on each rotor's thrust (and its drag torque): a damaged propeller or weak motor.
  void setThrustGain(const RotorArray& gain) { thrust_gain_ = gain; }

  // Advances one physics step of dt(). With `hand` the body is held: it is put at the hand's
  // state at the end of the step and the thrust is ignored (the rotors still follow the
  // command). Without it the body flies freely from where it is, so letting go of a held body
  // continues its pose, velocity and rate (the hand-over is continuous).
  void step(const KinematicState* hand = nullptr);

  const BodyState& state() const { return state_; }
  RotorArray thrusts() const { return motors_.thrusts(); }
  const MotorModel& motors() const { return motors_; }
  bool inContact() const { return in_contact_; }
  bool crashed() const { return crashed_; }
  // Contact change during the last step, if any.
  const std::optional<ContactEvent>& contactEvent() const { return contact_event_; }
  double time() const { return static_cast<double>(steps_) / params_.rate; }
  std::uint64_t steps() const { return steps_; }

 private:
  struct Bullet;
  void setBodyState(const KinematicState& s);
  void readBodyState();
  Eigen::Vector3d contactForceW() const;
  double nearestContactDistance() const;  // [m], +inf without contact points
  void detectContact(double normal_speed_before);

  common::Airframe airframe_;
  DynamicsParams params_;
  MotorModel motors_;
  std::unique_ptr<Bullet> bullet_;
  RotorArray command_{};
  RotorArray thrust_gain_{1.0, 1.0, 1.0, 1.0};
  Eigen::Vector3d F_push_E_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_wind_E_ = Eigen::Vector3d::Zero();
  BodyState state_;
  std::uint64_t steps_ = 0;
  bool in_contact_ = false;
  bool crashed_ = false;
  std::optional<ContactEvent> contact_event_;
};

// Per-rotor thrust gain of the ground effect at rotor height z above the ground [m]
// (Cheeseman-Bennett, T / T_inf = 1 / (1 - (R / 4z)^2)), capped at z = R / 2.
double groundEffectGain(double z, double rotor_radius);

// Rotor delta at which the four rotors together carry the weight (thesis (3.37) with
// T = m g / 4).
double hoverDelta(const common::Airframe& airframe);

}  // namespace sim
}  // namespace monoquad
