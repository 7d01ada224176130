#include <gtest/gtest.h>

#include "monoquad/common/time_buffer.h"

using namespace monoquad::common;

TEST(TimeBuffer, InterpolatesLinearly) {
  TimeBuffer<Eigen::Vector3d> buf(10.0);
  buf.insert(0.0, Eigen::Vector3d(0, 0, 0));
  buf.insert(1.0, Eigen::Vector3d(2, 4, 6));
  auto v = buf.interpolate(0.25);
  ASSERT_TRUE(v);
  EXPECT_TRUE(v->isApprox(Eigen::Vector3d(0.5, 1, 1.5)));
  EXPECT_FALSE(buf.interpolate(-0.1));
  EXPECT_FALSE(buf.interpolate(1.1));
  EXPECT_TRUE(buf.interpolate(1.0)->isApprox(Eigen::Vector3d(2, 4, 6)));
}

TEST(TimeBuffer, OutOfOrderInsertionKeepsOrder) {
  TimeBuffer<double> buf(10.0);
  for (double t : {3.0, 1.0, 2.0, 0.0, 2.5}) buf.insert(t, t * 10.0);
  ASSERT_EQ(buf.size(), 5u);
  EXPECT_EQ(buf.oldest().t, 0.0);
  EXPECT_EQ(buf.newest().t, 3.0);
  EXPECT_DOUBLE_EQ(*buf.interpolate(2.25), 22.5);
  const auto mid = buf.between(1.0, 2.5);
  ASSERT_EQ(mid.size(), 2u);
  EXPECT_EQ(mid[0].t, 2.0);
  EXPECT_EQ(mid[1].t, 2.5);
  EXPECT_EQ(buf.latestAtOrBefore(2.7)->t, 2.5);
  EXPECT_FALSE(buf.latestAtOrBefore(-1.0));
}

TEST(TimeBuffer, DuplicateReplacesAndOldDropped) {
  TimeBuffer<double> buf(1.0);
  EXPECT_TRUE(buf.insert(5.0, 1.0));
  EXPECT_FALSE(buf.insert(5.0, 2.0));
  EXPECT_EQ(buf.size(), 1u);
  EXPECT_DOUBLE_EQ(buf.newest().value, 2.0);
  EXPECT_FALSE(buf.insert(3.0, 0.0));  // older than the window
  buf.insert(5.5, 3.0);
  buf.insert(6.2, 4.0);  // drops 5.0
  EXPECT_EQ(buf.oldest().t, 5.5);
}

TEST(TimeBuffer, QuaternionSlerp) {
  TimeBuffer<Quat, QuatInterpolation> buf(1.0);
  buf.insert(0.0, quatIdentity());
  buf.insert(1.0, rotationToQuat(fromRollPitchYaw(0, 0, 0.8)));
  EXPECT_NEAR(yawOf(quatToRotation(*buf.interpolate(0.5))), 0.4, 1e-12);
}
