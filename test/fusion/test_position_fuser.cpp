// The robust integration (thesis 5.2) around the filter: initialisation, convergence from
// lambda0 = 10, accuracy, dropout and re-initialisation, latency from stamps, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>

#include "../support/fusion_sim_data.h"

using namespace monoquad;
using namespace monoquad::fusion;
using namespace monoquad::fusion::testing;

namespace {

struct RunStats {
  double t_init = -1.0;        // first valid output
  double t_healthy = -1.0;
  double t_scale_within_2pc = -1.0;  // from then on the scale stays within 2 %
  double rms_p = 0.0, rms_v = 0.0;   // over records after `eval_from`
  int n = 0;
  bool any_nan = false;
  double min_eig_at_init = 0.0;
};

RunStats runAndMeasure(PositionFuser& fuser, const SimData& data, double eval_from) {
  RunStats st;
  double se_p = 0.0, se_v = 0.0;
  double last_bad_scale = -1.0;
  run(fuser, data, [&](const Record& r) {
    if (!r.p_err.allFinite() || !r.v_err.allFinite()) st.any_nan = true;
    if (!r.valid) return;
    if (st.t_init < 0.0) {
      st.t_init = r.t;
      st.min_eig_at_init = Eigen::SelfAdjointEigenSolver<StateCov>(r.P).eigenvalues().minCoeff();
    }
    if (r.phase == Phase::Healthy && st.t_healthy < 0.0) st.t_healthy = r.t;
    if (std::abs(r.scale / r.scale_true - 1.0) > 0.02) last_bad_scale = r.t;
    if (r.t >= eval_from) {
      se_p += r.p_err.squaredNorm();
      se_v += r.v_err.squaredNorm();
      ++st.n;
    }
  });
  st.t_scale_within_2pc = last_bad_scale;
  st.rms_p = st.n ? std::sqrt(se_p / st.n) : std::numeric_limits<double>::infinity();
  st.rms_v = st.n ? std::sqrt(se_v / st.n) : std::numeric_limits<double>::infinity();
  return st;
}

// The hand-held stream of `duration` s with one camera blackout [from, to).
SimConfig withDropout(double duration, double from, double to) {
  SimConfig c;
  c.duration = duration;
  c.dropouts = {{from, to}};
  return c;
}

}  // namespace

// 5.2.2: the filter starts after 20 consecutive good VO measurements, with a positive definite
// covariance (no rank-one start), at lambda0 = 10.
TEST(PositionFuser, InitialisesAfter20GoodVoWithPositiveDefiniteCovariance) {
  SimConfig c;
  c.duration = 2.0;
  const SimData data = generate(c);
  PositionFuser fuser;
  const RunStats st = runAndMeasure(fuser, data, 1e9);
  // VO frames at 40 Hz from 0.1 s: the 20th (stamp 0.575 s) arrives 20 ms later.
  EXPECT_NEAR(st.t_init, 0.575 + 0.02, 0.003);
  EXPECT_GT(st.min_eig_at_init, 0.0);
  EXPECT_EQ(fuser.status().origin_reset_count, 1u);
}

// A VO jump before initialisation restarts the count of good measurements.
TEST(PositionFuser, JumpBeforeInitRestartsCount) {
  SimConfig c;
  c.duration = 2.0;
  SimData data = generate(c);
  int vo_seen = 0;
  for (auto& e : data.events) {
    if (e.kind == Event::kVo && ++vo_seen >= 10) e.vo.pbar_VS += Eigen::Vector3d(3.0, 0.0, 0.0);
  }
  PositionFuser fuser;
  const RunStats st = runAndMeasure(fuser, data, 1e9);
  EXPECT_NEAR(st.t_init, 0.1 + (9 + 19) * 0.025 + 0.02, 0.003);
  EXPECT_GE(fuser.status().vo_rejected_count, 1u);
}

