// The scale hand-over: the floor learnt from the scene depth while healthy, the new map's
// inverse scale from the camera height after a loss.
#include <gtest/gtest.h>

#include <cmath>

#include "monoquad/common/rotation.h"
#include "monoquad/fusion/scale_handover.h"

using namespace monoquad;
using namespace monoquad::fusion;

namespace {
const Eigen::Quaterniond kLevel = Eigen::Quaterniond::Identity();
}

TEST(ScaleHandover, SceneDepthMatchedToTheNearestFrame) {
  ScaleHandover h(ScaleHandoverParams(), 0.5);
  EXPECT_FALSE(h.sceneDepthAt(1.0).has_value());
  h.addSceneDepth(1.0, 2.0);
  h.addSceneDepth(1.025, 2.1);
  h.addSceneDepth(1.025, 9.0);  // not after the newest: ignored
  EXPECT_DOUBLE_EQ(*h.sceneDepthAt(1.02), 2.1);
  EXPECT_DOUBLE_EQ(*h.sceneDepthAt(1.005), 2.0);
  EXPECT_FALSE(h.sceneDepthAt(1.2).has_value());  // further than kMaxStampDistance
  h.newMap();
  EXPECT_FALSE(h.sceneDepthAt(1.02).has_value());
}

// A camera tilted by theta sees the floor at depth h / cos(theta) along its axis.
TEST(ScaleHandover, CameraHeightCorrectsTheTilt) {
  ScaleHandover h(ScaleHandoverParams(), 0.5);
  EXPECT_NEAR(h.cameraHeight(2.0, kLevel, 0.5), 1.0, 1e-12);
  const double tilt = 0.3;
  const Eigen::Quaterniond q(common::fromRollPitchYaw(tilt, 0.0, 0.0));
  EXPECT_NEAR(h.cameraHeight(2.0 / std::cos(tilt), q, 0.5), 1.0, 1e-12);
}

// Healthy at 1.5 m over the floor with lambda = 1.26; after a loss at the same height, a new
// map of scale 1.64 is recovered from its scene depth, with the bridge's height variance.
TEST(ScaleHandover, FloorLearntThenScaleHandedOver) {
  ScaleHandover h(ScaleHandoverParams(), 0.5);
  const double mu = 1.0 / 1.26, z = 0.3, floor = z - 1.5;
  for (int i = 0; i < 100; ++i) {
    const double t = 0.025 * i;
    h.addSceneDepth(t, 1.5 * 1.26);
    h.updateFloor(t, kLevel, z, mu);
  }
  ASSERT_TRUE(h.floorHeight().has_value());
  EXPECT_NEAR(*h.floorHeight(), floor, 1e-9);
  h.newMap();
  EXPECT_FALSE(h.handOver(3.0, kLevel, z, 0.0, 1.0).has_value());  // no depth of the new map yet
  h.addSceneDepth(3.0, 1.5 * 1.64);
  EXPECT_FALSE(h.handOver(3.0, kLevel, z, 0.0, 6.0).has_value());  // bridge longer than max_bridge
  EXPECT_EQ(h.count(), 0u);
  const double var_z = 0.03 * 0.03;
  const auto start = h.handOver(3.0, kLevel, z, var_z, 2.0);
  ASSERT_TRUE(start.has_value());
  EXPECT_NEAR(start->mu0, 1.0 / 1.64, 1e-9);
  EXPECT_NEAR(start->height, 1.5, 1e-9);
  const double rel = ScaleHandoverParams().rel_std;
  EXPECT_NEAR(start->sigma_mu0 / start->mu0, std::sqrt(rel * rel + var_z / (1.5 * 1.5)), 1e-12);
  EXPECT_EQ(h.count(), 1u);
  h.restartFloor(std::nullopt);
  EXPECT_FALSE(h.floorHeight().has_value());
}

TEST(ScaleHandover, NoneWhenDisabledOrTooLow) {
  ScaleHandoverParams off;
  off.enabled = false;
  ScaleHandover disabled(off, 0.5);
  disabled.addSceneDepth(0.0, 1.0);
  disabled.updateFloor(0.0, kLevel, 1.0, 1.0);
  EXPECT_FALSE(disabled.floorHeight().has_value());

  ScaleHandover low(ScaleHandoverParams(), 0.5);
  low.addSceneDepth(0.0, 0.1);  // 0.1 m: below min_height, no floor learnt
  low.updateFloor(0.0, kLevel, 0.0, 1.0);
  EXPECT_FALSE(low.floorHeight().has_value());
  low.restartFloor(-1.0);
  low.addSceneDepth(1.0, 0.1);
  EXPECT_FALSE(low.handOver(1.0, kLevel, -0.9, 0.0, 1.0).has_value());  // 0.1 m above the floor
}
