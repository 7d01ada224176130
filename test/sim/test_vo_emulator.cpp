// VO emulator: what it emits is what its parameters say (scale, latency, noise, drift,
// dropouts, stage sequence, alignment at (re)initialisation, map points), deterministically.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "monoquad/common/airframe.h"
#include "monoquad/common/constants.h"
#include "monoquad/common/params.h"
#include "monoquad/common/rotation.h"
#include "monoquad/sim/vo_emulator.h"

using namespace monoquad;
using namespace monoquad::sim;
using common::kDegToRad;

namespace {

constexpr double kFrameDt = 1.0 / 40.0;

Eigen::Isometry3d cameraExtrinsic() {
  const auto airframe = common::loadAirframe(std::string(MONOQUAD_SOURCE_DIR) + "/config/airframe.urdf",
                                             std::string(MONOQUAD_SOURCE_DIR) + "/config/propulsion.yaml");
  return airframe.T_S_camera;
}

// Hand-held-like motion about (0, 0, 1 m): 0.3 m, 0.25 m, 0.1 m sways, +-17 deg of yaw and
// +-6 deg of roll/pitch (not only hover).
Eigen::Isometry3d handheld(double t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0.3 * std::sin(1.1 * t), 0.25 * std::sin(0.7 * t + 1.0), 1.0 + 0.1 * std::sin(1.3 * t);
  T.linear() = common::fromRollPitchYaw(0.1 * std::sin(0.9 * t), 0.1 * std::sin(0.6 * t + 0.5), 0.3 * std::sin(0.5 * t));
  return T;
}

VoEmulatorParams quiet() {
  VoEmulatorParams p;
  p.position_sigma = 0.0;
  p.orientation_sigma = 0.0;
  return p;
}

FeatureQualityFn richFloor() {
  return [](double, double) { return 1.0; };
}

struct FrameLog {
  std::vector<VoOutput> out;
  std::vector<Eigen::Isometry3d> truth;
};

// Feeds frames at 40 Hz from t0 for n frames; `given` is the orientation handed to the VO.
FrameLog run(VoEmulator& emu, const std::function<Eigen::Isometry3d(double)>& traj, double t0, int n,
        const std::function<std::optional<common::Quat>(double)>& given = nullptr) {
  FrameLog r;
  for (int k = 0; k < n; ++k) {
    VoFrameInput in;
    in.t = t0 + k / 40.0;  // exact multiples, as the simulator's frame clock
    in.T_E_S = traj(in.t);
    if (given) {
      in.q_ES_given = given(in.t);
    } else {
      in.q_ES_given = common::rotationToQuat(in.T_E_S.linear());
    }
    r.out.push_back(emu.processFrame(in));
    r.truth.push_back(in.T_E_S);
  }
  return r;
}

int firstWithStage(const FrameLog& r, VoStage s, int from = 0) {
  for (int k = from; k < static_cast<int>(r.out.size()); ++k) {
    if (r.out[k].stage == s) return k;
  }
  return -1;
}

double meanOf(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / v.size();
}
double sigmaOf(const std::vector<double>& v) {
  const double m = meanOf(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

}  // namespace

TEST(VoEmulator, StaysInitializingWithoutParallax) {
  VoEmulator emu(quiet(), cameraExtrinsic(), richFloor(), Footprint());
  const Eigen::Isometry3d still = handheld(0.0);
  const FrameLog r = run(emu, [&](double) { return still; }, 0.0, 400);
  for (const auto& o : r.out) {
    EXPECT_EQ(o.stage, VoStage::kInitializing);
    EXPECT_FALSE(o.has_pose);
    EXPECT_NEAR(o.tracking_quality, 1.0, 1e-12);
    EXPECT_EQ(o.n_tracked_features, 120u);
  }
}

TEST(VoEmulator, InitialisesAfterFramesAndTranslationAlignedToGivenOrientation) {
  VoEmulatorParams p = quiet();
  p.init_frames = 15;
  p.init_translation = 0.08;
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  // The given orientation differs from the truth by 0.4 rad of yaw and 2 deg of roll: the VO
  // must take the given one, not the truth.
  const Eigen::Matrix3d R_err = common::fromRollPitchYaw(2.0 * kDegToRad, 0.0, 0.4);
  const FrameLog r = run(emu, handheld, 0.0, 200, [&](double t) {
    return std::optional<common::Quat>(common::rotationToQuat(R_err * handheld(t).linear()));
  });
  const int k0 = firstWithStage(r, VoStage::kTracking);
  ASSERT_GT(k0, 0);
  EXPECT_GE(k0 + 1, p.init_frames);
  // Enough camera translation since the first initialising frame, and not one frame earlier.
  const Eigen::Isometry3d T_S_C = cameraExtrinsic();
  const auto cam = [&](int k) { return Eigen::Vector3d((r.truth[k] * T_S_C).translation()); };
  EXPECT_GE((cam(k0) - cam(0)).norm(), p.init_translation);
  if (k0 + 1 > p.init_frames) {
    EXPECT_LT((cam(k0 - 1) - cam(0)).norm(), p.init_translation);
  }
  for (int k = 0; k < k0; ++k) EXPECT_FALSE(r.out[k].has_pose);

  // thesis 5.2.2: initial pose = (given orientation, origin).
  const VoOutput& o0 = r.out[k0];
  ASSERT_TRUE(o0.has_pose);
  EXPECT_LT(o0.T_V_B.translation().norm(), 1e-12);
  EXPECT_TRUE(o0.T_V_B.linear().isApprox(R_err * r.truth[k0].linear(), 1e-12));
  EXPECT_EQ(o0.reset_count, 0u);
  EXPECT_FALSE(o0.used_fallback_orientation);
  // Afterwards T_V_B = [R_init, 0] * scaled(T_E_S(t0)^-1 T_E_S(t)).
  const Eigen::Matrix3d R_VW = R_err * r.truth[k0].linear() * r.truth[k0].linear().transpose();
  for (int k = k0; k < 200; ++k) {
    ASSERT_TRUE(r.out[k].has_pose);
    const Eigen::Vector3d expected = 1.26 * R_VW * (r.truth[k].translation() - r.truth[k0].translation());
    EXPECT_LT((r.out[k].T_V_B.translation() - expected).norm(), 1e-12);
    EXPECT_TRUE(r.out[k].T_V_B.linear().isApprox(R_VW * r.truth[k].linear(), 1e-12));
  }
}

TEST(VoEmulator, Equation426UndoesTheAlignmentError) {
  // The fuser's thesis (4.26): pbar_E = q_ES (x) (q_VS^* (x) pbar_VS (x) q_VS) (x) q_ES^*, i.e.
  // R_ES R_VS^T pbar_V. With q_ES the current orientation, it gives lambda (p_E - p_W0) whatever
  // orientation error the VO was initialised with.
  VoEmulator emu(quiet(), cameraExtrinsic(), richFloor(), Footprint());
  const Eigen::Matrix3d R_err = common::fromRollPitchYaw(-3.0 * kDegToRad, 2.0 * kDegToRad, 0.7);
  const FrameLog r = run(emu, handheld, 0.0, 400, [&](double t) {
    return std::optional<common::Quat>(common::rotationToQuat(R_err * handheld(t).linear()));
  });
  const int k0 = firstWithStage(r, VoStage::kTracking);
  ASSERT_GE(k0, 0);
  for (int k = k0; k < 400; ++k) {
    const common::Quat q_ES = common::rotationToQuat(r.truth[k].linear());
    const common::Quat q_VS = common::rotationToQuat(r.out[k].T_V_B.linear());
    const common::Quat inner = common::quatMultiply(
        common::quatMultiply(common::quatConjugate(q_VS), common::quatPure(r.out[k].T_V_B.translation())), q_VS);
    const common::Quat outer = common::quatMultiply(common::quatMultiply(q_ES, inner), common::quatConjugate(q_ES));
    const Eigen::Vector3d expected = 1.26 * (r.truth[k].translation() - r.truth[k0].translation());
    EXPECT_LT((outer.tail<3>() - expected).norm(), 1e-9);
  }
}

TEST(VoEmulator, FallbackAlignmentUsesTrueRollPitchAndZeroYaw) {
  VoEmulator emu(quiet(), cameraExtrinsic(), richFloor(), Footprint());
  const FrameLog r = run(emu, handheld, 2.0, 120, [](double) { return std::optional<common::Quat>(); });
  const int k0 = firstWithStage(r, VoStage::kTracking);
  ASSERT_GT(k0, 0);
  EXPECT_TRUE(r.out[k0].used_fallback_orientation);
  const Eigen::Vector3d rpy_true = common::rollPitchYaw(r.truth[k0].linear());
  const Eigen::Vector3d rpy_vo = common::rollPitchYaw(r.out[k0].T_V_B.linear());
  EXPECT_NEAR(rpy_vo.x(), rpy_true.x(), 1e-9);
  EXPECT_NEAR(rpy_vo.y(), rpy_true.y(), 1e-9);
  EXPECT_NEAR(rpy_vo.z(), 0.0, 1e-9);
  EXPECT_GT(std::abs(rpy_true.z()), 0.1);  // the truth had yaw to drop
}

TEST(VoEmulator, ScaleIsTheParameterInBothModes) {
  for (double lambda : {1.26, 0.4, 3.0}) {
    VoEmulatorParams p = quiet();
    p.scale = lambda;
    VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
    const FrameLog r = run(emu, handheld, 0.0, 800);
    const int k0 = firstWithStage(r, VoStage::kTracking);
    ASSERT_GE(k0, 0);
    for (int k = k0 + 1; k < 800; k += 7) {
      const double metric = (r.truth[k].translation() - r.truth[k0].translation()).norm();
      if (metric < 0.05) continue;
      EXPECT_NEAR(r.out[k].T_V_B.translation().norm() / metric, lambda, 1e-9);
    }
  }
  // SVO-like: lambda = map_depth / mean scene depth at initialisation.
  VoEmulatorParams p = quiet();
  p.scale_mode = "depth";
  p.map_depth = 1.0;
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  const FrameLog r = run(emu, handheld, 0.0, 100);
  const int k0 = firstWithStage(r, VoStage::kTracking);
  ASSERT_GE(k0, 0);
  double depth = 0.0;
  emu.viewQuality(r.truth[k0] * cameraExtrinsic(), &depth);
  EXPECT_GT(depth, 0.8);
  EXPECT_NEAR(emu.scale(), 1.0 / depth, 1e-12);
}

// VoStatus.scene_depth: the view's mean depth in VO units (lambda x metres), with its
// configured relative noise; what the fuser's scale hand-over needs (docs/fusion.md).
TEST(VoEmulator, SceneDepthIsTheScaledViewDepthWithItsNoise) {
  VoEmulatorParams p = quiet();
  p.scale = 1.26;
  p.scene_depth_rel_sigma = 0.01;
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  const FrameLog r = run(emu, handheld, 0.0, 800);
  std::vector<double> rel;
  for (std::size_t k = 0; k < r.out.size(); ++k) {
    if (r.out[k].stage != VoStage::kTracking) {
      EXPECT_EQ(r.out[k].scene_depth, 0.0);
      continue;
    }
    double depth = 0.0;
    emu.viewQuality(r.truth[k] * cameraExtrinsic(), &depth);
    ASSERT_GT(depth, 0.5);
    rel.push_back(r.out[k].scene_depth / (p.scale * depth) - 1.0);
  }
  ASSERT_GT(rel.size(), 500u);
  EXPECT_NEAR(meanOf(rel), 0.0, 0.002);
  EXPECT_NEAR(sigmaOf(rel), 0.01, 0.001);
}

TEST(VoEmulator, NoiseStatisticsMatchTheParameters) {
  VoEmulatorParams noisy;  // defaults: 0.005 VO units, 0.2 deg
  VoEmulator emu_noisy(noisy, cameraExtrinsic(), richFloor(), Footprint());
  VoEmulator emu_clean(quiet(), cameraExtrinsic(), richFloor(), Footprint());
  const int n = 6000;
  const FrameLog a = run(emu_noisy, handheld, 0.0, n);
  const FrameLog b = run(emu_clean, handheld, 0.0, n);
  std::vector<double> ep[3], er[3];
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(a.out[k].has_pose, b.out[k].has_pose);
    if (!a.out[k].has_pose) continue;
    const Eigen::Vector3d dp = a.out[k].T_V_B.translation() - b.out[k].T_V_B.translation();
    const Eigen::Vector3d dr = common::logSO3(b.out[k].T_V_B.linear().transpose() * a.out[k].T_V_B.linear());
    for (int i = 0; i < 3; ++i) {
      ep[i].push_back(dp[i]);
      er[i].push_back(dr[i]);
    }
  }
  const double m = ep[0].size();
  ASSERT_GT(m, 5000);
  // Mean within 4 standard errors, sigma within 5% (its standard error is 1% here).
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(meanOf(ep[i]), 0.0, 4.0 * 0.005 / std::sqrt(m));
    EXPECT_NEAR(sigmaOf(ep[i]), 0.005, 0.05 * 0.005);
    EXPECT_NEAR(meanOf(er[i]), 0.0, 4.0 * 0.2 * kDegToRad / std::sqrt(m));
    EXPECT_NEAR(sigmaOf(er[i]), 0.2 * kDegToRad, 0.05 * 0.2 * kDegToRad);
  }
  // The reported covariance is the configured noise.
  const VoOutput& o = a.out.back();
  EXPECT_DOUBLE_EQ(o.pose_covariance(0, 0), 0.005 * 0.005);
  EXPECT_DOUBLE_EQ(o.pose_covariance(5, 5), std::pow(0.2 * kDegToRad, 2));
  EXPECT_DOUBLE_EQ(o.pose_covariance(0, 1), 0.0);
}

