#include "monoquad/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "monoquad/common/constants.h"
#include "monoquad/common/rotation.h"

namespace monoquad {
namespace sim {

namespace {

using common::kPi;

// A value with its first and second time derivatives (forward-mode differentiation), so
// every trajectory is written once and its velocity and acceleration are exact.
struct Jet {
  double v = 0.0, d = 0.0, dd = 0.0;
};
Jet operator+(Jet a, Jet b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
Jet operator-(Jet a, Jet b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
Jet operator*(double k, Jet a) { return {k * a.v, k * a.d, k * a.dd}; }
Jet operator+(double k, Jet a) { return {k + a.v, a.d, a.dd}; }
Jet operator+(Jet a, double k) { return k + a; }
Jet operator*(Jet a, Jet b) { return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd}; }
Jet sin(Jet a) { return {std::sin(a.v), std::cos(a.v) * a.d, std::cos(a.v) * a.dd - std::sin(a.v) * a.d * a.d}; }
Jet cos(Jet a) { return {std::cos(a.v), -std::sin(a.v) * a.d, -std::sin(a.v) * a.dd - std::cos(a.v) * a.d * a.d}; }

// Warped time: starts at rest (tau' = tau'' = 0 at t = 0), reaches unit speed at t = ramp with
// continuous acceleration: tau' = (1 - cos(pi t / ramp)) / 2 on [0, ramp].
Jet warpedTime(double t, double ramp) {
  if (ramp <= 0.0 || t >= ramp) return {t - 0.5 * ramp, 1.0, 0.0};
  const double w = kPi / ramp;
  return {0.5 * t - std::sin(w * t) / (2.0 * w), 0.5 * (1.0 - std::cos(w * t)), 0.5 * w * std::sin(w * t)};
}

// Sum of sinusoids sum_j a_j sin(2 pi f_j tau + phi_j): bounded by sum |a_j|, smooth.
struct Wiggle {
  std::vector<double> amplitude, frequency, phase;
  Jet operator()(Jet tau) const {
    Jet out;
    for (std::size_t j = 0; j < amplitude.size(); ++j) {
      out = out + amplitude[j] * sin(2.0 * kPi * frequency[j] * tau + phase[j]);
    }
    return out;
  }
};

// Seeded wiggle whose amplitude sums to `total`, frequencies in [0.7, 1.3] x f_base x (j + 1).
Wiggle randomWiggle(std::mt19937_64& rng, double total, double f_base, const std::vector<double>& weights) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Wiggle w;
  for (std::size_t j = 0; j < weights.size(); ++j) {
    w.amplitude.push_back(total * weights[j]);
    w.frequency.push_back(f_base * (j + 1) * (0.7 + 0.6 * unit(rng)));
    w.phase.push_back(2.0 * kPi * unit(rng));
  }
  return w;
}

struct Jet3 {
  Jet x, y, z;
};

// Largest roll/pitch amplitude for which tilt = acos(cos(roll) cos(pitch)) stays <= 30 deg.
const double kMaxRollPitchAmplitude = std::acos(std::sqrt(std::cos(30.0 * common::kDegToRad)));

// All scripted motions: a position shape of the warped time plus a seeded attitude wiggle.
class ScriptedTrajectory : public Trajectory {
 public:
  explicit ScriptedTrajectory(const TrajectorySpec& spec) : spec_(spec) {
    std::seed_seq seq{spec.seed, std::uint64_t{0x7a1ec7}};
    std::mt19937_64 rng(seq);
    const bool hold = spec.type == "hand_hold";
    // Hand tremor and sway are faster than the scripted paths.
    const double f_att = hold ? 0.4 : 1.0 / spec.period;
    const double tilt = hold ? spec.hold_tilt : spec.tilt_amplitude;
    const double yaw = hold ? spec.hold_tilt : spec.yaw_amplitude;
    for (int i = 0; i < 2; ++i) tilt_[i] = randomWiggle(rng, tilt, f_att, {0.6, 0.4});
    yaw_ = randomWiggle(rng, yaw, f_att, {0.6, 0.4});
    if (hold) {
      for (auto& w : pos_) w = randomWiggle(rng, spec.hold_wiggle, spec.hold_frequency, {0.6, 0.4});
    } else if (spec.type == "handheld") {
      // Smooth random walk in a box: |offset| <= size / 2 horizontally, height / 2 vertically.
      pos_[0] = randomWiggle(rng, 0.5 * spec.size, 1.0 / spec.period, {0.5, 0.3, 0.2});
      pos_[1] = randomWiggle(rng, 0.5 * spec.size, 1.0 / spec.period, {0.5, 0.3, 0.2});
      pos_[2] = randomWiggle(rng, 0.5 * spec.height, 1.0 / spec.period, {0.5, 0.3, 0.2});
    }
  }

