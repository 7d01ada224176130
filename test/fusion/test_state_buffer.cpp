// The delayed-state buffer (thesis 5.2.4): orientation lookup in the IMU history, roll back
// to a measurement's stamp and re-propagation of the newer IMU samples.
#include <gtest/gtest.h>

#include <cmath>

#include "monoquad/common/constants.h"
#include "monoquad/common/rotation.h"
#include "monoquad/fusion/state_buffer.h"

using namespace monoquad;
using namespace monoquad::fusion;

namespace {

ImuSample imuAt(double t, double yaw = 0.0) {
  ImuSample s;
  s.t = t;
  s.q_ES = Eigen::Quaterniond(common::fromRollPitchYaw(0.0, 0.0, yaw));
  s.accel_S = Eigen::Vector3d(0.5, 0.0, common::kGravity);  // 0.5 m/s^2 forward, level
  return s;
}

StateCov initialCov() { return StateCov::Identity() * 0.01; }

StateVec initialState() {
  StateVec x = StateVec::Zero();
  x[kS] = 1.0;
  return x;
}

}  // namespace

TEST(StateBuffer, OrientationSlerpedInsideTheHistoryOnly) {
  StateBuffer buf(KfNoise(), 0.5);
  EXPECT_FALSE(buf.orientationAt(0.0).has_value());
  buf.addImu(imuAt(1.0, 0.0));
  buf.addImu(imuAt(1.1, 0.2));
  const auto q = buf.orientationAt(1.05);
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR(common::yawOf(q->toRotationMatrix()), 0.1, 1e-9);
  EXPECT_FALSE(buf.orientationAt(0.99).has_value());
  EXPECT_FALSE(buf.orientationAt(1.11).has_value());
  EXPECT_EQ(buf.imuAtOrBefore(1.09).t, 1.0);
  EXPECT_EQ(buf.imuAtOrBefore(0.5).t, 1.0);  // all newer: the oldest
  // The history keeps 0.5 s.
  for (int i = 2; i <= 10; ++i) buf.addImu(imuAt(1.0 + 0.1 * i));
  EXPECT_FALSE(buf.orientationAt(1.4).has_value());
  EXPECT_TRUE(buf.orientationAt(1.5).has_value());
}

// Rolling back to a past stamp and re-propagating gives the state that stepping straight
// through would give (no measurement in between): the buffer loses nothing.
TEST(StateBuffer, RollBackAndRepropagateReproduceTheStraightRun) {
  StateBuffer straight(KfNoise(), 0.5), delayed(KfNoise(), 0.5);
  straight.start(initialState(), initialCov(), 0.0);
  delayed.start(initialState(), initialCov(), 0.0);
  for (int i = 1; i <= 100; ++i) {
    const ImuSample s = imuAt(0.0025 * i, 0.001 * i);
    straight.addImu(s);
    straight.step(s);
    delayed.addImu(s);
    delayed.step(s);
  }
  ASSERT_TRUE(delayed.rollBackTo(0.2001));  // between two IMU samples
  EXPECT_DOUBLE_EQ(delayed.filterTime(), 0.2001);
  delayed.repropagate();
  EXPECT_DOUBLE_EQ(delayed.filterTime(), 0.25);
  EXPECT_LT((delayed.filter().x() - straight.filter().x()).norm(), 1e-6);
  EXPECT_LT((delayed.filter().P() - straight.filter().P()).norm(), 1e-6);
  // The forward acceleration was integrated: v = 0.5 m/s^2 x 0.25 s (the filter's a starts at 0).
  EXPECT_GT(straight.filter().x()[kV], 0.0);
}

TEST(StateBuffer, TooOldToRollBack) {
  StateBuffer buf(KfNoise(), 0.1);
  buf.start(initialState(), initialCov(), 0.0);
  // Between the start and the first step the filter is still at its start: predicting is fine.
  EXPECT_TRUE(buf.rollBackTo(0.001));
  EXPECT_FALSE(buf.rollBackTo(-0.5));
  for (int i = 1; i <= 100; ++i) {
    const ImuSample s = imuAt(0.0025 * i);
    buf.addImu(s);
    buf.step(s);
  }
  EXPECT_FALSE(buf.rollBackTo(0.1));  // the snapshots cover the last 0.1 s only
  EXPECT_TRUE(buf.rollBackTo(0.2));
  buf.clearStates();
  EXPECT_FALSE(buf.rollBackTo(0.1));
}

// A kept update (flow, range) is applied again when a roll back to an older stamp (a VO image)
// re-runs its time: the result equals applying both in stamp order, and a roll back to the
// kept update's own stamp does not apply it twice.
TEST(StateBuffer, KeptUpdatesSurviveARollBack) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  auto flow = [&](ScaleKf& kf) { kf.updateFlowVelocity(Eigen::Vector2d(0.3, -0.1), 1e-4 * Eigen::Matrix2d::Identity(), I, 0.0); };
  auto accel = [&](ScaleKf& kf) { kf.updateAccel(Eigen::Vector3d(0.2, 0.0, 0.0), I); };
  auto run = [&](bool out_of_order) {
    StateBuffer buf(KfNoise(), 0.5);
    buf.start(initialState(), initialCov(), 1.0);
    for (int k = 1; k <= 40; ++k) {
      buf.addImu(imuAt(1.0 + 0.0025 * k));
      buf.step(imuAt(1.0 + 0.0025 * k));
    }
    if (out_of_order) {  // the flow (stamp 1.06) first, then an update stamped earlier (1.05)
      EXPECT_TRUE(buf.rollBackTo(1.06));
      flow(buf.filter());
      buf.keep(1.06, flow);
      buf.repropagate();
      EXPECT_TRUE(buf.rollBackTo(1.05));
      accel(buf.filter());
      buf.repropagate();
      EXPECT_TRUE(buf.rollBackTo(1.06));  // replays the flow once, at its stamp
      buf.repropagate();
    } else {
      EXPECT_TRUE(buf.rollBackTo(1.05));
      accel(buf.filter());
      buf.repropagate();
      EXPECT_TRUE(buf.rollBackTo(1.06));
      flow(buf.filter());
      buf.repropagate();
    }
    return std::make_pair(buf.filter().x(), buf.filter().P());
  };
  const auto a = run(true), b = run(false);
  EXPECT_LT((a.first - b.first).norm(), 1e-12);
  EXPECT_LT((a.second - b.second).norm(), 1e-12);
}
