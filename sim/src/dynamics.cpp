#include "monoquad/sim/dynamics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <btBulletDynamicsCommon.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "monoquad/common/constants.h"
#include "monoquad/common/rotation.h"

namespace monoquad {
namespace sim {

namespace {

btVector3 toBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d fromBt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btTransform toBt(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), toBt(p));
}

// A manifold point closer than this counts as touching [m]; contact ends only when every
// point is further than kContactEnd (hysteresis against resting-contact jitter).
constexpr double kContactBegin = 0.002;
constexpr double kContactEnd = 0.01;

}  // namespace

DynamicsParams DynamicsParams::fromParams(common::ParamReader& reader) {
  using common::Range;
  DynamicsParams p;
  p.rate = reader.getInt("rate", p.rate, Range::closed(100, 100000));
  const auto drag = reader.getDoubleList("linear_drag", {p.linear_drag.x(), p.linear_drag.y(), p.linear_drag.z()},
                                         3, Range::nonNegative());
  p.linear_drag = Eigen::Vector3d(drag[0], drag[1], drag[2]);
  p.rotor_drag = reader.getDouble("rotor_drag", p.rotor_drag, Range::nonNegative());
  p.ground_effect = reader.getBool("ground_effect", p.ground_effect);
  p.rotor_radius = reader.getDouble("rotor_radius", p.rotor_radius, Range::positive());
  p.friction = reader.getDouble("friction", p.friction, Range::closed(0.0, 10.0));
  p.restitution = reader.getDouble("restitution", p.restitution, Range::unit());
  p.crash_speed = reader.getDouble("crash_speed", p.crash_speed, Range::positive());
  p.crash_tilt = reader.getDouble("crash_tilt_deg", p.crash_tilt * common::kRadToDeg,
                                  Range::closed(1.0, 180.0)) * common::kDegToRad;
  return p;
}

Eigen::Vector3d collisionBoxFromUrdf(const std::string& urdf_path) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model) throw common::AirframeError("cannot read or parse URDF '" + urdf_path + "'");
  auto base = model->getLink("base_link");
  if (!base || !base->collision || !base->collision->geometry ||
      base->collision->geometry->type != urdf::Geometry::BOX) {
    throw common::AirframeError("URDF '" + urdf_path + "': base_link needs a <collision> <box>");
  }
  const auto box = std::dynamic_pointer_cast<urdf::Box>(base->collision->geometry);
  return Eigen::Vector3d(box->dim.x, box->dim.y, box->dim.z);
}

double groundEffectGain(double z, double rotor_radius) {
  const double ratio = rotor_radius / (4.0 * std::max(z, 0.5 * rotor_radius));
  return 1.0 / (1.0 - ratio * ratio);
}

double hoverDelta(const common::Airframe& airframe) {
  return airframe.propulsion.deltaForThrust(airframe.weight(common::kGravity) / 4.0);  // thesis (3.37)
}

struct QuadDynamics::Bullet {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btStaticPlaneShape ground_shape{btVector3(0, 0, 1), 0};
  btBoxShape body_shape;
  std::unique_ptr<btRigidBody> ground;
  std::unique_ptr<btRigidBody> body;

  explicit Bullet(const Eigen::Vector3d& half_extents) : body_shape(toBt(half_extents)) {}
  ~Bullet() {
    if (body) world.removeRigidBody(body.get());
    if (ground) world.removeRigidBody(ground.get());
  }
};

QuadDynamics::QuadDynamics(const common::Airframe& airframe, const DynamicsParams& params)
    : airframe_(airframe), params_(params), motors_(airframe.propulsion) {
  const Eigen::Matrix3d& J = airframe.J_S;
  const double off_diagonal = J(0, 1) * J(0, 1) + J(0, 2) * J(0, 2) + J(1, 2) * J(1, 2);
  if (off_diagonal > 1e-12 * J.squaredNorm()) {
    throw common::AirframeError("simulator: the base_link inertia must be diagonal (thesis (3.28))");
  }
  if (airframe.p_B_com.norm() > 1e-9) {
    throw common::AirframeError("simulator: the centre of mass must be at the base_link origin");
  }
  bullet_ = std::make_unique<Bullet>(0.5 * params.collision_box);
  bullet_->world.setGravity(btVector3(0, 0, -common::kGravity));

  btRigidBody::btRigidBodyConstructionInfo ground_info(0.0, nullptr, &bullet_->ground_shape);
  ground_info.m_friction = params.friction;
  ground_info.m_restitution = params.restitution;
  bullet_->ground = std::make_unique<btRigidBody>(ground_info);
  bullet_->world.addRigidBody(bullet_->ground.get());

  btRigidBody::btRigidBodyConstructionInfo body_info(airframe.mass, nullptr, &bullet_->body_shape,
                                                     btVector3(J(0, 0), J(1, 1), J(2, 2)));
  body_info.m_friction = params.friction;
  body_info.m_restitution = params.restitution;
  body_info.m_linearDamping = 0.0;   // drag is modelled explicitly
  body_info.m_angularDamping = 0.0;
  bullet_->body = std::make_unique<btRigidBody>(body_info);
  // A hovering body must never sleep: a sleeping body ignores thrust.
  bullet_->body->setActivationState(DISABLE_DEACTIVATION);
  bullet_->world.addRigidBody(bullet_->body.get());
  reset(KinematicState{});
}