  KinematicState at(double t) const override {
    const Jet tau = warpedTime(std::max(0.0, t - spec_.rest), spec_.ramp);
    const Jet3 p = position(tau);
    const Jet roll = tilt_[0](tau), pitch = tilt_[1](tau), yaw = spec_.yaw0 + yaw_(tau);
    KinematicState s;
    s.p_ES = spec_.origin + Eigen::Vector3d(p.x.v, p.y.v, p.z.v);
    s.v_ES = Eigen::Vector3d(p.x.d, p.y.d, p.z.d);
    s.a_ES = Eigen::Vector3d(p.x.dd, p.y.dd, p.z.dd);
    s.q_ES = Eigen::Quaterniond(common::fromRollPitchYaw(roll.v, pitch.v, yaw.v));
    s.omega_S = bodyRateFromEulerRates(Eigen::Vector3d(roll.v, pitch.v, yaw.v),
                                       Eigen::Vector3d(roll.d, pitch.d, yaw.d));
    return s;
  }

 private:
  // Offset from the origin [m].
  Jet3 position(Jet tau) const {
    const std::string& type = spec_.type;
    const double r = spec_.size, h = spec_.height;
    const Jet theta = (2.0 * kPi / spec_.period) * tau;
    if (type == "figure8") {  // lemniscate of Gerono, one loop per period
      return {r * sin(theta), 0.5 * r * sin(2.0 * theta), 0.5 * h * sin(theta)};
    }
    if (type == "spiral") {  // radius swings between 0.1 r and r every 4 loops
      const Jet radius = r * (0.55 + (-0.45) * cos(0.25 * theta));
      return {radius * cos(theta) - Jet{0.1 * r, 0.0, 0.0}, radius * sin(theta), 0.5 * h * sin(0.5 * theta)};
    }
    if (type == "helix") {  // climbs h and comes back down every 4 loops
      const Jet climb = 0.5 * h * (1.0 + (-1.0) * cos(0.25 * theta));
      return {r * cos(theta) - Jet{r, 0.0, 0.0}, r * sin(theta), climb};
    }
    if (type == "cube") return cubeEdges(tau);
    return {pos_[0](tau), pos_[1](tau), pos_[2](tau)};  // hand_hold, handheld
  }

  // Closed tour of the 8 corners of a cube of edge `size` centred on the origin, each edge
  // in period / 8 with a minimum-jerk profile (velocity and acceleration zero at the corners).
  Jet3 cubeEdges(Jet tau) const {
    static const int corners[9][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 1, 1},
                                      {1, 1, 1}, {1, 0, 1}, {0, 0, 1}, {0, 0, 0}};
    const double edge_time = spec_.period / 8.0;
    const double laps = std::floor(tau.v / edge_time);
    const int k = static_cast<int>(std::fmod(laps, 8.0));
    const Jet u{tau.v / edge_time - laps, tau.d / edge_time, tau.dd / edge_time};
    const Jet u3 = u * u * u;
    const Jet s = 10.0 * u3 + (-15.0) * (u3 * u) + 6.0 * (u3 * u * u);
    Jet out[3];
    for (int i = 0; i < 3; ++i) {
      const double a = spec_.size * (corners[k][i] - 0.5), b = spec_.size * (corners[k + 1][i] - 0.5);
      out[i] = a + (b - a) * s;
    }
    return {out[0], out[1], out[2]};
  }