// Issue 5: lambda from 10 to within 2 % in 5 s of hand-held motion; then position RMS <= 2 cm
// and velocity RMS <= 5 cm/s, with a slow 0.3 deg attitude error from the attitude filter.
TEST(PositionFuser, ConvergesFromLambda10AndIsAccurate) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SimConfig c;
    c.seed = seed;
    c.attitude_error = 0.3 * common::kDegToRad;
    const SimData data = generate(c);
    PositionFuser fuser;
    const RunStats st = runAndMeasure(fuser, data, 6.0);
    std::printf("seed %u (0.3 deg tilt error): scale within 2 %% %.3f s after init, HEALTHY after %.3f s, "
                "position RMS %.4f m, velocity RMS %.4f m/s\n",
                seed, st.t_scale_within_2pc - st.t_init, st.t_healthy - st.t_init, st.rms_p, st.rms_v);
    EXPECT_GT(st.t_init, 0.0);
    EXPECT_LT(st.t_scale_within_2pc - st.t_init, 5.0) << "seed " << seed;
    EXPECT_GT(st.t_healthy, 0.0);
    EXPECT_LT(st.rms_p, 0.02) << "seed " << seed;
    EXPECT_LT(st.rms_v, 0.05) << "seed " << seed;
    EXPECT_EQ(fuser.phase(), Phase::Healthy);
    EXPECT_FALSE(st.any_nan);
    EXPECT_NEAR(fuser.status().scale, 1.26, 0.02);
    // The accelerometer bias is observable under rotation; it also absorbs the tilt error
    // (g sin(0.3 deg) = 0.05 m/s^2), which is what keeps the position accurate.
    EXPECT_LT((fuser.status().accel_bias - data.accel_bias_end).norm(), 0.03 + common::kGravity * c.attitude_error);
  }
}

// Issue 5: a 2 s VO dropout is detected within 0.6 s, the VO is asked to reset, the filter
// re-initialises at the new origin and re-converges within 2 s of the VO returning.
TEST(PositionFuser, DropoutDetectedReinitialisedReconverged) {
  const SimData data = generate(withDropout(16.0, 8.0, 10.0));
  PositionFuser fuser;
  double t_lost = -1.0, t_reset_request = -1.0, t_reinit = -1.0, t_back_healthy = -1.0;
  double last_bad_scale = -1.0;
  double v_err_at_reinit = 0.0;
  std::uint32_t origin_count_before = 0;
  double se_p = 0.0;
  int n = 0;
  run(fuser, data, [&](const Record& r) {
    if (r.t < 8.0) origin_count_before = fuser.status().origin_reset_count;
    if (r.t >= 8.0 && r.phase == Phase::Lost && t_lost < 0.0) t_lost = r.t;
    if (t_reset_request < 0.0 && fuser.takeVoResetRequest()) t_reset_request = r.t;
    if (t_lost > 0.0 && r.valid && t_reinit < 0.0) {
      t_reinit = r.t;
      v_err_at_reinit = r.v_err.norm();
    }
    if (t_reinit > 0.0 && r.phase == Phase::Healthy && t_back_healthy < 0.0) t_back_healthy = r.t;
    if (t_reinit > 0.0 && std::abs(r.scale / r.scale_true - 1.0) > 0.02) last_bad_scale = r.t;
    if (r.t > 12.0 && r.valid) {
      se_p += r.p_err.squaredNorm();
      ++n;
    }
  });
  std::printf("dropout 8-10 s: lost after %.3f s, scale within 2 %% %.3f s and HEALTHY %.3f s after the VO "
              "returned; velocity error at re-initialisation %.3f m/s\n",
              t_lost - 8.0, last_bad_scale - 10.0, t_back_healthy - 10.0, v_err_at_reinit);
  // The IMU-only bridge carried the velocity over the 2.7 s without a filter.
  EXPECT_LT(v_err_at_reinit, 0.1);
  // The last frame before the dropout has stamp 7.975 s.
  EXPECT_GT(t_lost, 8.0);
  EXPECT_LT(t_lost - 8.0, 0.6);
  // The VO keeps its map while it relocalises: vo/reset when it reports LOST (its
  // relocalize_timeout after the last good frame), not at the fuser's own loss.
  EXPECT_GE(t_reset_request, t_lost);
  EXPECT_LT(t_reset_request - 8.0, 0.6);
  EXPECT_GT(t_reinit, 10.0);
  EXPECT_LT(last_bad_scale - 10.0, 2.0);
  EXPECT_GT(t_back_healthy, 10.0);
  EXPECT_LT(t_back_healthy - 10.0, 2.0);
  EXPECT_EQ(fuser.status().origin_reset_count, origin_count_before + 1);
  ASSERT_GT(n, 0);
  EXPECT_LT(std::sqrt(se_p / n), 0.02);  // relative to the new origin
}

