// Consistency, not only accuracy (issue 5): 20 Monte Carlo runs on the simulator's hand-held
// trajectory (seed-dependent motion and noise). The average NEES of position, velocity and
// scale and the average NIS of the vision update must lie in the two-sided 95 % chi-square
// band. MONOQUAD_FUSION_CSV=<prefix> writes <prefix>_nees.csv (per-time averages) and
// <prefix>_trace.csv (run 1 from lambda0 = 10) for scripts/fusion_consistency.py.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "../support/fusion_sim_data.h"

using namespace monoquad;
using namespace monoquad::fusion;
using namespace monoquad::fusion::testing;

namespace {

constexpr int kRuns = 20;
constexpr double kEvalFrom = 6.0;  // [s] after convergence (< 3 s from init, see the accuracy test)

// Wilson-Hilferty quantile of the chi-square distribution with k dof (z: normal quantile).
double chi2Quantile(double k, double z) {
  const double h = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - h + z * std::sqrt(h), 3);
}
struct Band {
  double lo, hi;
  bool contains(double v) const { return v >= lo && v <= hi; }
};
// 95 % band of the average of `runs` chi-square(dof) values.
Band band(int dof, int runs) {
  return {chi2Quantile(dof * runs, -1.959964) / runs, chi2Quantile(dof * runs, 1.959964) / runs};
}

SimConfig monteCarloConfig(unsigned seed) {
  SimConfig c;
  c.seed = seed;
  c.trajectory.seed = 1000 + seed;
  return c;
}

struct RunConsistency {
  double nees_p = 0.0, nees_v = 0.0, nees_s = 0.0, nis = 0.0;
  bool always_healthy = true;  // over the evaluated interval
  std::vector<double> t, p_t, v_t, s_t;  // per evaluated IMU step (every 10th)
};

// `trace`, when open, gets t, scale, its std, |p error|, |v error| and phase every 10 ms.
RunConsistency evaluate(const SimData& data, const FuserParams& params, std::ofstream* trace = nullptr) {
  PositionFuser fuser(params);
  RunConsistency rc;
  int n = 0, n_nis = 0;
  int imu_count = 0;
  for (const auto& e : data.events) {
    feed(fuser, e);
    if (e.kind == Event::kVo && fuser.running() && e.vo.t >= kEvalFrom) {
      rc.nis += fuser.status().last_vision_nis;
      ++n_nis;
    }
    if (e.kind != Event::kImu) continue;
    ++imu_count;
    if (trace && fuser.running() && imu_count % 4 == 0) {
      const Truth s = data.truthAt(e.imu.t);
      const FuserOutput out = fuser.output();
      const FuserStatus st = fuser.status();
      *trace << e.imu.t << "," << st.scale << "," << std::sqrt(st.scale_variance) << ","
             << (out.p_ES - (s.p - data.originAt(e.imu.t))).norm() << "," << (out.v_ES - s.v).norm() << ","
             << static_cast<int>(st.phase) << "\n";
    }
    if (e.imu.t < kEvalFrom || imu_count % 10 != 0) continue;
    if (fuser.phase() != Phase::Healthy) rc.always_healthy = false;
    const double t = e.imu.t;
    const Truth s = data.truthAt(t);
    const StateVec& x = fuser.filter().x();
    const StateCov& P = fuser.filter().P();
    const Eigen::Vector3d ep = x.segment<3>(kP) - (s.p - data.originAt(t));
    const Eigen::Vector3d ev = x.segment<3>(kV) - s.v;
    const double es = x[kS] - 1.0 / data.scaleAt(t);
    const double np = ep.dot(P.block<3, 3>(kP, kP).ldlt().solve(ep));
    const double nv = ev.dot(P.block<3, 3>(kV, kV).ldlt().solve(ev));
    const double ns = es * es / P(kS, kS);
    rc.nees_p += np;
    rc.nees_v += nv;
    rc.nees_s += ns;
    rc.t.push_back(t);
    rc.p_t.push_back(np);
    rc.v_t.push_back(nv);
    rc.s_t.push_back(ns);
    ++n;
  }
  rc.nees_p /= std::max(n, 1);
  rc.nees_v /= std::max(n, 1);
  rc.nees_s /= std::max(n, 1);
  rc.nis /= std::max(n_nis, 1);
  return rc;
}

}  // namespace

