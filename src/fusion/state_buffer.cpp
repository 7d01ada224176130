#include "monoquad/fusion/state_buffer.h"

namespace monoquad {
namespace fusion {

ImuSample ImuInterpolation::interpolate(const ImuSample& a, const ImuSample& b, double s) {
  ImuSample out;
  out.t = a.t + s * (b.t - a.t);
  out.q_ES = a.q_ES.slerp(s, b.q_ES);  // along the shorter arc
  out.gyro_S = a.gyro_S + s * (b.gyro_S - a.gyro_S);
  out.accel_S = a.accel_S + s * (b.accel_S - a.accel_S);
  return out;
}

StateBuffer::StateBuffer(const KfNoise& noise, double history) : history_(history), kf_(noise), imu_(history) {}

void StateBuffer::addImu(const ImuSample& imu) { imu_.insert(imu.t, imu); }

std::optional<Eigen::Quaterniond> StateBuffer::orientationAt(double t) const {
  const std::optional<ImuSample> imu = imu_.interpolate(t);
  if (!imu) return std::nullopt;
  return imu->q_ES;
}

ImuSample StateBuffer::imuAtOrBefore(double t) const {
  const auto sample = imu_.latestAtOrBefore(t);
  return sample ? sample->value : imu_.oldest().value;
}

void StateBuffer::start(const StateVec& x0, const StateCov& P0, double t) {
  kf_.reset(x0, P0);
  filter_t_ = t;
  snapshots_.clear();
  kept_.clear();
}

void StateBuffer::step(const ImuSample& imu) {
  kf_.predict(imu.t - filter_t_);
  filter_t_ = imu.t;
  kf_.updateAccel(dynamicAccelerationE(imu.q_ES, imu.accel_S), imu.q_ES.toRotationMatrix());
  snapshots_.push_back(Snapshot{filter_t_, kf_.x(), kf_.P()});
  while (snapshots_.front().t < imu.t - history_) snapshots_.pop_front();
  while (!kept_.empty() && kept_.front().t < snapshots_.front().t) kept_.pop_front();
}

void StateBuffer::keep(double t, Update update) { kept_.push_back(Kept{t, std::move(update)}); }

void StateBuffer::replay(double from, double to, bool from_inclusive, bool to_inclusive) {
  for (const Kept& k : kept_) {
    if (k.t > to || (k.t == to && !to_inclusive)) break;
    if (k.t < from || (k.t == from && !from_inclusive)) continue;
    kf_.predict(k.t - filter_t_);
    filter_t_ = k.t;
    k.update(kf_);
  }
}

bool StateBuffer::rollBackTo(double t) {
  if (snapshots_.empty() || t < snapshots_.front().t) {
    if (!(snapshots_.empty() && t >= filter_t_)) return false;
    kf_.predict(t - filter_t_);
    filter_t_ = t;
    return true;
  }
  std::size_t i = snapshots_.size() - 1;
  while (snapshots_[i].t > t) --i;  // stops: snapshots_.front().t <= t
  const Snapshot& s = snapshots_[i];
  kf_.reset(s.x, s.P);
  filter_t_ = s.t;
  snapshots_.resize(i + 1);
  // The snapshot was taken by the IMU step, before the updates of its stamp.
  replay(filter_t_, t, true, true);
  kf_.predict(t - filter_t_);
  filter_t_ = t;
  return true;
}

void StateBuffer::repropagate() {
  if (imu_.empty()) return;
  // Updates at the filter time are in already (rollBackTo's or the caller's); one at a sample's
  // stamp goes after its step, as when it was first applied.
  for (const auto& s : imu_.between(filter_t_, imu_.newest().t)) {
    replay(filter_t_, s.value.t, false, false);
    step(s.value);
    replay(s.value.t, s.value.t, true, true);
  }
}

}  // namespace fusion
}  // namespace monoquad