TEST(VoEmulator, DriftRandomWalksHaveTheConfiguredRates) {
  VoEmulatorParams p = quiet();
  p.drift_position = 0.01;           // VO units / sqrt(s)
  p.drift_yaw = 0.5 * kDegToRad;     // rad / sqrt(s)
  p.drift_scale = 0.02;              // 1 / sqrt(s)
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  VoEmulator ref(quiet(), cameraExtrinsic(), richFloor(), Footprint());
  std::vector<double> d_log_scale, d_yaw;
  double prev_log_scale = 0.0, prev_yaw = 0.0;
  bool have_prev = false;
  for (int k = 0; k < 8000; ++k) {
    VoFrameInput in;
    in.t = k * kFrameDt;
    in.T_E_S = handheld(in.t);
    in.q_ES_given = common::rotationToQuat(in.T_E_S.linear());
    const VoOutput a = emu.processFrame(in);
    const VoOutput b = ref.processFrame(in);
    if (!a.has_pose) continue;
    const double log_scale = std::log(emu.scale() / 1.26);
    const double yaw = common::yawOf(a.T_V_B.linear() * b.T_V_B.linear().transpose());
    if (have_prev) {
      d_log_scale.push_back(log_scale - prev_log_scale);
      d_yaw.push_back(common::wrapAngle(yaw - prev_yaw));
    }
    prev_log_scale = log_scale;
    prev_yaw = yaw;
    have_prev = true;
  }
  ASSERT_GT(d_yaw.size(), 7000u);
  const double rt = std::sqrt(kFrameDt);
  EXPECT_NEAR(sigmaOf(d_log_scale), 0.02 * rt, 0.05 * 0.02 * rt);
  EXPECT_NEAR(sigmaOf(d_yaw), 0.5 * kDegToRad * rt, 0.05 * 0.5 * kDegToRad * rt);
}