QuadDynamics::~QuadDynamics() = default;

void QuadDynamics::reset(const KinematicState& state, const RotorArray& delta) {
  motors_.reset(delta);
  command_ = delta;
  steps_ = 0;
  in_contact_ = false;
  crashed_ = false;
  contact_event_.reset();
  setBodyState(state);
}

void QuadDynamics::setBodyState(const KinematicState& s) {
  btRigidBody& body = *bullet_->body;
  const Eigen::Quaterniond q = s.q_ES.normalized();
  body.setWorldTransform(toBt(s.p_ES, q));
  body.setInterpolationWorldTransform(body.getWorldTransform());
  body.setLinearVelocity(toBt(s.v_ES));
  body.setAngularVelocity(toBt(q * s.omega_S));
  body.setInterpolationLinearVelocity(toBt(s.v_ES));
  body.setInterpolationAngularVelocity(toBt(q * s.omega_S));
  body.clearForces();
  state_.p_ES = s.p_ES;
  state_.v_ES = s.v_ES;
  state_.q_ES = q;
  state_.omega_S = s.omega_S;
  // The hand's specific force: R^T (a - g_E), g_E = (0, 0, -g).
  state_.f_S = q.conjugate() * (s.a_ES + Eigen::Vector3d(0.0, 0.0, common::kGravity));
  state_.alpha_S.setZero();
}

void QuadDynamics::readBodyState() {
  const btRigidBody& body = *bullet_->body;
  const btTransform& T = body.getWorldTransform();
  const btQuaternion q = T.getRotation();
  state_.p_ES = fromBt(T.getOrigin());
  state_.q_ES = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  state_.v_ES = fromBt(body.getLinearVelocity());
  state_.omega_S = state_.q_ES.conjugate() * fromBt(body.getAngularVelocity());
}

void QuadDynamics::step(const KinematicState* hand) {
  contact_event_.reset();
  const double dt = this->dt();
  // Thrust at the middle of the step: the lag state is then second-order accurate over it.
  MotorModel midpoint = motors_;
  midpoint.step(command_, 0.5 * dt);
  RotorArray T = midpoint.thrusts();  // thesis (3.16)
  for (int i = 0; i < 4; ++i) T[i] *= thrust_gain_[i];
  motors_.step(command_, dt);
  ++steps_;

  if (hand) {  // held: thrust ignored, the body is where the hand is
    setBodyState(*hand);
    return;
  }

  // Body attitude at the middle of the step (forces are held constant over it in world axes).
  const Eigen::Matrix3d R_ES = common::expSO3(0.5 * dt * (state_.q_ES * state_.omega_S)) *
                               state_.q_ES.toRotationMatrix();
  if (params_.ground_effect) {
    for (int i = 0; i < 4; ++i) {
      const double z_rotor = (state_.p_ES + R_ES * airframe_.rotors[i].p_BR).z();
      T[i] *= groundEffectGain(z_rotor, params_.rotor_radius);
    }
  }
  const Eigen::Vector4d T_vec(T[0], T[1], T[2], T[3]);
  const double T_total = T_vec.sum();                                  // thesis (3.20)
  const Eigen::Vector3d F_thrust_S(0.0, 0.0, T_total);                 // thesis (3.19), body axes
  const Eigen::Vector3d M_S = airframe_.momentMatrix() * T_vec;        // thesis (3.22) to (3.25)
  const Eigen::Vector3d v_air_S = R_ES.transpose() * (state_.v_ES - v_wind_E_);
  const Eigen::Vector3d F_drag_S = -params_.linear_drag.cwiseProduct(v_air_S) -
                                   params_.rotor_drag * T_total * Eigen::Vector3d(v_air_S.x(), v_air_S.y(), 0.0);
  const Eigen::Vector3d F_body_S = F_thrust_S + F_drag_S;

  btRigidBody& body = *bullet_->body;
  body.clearForces();  // forces are re-applied every step
  // thesis (3.21), (3.26): gravity (3.18) is Bullet's; thrust and drag rotated into world.
  body.applyCentralForce(toBt(R_ES * F_body_S + F_push_E_));
  // thesis (3.27) with the gyroscopic term Omega x J Omega (Bullet's implicit gyroscopic force),
  // which (3.27) omits.
  body.applyTorque(toBt(R_ES * M_S));
  const double normal_speed_before = -state_.v_ES.z();
  const Eigen::Vector3d p0 = state_.p_ES, v0 = state_.v_ES, w0_E = state_.q_ES * state_.omega_S;
  const Eigen::Quaterniond q0 = state_.q_ES;
  bullet_->world.stepSimulation(dt, 0);  // exactly one internal step of dt

  readBodyState();
  if (nearestContactDistance() > kContactEnd) {
    // Free flight: Bullet's semi-implicit Euler moves the pose with the end-of-step velocities
    // (first order: 0.1 deg off after 2 s at 200 deg/s). Replace the pose with the trapezoidal
    // update, second order; the velocities stay Bullet's. In contact Bullet's pose stands (its
    // solver corrects penetration through it).
    const Eigen::Vector3d w1_E = state_.q_ES * state_.omega_S;
    const Eigen::Vector3d phi = 0.5 * dt * (w0_E + w1_E);
    const double angle = phi.norm();
    const Eigen::Quaterniond dq =
        angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle)) : Eigen::Quaterniond::Identity();
    state_.q_ES = (dq * q0).normalized();
    state_.p_ES = p0 + 0.5 * dt * (v0 + state_.v_ES);
    state_.omega_S = state_.q_ES.conjugate() * w1_E;
    body.setWorldTransform(toBt(state_.p_ES, state_.q_ES));
    body.setInterpolationWorldTransform(body.getWorldTransform());
  }
  const Eigen::Vector3d omega = state_.omega_S;
  state_.f_S = F_body_S / airframe_.mass +
               state_.q_ES.conjugate() * ((F_push_E_ + contactForceW()) / airframe_.mass);
  state_.alpha_S = airframe_.J_S.inverse() * (M_S - omega.cross(airframe_.J_S * omega));
  detectContact(normal_speed_before);
}