// A camera blackout (no frames, so no VO pose or status) leaves the VO its map: the fuser goes
// LOST but asks for no vo/reset while the VO is silent, and re-initialises on the same map
// when the VO tracks again.
TEST(PositionFuser, SilentVoKeepsItsMap) {
  SimConfig c;
  c.duration = 14.0;
  SimData data = generate(c);
  data.events.erase(std::remove_if(data.events.begin(), data.events.end(),
                                   [](const Event& e) { return e.kind != Event::kImu && e.vo.t >= 8.0 && e.vo.t < 9.0; }),
                    data.events.end());
  PositionFuser fuser;
  bool reset_requested = false;
  double t_lost = -1.0, t_back_healthy = -1.0;
  run(fuser, data, [&](const Record& r) {
    if (fuser.takeVoResetRequest()) reset_requested = true;
    if (r.t >= 8.0 && r.phase == Phase::Lost && t_lost < 0.0) t_lost = r.t;
    if (t_lost > 0.0 && r.phase == Phase::Healthy && t_back_healthy < 0.0) t_back_healthy = r.t;
  });
  EXPECT_FALSE(reset_requested);
  EXPECT_GT(t_lost, 8.0);
  EXPECT_LT(t_lost - 8.0, 0.6);
  EXPECT_GT(t_back_healthy, 9.0);
  EXPECT_LT(t_back_healthy - 9.0, 2.0);
}

namespace {

struct HoverDropoutResult {
  double t_back_healthy = -1.0;     // first HEALTHY after the VO returned
  double max_scale_err = 0.0;       // relative, after the re-initialisation
  double max_scale_sigmas = 0.0;    // the same in units of the filter's own std(lambda)
  double rms_p_after = 0.0;         // [m] from 1 s after the VO returned
  double rms_v_after = 0.0;         // [m/s]
  std::uint32_t handovers = 0;
  bool handed_over_at_healthy = false;
};

// Excited hand-held motion, then a hover from 8 s, a VO blackout at 14-16 s+ in the hover and
// a new map whose scale is 30 % larger (as a re-initialised SVO picks its own scale).
HoverDropoutResult runHoverDropout(const FuserParams& params, double dropout_s, bool scene_depth) {
  SimConfig c = withDropout(24.0, 14.0, 14.0 + dropout_s);
  c.settle_from = 8.0;
  c.reinit_scale_factor = 1.3;
  c.scene_depth = scene_depth;
  const SimData data = generate(c);
  const double t_return = 14.0 + dropout_s;
  PositionFuser fuser(params);
  HoverDropoutResult res;
  bool reinit = false;
  double se_p = 0.0, se_v = 0.0;
  int n = 0;
  run(fuser, data, [&](const Record& r) {
    if (r.t < t_return) return;
    if (r.valid) reinit = true;
    if (reinit && r.valid) {
      const double err = std::abs(r.scale / r.scale_true - 1.0);
      res.max_scale_err = std::max(res.max_scale_err, err);
      res.max_scale_sigmas = std::max(res.max_scale_sigmas, err / (std::sqrt(r.P(kS, kS)) / r.x[kS]));
    }
    if (r.phase == Phase::Healthy && res.t_back_healthy < 0.0) {
      res.t_back_healthy = r.t - t_return;
      res.handed_over_at_healthy = fuser.status().scale_handed_over;
    }
    if (r.t > t_return + 1.0 && r.valid) {
      se_p += r.p_err.squaredNorm();
      se_v += r.v_err.squaredNorm();
      ++n;
    }
  });
  res.handovers = fuser.status().handover_count;
  res.rms_p_after = n ? std::sqrt(se_p / n) : std::numeric_limits<double>::infinity();
  res.rms_v_after = n ? std::sqrt(se_v / n) : std::numeric_limits<double>::infinity();
  return res;
}

}  // namespace

