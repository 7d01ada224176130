// A stream's stamps must increase; this guards them against one corrupted stamp far in the
// future. Taken, such a stamp becomes "the last one" and every later, correct sample is then
// out of order: one bad message from a driver or another publisher would lock a node out of
// its input for good (the controller: IMU failsafe, motors off). A forward jump beyond
// `max_jump` is taken only when the next stamp confirms it (it follows the jumped one within
// max_jump), so a real jump of the clock (a replay started further on, a stalled stream)
// costs one sample.
#pragma once

#include <optional>

namespace monoquad {
namespace common {

// [s] a forward jump beyond this waits for a second stamp (IMU 400 Hz, camera 20 to 80 Hz,
// odometry 50 Hz or more: no healthy stream is this sparse).
constexpr double kMaxStampJump = 1.0;

class ForwardJumpGuard {
 public:
  explicit ForwardJumpGuard(double max_jump = kMaxStampJump) : max_jump_(max_jump) {}

  // Whether `t` (finite, after the last accepted stamp `last`) may be taken: true unless it is
  // more than max_jump ahead of `last` without a rejected stamp up to max_jump before it.
  bool accept(double last, double t) {
    if (t - last <= max_jump_) {
      pending_.reset();
      return true;
    }
    const bool confirmed = pending_ && t > *pending_ && t - *pending_ <= max_jump_;
    pending_ = t;
    if (confirmed) pending_.reset();
    return confirmed;
  }
  void reset() { pending_.reset(); }

 private:
  double max_jump_;
  std::optional<double> pending_;  // the last rejected jump's stamp
};

}  // namespace common
}  // namespace monoquad