TEST(VoEmulator, PositionDriftIsARandomWalkOfTheConfiguredRate) {
  VoEmulatorParams p = quiet();
  p.drift_position = 0.01;  // VO units / sqrt(s)
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  VoEmulator ref(quiet(), cameraExtrinsic(), richFloor(), Footprint());
  const FrameLog a = run(emu, handheld, 0.0, 8000);
  const FrameLog b = run(ref, handheld, 0.0, 8000);
  std::vector<double> inc[3];
  for (int k = 1; k < 8000; ++k) {
    if (!a.out[k].has_pose || !a.out[k - 1].has_pose) continue;
    const Eigen::Vector3d d1 = a.out[k].T_V_B.translation() - b.out[k].T_V_B.translation();
    const Eigen::Vector3d d0 = a.out[k - 1].T_V_B.translation() - b.out[k - 1].T_V_B.translation();
    for (int i = 0; i < 3; ++i) inc[i].push_back(d1[i] - d0[i]);
  }
  ASSERT_GT(inc[0].size(), 7000u);
  const double expected = 0.01 * std::sqrt(kFrameDt);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sigmaOf(inc[i]), expected, 0.05 * expected);
    EXPECT_NEAR(meanOf(inc[i]), 0.0, 4.0 * expected / std::sqrt(inc[i].size()));
  }
}

