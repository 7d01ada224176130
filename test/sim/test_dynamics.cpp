// Physics of the simulator: free fall, hover, open-loop response against an independent RK4
// integration of the same equations, motor lag, ground contact, hold and hand-over.
#include <cmath>

#include <gtest/gtest.h>

#include "monoquad/common/constants.h"
#include "monoquad/sim/dynamics.h"
#include "sim_test_util.h"

namespace monoquad {
namespace sim {
namespace {

using common::kGravity;

KinematicState at(const Eigen::Vector3d& p) {
  KinematicState s;
  s.p_ES = p;
  return s;
}

TEST(Dynamics, FreeFallMatchesGravity) {
  DynamicsParams params = testing::dynamicsParams();
  params.linear_drag.setZero();
  QuadDynamics dyn(testing::airframe(), params);
  dyn.reset(at({0, 0, 30.0}));
  const int n = 2 * params.rate;
  for (int i = 0; i < n; ++i) dyn.step();
  const double t = dyn.time();
  EXPECT_NEAR(-dyn.state().v_ES.z() / t, kGravity, 1e-3 * kGravity);
  EXPECT_NEAR(2.0 * (30.0 - dyn.state().p_ES.z()) / (t * t), kGravity, 1e-3 * kGravity);
  // An accelerometer in free fall reads nothing.
  EXPECT_LT(dyn.state().f_S.norm(), 1e-9);
  EXPECT_LT(dyn.state().p_ES.head<2>().norm(), 1e-12);
}

TEST(Dynamics, HoverDeltaHolds) {
  const common::Airframe a = testing::airframe();
  QuadDynamics dyn(a, testing::dynamicsParams());
  const double d = hoverDelta(a);
  EXPECT_NEAR(4.0 * a.propulsion.thrust(d), a.mass * kGravity, 1e-9);
  dyn.reset(at({0, 0, 2.0}), {d, d, d, d});
  for (int i = 0; i < 1000; ++i) dyn.step();
  // Net vertical acceleration over 1 s (ground effect at 2 m included).
  EXPECT_LT(std::abs(dyn.state().v_ES.z() / dyn.time()), 0.01);
  EXPECT_NEAR(dyn.state().f_S.z(), kGravity, 0.01);
  EXPECT_LT(dyn.state().omega_S.norm(), 1e-9);
  EXPECT_LT(std::abs(dyn.state().p_ES.z() - 2.0), 0.005);
}

// The model of dynamics.cpp written independently: state x = [p, v, q, omega, delta_eff].
struct Rk4Model {
  common::Airframe a;
  DynamicsParams p;
  struct X {
    Eigen::Vector3d p, v;
    Eigen::Quaterniond q;
    Eigen::Vector3d w;
    Eigen::Vector4d d;
  };
  X derivative(const X& x, const Eigen::Vector4d& cmd) const {
    Eigen::Vector4d T;
    for (int i = 0; i < 4; ++i) T(i) = a.propulsion.thrust(x.d(i));
    const Eigen::Matrix3d R = x.q.normalized().toRotationMatrix();
    const Eigen::Vector3d v_S = R.transpose() * x.v;
    const Eigen::Vector3d F_S = Eigen::Vector3d(0, 0, T.sum()) - p.linear_drag.cwiseProduct(v_S) -
                                p.rotor_drag * T.sum() * Eigen::Vector3d(v_S.x(), v_S.y(), 0);
    // Moments by hand from the geometry: roll = y T, pitch = -x T, yaw = -spin c_Q T.
    Eigen::Vector3d M = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      M += Eigen::Vector3d(a.rotors[i].p_BR.y(), -a.rotors[i].p_BR.x(), -a.rotors[i].spin * a.propulsion.c_Q) * T(i);
    }
    X dx;
    dx.p = x.v;
    dx.v = R * F_S / a.mass - Eigen::Vector3d(0, 0, kGravity);
    const Eigen::Quaterniond wq(0, x.w.x(), x.w.y(), x.w.z());
    dx.q.coeffs() = 0.5 * (x.q * wq).coeffs();
    dx.w = a.J_S.inverse() * (M - x.w.cross(a.J_S * x.w));
    dx.d = (cmd - x.d) / a.propulsion.motor_time_constant;
    return dx;
  }
  static X add(const X& x, const X& dx, double h) {
    X y;
    y.p = x.p + h * dx.p;
    y.v = x.v + h * dx.v;
    y.q.coeffs() = x.q.coeffs() + h * dx.q.coeffs();
    y.w = x.w + h * dx.w;
    y.d = x.d + h * dx.d;
    return y;
  }
  X step(const X& x, const Eigen::Vector4d& cmd, double h) const {
    const X k1 = derivative(x, cmd), k2 = derivative(add(x, k1, h / 2), cmd);
    const X k3 = derivative(add(x, k2, h / 2), cmd), k4 = derivative(add(x, k3, h), cmd);
    X y = x;
    y.p += h / 6 * (k1.p + 2 * k2.p + 2 * k3.p + k4.p);
    y.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
    y.q.coeffs() += h / 6 * (k1.q.coeffs() + 2 * k2.q.coeffs() + 2 * k3.q.coeffs() + k4.q.coeffs());
    y.q.normalize();
    y.w += h / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
    y.d += h / 6 * (k1.d + 2 * k2.d + 2 * k3.d + k4.d);
    return y;
  }
};

// A motor sequence that climbs, rolls, pitches and yaws: around 10 deg of tilt, over 1 m/s and
// 100 deg/s of rate — far from hover.
Eigen::Vector4d motorSequence(double t, double hover) {
  const double up = 0.04, roll = 0.01, pitch = 0.008, yaw = 0.05;
  Eigen::Vector4d d = Eigen::Vector4d::Constant(hover);
  if (t < 0.4) d.array() += up;                                                           // climb
  else if (t < 0.55) d += roll * Eigen::Vector4d(1, -1, -1, 1);                          // roll +
  else if (t < 0.70) d -= roll * Eigen::Vector4d(1, -1, -1, 1);                          // roll back
  else if (t < 0.85) d += pitch * Eigen::Vector4d(-1, -1, 1, 1);                         // pitch +
  else if (t < 1.0) d -= pitch * Eigen::Vector4d(-1, -1, 1, 1);
  else if (t < 1.5) d += yaw * Eigen::Vector4d(1, -1, 1, -1);                           // yaw
  else d.array() -= 0.02;                                                                // descend
  return d;
}

TEST(Dynamics, OpenLoopMatchesRk4) {
  const common::Airframe a = testing::airframe();
  DynamicsParams params = testing::dynamicsParams();
  params.ground_effect = false;
  QuadDynamics dyn(a, params);
  const double hover = hoverDelta(a);
  KinematicState s0 = at({0, 0, 3.0});
  s0.v_ES = Eigen::Vector3d(0.5, -0.3, 0.0);
  dyn.reset(s0, {hover, hover, hover, hover});
  Rk4Model model{a, params};
  Rk4Model::X x{s0.p_ES, s0.v_ES, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector4d::Constant(hover)};

  double max_pos_err = 0, max_att_err = 0, max_tilt = 0, max_rate = 0, max_speed = 0;
  const int substeps = 10;  // RK4 at 10 kHz, the command held over each 1 ms physics step
  for (int k = 0; k < 2 * params.rate; ++k) {
    const Eigen::Vector4d cmd = motorSequence(dyn.time(), hover);
    dyn.setCommand({cmd(0), cmd(1), cmd(2), cmd(3)});
    dyn.step();
    for (int j = 0; j < substeps; ++j) x = model.step(x, cmd, dyn.dt() / substeps);
    max_pos_err = std::max(max_pos_err, (dyn.state().p_ES - x.p).norm());
    max_att_err = std::max(max_att_err, dyn.state().q_ES.angularDistance(x.q));
    max_tilt = std::max(max_tilt, std::acos(std::min(1.0, x.q.toRotationMatrix()(2, 2))));
    max_rate = std::max(max_rate, x.w.norm());
    max_speed = std::max(max_speed, x.v.norm());
  }
  std::printf("open loop vs RK4 over 2 s: max position error %.3f mm, attitude error %.4f deg "
              "(tilt up to %.1f deg, rate %.0f deg/s, speed %.2f m/s)\n",
              1e3 * max_pos_err, max_att_err * common::kRadToDeg, max_tilt * common::kRadToDeg,
              max_rate * common::kRadToDeg, max_speed);
  EXPECT_GT(max_tilt, 5.0 * common::kDegToRad);
  EXPECT_GT(max_rate, 60.0 * common::kDegToRad);
  EXPECT_LT(max_pos_err, 0.005);
  EXPECT_LT(max_att_err, 0.05 * common::kDegToRad);
}

TEST(Dynamics, PushAndWindActOnTheBody) {
  const common::Airframe a = testing::airframe();
  const DynamicsParams params = testing::dynamicsParams();
  const double d = hoverDelta(a);
  QuadDynamics dyn(a, params);
  dyn.reset(at({0, 0, 3.0}), {d, d, d, d});
  dyn.setExternalForce(Eigen::Vector3d(-1.2, 0.0, 0.0));  // the pull of thesis 5.3.3
  dyn.step();
  EXPECT_NEAR(dyn.state().f_S.x(), -1.2 / a.mass, 1e-6);  // the accelerometer feels the pull
  for (int i = 1; i < 500; ++i) dyn.step();
  // 0.5 s of the pull against body and rotor drag c = linear_drag + rotor_drag T_total:
  // v = -(F / c) (1 - exp(-c t / m)).
  const double c = params.linear_drag.x() + params.rotor_drag * a.mass * kGravity;
  EXPECT_NEAR(dyn.state().v_ES.x(), -1.2 / c * (1.0 - std::exp(-c * 0.5 / a.mass)), 1e-3);

  QuadDynamics windy(a, params);
  windy.reset(at({0, 0, 3.0}), {d, d, d, d});
  windy.setWind(Eigen::Vector3d(0.0, 1.0, 0.0));
  windy.step();
  // Air moving +y past a body at rest: body drag plus rotor drag push it along +y.
  const double expected = (params.linear_drag.y() + params.rotor_drag * a.mass * kGravity) / a.mass;
  EXPECT_NEAR(windy.state().v_ES.y() / windy.dt(), expected, 0.02 * expected);
  EXPECT_NEAR(windy.state().f_S.y(), expected, 0.02 * expected);
}

TEST(MotorModel, FirstOrderLag) {
  common::Propulsion prop = testing::airframe().propulsion;
  MotorModel m(prop);
  m.reset({0.2, 0.2, 0.2, 0.2});
  const double tau = prop.motor_time_constant;
  const int n = 1000;
  for (int i = 0; i < n; ++i) m.step({0.8, 0.2, 0.2, 0.2}, tau / n);
  EXPECT_NEAR(m.effectiveDelta()[0], 0.2 + 0.6 * (1.0 - std::exp(-1.0)), 1e-9);
  EXPECT_DOUBLE_EQ(m.effectiveDelta()[1], 0.2);
  EXPECT_NEAR(m.thrusts()[0], prop.thrust(m.effectiveDelta()[0]), 1e-12);
  EXPECT_NEAR(prop.thrust(1.0), 5.1, 0.01);  // 520 g per rotor, thesis 5.1.2
  EXPECT_EQ(prop.thrust(0.5 * prop.c_o), 0.0);
}

TEST(MotorCommandGate, RejectsBadInputAndTimesOut) {
  MotorCommandGate gate(0.1);
  EXPECT_EQ(gate.at(0.0), RotorArray{});
  EXPECT_EQ(gate.submit(0.0, {0.5, 0.5, 0.5, 0.5}, true), MotorCommandGate::Result::kAccepted);
  EXPECT_EQ(gate.submit(0.01, {std::nan(""), 0.5, 0.5, 0.5}, true), MotorCommandGate::Result::kRejected);
  EXPECT_EQ(gate.submit(0.02, {0.5, 1.5, 0.5, 0.5}, true), MotorCommandGate::Result::kRejected);
  EXPECT_EQ(gate.submit(0.03, {0.5, -0.1, 0.5, 0.5}, true), MotorCommandGate::Result::kRejected);
  EXPECT_EQ(gate.submit(0.04, {0.5, INFINITY, 0.5, 0.5}, true), MotorCommandGate::Result::kRejected);
  EXPECT_EQ(gate.at(0.09)[1], 0.5);  // the last valid command stays
  EXPECT_EQ(gate.at(0.11), RotorArray{});
  EXPECT_EQ(gate.timeouts(), 1u);
  gate.submit(0.2, {0.6, 0.6, 0.6, 0.6}, true);
  EXPECT_EQ(gate.submit(0.21, {0.6, 0.6, 0.6, 0.6}, false), MotorCommandGate::Result::kDisarmed);
  EXPECT_EQ(gate.at(0.21), RotorArray{});  // disarm stops at once
  EXPECT_EQ(gate.submit(0.22, {std::nan(""), 0, 0, 0}, false), MotorCommandGate::Result::kRejected);
}

TEST(Dynamics, GroundEffectGain) {
  EXPECT_NEAR(groundEffectGain(1.0, 0.0635), 1.0, 3e-4);
  EXPECT_GT(groundEffectGain(0.05, 0.0635), 1.1);
  EXPECT_DOUBLE_EQ(groundEffectGain(0.0, 0.0635), groundEffectGain(0.5 * 0.0635, 0.0635));
}

TEST(Dynamics, RestsOnGroundMeasuresGravityAndNeverSleeps) {
  const common::Airframe a = testing::airframe();
  const DynamicsParams params = testing::dynamicsParams();
  QuadDynamics dyn(a, params);
  const double half_height = 0.5 * params.collision_box.z();
  dyn.reset(at({0, 0, half_height + 0.05}));
  bool touched = false;
  Eigen::Vector3d f_sum = Eigen::Vector3d::Zero();
  int n_sum = 0;
  for (int i = 0; i < 4000; ++i) {  // 4 s: past Bullet's 2 s sleep timer
    dyn.step();
    if (dyn.contactEvent()) {
      EXPECT_EQ(dyn.contactEvent()->type, ContactEvent::Type::kTouchdown);
      EXPECT_NEAR(dyn.contactEvent()->impact_speed, std::sqrt(2 * kGravity * 0.05), 0.05);
      EXPECT_FALSE(touched);
      touched = true;
    }
    if (i >= 1000) {
      f_sum += dyn.state().f_S;
      ++n_sum;
    }
  }
  EXPECT_TRUE(touched);
  EXPECT_TRUE(dyn.inContact());
  EXPECT_NEAR(dyn.state().p_ES.z(), half_height, 0.005);
  EXPECT_LT((f_sum / n_sum - Eigen::Vector3d(0, 0, kGravity)).norm(), 0.05);
  // Thrust above weight after resting must lift it off (a sleeping body would not move).
  const double d = a.propulsion.deltaForThrust(0.4 * a.mass * kGravity);
  dyn.setCommand({d, d, d, d});
  bool lifted = false;
  for (int i = 0; i < 1000; ++i) {
    dyn.step();
    lifted = lifted || (dyn.contactEvent() && dyn.contactEvent()->type == ContactEvent::Type::kLiftoff);
  }
  EXPECT_TRUE(lifted);
  EXPECT_GT(dyn.state().p_ES.z(), half_height + 0.3);
  EXPECT_FALSE(dyn.crashed());
}

TEST(Dynamics, FastImpactIsACrash) {
  QuadDynamics dyn(testing::airframe(), testing::dynamicsParams());
  dyn.reset(at({0, 0, 1.0}));
  bool crashed = false;
  for (int i = 0; i < 1500; ++i) {
    dyn.step();
    if (dyn.contactEvent() && dyn.contactEvent()->type == ContactEvent::Type::kCrash) {
      crashed = true;
      EXPECT_GT(dyn.contactEvent()->impact_speed, 3.5);
    }
  }
  EXPECT_TRUE(crashed);
  EXPECT_TRUE(dyn.crashed());
}

TEST(Dynamics, HeldBodyIgnoresThrustAndHandOverIsContinuous) {
  const common::Airframe a = testing::airframe();
  QuadDynamics dyn(a, testing::dynamicsParams());
  TrajectorySpec spec;
  spec.type = "figure8";
  spec.ramp = 0.0;
  spec.origin = Eigen::Vector3d(0, 0, 1.5);
  const auto hand = makeTrajectory(spec);
  dyn.reset(hand->at(0.0));
  dyn.setCommand({1.0, 1.0, 1.0, 1.0});  // full thrust: ignored while held
  KinematicState h;
  for (int i = 0; i < 500; ++i) {
    h = hand->at(dyn.time() + dyn.dt());
    dyn.step(&h);
  }
  EXPECT_LT((dyn.state().p_ES - h.p_ES).norm(), 1e-12);
  EXPECT_NEAR(dyn.motors().effectiveDelta()[0], 1.0, 1e-6);  // rotors spun up meanwhile
  // Let go at hover thrust: the first free step continues the hand's velocity and rate.
  const double d = hoverDelta(a);
  dyn.setCommand({d, d, d, d});
  const Eigen::Vector3d v0 = dyn.state().v_ES, w0 = dyn.state().omega_S, p0 = dyn.state().p_ES;
  dyn.step();
  const double dt = dyn.dt();
  EXPECT_LT((dyn.state().p_ES - (p0 + v0 * dt)).norm(), 40.0 * dt * dt);
  EXPECT_LT((dyn.state().v_ES - v0).norm(), 40.0 * dt);
  EXPECT_LT((dyn.state().omega_S - w0).norm(), 0.01);
}

TEST(Dynamics, CollisionBoxFromUrdf) {
  const Eigen::Vector3d box = collisionBoxFromUrdf(testing::sourceFile("config/airframe.urdf"));
  EXPECT_NEAR(box.x(), 0.18, 1e-12);
  EXPECT_NEAR(box.z(), 0.05, 1e-12);
  EXPECT_THROW(collisionBoxFromUrdf("/nonexistent.urdf"), common::AirframeError);
}

}  // namespace
}  // namespace sim
}  // namespace monoquad
