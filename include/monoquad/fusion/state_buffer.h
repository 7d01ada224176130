// The delayed-state buffer of thesis 5.2.4, done exactly: the filter with its recent past.
// It keeps `history` seconds of IMU samples and one filter snapshot per IMU sample, so that a
// VO measurement stamped t_img is applied to the state at t_img (rollBackTo) and the newer IMU
// samples are run again (repropagate): the estimate stays at the newest IMU stamp, and the
// "velocity delay compensation" of 5.2.4 is this re-propagation.
#pragma once

#include <deque>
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
  void clearStates() { snapshots_.clear(); }
  // One IMU step: predict to imu.t, accelerometer update, snapshot; snapshots older than the
  // history are dropped.
  void step(const ImuSample& imu);
  // Restores the newest snapshot at or before t and predicts to t; false when t is older than
  // every snapshot (between the start and the first IMU step the filter is still at its start).
  bool rollBackTo(double t);
  // Runs step() again over the buffered IMU samples newer than the filter time.
  void repropagate();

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
};

}  // namespace fusion
}  // namespace monoquad