TEST(VoEmulator, ConstantFrameOffsetIsApplied) {
  VoEmulatorParams p = quiet();
  p.offset_position = Eigen::Vector3d(0.1, -0.2, 0.05);
  p.offset_rpy = Eigen::Vector3d(0.0, 0.0, 10.0 * kDegToRad);
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  VoEmulator ref(quiet(), cameraExtrinsic(), richFloor(), Footprint());
  const FrameLog a = run(emu, handheld, 0.0, 300);
  const FrameLog b = run(ref, handheld, 0.0, 300);
  const Eigen::Matrix3d R_off = common::fromRollPitchYaw(0.0, 0.0, 10.0 * kDegToRad);
  for (int k = 0; k < 300; ++k) {
    if (!b.out[k].has_pose) continue;
    EXPECT_LT((a.out[k].T_V_B.translation() - (R_off * b.out[k].T_V_B.translation() + p.offset_position)).norm(), 1e-12);
    EXPECT_TRUE(a.out[k].T_V_B.linear().isApprox(R_off * b.out[k].T_V_B.linear(), 1e-12));
  }
}

TEST(VoEmulator, LatencyStampsAndQueue) {
  VoEmulatorParams p;
  p.latency = 0.02;
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  LatencyQueue queue;
  std::vector<VoOutput> released;
  std::vector<double> release_time;
  // Ground truth at 400 Hz drives the clock, frames at 40 Hz, as in the node.
  for (int i = 0; i < 4010; ++i) {
    const double now = i / 400.0;
    if (i % 10 == 0 && i < 4000) {
      VoFrameInput in;
      in.t = now;
      in.T_E_S = handheld(now);
      in.q_ES_given = common::rotationToQuat(in.T_E_S.linear());
      const VoOutput o = emu.processFrame(in);
      EXPECT_DOUBLE_EQ(o.stamp, now);
      EXPECT_DOUBLE_EQ(o.publish_time, now + 0.02);
      EXPECT_DOUBLE_EQ(o.processing_time, 0.02);
      queue.push(o);
    }
    for (auto& o : queue.popDue(now)) {
      released.push_back(o);
      release_time.push_back(now);
    }
  }
  ASSERT_EQ(released.size(), 400u);
  for (std::size_t k = 0; k < released.size(); ++k) {
    EXPECT_EQ(released[k].frame_count, k + 1);  // in order
    EXPECT_NEAR(release_time[k] - released[k].stamp, 0.02, 1e-9);
  }
  EXPECT_EQ(queue.size(), 0u);
}

TEST(VoEmulator, ShortDropoutRecoversInTheSameFrame) {
  VoEmulatorParams p = quiet();
  p.dropout_windows = {{5.0, 5.3}};
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  const FrameLog r = run(emu, handheld, 0.0, 400);
  int n_reloc = 0;
  for (int k = 0; k < 400; ++k) {
    const double t = k * kFrameDt;
    const bool in_window = t >= 5.0 - 1e-9 && t < 5.3 - 1e-9;
    EXPECT_EQ(r.out[k].stage == VoStage::kRelocalizing, in_window) << "t = " << t;
    EXPECT_EQ(r.out[k].has_pose, r.out[k].stage == VoStage::kTracking);
    if (in_window) {
      ++n_reloc;
      EXPECT_EQ(r.out[k].tracking_quality, 0.0);
    }
    EXPECT_EQ(r.out[k].reset_count, 0u);
  }
  EXPECT_EQ(n_reloc, 12);  // 0.3 s at 40 Hz
  // Same `vision` frame after the recovery: the pose continues the pre-dropout model.
  const int k0 = firstWithStage(r, VoStage::kTracking);
  const int k1 = static_cast<int>(std::round(5.3 / kFrameDt));
  const Eigen::Matrix3d R_VW = r.out[k0].T_V_B.linear() * r.truth[k0].linear().transpose();
  const Eigen::Vector3d expected = 1.26 * R_VW * (r.truth[k1].translation() - r.truth[k0].translation());
  EXPECT_LT((r.out[k1].T_V_B.translation() - expected).norm(), 1e-12);
}