TEST(Consistency, MonteCarloNeesAndNisInsideChiSquareBand) {
  const FuserParams params;
  std::vector<RunConsistency> runs;
  double anees_p = 0.0, anees_v = 0.0, anees_s = 0.0, anis = 0.0;
  const char* prefix = std::getenv("MONOQUAD_FUSION_CSV");
  std::ofstream trace;
  if (prefix) {
    trace.open(std::string(prefix) + "_trace.csv");
    trace << "t,scale,scale_std,p_err,v_err,phase\n";
  }
  for (int i = 0; i < kRuns; ++i) {
    runs.push_back(evaluate(generate(monteCarloConfig(i + 1)), params, i == 0 && prefix ? &trace : nullptr));
    EXPECT_TRUE(runs.back().always_healthy) << "run " << i;
    anees_p += runs.back().nees_p / kRuns;
    anees_v += runs.back().nees_v / kRuns;
    anees_s += runs.back().nees_s / kRuns;
    anis += runs.back().nis / kRuns;
  }
  const Band b3 = band(3, kRuns), b1 = band(1, kRuns);
  std::printf("ANEES position %.3f velocity %.3f (band [%.3f, %.3f]); scale %.3f (band [%.3f, %.3f]); "
              "ANIS vision %.3f (band [%.3f, %.3f])\n",
              anees_p, anees_v, b3.lo, b3.hi, anees_s, b1.lo, b1.hi, anis, b3.lo, b3.hi);
  EXPECT_TRUE(b3.contains(anees_p)) << anees_p;
  EXPECT_TRUE(b3.contains(anees_v)) << anees_v;
  EXPECT_TRUE(b1.contains(anees_s)) << anees_s;
  EXPECT_TRUE(b3.contains(anis)) << anis;

  // Per-time average over the runs: the fraction of instants inside the band.
  const std::size_t n_t = runs.front().t.size();
  int in_p = 0, in_v = 0, in_s = 0;
  std::ofstream csv;
  if (prefix) {
    csv.open(std::string(prefix) + "_nees.csv");
    csv << "t,anees_p,anees_v,anees_s,band3_lo,band3_hi,band1_lo,band1_hi\n";
  }
  for (std::size_t k = 0; k < n_t; ++k) {
    double p = 0.0, v = 0.0, s = 0.0;
    for (const auto& r : runs) {
      p += r.p_t[k] / kRuns;
      v += r.v_t[k] / kRuns;
      s += r.s_t[k] / kRuns;
    }
    in_p += b3.contains(p);
    in_v += b3.contains(v);
    in_s += b1.contains(s);
    if (csv.is_open()) {
      csv << runs.front().t[k] << "," << p << "," << v << "," << s << "," << b3.lo << "," << b3.hi << ","
          << b1.lo << "," << b1.hi << "\n";
    }
  }
  std::printf("instants inside the band: position %.0f %%, velocity %.0f %%, scale %.0f %%\n",
              100.0 * in_p / n_t, 100.0 * in_v / n_t, 100.0 * in_s / n_t);
  // Velocity sits at the conservative edge of the band (docs/fusion.md), so its per-instant
  // fraction is only reported.
  EXPECT_GT(in_p, 0.8 * n_t);
  EXPECT_GT(in_s, 0.6 * n_t);  // the scale error is slowly varying: fewer independent samples
}

// Pitfall of the published filter: a vision noise that does not match the VO's real error.
// With the VO three times noisier than sigma_vs the vision NIS leaves the band: the NIS is the
// check that tells the configured sigma_vs is wrong.
TEST(Consistency, MismatchedVisionNoiseShowsInNis) {
  const FuserParams params;
  double anis = 0.0;
  const int runs = 5;
  for (int i = 0; i < runs; ++i) {
    SimConfig c = monteCarloConfig(i + 1);
    c.vo_sigma = 3.0 * params.noise.sigma_vs;
    anis += evaluate(generate(c), params).nis / runs;
  }
  EXPECT_GT(anis, band(3, runs).hi);
}
