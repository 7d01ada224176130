// Optical-flow velocity and range aiding of the position fuser (docs/flow.md): the update
// models against numerical differentiation, the consistency of the updates, and a VO loss in
// hover held HEALTHY on flow and range.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include "../support/fusion_sim_data.h"
#include "monoquad/common/random.h"

using namespace monoquad;
using namespace monoquad::fusion;
using namespace monoquad::fusion::testing;

namespace {

// Optical flow and range as the flow node and the sonar give them: the body velocity across
// the optical axis at 100 Hz (stamped at the middle of the frame interval, 10 ms late) and the
// range along body -z at 40 Hz, from the truth with white noise.
struct AidingConfig {
  double flow_rate = 100.0, flow_sigma = 0.02, flow_latency = 0.01;
  double range_rate = 40.0, range_sigma = 0.008;
  unsigned seed = 11;
};

struct AidedEvent {
  double arrival;
  bool is_flow;
  FlowSample flow;
  RangeSample range;
};

std::vector<AidedEvent> aidingStream(const SimData& data, const AidingConfig& a) {
  std::vector<AidedEvent> out;
  std::mt19937 rng(a.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double T = data.config.duration;
  for (double t = 1.0 / a.flow_rate; t < T; t += 1.0 / a.flow_rate) {
    const Truth s = data.truthAt(t - 0.5 / a.flow_rate);
    FlowSample f;
    f.t = t - 0.5 / a.flow_rate;
    f.v_S = (s.R_ES.transpose() * s.v).head<2>() + a.flow_sigma * common::randomVector<2>(n01, rng);
    f.cov = a.flow_sigma * a.flow_sigma * Eigen::Matrix2d::Identity();
    out.push_back({t + a.flow_latency, true, f, {}});
  }
  for (double t = 0.0; t < T; t += 1.0 / a.range_rate) {
    const Truth s = data.truthAt(t);
    const double c = -(s.R_ES * Eigen::Vector3d(0, 0, -1)).z();
    out.push_back({t + 0.002, false, {}, RangeSample{t, s.p.z() / c + a.range_sigma * n01(rng)}});
  }
  std::sort(out.begin(), out.end(), [](const AidedEvent& x, const AidedEvent& y) { return x.arrival < y.arrival; });
  return out;
}

// run() with the aiding stream merged in arrival order (before IMU samples arriving later).
template <typename F>
void runAided(PositionFuser& fuser, const SimData& data, const std::vector<AidedEvent>& aid, F on_record) {
  std::size_t k = 0;
  SimData copy = data;
  std::vector<Event> events;
  events.swap(copy.events);
  for (const auto& e : events) {
    while (k < aid.size() && aid[k].arrival <= e.arrival) {
      if (aid[k].is_flow) {
        fuser.addFlow(aid[k].flow);
      } else {
        fuser.addRange(aid[k].range);
      }
      ++k;
    }
    copy.events = {e};
    run(fuser, copy, on_record);
  }
}

FuserParams aidedParams() {
  FuserParams p;
  p.flow.range_std = 0.008;
  p.flow.range_rel_std = 0.0;
  return p;
}

}  // namespace

TEST(FlowAiding, FlowJacobianMatchesNumericalDifferentiation) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    StateVec x = common::randomVector<kStateDim>(n01, rng);
    const Eigen::Matrix3d R_ES = common::expSO3(0.5 * common::randomVector3(n01, rng));
    const FlowJacobian H = ScaleKf::flowJacobian(R_ES);
    for (int i = 0; i < kStateDim; ++i) {
      const double h = 1e-6;
      StateVec xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const Eigen::Vector2d d = (ScaleKf::flowModel(xp, R_ES) - ScaleKf::flowModel(xm, R_ES)) / (2 * h);
      EXPECT_NEAR((d - H.col(i)).norm(), 0.0, 1e-8) << "state " << i;
    }
  }
}

TEST(FlowAiding, RangeJacobianMatchesNumericalDifferentiation) {
  std::mt19937 rng(6);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Vector3d axis(0, 0, -1);
  for (int trial = 0; trial < 20; ++trial) {
    StateVec x = common::randomVector<kStateDim>(n01, rng);
    const Eigen::Matrix3d R_ES = common::expSO3(0.3 * common::randomVector3(n01, rng));
    const RangeJacobian H = ScaleKf::rangeJacobian(R_ES, axis);
    for (int i = 0; i < kStateDim; ++i) {
      const double h = 1e-6;
      StateVec xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const double d = (*ScaleKf::rangeModel(xp, -1.2, R_ES, axis) - *ScaleKf::rangeModel(xm, -1.2, R_ES, axis)) / (2 * h);
      EXPECT_NEAR(d, H(0, i), 1e-7) << "state " << i;
    }
  }
  // A beam that does not point at the floor has no range model.
  EXPECT_FALSE(ScaleKf::rangeModel(StateVec::Zero(), -1.0, common::fromRollPitchYaw(1.6, 0, 0), axis));
}

