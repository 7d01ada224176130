// Time-ordered sample buffer with interpolation, for delay compensation and for matching
// measurements that arrive at different rates (thesis 5.2.4).
#pragma once

#include <algorithm>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include "monoquad/common/rotation.h"

namespace monoquad {
namespace common {

// Linear interpolation for vector-like values.
template <typename T>
struct LinearInterpolation {
  static T interpolate(const T& a, const T& b, double s) { return a + (b - a) * s; }
};

// Spherical interpolation for unit quaternions stored as Quat.
struct QuatInterpolation {
  static Quat interpolate(const Quat& a, const Quat& b, double s) { return quatSlerp(a, b, s); }
};

// Samples sorted by time stamp [s]. Insertion in any order; samples older than
// `max_age` before the newest one are dropped on insertion.
template <typename T, typename Interpolation = LinearInterpolation<T>>
class TimeBuffer {
 public:
  struct Sample {
    double t;
    T value;
  };

  explicit TimeBuffer(double max_age) : max_age_(max_age) {}

  // Inserts a sample at its place in time. A sample with the stamp of one already held
  // replaces it (returns false); a sample older than the kept window is dropped (false).
  bool insert(double t, const T& value) {
    if (!samples_.empty() && t < samples_.back().t - max_age_) return false;
    auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                               [](const Sample& s, double time) { return s.t < time; });
    if (it != samples_.end() && it->t == t) {
      it->value = value;
      return false;
    }
    samples_.insert(it, Sample{t, value});
    const double oldest_kept = samples_.back().t - max_age_;
    while (samples_.front().t < oldest_kept) samples_.pop_front();
    return true;
  }

  // Value at time t, interpolated between the two samples around it; empty outside
  // [oldest, newest].
  std::optional<T> interpolate(double t) const {
    if (samples_.empty() || t < samples_.front().t || t > samples_.back().t) return std::nullopt;
    auto hi = std::lower_bound(samples_.begin(), samples_.end(), t,
                               [](const Sample& s, double time) { return s.t < time; });
    if (hi->t == t) return hi->value;
    auto lo = hi - 1;
    const double s = (t - lo->t) / (hi->t - lo->t);
    return Interpolation::interpolate(lo->value, hi->value, s);
  }

  // Newest sample with stamp <= t.
  std::optional<Sample> latestAtOrBefore(double t) const {
    auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                               [](double time, const Sample& s) { return time < s.t; });
    if (it == samples_.begin()) return std::nullopt;
    return *(it - 1);
  }

  // Samples with t0 < t <= t1, oldest first.
  std::vector<Sample> between(double t0, double t1) const {
    std::vector<Sample> out;
    auto it = std::upper_bound(samples_.begin(), samples_.end(), t0,
                               [](double time, const Sample& s) { return time < s.t; });
    for (; it != samples_.end() && it->t <= t1; ++it) out.push_back(*it);
    return out;
  }

  void eraseBefore(double t) {
    while (!samples_.empty() && samples_.front().t < t) samples_.pop_front();
  }
  void clear() { samples_.clear(); }
  bool empty() const { return samples_.empty(); }
  std::size_t size() const { return samples_.size(); }
  const Sample& oldest() const { return samples_.front(); }
  const Sample& newest() const { return samples_.back(); }
  double maxAge() const { return max_age_; }

 private:
  double max_age_;
  std::deque<Sample> samples_;
};

}  // namespace common
}  // namespace monoquad
