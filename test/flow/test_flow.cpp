// Optical-flow velocity (docs/flow.md) on frames rendered by the simulator's camera.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "flow_test_scene.h"
#include "monoquad/common/params.h"
#include "monoquad/flow/optical_flow.h"
#include "monoquad/flow/px4flow_reference.h"

using namespace monoquad;
using namespace monoquad::flow;
using namespace monoquad::flow::test;

namespace {

constexpr double kRate = 100.0;  // [Hz] the flow camera's frame rate

struct RunStats {
  int reported = 0;
  int frames = 0;
  double max_error = 0.0;   // [m/s] largest |v_S - truth| (x, y) over the reported frames
  double mean_quality = 0.0;
  Eigen::Vector2d mean_error = Eigen::Vector2d::Zero();
};

// Flies `m` for n frames and compares every reported velocity with the truth in S.
// gyro_scale scales the gyro given to the flow (0: no rotation compensation).
RunStats fly(const Motion& m, int n, std::shared_ptr<const sim::World> world = richFloor(), double gyro_scale = 1.0,
             FlowParams params = flowParams()) {
  FlowScene scene(std::move(world));
  OpticalFlow flow(params);
  RunStats s;
  for (int k = 0; k < n; ++k) {
    const double t = k / kRate;
    const FlowResult r = flow.update(scene.render(m, t), t, gyro_scale * m.omega_S, scene.range(m, t));
    if (k == 0) {
      EXPECT_EQ(r.status, FlowStatus::FirstFrame);
      continue;
    }
    ++s.frames;
    s.mean_quality += r.quality;
    if (!r.v_S) continue;
    ++s.reported;
    // The velocity over the frame interval is the velocity at its middle.
    const Eigen::Vector2d e = r.v_S->head<2>() - m.v_S(t - 0.5 / kRate).head<2>();
    s.mean_error += e;
    s.max_error = std::max(s.max_error, e.norm());
  }
  if (s.frames) s.mean_quality /= s.frames;
  if (s.reported) s.mean_error /= s.reported;
  return s;
}

}  // namespace