TEST(VoEmulator, LongDropoutGoesLostAndResetMakesANewAlignedFrame) {
  VoEmulatorParams p = quiet();
  p.dropout_windows = {{4.0, 6.0}};
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  FrameLog r = run(emu, handheld, 0.0, 280);  // to t = 6.975
  const int k_reloc = firstWithStage(r, VoStage::kRelocalizing);
  const int k_lost = firstWithStage(r, VoStage::kLost);
  ASSERT_GT(k_reloc, 0);
  ASSERT_GT(k_lost, k_reloc);
  EXPECT_NEAR(k_reloc * kFrameDt, 4.0, 1e-9);
  // RELOCALIZING for 0.5 s, then LOST, and LOST stays (dropout over or not) until a reset.
  EXPECT_NEAR((k_lost - k_reloc) * kFrameDt, 0.5, 1e-9);
  for (int k = k_lost; k < 280; ++k) EXPECT_EQ(r.out[k].stage, VoStage::kLost);

  emu.reset();
  EXPECT_EQ(emu.stage(), VoStage::kInitializing);
  const Eigen::Matrix3d R_err = common::fromRollPitchYaw(0.0, 1.0 * kDegToRad, -0.3);
  const FrameLog r2 = run(emu, handheld, 7.0, 200, [&](double t) {
    return std::optional<common::Quat>(common::rotationToQuat(R_err * handheld(t).linear()));
  });
  const int k0 = firstWithStage(r2, VoStage::kTracking);
  ASSERT_GE(k0, 9);  // init_frames default 10
  for (const auto& o : r2.out) EXPECT_EQ(o.reset_count, 1u);
  EXPECT_EQ(r2.out[0].n_map_points, 0u);
  // New V: origin at the current position, orientation the one given at that time.
  EXPECT_LT(r2.out[k0].T_V_B.translation().norm(), 1e-12);
  EXPECT_TRUE(r2.out[k0].T_V_B.linear().isApprox(R_err * r2.truth[k0].linear(), 1e-12));
  // Map point ids of the new map differ from the old ones.
  std::set<std::uint64_t> old_ids;
  for (const auto& o : r.out)
    for (const auto& mp : o.map) old_ids.insert(mp.id);
  ASSERT_FALSE(old_ids.empty());
  for (const auto& o : r2.out)
    for (const auto& mp : o.map) EXPECT_EQ(old_ids.count(mp.id), 0u);
}

TEST(VoEmulator, AutoResetAfterLost) {
  VoEmulatorParams p = quiet();
  p.dropout_windows = {{3.0, 4.0}};
  p.lost_auto_reset = 1.0;
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  const FrameLog r = run(emu, handheld, 0.0, 400);
  const int k_lost = firstWithStage(r, VoStage::kLost);
  ASSERT_GT(k_lost, 0);
  const int k_init = firstWithStage(r, VoStage::kInitializing, k_lost);
  EXPECT_NEAR((k_init - k_lost) * kFrameDt, 1.0, 1e-9);  // reset on the frame 1 s later
  EXPECT_EQ(r.out[k_init].reset_count, 1u);
  EXPECT_GT(firstWithStage(r, VoStage::kTracking, k_init), k_init);
}

TEST(VoEmulator, TrackingLostOverLowContrastFloorAndRecoveryRules) {
  // A grey strip x in [2, 3.5] m (quality 0.05) on a rich floor; the vehicle flies along x at
  // 1 m height, first slowly (the strip holds the view > 0.5 s: LOST), the stage machine
  // obeying the thresholds at every frame.
  const auto floor = [](double x, double) { return x >= 2.0 && x <= 3.5 ? 0.05 : 1.0; };
  VoEmulatorParams p = quiet();
  const auto line = [](double speed) {
    return [speed](double t) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() << speed * t, 0.02 * std::sin(3.0 * t), 1.0;
      return T;
    };
  };
  for (double speed : {1.0, 6.0}) {
    VoEmulator emu(p, cameraExtrinsic(), floor, Footprint());
    const FrameLog r = run(emu, line(speed), 0.0, static_cast<int>(5.0 / speed / kFrameDt));
    bool lost = false, relocalized = false;
    for (std::size_t k = 1; k < r.out.size(); ++k) {
      const VoOutput& prev = r.out[k - 1];
      const VoOutput& o = r.out[k];
      if (prev.stage == VoStage::kTracking) {
        EXPECT_EQ(o.stage == VoStage::kRelocalizing, o.tracking_quality < p.quality_lost) << k;
      }
      if (prev.stage == VoStage::kRelocalizing && o.tracking_quality >= p.quality_recover) {
        EXPECT_EQ(o.stage, VoStage::kTracking) << k;
      }
      if (o.stage == VoStage::kRelocalizing) relocalized = true;
      if (o.stage == VoStage::kLost) lost = true;
      EXPECT_NEAR(o.tracking_quality, emu.viewQuality(r.truth[k] * cameraExtrinsic()), 1e-12);
    }
    EXPECT_TRUE(relocalized) << speed;
    // 1 m/s: about 0.9 s below the threshold, so LOST; 6 m/s: 0.15 s, recovered.
    EXPECT_EQ(lost, speed < 2.0) << speed;
    if (speed > 2.0) {
      EXPECT_EQ(r.out.back().stage, VoStage::kTracking);
    }
  }
}