TEST(FlowAiding, RangeOfATiltedBeam) {
  StateVec x = StateVec::Zero();
  x[kP + 2] = 0.5;
  const Eigen::Matrix3d R_ES = common::fromRollPitchYaw(0.3, 0.0, 0.0);
  EXPECT_NEAR(*ScaleKf::rangeModel(x, -1.0, R_ES, Eigen::Vector3d(0, 0, -1)), 1.5 / std::cos(0.3), 1e-12);
}

// A flow update corrects the velocity across the axis only: the vertical velocity keeps its
// variance, the horizontal one shrinks.
TEST(FlowAiding, UpdateObservesTheHorizontalBodyVelocity) {
  ScaleKf kf;
  StateCov P = StateCov::Identity();
  kf.reset(StateVec::Zero(), P);
  const Eigen::Matrix3d R_ES = common::fromRollPitchYaw(0.0, 0.0, 0.8);
  const UpdateResult r = kf.updateFlowVelocity(Eigen::Vector2d(0.5, 0.0), 1e-4 * Eigen::Matrix2d::Identity(), R_ES, 0.0);
  EXPECT_TRUE(r.applied);
  EXPECT_NEAR((R_ES.transpose() * kf.x().segment<3>(kV)).x(), 0.5, 1e-3);
  EXPECT_LT(kf.P()(kV, kV), 1e-3);
  EXPECT_NEAR(kf.P()(kV + 2, kV + 2), 1.0, 1e-9);
}

struct LossResult {
  bool healthy_throughout = false;  // HEALTHY and valid from the first HEALTHY before the loss to the end
  double max_p_err_loss = 0.0;      // [m] largest position error from the loss to 2 s after the VO returned
  double max_v_err_loss = 0.0;      // [m/s]
  double mean_flow_nis = 0.0;
  double nees_p = 0.0, nees_v = 0.0;  // time-averaged over the outage
  std::uint32_t origin_resets = 0;
  std::uint32_t range_applied = 0;
  double height_std_end = 0.0;        // [m] std of p_z at the end of the outage
};

LossResult hoverLoss(bool with_flow, double outage, unsigned seed) {
  SimConfig c = hoverConfig();
  c.duration = 24.0;
  c.settle_from = 8.0;
  c.dropouts = {{14.0, 14.0 + outage}};
  c.reinit_scale_factor = 1.3;
  c.seed = seed;
  // The hold starts with the hand wiggle (the VO's and the scale's excitation), then hovers.
  c.trajectory = handheldSpec();
  c.trajectory.seed = seed;
  const SimData data = generate(c);
  AidingConfig a;
  a.seed = seed + 100;
  const std::vector<AidedEvent> aid = with_flow ? aidingStream(data, a) : std::vector<AidedEvent>{};
  PositionFuser fuser(aidedParams());
  LossResult res;
  bool was_healthy = false;
  res.healthy_throughout = true;
  double nis_sum = 0.0, nees_p = 0.0, nees_v = 0.0;
  int nis_n = 0, nees_n = 0;
  std::uint32_t flow_applied = 0, resets = 0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  runAided(fuser, data, aid, [&](const Record& r) {
    // The fuser's origin is the VO map's it started from (a new map's only once the fuser
    // restarts on it: Record's own origin switches with the map's first pose).
    const FuserStatus s = fuser.status();
    if (s.origin_reset_count != resets) {
      resets = s.origin_reset_count;
      origin = data.originAt(r.t);
    }
    const Eigen::Vector3d p_err = r.p_err + r.p_true - (data.truthAt(r.t).p - origin);
    if (r.t < 13.0) {
      was_healthy = was_healthy || r.phase == Phase::Healthy;
      return;
    }
    if (r.phase != Phase::Healthy || !r.valid) res.healthy_throughout = false;
    if (s.flow_applied_count != flow_applied) {
      flow_applied = s.flow_applied_count;
      nis_sum += s.last_flow_nis;
      ++nis_n;
    }
    if (r.t >= 14.0 && r.t <= 14.0 + outage + 2.0 && r.valid) {
      res.max_p_err_loss = std::max(res.max_p_err_loss, p_err.norm());
      res.max_v_err_loss = std::max(res.max_v_err_loss, r.v_err.norm());
      if (r.t <= 14.0 + outage) {
        res.height_std_end = std::sqrt(r.P(kP + 2, kP + 2));
        nees_p += p_err.dot(r.P.block<3, 3>(kP, kP).inverse() * p_err);
        nees_v += r.v_err.dot(r.P.block<3, 3>(kV, kV).inverse() * r.v_err);
        ++nees_n;
      }
    }
  });
  res.healthy_throughout = res.healthy_throughout && was_healthy;
  res.mean_flow_nis = nis_n ? nis_sum / nis_n : 0.0;
  res.nees_p = nees_n ? nees_p / nees_n : 0.0;
  res.nees_v = nees_n ? nees_v / nees_n : 0.0;
  res.origin_resets = fuser.status().origin_reset_count;
  res.range_applied = fuser.status().range_applied_count;
  return res;
}