// Issue 5 in hover: a VO dropout while hovering (no excitation, the new map's scale is
// unobservable) re-converges within 2 s of the VO returning, through the scale hand-over
// from the camera height carried over the loss by the IMU. 2 s and 3 s (issue 6) blackouts.
// The hand-over is as good as the IMU-only height over the loss (here 2.3 and 3.4 cm at
// 1.5 m): the scale is claimed with that uncertainty, and the error stays within it.
TEST(PositionFuser, HoverDropoutReconvergesThroughScaleHandover) {
  for (const double dropout : {2.0, 3.0}) {
    const HoverDropoutResult r = runHoverDropout(FuserParams(), dropout, true);
    std::printf("hover, %.0f s dropout, new map scale x1.3: HEALTHY %.3f s after the VO returned, max scale "
                "error %.2f %% (%.2f sigma), then position RMS %.4f m, velocity RMS %.4f m/s\n",
                dropout, r.t_back_healthy, 100.0 * r.max_scale_err, r.max_scale_sigmas, r.rms_p_after,
                r.rms_v_after);
    EXPECT_EQ(r.handovers, 1u);
    EXPECT_TRUE(r.handed_over_at_healthy);
    EXPECT_GT(r.t_back_healthy, 0.0);
    EXPECT_LT(r.t_back_healthy, 2.0);
    EXPECT_LT(r.max_scale_err, 0.05);
    EXPECT_LT(r.max_scale_sigmas, 3.0);
    EXPECT_LT(r.rms_p_after, 0.02);
    EXPECT_LT(r.rms_v_after, 0.05);
  }
}

// Without a scene depth (or with the hand-over disabled) the re-initialised scale is not
// claimed in hover: the fuser stays INITIALISING rather than fly on a guessed scale.
TEST(PositionFuser, HoverDropoutWithoutDepthDoesNotClaimScale) {
  const HoverDropoutResult no_depth = runHoverDropout(FuserParams(), 2.0, false);
  EXPECT_EQ(no_depth.handovers, 0u);
  EXPECT_LT(no_depth.t_back_healthy, 0.0);
  FuserParams off;
  off.handover.enabled = false;
  const HoverDropoutResult disabled = runHoverDropout(off, 2.0, true);
  EXPECT_EQ(disabled.handovers, 0u);
  EXPECT_LT(disabled.t_back_healthy, 0.0);
}

// A short loss (< 0.5 s, 5.2.3) is bridged by the IMU without re-initialisation.
TEST(PositionFuser, ShortDropoutBridged) {
  const SimData data = generate(withDropout(12.0, 8.0, 8.3));
  PositionFuser fuser;
  double max_err = 0.0;
  run(fuser, data, [&](const Record& r) {
    if (r.t > 8.0) max_err = std::max(max_err, r.p_err.norm());
  });
  EXPECT_EQ(fuser.phase(), Phase::Healthy);
  EXPECT_EQ(fuser.status().origin_reset_count, 1u);
  EXPECT_LT(max_err, 0.05);
}

// Pitfall of the published filter: VO latency handled from the stamps. A 30 ms latency raises
// the position RMS by at most 1 cm over no latency, and the measured latency is reported.
TEST(PositionFuser, LatencyFromStamps) {
  double rms[2];
  const double latency[2] = {0.0, 0.03};
  for (int i = 0; i < 2; ++i) {
    SimConfig c;
    c.vo_latency = latency[i];
    const SimData data = generate(c);
    PositionFuser fuser;
    const RunStats st = runAndMeasure(fuser, data, 6.0);
    rms[i] = st.rms_p;
    EXPECT_NEAR(fuser.status().vo_latency, latency[i], 0.003);
    EXPECT_LT((fuser.status().accel_bias - data.accel_bias_end).norm(), 0.02);
  }
  std::printf("position RMS: latency 0 ms %.4f m, 30 ms %.4f m\n", rms[0], rms[1]);
  EXPECT_LT(rms[1] - rms[0], 0.01);
  EXPECT_LT(rms[1], 0.02);
}

