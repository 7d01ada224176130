#include "monoquad/control/setpoint_script.h"

#include <algorithm>
#include <cmath>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace control {

using common::Range;

SmoothProfile::SmoothProfile(double length_, double speed_, double ramp_time_)
    : length(length_), speed(speed_), ramp_time(ramp_time_) {
  // Too short to reach the cruise speed: two ramps, no cruise.
  if (ramp_time > 0.0 && length < speed * ramp_time) speed = length / ramp_time;
}

double SmoothProfile::duration() const {
  return speed > 0.0 ? length / speed + ramp_time : 0.0;
}

void SmoothProfile::sample(double tau, double& s, double& v, double& a) const {
  const double D = duration();
  if (length <= 0.0 || tau <= 0.0) {
    s = v = a = 0.0;
    return;
  }
  if (tau >= D) {
    s = length;
    v = a = 0.0;
    return;
  }
  // Raised-cosine ramp from rest: v = V/2 (1 - cos(pi u / T_r)).
  auto ramp = [this](double u, double& rs, double& rv, double& ra) {
    const double w = common::kPi / ramp_time;
    rs = 0.5 * speed * (u - std::sin(w * u) / w);
    rv = 0.5 * speed * (1.0 - std::cos(w * u));
    ra = 0.5 * speed * w * std::sin(w * u);
  };
  if (ramp_time > 0.0 && tau < ramp_time) {
    ramp(tau, s, v, a);
  } else if (ramp_time > 0.0 && tau > D - ramp_time) {
    ramp(D - tau, s, v, a);
    s = length - s;
    a = -a;
  } else {
    s = 0.5 * speed * ramp_time + speed * (tau - ramp_time);
    v = speed;
    a = 0.0;
  }
}

void SetpointScript::setWaypoints(const std::vector<Eigen::Vector4d>& waypoints, double speed,
                                  double ramp_time, bool blend) {
  segments_.clear();
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  double t = 0.0;
  for (const auto& w : waypoints) {
    const Eigen::Vector3d to = w.head<3>();
    const double length = (to - from).norm();
    if (length > 1e-9) {
      Segment seg;
      seg.start = from;
      seg.unit = (to - from) / length;
      seg.profile = SmoothProfile(length, speed, ramp_time);
      seg.t_start = t;
      segments_.push_back(seg);
      t += seg.profile.duration();
      // A blended corner starts the next segment during this one's ramp-down.
      if (blend && w[3] <= 0.0) t -= seg.profile.ramp_time;
    }
    t += std::max(w[3], 0.0);
    from = to;
  }
  waypoints_end_ = 0.0;
  for (const auto& s : segments_) waypoints_end_ = std::max(waypoints_end_, s.t_start + s.profile.duration());
  if (!waypoints.empty()) waypoints_end_ = std::max(waypoints_end_, t);
  last_point_ = from;
  updateDuration();
}

void SetpointScript::setPattern(Pattern pattern, double amplitude_x, double amplitude_y, double period,
                                double laps, double ramp_time) {
  pattern_ = pattern;
  pattern_ax_ = amplitude_x;
  pattern_ay_ = amplitude_y;
  // The phase theta runs 2 pi laps at 2 pi / period with the same smooth ramps.
  pattern_phase_ = SmoothProfile(2.0 * common::kPi * laps, 2.0 * common::kPi / period, ramp_time);
  updateDuration();
}

void SetpointScript::updateDuration() {
  duration_ = waypoints_end_ + (pattern_ != Pattern::kNone ? pattern_phase_.duration() : 0.0) + end_hold_;
}

