// The initialisation condition of thesis 5.2.2: a run of good VO positions without jumps,
// and the initial velocity fitted to its newest points.
#include <gtest/gtest.h>

#include <cmath>

#include "monoquad/fusion/vo_initialiser.h"

using monoquad::fusion::VoInitialiser;

TEST(VoInitialiser, ReadyAfterGoodCountPositions) {
  VoInitialiser init(5, 10.0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(init.add(0.025 * i, Eigen::Vector3d(0.01 * i, 0.0, 0.0)));
    EXPECT_FALSE(init.ready());
  }
  EXPECT_TRUE(init.add(0.1, Eigen::Vector3d(0.04, 0.0, 0.0)));
  EXPECT_TRUE(init.ready());
  EXPECT_EQ(init.count(), 5);
  init.clear();
  EXPECT_EQ(init.count(), 0);
  EXPECT_FALSE(init.ready());
}

// A position further from the previous one than max_speed allows restarts the run there.
TEST(VoInitialiser, JumpRestartsTheRun) {
  VoInitialiser init(5, 1.0);  // 1 VO unit/s: 0.025 units per 40 Hz frame
  EXPECT_TRUE(init.add(0.0, Eigen::Vector3d::Zero()));
  EXPECT_TRUE(init.add(0.025, Eigen::Vector3d(0.02, 0.0, 0.0)));
  EXPECT_FALSE(init.add(0.05, Eigen::Vector3d(0.5, 0.0, 0.0)));
  EXPECT_EQ(init.count(), 1);
  // The velocity now comes from the new run only.
  EXPECT_TRUE(init.add(0.075, Eigen::Vector3d(0.51, 0.0, 0.0)));
  EXPECT_NEAR(init.velocity().x(), 0.01 / 0.025, 1e-9);
}

// The slope of a straight line is exact; the fit uses the newest kVelocityFitWindow points.
TEST(VoInitialiser, VelocityIsTheSlopeOfTheNewestWindow) {
  VoInitialiser init(100, 100.0);
  EXPECT_TRUE(init.velocity().isZero());
  init.add(0.0, Eigen::Vector3d::Zero());
  EXPECT_TRUE(init.velocity().isZero());  // one point: no slope
  const Eigen::Vector3d v(0.4, -0.2, 0.1);
  // 10 points at a constant velocity after an offset the window must forget.
  for (int i = 1; i <= 10; ++i) init.add(0.025 * i, Eigen::Vector3d(1.0, 0.0, 0.0) + v * 0.025 * i);
  EXPECT_LT((init.velocity() - v).norm(), 1e-9);
  // A point far off the line changes the slope only through the window.
  init.add(0.275, Eigen::Vector3d(1.0, 0.0, 0.0) + v * 0.275 + Eigen::Vector3d(0.0, 0.0, 0.01));
  const double n = VoInitialiser::kVelocityFitWindow;
  // Slope of a single offset d at the window's newest point: d (t_n - t_mean) / sum (t_i - t_mean)^2.
  const double dt = 0.025;
  double stt = 0.0;
  for (int i = 0; i < n; ++i) stt += std::pow((i - (n - 1) / 2.0) * dt, 2);
  EXPECT_NEAR(init.velocity().z() - v.z(), 0.01 * ((n - 1) / 2.0) * dt / stt, 1e-9);
}
