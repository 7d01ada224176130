// The first-order low-pass every module uses: y += k (x - y). Two ways to give k:
//   - a time constant (or cut-off) and the step dt, for signals sampled at varying rates:
//     k = 1 - exp(-dt / tau), the exact discretisation of tau dy/dt = x - y;
//   - a fixed per-sample gain, an exponential mean over about 1/k samples (VO-rate statistics).
#pragma once

#include <cmath>
#include <optional>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace common {

// k = 1 - exp(-dt / tau); tau <= 0 passes the input straight through (k = 1).
inline double lowPassGain(double dt, double tau) { return tau > 0.0 ? 1.0 - std::exp(-dt / tau) : 1.0; }
// The same for a cut-off frequency [Hz] (tau = 1 / (2 pi f)).
inline double lowPassGainHz(double dt, double cutoff_hz) { return lowPassGain(dt, 1.0 / (2.0 * kPi * cutoff_hz)); }

// T: double or an Eigen vector. Unset until the first sample, which it takes as it is.
template <typename T>
class LowPass {
 public:
  // One step with gain k in (0, 1]; returns the new value.
  const T& update(const T& x, double k) {
    if (!y_) {
      y_ = x;
    } else {
      *y_ += k * (x - *y_);
    }
    return *y_;
  }
  void reset() { y_.reset(); }
  void reset(const T& y) { y_ = y; }
  bool hasValue() const { return y_.has_value(); }
  // The filtered value; `fallback` before the first sample.
  T valueOr(const T& fallback) const { return y_ ? *y_ : fallback; }
  const T& value() const { return *y_; }  // only after the first sample

 private:
  std::optional<T> y_;
};

}  // namespace common
}  // namespace monoquad