  TrajectorySpec spec_;
  Wiggle pos_[3];
  Wiggle tilt_[2];
  Wiggle yaw_;
};

}  // namespace

const std::vector<std::string>& TrajectorySpec::types() {
  static const std::vector<std::string> kTypes{"hand_hold", "figure8", "cube", "handheld", "spiral", "helix"};
  return kTypes;
}

TrajectorySpec TrajectorySpec::fromParams(common::ParamReader& reader, std::uint64_t seed) {
  using common::Range;
  using common::kDegToRad;
  using common::kRadToDeg;
  TrajectorySpec s;
  s.seed = seed;
  s.type = reader.getString("type", s.type, types());
  const auto o = reader.getDoubleList("origin", {s.origin.x(), s.origin.y(), s.origin.z()}, 3);
  s.origin = Eigen::Vector3d(o[0], o[1], o[2]);
  s.yaw0 = reader.getDouble("yaw0_deg", 0.0, Range::closed(-360.0, 360.0)) * kDegToRad;
  s.size = reader.getDouble("size", s.size, Range::closed(0.0, 20.0));
  s.height = reader.getDouble("height", s.height, Range::closed(0.0, 10.0));
  s.period = reader.getDouble("period", s.period, Range::closed(1.0, 1000.0));
  s.rest = reader.getDouble("rest", s.rest, Range::closed(0.0, 1000.0));
  s.ramp = reader.getDouble("ramp", s.ramp, Range::closed(0.0, 100.0));
  s.tilt_amplitude = reader.getDouble("tilt_amplitude_deg", s.tilt_amplitude * kRadToDeg,
                                      Range::closed(0.0, kMaxRollPitchAmplitude * kRadToDeg)) * kDegToRad;
  s.yaw_amplitude = reader.getDouble("yaw_amplitude_deg", s.yaw_amplitude * kRadToDeg,
                                     Range::closed(0.0, 180.0)) * kDegToRad;
  s.hold_wiggle = reader.getDouble("hold_wiggle", s.hold_wiggle, Range::closed(0.0, 0.5));
  s.hold_frequency = reader.getDouble("hold_frequency", s.hold_frequency, Range::closed(0.01, 3.0));
  s.hold_tilt = reader.getDouble("hold_tilt_deg", s.hold_tilt * kRadToDeg,
                                 Range::closed(0.0, kMaxRollPitchAmplitude * kRadToDeg)) * kDegToRad;
  return s;
}

std::unique_ptr<Trajectory> makeTrajectory(const TrajectorySpec& spec) {
  bool known = false;
  for (const auto& t : TrajectorySpec::types()) known = known || t == spec.type;
  if (!known) throw TrajectoryError("unknown trajectory type '" + spec.type + "'");
  if (spec.tilt_amplitude > kMaxRollPitchAmplitude + 1e-12 || spec.hold_tilt > kMaxRollPitchAmplitude + 1e-12) {
    throw TrajectoryError("trajectory tilt amplitude above 21.5 deg would tilt more than 30 deg");
  }
  if (!(spec.period > 0.0) || spec.size < 0.0 || spec.height < 0.0) {
    throw TrajectoryError("trajectory period must be positive, size and height non-negative");
  }
  return std::make_unique<ScriptedTrajectory>(spec);
}

Eigen::Vector3d bodyRateFromEulerRates(const Eigen::Vector3d& rpy, const Eigen::Vector3d& rpy_dot) {
  const double sr = std::sin(rpy.x()), cr = std::cos(rpy.x());
  const double sp = std::sin(rpy.y()), cp = std::cos(rpy.y());
  return Eigen::Vector3d(rpy_dot.x() - rpy_dot.z() * sp,
                         rpy_dot.y() * cr + rpy_dot.z() * sr * cp,
                         -rpy_dot.y() * sr + rpy_dot.z() * cr * cp);
}

}  // namespace sim
}  // namespace monoquad