TEST(VoEmulator, CameraBlackoutCountsAsTrackingFailure) {
  // No frames in (5, 5.3) s: back in track; no frames in (8, 9) s: LOST on the first frame back.
  VoEmulator emu(quiet(), cameraExtrinsic(), richFloor(), Footprint());
  std::vector<VoOutput> out;
  for (int k = 0; k < 480; ++k) {
    const double t = k / 40.0;
    if ((t > 5.0 && t < 5.3) || (t > 8.0 && t < 9.0)) continue;
    VoFrameInput in;
    in.t = t;
    in.T_E_S = handheld(t);
    in.q_ES_given = common::rotationToQuat(in.T_E_S.linear());
    out.push_back(emu.processFrame(in));
    if (std::abs(t - 5.3) < 1e-9) {
      EXPECT_EQ(out.back().stage, VoStage::kTracking);
      EXPECT_EQ(out.back().reset_count, 0u);
    }
    if (std::abs(t - 9.0) < 1e-9) {
      EXPECT_EQ(out.back().stage, VoStage::kLost);
    }
  }
  EXPECT_EQ(out.back().stage, VoStage::kLost);
}

TEST(VoEmulator, NoTrackingTooCloseToTheGround) {
  VoEmulatorParams p = quiet();
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0, 0, 0.12;  // camera 9 cm up (thesis 5.4: < 10 cm fails)
  EXPECT_EQ(emu.viewQuality(T * cameraExtrinsic()), 0.0);
  T.translation().z() = 0.2;
  EXPECT_EQ(emu.viewQuality(T * cameraExtrinsic()), 1.0);
}

TEST(VoEmulator, RandomDropoutsHaveTheConfiguredRateAndDurations) {
  VoEmulatorParams p = quiet();
  p.dropout_rate = 0.2;     // per second
  p.dropout_min = 0.1;
  p.dropout_max = 0.2;      // even two back to back stay < relocalize_timeout: all recover
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  const int n = 40 * 3000;  // 3000 s
  const FrameLog r = run(emu, handheld, 0.0, n);
  std::vector<double> durations;
  int start = -1;
  double tracked_time = 0.0;
  for (int k = 1; k < n; ++k) {
    const VoStage s = r.out[k].stage;
    if (s == VoStage::kTracking) tracked_time += kFrameDt;
    if (s == VoStage::kRelocalizing && r.out[k - 1].stage == VoStage::kTracking) start = k;
    if (s == VoStage::kTracking && r.out[k - 1].stage == VoStage::kRelocalizing && start >= 0) {
      durations.push_back((k - start) * kFrameDt);
    }
    EXPECT_NE(s, VoStage::kLost);
  }
  // Starts are Poisson with the rate over the time not already in a dropout.
  const double expected = p.dropout_rate * tracked_time;
  EXPECT_NEAR(durations.size(), expected, 4.0 * std::sqrt(expected));
  // Durations uniform in [0.1, 0.2] rounded up to whole frames: mean 0.15 + half a frame
  // (the standard error is 1.2 ms); a few may merge with the next one.
  EXPECT_NEAR(meanOf(durations), 0.15 + 0.5 * kFrameDt, 0.005);
  int merged = 0;
  for (double d : durations) {
    EXPECT_GE(d, 0.1 - 1e-9);
    if (d > 0.2 + kFrameDt + 1e-9) ++merged;
  }
  EXPECT_LT(merged, 0.02 * durations.size());
}

TEST(VoEmulator, BadInitialisationJumpsThenFails) {
  VoEmulatorParams p = quiet();
  p.bad_init_probability = 1.0;
  p.bad_init_frames = 30;
  p.bad_init_jump_probability = 0.2;
  p.bad_init_jump = 0.3;
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  const FrameLog r = run(emu, handheld, 0.0, 200);
  const int k0 = firstWithStage(r, VoStage::kTracking);
  ASSERT_GE(k0, 0);
  int jumps = 0;
  for (int k = k0 + 1; k < k0 + 30; ++k) {
    ASSERT_TRUE(r.out[k].has_pose) << k;
    const double step = (r.out[k].T_V_B.translation() - r.out[k - 1].T_V_B.translation()).norm();
    if (step > 0.25) ++jumps;  // motion alone moves < 0.02 VO units per frame
  }
  EXPECT_GE(jumps, 1);
  EXPECT_EQ(r.out[k0 + 30].stage, VoStage::kRelocalizing);
  const int k_lost = firstWithStage(r, VoStage::kLost);
  EXPECT_NEAR((k_lost - (k0 + 30)) * kFrameDt, 0.5, 1e-9);

  // A good initialisation (the default) never jumps.
  VoEmulator good(quiet(), cameraExtrinsic(), richFloor(), Footprint());
  const FrameLog g = run(good, handheld, 0.0, 400);
  for (int k = 1; k < 400; ++k) {
    if (g.out[k].has_pose && g.out[k - 1].has_pose) {
      EXPECT_LT((g.out[k].T_V_B.translation() - g.out[k - 1].T_V_B.translation()).norm(), 0.03);
    }
  }
}