// Issue 17: a 3 s VO loss in hover (the VO emulator's blackout: lost after 0.5 s, a new map
// with a 30 % larger scale 0.2 s after the camera returns) with the flow healthy: the fuser
// stays HEALTHY (the controller keeps position control), the position error stays within
// 10 cm, and the new map starts from the bridge without a gap. Without flow it goes LOST.
TEST(FlowAiding, HoverVoLossHeldOnFlow) {
  const LossResult flow = hoverLoss(true, 3.0, 1);
  const LossResult none = hoverLoss(false, 3.0, 1);
  std::printf("3 s VO loss in hover: with flow HEALTHY throughout %d, max position error %.4f m, velocity %.4f m/s, "
              "mean flow NIS %.2f, NEES p %.2f v %.2f over the outage, %u range updates, height std %.4f m at its end; "
              "without flow HEALTHY throughout %d\n",
              flow.healthy_throughout, flow.max_p_err_loss, flow.max_v_err_loss, flow.mean_flow_nis, flow.nees_p,
              flow.nees_v, flow.range_applied, flow.height_std_end, none.healthy_throughout);
  EXPECT_TRUE(flow.healthy_throughout);
  EXPECT_LT(flow.max_p_err_loss, 0.10);
  EXPECT_LT(flow.max_v_err_loss, 0.10);
  EXPECT_EQ(flow.origin_resets, 2u);  // the start and the new map
  // The range held the height over the outage (40 Hz for 3 s).
  EXPECT_GT(flow.range_applied, 100u);
  EXPECT_LT(flow.height_std_end, 0.02);
  EXPECT_FALSE(none.healthy_throughout);
}

// NEES over the outage and flow NIS over 20 runs inside their 95 % bands (average of 20
// runs: chi2(20 n) / 20, n = 3 for position and velocity, 2 for the flow).
TEST(FlowAiding, MonteCarloNeesAndNisInsideChiSquareBand) {
  constexpr int kRuns = 20;
  double nees_p = 0.0, nees_v = 0.0, nis = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    const LossResult r = hoverLoss(true, 3.0, 1000 + run);
    nees_p += r.nees_p / kRuns;
    nees_v += r.nees_v / kRuns;
    nis += r.mean_flow_nis / kRuns;
  }
  std::printf("20 runs, 3 s VO loss on flow: ANEES position %.2f, velocity %.2f (band [2.02, 4.17]); ANIS flow %.2f "
              "(band [1.22, 2.97])\n", nees_p, nees_v, nis);
  EXPECT_GT(nis, 1.22);
  EXPECT_LT(nis, 2.97);
  EXPECT_LT(nees_p, 4.17);
  EXPECT_LT(nees_v, 4.17);
}

// Close-to-ground take-off (issue 17, flow/start_without_vo): no VO for the first 6 s (below
// the VO's working height), the fuser starts HEALTHY on flow and range within a few frames,
// holds the position within 5 cm on them alone, and the first VO map then starts on the flow
// bridge without leaving HEALTHY.
TEST(FlowAiding, StartsOnFlowAndRangeBeforeTheVo) {
  SimConfig c = hoverConfig();
  c.duration = 14.0;
  c.settle_from = 8.0;
  c.dropouts = {{0.0, 6.0}};
  c.trajectory = handheldSpec();
  const SimData data = generate(c);
  AidingConfig a;
  FuserParams params = aidedParams();
  params.flow.start_without_vo = true;
  PositionFuser fuser(params);
  std::optional<double> healthy_from;
  std::optional<Eigen::Vector3d> start_xy;
  bool left_healthy = false;
  double max_err_flow = 0.0;
  std::uint32_t resets_on_flow = 0;
  runAided(fuser, data, aidingStream(data, a), [&](const Record& r) {
    const FuserStatus s = fuser.status();
    if (r.phase == Phase::Healthy && r.valid && !healthy_from) {
      healthy_from = r.t;
      start_xy = data.truthAt(r.t).p;
    }
    if (!healthy_from) return;
    if (r.phase != Phase::Healthy || !r.valid) left_healthy = true;
    if (r.t < 6.0) {
      // E of the flow start: origin on the floor below the start point.
      const Eigen::Vector3d truth = data.truthAt(r.t).p - Eigen::Vector3d(start_xy->x(), start_xy->y(), 0.0);
      max_err_flow = std::max(max_err_flow, (r.p_err + r.p_true - truth).norm());
      resets_on_flow = s.origin_reset_count;
    }
  });
  std::printf("start on flow and range: HEALTHY from %.3f s, max position error before the VO %.4f m, origin resets "
              "%u then %u, left HEALTHY %d\n",
              healthy_from.value_or(-1.0), max_err_flow, resets_on_flow, fuser.status().origin_reset_count, left_healthy);
  ASSERT_TRUE(healthy_from.has_value());
  EXPECT_LT(*healthy_from, 0.2);
  EXPECT_LT(max_err_flow, 0.05);
  EXPECT_EQ(resets_on_flow, 1u);
  EXPECT_EQ(fuser.status().origin_reset_count, 2u);  // the flow start and the first VO map
  EXPECT_FALSE(left_healthy);
  EXPECT_FALSE(fuser.status().flow_bridging);
}