Eigen::Vector3d QuadDynamics::contactForceW() const {
  // Force of the ground on the body from the impulses the solver applied in the last step.
  Eigen::Vector3d impulse = Eigen::Vector3d::Zero();
  btCollisionDispatcher& dispatcher = bullet_->dispatcher;
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    const double sign = manifold->getBody0() == bullet_->body.get() ? 1.0 : -1.0;
    for (int i = 0; i < manifold->getNumContacts(); ++i) {
      const btManifoldPoint& pt = manifold->getContactPoint(i);
      impulse += sign * (fromBt(pt.m_normalWorldOnB) * pt.m_appliedImpulse +
                         fromBt(pt.m_lateralFrictionDir1) * pt.m_appliedImpulseLateral1 +
                         fromBt(pt.m_lateralFrictionDir2) * pt.m_appliedImpulseLateral2);
    }
  }
  return impulse / dt();
}

double QuadDynamics::nearestContactDistance() const {
  double min_distance = std::numeric_limits<double>::infinity();
  btCollisionDispatcher& dispatcher = bullet_->dispatcher;
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    for (int i = 0; i < manifold->getNumContacts(); ++i) {
      min_distance = std::min(min_distance, static_cast<double>(manifold->getContactPoint(i).getDistance()));
    }
  }
  return min_distance;
}

void QuadDynamics::detectContact(double normal_speed_before) {
  const double min_distance = nearestContactDistance();
  const double tilt = std::acos(std::clamp(state_.q_ES.toRotationMatrix()(2, 2), -1.0, 1.0));
  ContactEvent e;
  e.t = time();
  e.tilt = tilt;
  e.p_ES = state_.p_ES;
  if (!in_contact_ && min_distance < kContactBegin) {
    in_contact_ = true;
    e.impact_speed = std::max(normal_speed_before, 0.0);
    const bool crash = normal_speed_before > params_.crash_speed || tilt > params_.crash_tilt;
    e.type = crash ? ContactEvent::Type::kCrash : ContactEvent::Type::kTouchdown;
    crashed_ = crashed_ || crash;
    contact_event_ = e;
  } else if (in_contact_ && !crashed_ && tilt > params_.crash_tilt) {  // tipped over on the ground
    crashed_ = true;
    e.type = ContactEvent::Type::kCrash;
    contact_event_ = e;
  } else if (in_contact_ && min_distance > kContactEnd) {
    in_contact_ = false;
    e.type = ContactEvent::Type::kLiftoff;
    contact_event_ = e;
  }
}

}  // namespace sim
}  // namespace monoquad