TEST(VoEmulator, MapPointsOnTexturedGroundWithPersistentIdsAndPlausibleCovariance) {
  // Left half of the floor (y > 0) rich, right half grey.
  const auto floor = [](double, double y) { return y > 0.0 ? 1.0 : 0.1; };
  VoEmulatorParams p;
  p.position_sigma = 0.0;
  p.orientation_sigma = 0.0;
  p.max_map_points = 100;
  const Eigen::Isometry3d T_S_C = cameraExtrinsic();
  VoEmulator emu(p, T_S_C, floor, Footprint());
  const auto traj = [](double t) {
    Eigen::Isometry3d T = handheld(t);
    T.translation().y() += 0.3;  // keep the view mostly on the rich half
    return T;
  };
  const FrameLog r = run(emu, traj, 0.0, 800);
  const int k0 = firstWithStage(r, VoStage::kTracking);
  ASSERT_GE(k0, 0);
  EXPECT_TRUE(r.out[k0].keyframe);  // the first tracked frame is a keyframe
  const Eigen::Matrix3d R_VW = r.out[k0].T_V_B.linear() * r.truth[k0].linear().transpose();
  const Eigen::Vector3d p_W0 = r.truth[k0].translation();
  int keyframes = 0, overlapping = 0;
  std::vector<double> z_nees;
  std::set<std::uint64_t> prev_ids;
  Eigen::Vector3d c_last_kf = (r.truth[k0] * T_S_C).translation();
  for (int k = k0; k < 800; ++k) {
    const VoOutput& o = r.out[k];
    const Eigen::Vector3d c = (r.truth[k] * T_S_C).translation();
    if (!o.keyframe) {
      EXPECT_TRUE(o.map.empty());
      continue;
    }
    if (k > k0) {
      EXPECT_GT((c - c_last_kf).norm(), 0.1 * c_last_kf.z());  // moved > 10% of the height
    }
    c_last_kf = c;
    ++keyframes;
    ASSERT_FALSE(o.map.empty());
    EXPECT_LE(o.map.size(), 100u);
    EXPECT_EQ(o.n_map_points, o.map.size());
    std::set<std::uint64_t> ids;
    const Eigen::Isometry3d T_C_E = (r.truth[k] * T_S_C).inverse();
    for (const VoMapPoint& mp : o.map) {
      ids.insert(mp.id);
      // Back to the world: on the ground as the covariance says, on the rich half, in view.
      const Eigen::Vector3d p_E = R_VW.transpose() * mp.p_V / 1.26 + p_W0;
      const Eigen::Matrix3d cov_E = R_VW.transpose() * mp.cov_V * R_VW / (1.26 * 1.26);
      z_nees.push_back(p_E.z() * p_E.z() / cov_E(2, 2));
      EXPECT_LT(std::abs(p_E.z()), 5.5 * std::sqrt(cov_E(2, 2)));
      EXPECT_GT(p_E.y(), -4.0 * std::sqrt(cov_E(1, 1)));
      const Eigen::Vector3d p_C = T_C_E * p_E;
      ASSERT_GT(p_C.z(), 0.0);
      const Footprint fp;
      EXPECT_NEAR(fp.fx * p_C.x() / p_C.z() + fp.cx, 320.0, 330.0);  // in the image, 10 px margin
      EXPECT_NEAR(fp.fy * p_C.y() / p_C.z() + fp.cy, 240.0, 250.0);
      // Symmetric positive definite, elongated along the viewing ray.
      EXPECT_TRUE(mp.cov_V.isApprox(mp.cov_V.transpose(), 1e-12));
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov_E);
      EXPECT_GT(es.eigenvalues()(0), 0.0);
      const Eigen::Vector3d ray = (p_E - c).normalized();
      EXPECT_GT(std::abs(es.eigenvectors().col(2).dot(ray)), 0.99);
      EXPECT_GE(mp.n_observations, 1u);
    }
    EXPECT_EQ(ids.size(), o.map.size());  // unique
    if (!prev_ids.empty()) {
      int common_ids = 0;
      for (auto id : ids) common_ids += prev_ids.count(id);
      if (common_ids > 0.5 * ids.size()) ++overlapping;
    }
    prev_ids = ids;
  }
  EXPECT_GE(keyframes, 10);
  EXPECT_NEAR(meanOf(z_nees), 1.0, 0.2);  // the error is as large as the covariance claims
  EXPECT_GE(overlapping, keyframes - 2);  // consecutive keyframes share most points
  EXPECT_LE(r.out.back().n_keyframes, 10u);
}

TEST(VoEmulator, MapCovarianceGrowsWithDepthAndShrinksWithObservations) {
  VoEmulatorParams p = quiet();
  const auto at = [](double height) {
    return [height](double t) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() << 0.02 * t, 0.0, height;  // slow: consecutive keyframes see the same points
      return T;
    };
  };
  const auto meanTrace = [](const VoOutput& o, std::uint32_t n_obs) {
    double s = 0.0;
    int n = 0;
    for (const auto& mp : o.map) {
      if (mp.n_observations != n_obs) continue;
      s += mp.cov_V.trace();
      ++n;
    }
    return n ? s / n : -1.0;
  };
  // Depth: the first keyframe at 1 m against at 3 m (n_obs = 1 everywhere).
  const auto firstKeyframe = [&](double height) {
    VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
    VoFrameInput in;
    in.t = 0.0;
    for (int k = 0; k < 2000; ++k) {
      in.t = k * kFrameDt;
      in.T_E_S = at(height)(in.t * 10.0);
      in.q_ES_given = common::quatIdentity();
      VoOutput o = emu.processFrame(in);
      if (o.keyframe) return o;
    }
    return VoOutput();
  };
  const VoOutput low = firstKeyframe(1.0), high = firstKeyframe(3.0);
  ASSERT_TRUE(low.keyframe && high.keyframe);
  EXPECT_GT(meanTrace(high, 1), 5.0 * meanTrace(low, 1));  // sigma ~ depth (x3), trace ~ depth^2
  // Observations: a point seen in more keyframes is tighter.
  VoEmulator emu(p, cameraExtrinsic(), richFloor(), Footprint());
  std::map<std::uint64_t, double> trace_of;
  int shrunk = 0, grown = 0;
  for (int k = 0; k < 4000; ++k) {
    VoFrameInput in;
    in.t = k * kFrameDt;
    in.T_E_S = at(1.0)(in.t * 10.0);
    in.q_ES_given = common::quatIdentity();
    const VoOutput o = emu.processFrame(in);
    for (const auto& mp : o.map) {
      const auto it = trace_of.find(mp.id);
      if (it != trace_of.end() && mp.n_observations > 1 && mp.n_observations <= 4) {
        (mp.cov_V.trace() < it->second ? shrunk : grown)++;
      }
      trace_of[mp.id] = mp.cov_V.trace();
    }
  }
  EXPECT_GT(shrunk, 100);
  EXPECT_LT(grown, shrunk / 10);  // depth changes between keyframes are small against 1/n
}