TEST(Geometry, CameraRotationOfAYawIsARotationAboutTheOpticalAxis) {
  const Eigen::Matrix3d R = cameraRotation(flowParams().R_SC, Eigen::Vector3d(0, 0, 1.0), 0.1);
  // The optical axis (camera z) is body -z: a body yaw turns the camera about its own z.
  EXPECT_NEAR((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::acos((R.trace() - 1.0) / 2.0), 0.1, 1e-12);
}

TEST(Geometry, TranslationalFlowScalesToVelocity) {
  // A camera 2 m over the floor moving 0.5 m/s along its x sees the floor move by -0.25 /s.
  const Eigen::Vector2d v = cameraVelocityFromFlow(Eigen::Vector2d(-0.25, 0.1), 2.0);
  EXPECT_NEAR(v.x(), 0.5, 1e-12);
  EXPECT_NEAR(v.y(), -0.2, 1e-12);
}

TEST(OpticalFlow, MeasuresHorizontalVelocityInHover) {
  Motion m;
  m.v_E = Eigen::Vector3d(0.4, -0.25, 0.0);
  const RunStats s = fly(m, 40);
  EXPECT_EQ(s.reported, s.frames);
  EXPECT_GT(s.mean_quality, 0.9);
  // Per frame the 0.5 px of flow is measured to about 0.04 px; the mean carries no bias.
  EXPECT_LT(s.max_error, 0.05);
  EXPECT_LT(s.mean_error.norm(), 0.005);
}

TEST(OpticalFlow, VelocityInTheBodyFrameWhenYawed) {
  Motion m;
  m.R0 = common::fromRollPitchYaw(0.0, 0.0, 0.7);
  m.v_E = Eigen::Vector3d(0.3, 0.3, 0.0);
  const RunStats s = fly(m, 30);
  EXPECT_EQ(s.reported, s.frames);
  EXPECT_LT(s.max_error, 0.03);
}

TEST(OpticalFlow, FastMotionAtLowHeight) {
  // 1.5 m/s at 0.5 m: 5 px per frame at 100 Hz, beyond the patch; the pyramid finds it.
  Motion m;
  m.p0.z() = 0.5;
  m.v_E = Eigen::Vector3d(1.5, 0.0, 0.0);
  const RunStats s = fly(m, 30);
  EXPECT_EQ(s.reported, s.frames);
  EXPECT_LT(s.max_error, 0.06);
  EXPECT_LT(s.mean_error.norm(), 0.01);
}

TEST(OpticalFlow, RotationOnlyGivesZeroVelocityAfterCompensation) {
  // Roll and pitch at 1.5 rad/s over a motionless position: 2 px of rotational flow per frame.
  Motion m;
  m.omega_S = Eigen::Vector3d(1.2, -0.9, 0.3);
  m.R0 = common::fromRollPitchYaw(-0.05, 0.05, 0.0);
  const RunStats s = fly(m, 20);
  EXPECT_EQ(s.reported, s.frames);
  EXPECT_LT(s.max_error, 0.03);
  // Without the gyro the same frames read as metres per second of velocity.
  const RunStats raw = fly(m, 20, richFloor(), 0.0);
  EXPECT_GT(raw.mean_error.norm(), 1.0);
}

TEST(OpticalFlow, BlankFloorGivesLowQualityAndNoVelocity) {
  Motion m;
  m.v_E = Eigen::Vector3d(0.4, 0.0, 0.0);
  m.omega_S = Eigen::Vector3d(0.3, 0.2, 0.0);
  const RunStats s = fly(m, 40, blankFloor());
  EXPECT_EQ(s.reported, 0);
  EXPECT_LT(s.mean_quality, 0.1);
}

TEST(OpticalFlow, BlankFloorWithoutTheContrastCheckStillReportsNoVelocity) {
  // The Lucas-Kanade eigenvalue test alone rejects a patch of sensor noise.
  FlowParams p = flowParams();
  p.min_contrast = 0.0;
  Motion m;
  m.v_E = Eigen::Vector3d(0.4, 0.0, 0.0);
  const RunStats s = fly(m, 40, blankFloor(), 1.0, p);
  EXPECT_EQ(s.reported, 0);
  EXPECT_LT(s.mean_quality, 0.5);
}

TEST(OpticalFlow, NoVelocityWithoutAValidRange) {
  Motion m;
  m.v_E = Eigen::Vector3d(0.3, 0.0, 0.0);
  FlowScene scene;
  OpticalFlow flow(flowParams());
  flow.update(scene.render(m, 0.0), 0.0, Eigen::Vector3d::Zero(), std::nullopt);
  FlowResult r = flow.update(scene.render(m, 0.01), 0.01, Eigen::Vector3d::Zero(), std::nullopt);
  EXPECT_EQ(r.status, FlowStatus::NoRange);
  EXPECT_FALSE(r.v_S);
  EXPECT_GT(r.quality, 0.9);  // the flow itself is measured
  r = flow.update(scene.render(m, 0.02), 0.02, Eigen::Vector3d::Zero(), 7.0);  // beyond max_range
  EXPECT_EQ(r.status, FlowStatus::NoRange);
}

TEST(OpticalFlow, BadInputAndGaps) {
  Motion m;
  FlowScene scene;
  OpticalFlow flow(flowParams());
  EXPECT_EQ(flow.update(cv::Mat(32, 32, CV_8UC1, cv::Scalar(0)), 0.0, Eigen::Vector3d::Zero(), 1.0).status,
            FlowStatus::BadInput);
  EXPECT_EQ(flow.update(scene.render(m, 0.0), 0.0, Eigen::Vector3d::Zero(), 1.5).status, FlowStatus::FirstFrame);
  EXPECT_EQ(flow.update(scene.render(m, 0.0), 0.0, Eigen::Vector3d::Zero(), 1.5).status, FlowStatus::BadInput);
  EXPECT_EQ(flow.update(scene.render(m, 0.01), 0.01, Eigen::Vector3d(NAN, 0, 0), 1.5).status, FlowStatus::BadInput);
  EXPECT_EQ(flow.update(scene.render(m, 0.01), 0.01, Eigen::Vector3d::Zero(), 1.5).status, FlowStatus::Ok);
  EXPECT_EQ(flow.update(scene.render(m, 0.5), 0.5, Eigen::Vector3d::Zero(), 1.5).status, FlowStatus::FirstFrame);
  FlowParams too_big = flowParams();
  too_big.window = 80;
  EXPECT_THROW(OpticalFlow{too_big}, std::invalid_argument);
}

TEST(OpticalFlow, CovarianceCoversTheError) {
  // Normalised errors of the reported velocity: mean square about 2 (two observed axes).
  Motion m;
  m.v_E = Eigen::Vector3d(0.3, 0.2, 0.0);
  m.omega_S = Eigen::Vector3d(0.4, -0.3, 0.1);
  FlowScene scene;
  OpticalFlow flow(flowParams());
  double nees = 0.0;
  int n = 0;
  for (int k = 0; k < 60; ++k) {
    const double t = k / kRate;
    const FlowResult r = flow.update(scene.render(m, t), t, m.omega_S, scene.range(m, t));
    if (!r.v_S) continue;
    const Eigen::Vector2d e = r.v_S->head<2>() - m.v_S(t - 0.5 / kRate).head<2>();
    nees += e.dot(r.cov_v_S.topLeftCorner<2, 2>().inverse() * e);
    ++n;
    EXPECT_GT(r.cov_v_S(2, 2), 1e5);  // along the optical axis: unobserved
  }
  ASSERT_GT(n, 50);
  EXPECT_LT(nees / n, 6.0);
  EXPECT_GT(nees / n, 0.2);
}

// Mean velocity errors over `frames` frames of `m`: the thesis' PX4Flow processing
// (first-order gyro compensation at the image centre, on the same measured flow) and the
// derotated flow.
struct ReferenceComparison {
  double px4flow = 0.0, derotated = 0.0;  // [m/s]
  int n = 0;
};

ReferenceComparison compareWithReference(const Motion& m, int frames) {
  FlowScene scene;
  OpticalFlow flow(flowParams());
  const FlowParams p = flowParams();
  ReferenceComparison c;
  for (int k = 0; k < frames; ++k) {
    const double t = k / kRate;
    const double range = scene.range(m, t);
    const FlowResult r = flow.update(scene.render(m, t), t, m.omega_S, range);
    if (!r.v_S) continue;
    const Eigen::Vector2d v_C = px4flowCameraVelocity(r.flow_px, p.R_SC.transpose() * m.omega_S, r.dt, p.camera.fx, range);
    const Eigen::Vector2d truth = m.v_S(t - 0.5 / kRate).head<2>();
    c.px4flow += ((p.R_SC * Eigen::Vector3d(v_C.x(), v_C.y(), 0.0)).head<2>() - truth).norm();
    c.derotated += (r.v_S->head<2>() - truth).norm();
    ++c.n;
  }
  if (c.n) {
    c.px4flow /= c.n;
    c.derotated /= c.n;
  }
  return c;
}

TEST(Reference, Px4flowScalingMatchesForSmallRotations) {
  Motion m;
  m.v_E = Eigen::Vector3d(0.3, 0.1, 0.0);
  m.omega_S = Eigen::Vector3d(0.3, 0.2, 0.0);
  const ReferenceComparison c = compareWithReference(m, 30);
  ASSERT_GT(c.n, 25);
  std::printf("0.32 m/s at 1.5 m, rotating at 0.36 rad/s: mean velocity error PX4Flow-style %.4f m/s, derotated %.4f m/s\n",
              c.px4flow, c.derotated);
  EXPECT_LT(c.px4flow, 0.05);
  EXPECT_LT(c.derotated, 0.02);
}

TEST(Reference, Px4flowScalingWorseWithFastRotation) {
  // At 3 rad/s (a fast attitude correction) the first-order compensation is worse than the
  // exact derotation; over a 21 deg window the difference stays small (second order in the
  // angle off the axis).
  Motion m;
  m.v_E = Eigen::Vector3d(0.2, 0.0, 0.0);
  m.omega_S = Eigen::Vector3d(2.5, 1.5, 0.0);
  const ReferenceComparison c = compareWithReference(m, 12);
  ASSERT_GT(c.n, 8);
  std::printf("0.2 m/s at 1.5 m, rotating at 2.9 rad/s: mean velocity error PX4Flow-style %.4f m/s, derotated %.4f m/s\n",
              c.px4flow, c.derotated);
  EXPECT_LT(c.derotated, 0.03);
  EXPECT_GT(c.px4flow, c.derotated);
}

TEST(Reference, HeadingVelocityProjectsTheBodyAxes) {
  // (3.55): level, the heading frame is the body frame; pitched by 0.3 rad, x shrinks by cos.
  EXPECT_NEAR((headingVelocity(Eigen::Matrix3d::Identity(), Eigen::Vector2d(1, 2)) - Eigen::Vector3d(1, 2, 0)).norm(),
              0.0, 1e-12);
  const Eigen::Vector3d v = headingVelocity(common::fromRollPitchYaw(0.0, 0.3, 1.0), Eigen::Vector2d(1, 2));
  EXPECT_NEAR(v.x(), std::cos(0.3), 1e-12);
  EXPECT_NEAR(v.y(), 2.0, 1e-12);
}

TEST(Reference, ComplementaryFilterFollowsTheFlowAndIntegratesPosition) {
  // (3.56)-(3.58): a constant measured velocity with no acceleration converges with tau; the
  // position integrates it; the height rate comes from the range.
  ComplementaryVelocityFilter f(0.1);
  f.setFlowVelocity(Eigen::Vector3d(0.5, -0.2, 0.0));
  f.setHeight(1.0, 0.0);
  f.setHeight(1.01, 0.1);
  const double dt = 1.0 / 400.0;
  for (int k = 0; k < 800; ++k) f.step(dt, Eigen::Vector3d::Zero());
  EXPECT_NEAR(f.velocity().x(), 0.5, 1e-6);
  EXPECT_NEAR(f.velocity().y(), -0.2, 1e-6);
  EXPECT_NEAR(f.velocity().z(), 0.1, 1e-12);
  // After the time constant the position lags the integral of 0.5 m/s by about 0.5 tau.
  EXPECT_NEAR(f.position().x(), 0.5 * (2.0 - 0.1), 0.01);
  // The accelerometer carries the velocity between flow measurements.
  ComplementaryVelocityFilter g(1e6);
  for (int k = 0; k < 400; ++k) g.step(dt, Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_NEAR(g.velocity().x(), 1.0, 1e-3);
}

TEST(Params, ReadsTheShippedConfigAndRejectsBadValues) {
  const auto src = common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/flow.yaml");
  common::ParamReader reader(src);
  const FlowParams p = FlowParams::fromParams(reader);
  EXPECT_EQ(p.window, 48);
  EXPECT_EQ(p.grid, 6);
  const auto bad = common::YamlParamSource::fromString("patch: 8\n");
  common::ParamReader bad_reader(bad);
  EXPECT_THROW(FlowParams::fromParams(bad_reader), common::ParamError);
}