PositionSetpoint SetpointScript::at(double t) const {
  PositionSetpoint out;
  // Blended segments overlap: the position is the start plus every displacement so far.
  if (!segments_.empty()) out.p_E = segments_.front().start;
  for (const auto& seg : segments_) {
    double s, v, a;
    seg.profile.sample(t - seg.t_start, s, v, a);
    out.p_E += seg.unit * s;
    out.v_E += seg.unit * v;
    out.a_E += seg.unit * a;
  }
  if (pattern_ != Pattern::kNone && t > waypoints_end_) {
    double th, thd, thdd;
    pattern_phase_.sample(t - waypoints_end_, th, thd, thdd);
    const double s = std::sin(th), c = std::cos(th), ax = pattern_ax_, ay = pattern_ay_;
    // The curve f(theta) and its derivatives df/dtheta, d2f/dtheta2; both curves start at f = 0.
    Eigen::Vector3d f, df, ddf;
    if (pattern_ == Pattern::kFigure8) {
      // y = A_y sin(theta) cos(theta) = A_y/2 sin(2 theta).
      const double s2 = std::sin(2.0 * th), c2 = std::cos(2.0 * th);
      f << ax * s, 0.5 * ay * s2, 0.0;
      df << ax * c, ay * c2, 0.0;
      ddf << -ax * s, -2.0 * ay * s2, 0.0;
    } else {
      f << ax * (c - 1.0), ay * s, 0.0;
      df << -ax * s, ay * c, 0.0;
      ddf << -ax * c, -ay * s, 0.0;
    }
    out.p_E = last_point_ + f;
    out.v_E = df * thd;
    out.a_E = ddf * thd * thd + df * thdd;
  }
  return out;
}

SetpointScript SetpointScript::load(common::ParamReader& r) {
  SetpointScript script;
  script.name_ = r.requireString("mission/name");
  script.start_delay_ = r.getDouble("mission/start_delay", 2.0, Range::nonNegative());
  const auto flat = r.getDoubleList("mission/waypoints", {});
  if (flat.size() % 4 != 0) {
    throw common::ParamError("parameter 'mission/waypoints' must hold [x, y, z, dwell] quadruples");
  }
  std::vector<Eigen::Vector4d> waypoints;
  for (std::size_t i = 0; i < flat.size(); i += 4) {
    waypoints.emplace_back(flat[i], flat[i + 1], flat[i + 2], flat[i + 3]);
    if (flat[i + 3] < 0.0) throw common::ParamError("parameter 'mission/waypoints': negative dwell");
  }
  // A long run (the soak) flies the same cycle many times; the list is written once.
  const int repeat = r.getInt("mission/repeat", 1, Range::closed(1, 1000));
  const std::vector<Eigen::Vector4d> cycle = waypoints;
  for (int k = 1; k < repeat; ++k) waypoints.insert(waypoints.end(), cycle.begin(), cycle.end());
  const double speed = r.getDouble("mission/speed", 0.5, Range::closed(0.01, 3.0));
  const double ramp = r.getDouble("mission/ramp_time", 1.0, Range::closed(0.0, 10.0));
  const bool blend = r.getBool("mission/blend_corners", true);
  script.setWaypoints(waypoints, speed, ramp, blend);
  const std::string pattern = r.getString("mission/pattern", "none", {"none", "figure8", "circle"});
  if (pattern == "figure8") {
    script.setPattern(Pattern::kFigure8, r.getDouble("mission/figure8/amplitude_x", 1.0, Range::positive()),
                      r.getDouble("mission/figure8/amplitude_y", 1.0, Range::positive()),
                      r.getDouble("mission/figure8/period", 12.0, Range::closed(2.0, 120.0)),
                      r.getDouble("mission/figure8/laps", 2.0, Range::positive()),
                      r.getDouble("mission/figure8/ramp_time", 3.0, Range::nonNegative()));
  } else if (pattern == "circle") {
    const double radius = r.getDouble("mission/circle/radius", 1.0, Range::positive());
    const double speed = r.getDouble("mission/circle/speed", 0.5, Range::closed(0.01, 3.0));
    script.setPattern(Pattern::kCircle, radius, radius, 2.0 * common::kPi * radius / speed,
                      r.getDouble("mission/circle/laps", 2.0, Range::positive()),
                      r.getDouble("mission/circle/ramp_time", 2.0, Range::nonNegative()));
  }
  script.setEndHold(r.getDouble("mission/end_hold", 5.0, Range::nonNegative()));
  return script;
}

}  // namespace control
}  // namespace monoquad