TEST(VoEmulator, DeterministicForASeed) {
  VoEmulatorParams p;
  p.dropout_rate = 0.5;
  p.drift_position = 0.001;
  p.bad_init_probability = 0.3;
  p.lost_auto_reset = 0.5;
  const auto once = [&](std::uint64_t seed) {
    VoEmulatorParams q = p;
    q.seed = seed;
    VoEmulator emu(q, cameraExtrinsic(), richFloor(), Footprint());
    return run(emu, handheld, 0.0, 2000);
  };
  const FrameLog a = once(7), b = once(7), c = once(8);
  bool differs = false;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(a.out[k].stage, b.out[k].stage);
    ASSERT_EQ(a.out[k].reset_count, b.out[k].reset_count);
    EXPECT_EQ(a.out[k].T_V_B.matrix(), b.out[k].T_V_B.matrix());  // bit-identical
    ASSERT_EQ(a.out[k].map.size(), b.out[k].map.size());
    for (std::size_t i = 0; i < a.out[k].map.size(); ++i) {
      EXPECT_EQ(a.out[k].map[i].id, b.out[k].map[i].id);
      EXPECT_EQ(a.out[k].map[i].p_V, b.out[k].map[i].p_V);
    }
    differs = differs || a.out[k].stage != c.out[k].stage ||
              !(a.out[k].T_V_B.matrix() == c.out[k].T_V_B.matrix());
  }
  EXPECT_TRUE(differs);
}

TEST(VoEmulator, RejectsBadFramesWithoutChangingState) {
  VoEmulator emu(VoEmulatorParams(), cameraExtrinsic(), richFloor(), Footprint());
  VoFrameInput in;
  in.t = 1.0;
  in.T_E_S = handheld(1.0);
  EXPECT_EQ(emu.check(in), "");
  emu.processFrame(in);
  VoFrameInput dup = in;
  EXPECT_EQ(emu.check(dup), "duplicate stamp");
  VoFrameInput back = in;
  back.t = 0.5;
  EXPECT_EQ(emu.check(back), "time going backwards");
  VoFrameInput nan = in;
  nan.t = 2.0;
  nan.T_E_S.translation().x() = std::nan("");
  EXPECT_EQ(emu.check(nan), "non-finite pose");
  EXPECT_THROW(emu.processFrame(nan), std::invalid_argument);
  VoFrameInput bad_q = in;
  bad_q.t = 2.0;
  bad_q.q_ES_given = common::Quat(2.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(emu.check(bad_q), "invalid given orientation");
  VoFrameInput ok = in;
  ok.t = 2.0;
  EXPECT_EQ(emu.processFrame(ok).frame_count, 2u);  // the rejected ones did not count
}

TEST(VoEmulator, ParamsFromConfigFileAndValidation) {
  const auto src = common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/vo_emulator.yaml");
  common::ParamReader reader(src);
  const VoEmulatorParams p = VoEmulatorParams::fromParams(reader);
  EXPECT_DOUBLE_EQ(p.scale, 1.26);
  EXPECT_DOUBLE_EQ(p.position_sigma, 0.005);
  EXPECT_NEAR(p.orientation_sigma, 0.2 * kDegToRad, 1e-15);
  EXPECT_DOUBLE_EQ(p.latency, 0.02);
  EXPECT_DOUBLE_EQ(p.relocalize_timeout, 0.5);
  EXPECT_DOUBLE_EQ(p.bad_init_probability, 0.0);

  const auto errorOf = [](const std::string& yaml) {
    auto s = common::YamlParamSource::fromString(yaml);
    common::ParamReader r(s);
    try {
      VoEmulatorParams::fromParams(r);
    } catch (const common::ParamError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(errorOf("scale: {lambda: -1}").find("scale/lambda"), std::string::npos);
  EXPECT_NE(errorOf("tracking: {quality_lost: 0.5, quality_recover: 0.4}").find("tracking/quality_recover"),
            std::string::npos);
  EXPECT_NE(errorOf("dropout: {windows: [1.0, 2.0, 3.0]}").find("dropout/windows"), std::string::npos);
  EXPECT_NE(errorOf("dropout: {windows: [2.0, 1.0]}").find("dropout/windows"), std::string::npos);
  EXPECT_NE(errorOf("scale: {mode: magic}").find("scale/mode"), std::string::npos);
  EXPECT_NE(errorOf("latency: .nan").find("latency"), std::string::npos);
  EXPECT_NE(errorOf("offset: {position: [1, 2]}").find("offset/position"), std::string::npos);
}
