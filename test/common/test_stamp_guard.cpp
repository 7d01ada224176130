#include <gtest/gtest.h>

#include "monoquad/common/stamp_guard.h"

using monoquad::common::ForwardJumpGuard;

TEST(ForwardJumpGuard, StepsPassALoneFarStampDoesNot) {
  ForwardJumpGuard guard(1.0);
  EXPECT_TRUE(guard.accept(10.0, 10.5));
  EXPECT_FALSE(guard.accept(10.5, 1e9));   // one corrupted stamp
  EXPECT_TRUE(guard.accept(10.5, 10.51));  // the stream goes on
  EXPECT_FALSE(guard.accept(10.51, 1e9 + 1.0));
  EXPECT_TRUE(guard.accept(10.51, 10.52));  // the step in between forgot the first jump
}

TEST(ForwardJumpGuard, AConfirmedJumpIsTaken) {
  ForwardJumpGuard guard(1.0);
  EXPECT_FALSE(guard.accept(10.0, 50.0));  // the clock moved on (a replay started later)
  EXPECT_TRUE(guard.accept(10.0, 50.01));  // the next stamp confirms it
  EXPECT_FALSE(guard.accept(50.01, 60.0));
  EXPECT_FALSE(guard.accept(50.01, 59.0));  // before the pending one: no confirmation
  EXPECT_FALSE(guard.accept(50.01, 61.5));  // beyond max_jump after it: neither
  EXPECT_TRUE(guard.accept(50.01, 61.6));   // but it confirms 61.5
}
