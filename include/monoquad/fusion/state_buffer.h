// The delayed-state buffer of thesis 5.2.4, done exactly: the filter with its recent past.
// It keeps `history` seconds of IMU samples and one filter snapshot per IMU sample, so that a
// VO measurement stamped t_img is applied to the state at t_img (rollBackTo) and the newer IMU
// samples are run again (repropagate): the estimate stays at the newest IMU stamp, and the
// "velocity delay compensation" of 5.2.4 is this re-propagation.
#pragma once

#include <deque>
#include <functional>
#include <optional>

#include "monoquad/common/time_buffer.h"
#include "monoquad/fusion/inputs.h"
#include "monoquad/fusion/scale_kf.h"

namespace monoquad {
namespace fusion {

// TimeBuffer's interpolation of IMU samples: orientation slerped, the vectors linear.
struct ImuInterpolation {
  static ImuSample interpolate(const ImuSample& a, const ImuSample& b, double s);
};

class StateBuffer {
 public:
  StateBuffer(const KfNoise& noise, double history);

  // The IMU history, kept whether or not the filter runs (samples in time order).
  void addImu(const ImuSample& imu);
  bool hasImu() const { return !imu_.empty(); }
  const ImuSample& newestImu() const { return imu_.newest().value; }  // only with hasImu()
  // The orientation at t, slerped between the IMU samples around it; empty outside the history.
  std::optional<Eigen::Quaterniond> orientationAt(double t) const;
  // The newest IMU sample at or before t, the oldest one if all are newer (only with hasImu()).
  ImuSample imuAtOrBefore(double t) const;

  // (Re)starts the filter at time t from (x0, P0), with no snapshot yet.
  void start(const StateVec& x0, const StateCov& P0, double t);
  // Forgets the snapshots (the filter stopped).
  void clearStates() {
    snapshots_.clear();
    kept_.clear();
  }
  // One IMU step: predict to imu.t, accelerometer update, snapshot; snapshots older than the
  // history are dropped.
  void step(const ImuSample& imu);
  // Restores the newest snapshot at or before t, re-applies the kept updates since it (up to t)
  // and predicts to t; false when t is older than every snapshot (between the start and the
  // first IMU step the filter is still at its start).
  bool rollBackTo(double t);
  // Runs step() again over the buffered IMU samples newer than the filter time, with the kept
  // updates newer than it at their stamps.
  void repropagate();

  // A measurement update applied at time t (after rollBackTo(t)) that a later roll back to an
  // older stamp must apply again (the flow and range updates: a VO image is older than the flow
  // applied meanwhile). Kept for the history; stamps must not decrease.
  using Update = std::function<void(ScaleKf&)>;
  void keep(double t, Update update);

  ScaleKf& filter() { return kf_; }
  const ScaleKf& filter() const { return kf_; }
  double filterTime() const { return filter_t_; }

 private:
  struct Snapshot {
    double t;
    StateVec x;
    StateCov P;
  };

  double history_;
  ScaleKf kf_;
  double filter_t_ = 0.0;
  common::TimeBuffer<ImuSample, ImuInterpolation> imu_;
  std::deque<Snapshot> snapshots_;  // oldest first, one per IMU step since the start
  struct Kept {
    double t;
    Update update;
  };
  std::deque<Kept> kept_;  // oldest first; applied after the IMU step of the same stamp
  // Predicts to each kept update with a stamp in [from, to] (from excluded unless from_inclusive,
  // to excluded unless to_inclusive) and applies it.
  void replay(double from, double to, bool from_inclusive, bool to_inclusive);
};

}  // namespace fusion
}  // namespace monoquad