// Pitfall: the scale random walk must let the filter follow a slow scale drift of the VO
// (here +0.1 %/s, 4 % over the run).
TEST(PositionFuser, TracksSlowScaleDrift) {
  SimConfig c;
  c.duration = 40.0;
  c.scale_drift = 0.001;
  const SimData data = generate(c);
  PositionFuser fuser;
  double max_rel_err = 0.0;
  double se_p = 0.0;
  int n = 0;
  run(fuser, data, [&](const Record& r) {
    if (r.t < 10.0 || !r.valid) return;
    max_rel_err = std::max(max_rel_err, std::abs(r.scale / r.scale_true - 1.0));
    se_p += r.p_err.squaredNorm();
    ++n;
  });
  EXPECT_LT(max_rel_err, 0.01);
  EXPECT_LT(std::sqrt(se_p / n), 0.02);
  EXPECT_EQ(fuser.phase(), Phase::Healthy);
}

// Issue 5: a hover-only run must not claim a converged scale.
TEST(PositionFuser, HoverDoesNotClaimScale) {
  SimConfig c = hoverConfig();
  c.duration = 20.0;
  const SimData data = generate(c);
  PositionFuser fuser;
  bool ever_healthy = false;
  double min_rel_std = 1e9;
  run(fuser, data, [&](const Record& r) {
    if (r.phase == Phase::Healthy) ever_healthy = true;
    if (r.valid) min_rel_std = std::min(min_rel_std, std::sqrt(r.P(kS, kS)) / r.x[kS]);
  });
  EXPECT_FALSE(ever_healthy);
  EXPECT_GT(min_rel_std, 0.2);
  EXPECT_EQ(fuser.phase(), Phase::Initialising);
  const FuserStatus s = fuser.status();
  EXPECT_GT(std::sqrt(s.scale_variance) / s.scale, 0.2);
}

// Bad input never crashes, never propagates, is counted once per kind in the log.
TEST(PositionFuser, BadInputDroppedAndCounted) {
  SimConfig c;
  c.duration = 10.0;
  const SimData data = generate(c);
  PositionFuser fuser;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t k = 0;
  bool any_nan = false;
  for (const auto& e : data.events) {
    feed(fuser, e);
    ++k;
    if (e.kind == Event::kImu && k % 97 == 0) {
      ImuSample bad = e.imu;
      bad.accel_S.x() = nan;
      EXPECT_FALSE(fuser.addImu(bad));
      EXPECT_FALSE(fuser.addImu(e.imu));  // duplicate stamp
      ImuSample old = e.imu;
      old.t -= 0.01;
      EXPECT_FALSE(fuser.addImu(old));    // out of order
      ImuSample unnorm = e.imu;
      unnorm.t += 1e-6;
      unnorm.q_ES.coeffs() *= 3.0;
      EXPECT_FALSE(fuser.addImu(unnorm));
      ImuSample future = e.imu;  // a corrupted stamp a day ahead: dropped, the stream goes on
      future.t += 86400.0;
      EXPECT_FALSE(fuser.addImu(future));
    }
    if (e.kind == Event::kVo && k % 13 == 0) {
      VoSample bad = e.vo;
      bad.t += 0.001;
      bad.pbar_VS.y() = std::numeric_limits<double>::infinity();
      EXPECT_FALSE(fuser.addVo(bad));
      EXPECT_FALSE(fuser.addVo(e.vo));    // duplicate
    }
    const FuserOutput out = fuser.output();
    if (!out.p_ES.allFinite() || !out.v_ES.allFinite()) any_nan = true;
  }
  EXPECT_FALSE(any_nan);
  EXPECT_EQ(fuser.phase(), Phase::Healthy);
  const auto& rej = fuser.rejects();
  EXPECT_GT(rej.count("imu_not_finite"), 10u);
  EXPECT_GT(rej.count("imu_duplicate"), 10u);
  EXPECT_GT(rej.count("imu_out_of_order"), 10u);
  EXPECT_GT(rej.count("imu_bad_quaternion"), 10u);
  EXPECT_GT(rej.count("imu_time_jump"), 10u);
  EXPECT_GT(rej.count("vo_not_finite"), 5u);
  EXPECT_GT(rej.count("vo_duplicate"), 5u);
  EXPECT_EQ(fuser.status().bad_input_count, rej.total());
  int first_time_logs = 0;
  for (const auto& m : fuser.takeLogMessages()) {
    if (m.find("dropped input") != std::string::npos) ++first_time_logs;
  }
  EXPECT_EQ(first_time_logs, 7);  // one per kind above
}

// 5.2.2: a single giant VO jump is gated (counted, no effect); a persistent one means the VO
// is broken: lost and /vo/reset.
TEST(PositionFuser, VoJumpsGatedThenLost) {
  SimConfig c;
  c.duration = 14.0;
  SimData data = generate(c);
  for (auto& e : data.events) {
    if (e.kind != Event::kVo) continue;
    if (e.vo.t > 8.0 && e.vo.t < 8.01) e.vo.pbar_VS += Eigen::Vector3d(0.0, 0.5, 0.0);  // one jump
    if (e.vo.t > 11.0) e.vo.pbar_VS += Eigen::Vector3d(1.0, 0.0, 0.0);               // map corrupted
  }
  PositionFuser fuser;
  double max_err_after_jump = 0.0;
  double t_lost = -1.0;
  run(fuser, data, [&](const Record& r) {
    if (r.t > 8.0 && r.t < 11.0) max_err_after_jump = std::max(max_err_after_jump, r.p_err.norm());
    if (r.t > 11.0 && r.phase == Phase::Lost && t_lost < 0.0) t_lost = r.t;
    if (r.t > 8.0 && r.t < 11.0) {
      EXPECT_EQ(r.phase, Phase::Healthy);
    }
  });
  EXPECT_LT(max_err_after_jump, 0.02);
  EXPECT_GT(t_lost, 11.0);
  EXPECT_LT(t_lost, 11.5);
  EXPECT_TRUE(fuser.takeVoResetRequest());
  // The single jump is dropped or, by the soft gate, applied with its noise inflated by NIS / gate
  // (the error bound above holds either way); the corrupted map is rejected until lost.
  EXPECT_GE(fuser.status().vo_rejected_count + fuser.status().vo_softened_count, 9u);
  EXPECT_GE(fuser.status().vo_rejected_count, 8u);
}

// Missing IMU: a gap longer than max_imu_gap, or the node's timeout, stops the filter.
TEST(PositionFuser, MissingImuIsLost) {
  SimConfig c;
  c.duration = 8.0;
  SimData data = generate(c);
  PositionFuser fuser;
  bool lost_in_gap = false;
  for (const auto& e : data.events) {
    if (e.kind == Event::kImu && e.imu.t > 6.0 && e.imu.t < 6.3) continue;  // 0.3 s gap
    feed(fuser, e);
    if (e.kind == Event::kImu && e.imu.t >= 6.3 && e.imu.t < 6.31 && fuser.phase() == Phase::Lost) lost_in_gap = true;
  }
  EXPECT_TRUE(lost_in_gap);
  EXPECT_GE(fuser.rejects().count("imu_gap"), 1u);

  PositionFuser fuser2;
  for (const auto& e : data.events) {
    if (e.kind == Event::kImu && e.imu.t > 5.0) break;
    feed(fuser2, e);
  }
  ASSERT_EQ(fuser2.phase(), Phase::Healthy);
  fuser2.reportImuTimeout(0.2);
  EXPECT_EQ(fuser2.phase(), Phase::Lost);
  EXPECT_FALSE(fuser2.output().valid);
}

// Divergence (here: a covariance bound that any state violates) is reported as lost.
TEST(PositionFuser, DivergenceIsLost) {
  SimConfig c;
  c.duration = 2.0;
  const SimData data = generate(c);
  FuserParams p;
  p.max_state_variance = 1e-9;
  PositionFuser fuser(p);
  run(fuser, data, [](const Record&) {});
  EXPECT_EQ(fuser.phase(), Phase::Lost);
  bool logged = false;
  for (const auto& m : fuser.takeLogMessages()) logged |= m.find("diverged") != std::string::npos;
  EXPECT_TRUE(logged);
}

// The VO re-initialising by itself (new reset_count) moves its origin: the filter restarts and
// the origin counter tells the controller. /fusion/reset does the same on request.
TEST(PositionFuser, VoResetCountAndFusionReset) {
  SimConfig c;
  c.duration = 10.0;
  SimData data = generate(c);
  for (auto& e : data.events) {
    if (e.kind == Event::kStatus && e.vo.t >= 6.0) e.reset_count = 1;
  }
  PositionFuser fuser;
  bool was_lost = false;
  for (const auto& e : data.events) {
    feed(fuser, e);
    if (e.arrival > 6.0 && fuser.phase() == Phase::Lost) was_lost = true;
  }
  EXPECT_TRUE(was_lost);
  EXPECT_EQ(fuser.status().origin_reset_count, 2u);
  EXPECT_TRUE(fuser.running());

  fuser.reset();
  EXPECT_EQ(fuser.phase(), Phase::Waiting);
  EXPECT_FALSE(fuser.output().valid);
  EXPECT_TRUE(fuser.takeVoResetRequest());
  EXPECT_FALSE(fuser.takeVoResetRequest());
}

// Lost and no good VO: /vo/reset is repeated every vo_reset_retry while the VO cannot track
// (relocalising), never while it builds a new map (initialising): that would restart it; nor
// right after it has started tracking again, before its first pose is in.
TEST(PositionFuser, NoVoResetRetryWhileTheVoInitialises) {
  const SimConfig c = withDropout(20.0, 8.0, 17.0);
  // A VO that keeps relocalising through the blackout, and one that builds a new map.
  SimData relocalising = generate(c);
  for (auto& e : relocalising.events) {
    if (e.kind == Event::kStatus && inDropout(c, e.vo.t)) e.stage = VoStage::Relocalizing;
  }
  SimData initialising = relocalising;
  for (auto& e : initialising.events) {
    if (e.kind == Event::kStatus && inDropout(c, e.vo.t)) e.stage = VoStage::Initializing;
  }
  auto resetRequests = [](const SimData& data) {
    PositionFuser fuser;
    int requests = 0;
    run(fuser, data, [&](const Record&) { requests += fuser.takeVoResetRequest() ? 1 : 0; });
    return requests;
  };
  EXPECT_GE(resetRequests(relocalising), 3);  // on loss at 8.5 s, then every 3 s
  EXPECT_EQ(resetRequests(initialising), 1);
  // Initialising until 11.6 s, then tracking but its poses not yet in when the retry is due.
  SimData late_pose = initialising;
  for (auto& e : late_pose.events) {
    if (e.kind == Event::kStatus && e.vo.t >= 11.6 && inDropout(c, e.vo.t)) e.stage = VoStage::Tracking;
  }
  EXPECT_EQ(resetRequests(late_pose), 2);  // the second only 3 s after tracking began
}

TEST(PositionFuser, ParamsValidated) {
  auto src = common::YamlParamSource::fromString("scale_min: 2.0\nscale_max: 1.0\n");
  common::ParamReader r(src);
  EXPECT_THROW(loadFuserParams(r), common::ParamError);
  auto src2 = common::YamlParamSource::fromString("sigma_vs: -1\n");
  common::ParamReader r2(src2);
  EXPECT_THROW(loadFuserParams(r2), common::ParamError);
  auto src3 = common::YamlParamSource::fromString("scale_handover:\n  camera_axis_S: [0, 0, 0]\n");
  common::ParamReader r4(src3);
  EXPECT_THROW(loadFuserParams(r4), common::ParamError);
  auto ok = common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/position_fuser.yaml");
  common::ParamReader r3(ok);
  const FuserParams p = loadFuserParams(r3);
  EXPECT_EQ(p.init_good_count, 20);
  EXPECT_DOUBLE_EQ(p.initial_scale, 10.0);
}

// A scale that looks certain but does not fit the VO (here: the VO twice as noisy as sigma_vs,
// mean NIS ~12 instead of 3) is never declared HEALTHY; with the matched VO it is (above). The
// simulator chain's tilt errors produce the same signature (docs/fusion.md).
TEST(PositionFuser, InconsistentFitNotHealthy) {
  SimConfig c;
  c.duration = 12.0;
  c.vo_sigma = 2.0 * FuserParams().noise.sigma_vs;
  const SimData data = generate(c);
  PositionFuser fuser;
  bool ever_healthy = false;
  run(fuser, data, [&](const Record& r) { ever_healthy |= r.phase == Phase::Healthy; });
  EXPECT_FALSE(ever_healthy);
  EXPECT_EQ(fuser.phase(), Phase::Initialising);
  EXPECT_GT(fuser.status().mean_vision_nis, 6.0);
}
