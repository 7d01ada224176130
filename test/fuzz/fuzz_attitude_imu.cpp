// IMU samples (and VO orientations) into the attitude filter: any stream, the estimate stays a
// finite unit quaternion with a finite bias and covariance.
#include <Eigen/Core>

#include "fuzz_input.h"
#include "monoquad/attitude/attitude_filter.h"

using monoquad::fuzz::FuzzInput;
using monoquad::fuzz::require;

namespace {
constexpr int kMaxOps = 4000;  // a bounded run per input

void check(const monoquad::attitude::AttitudeFilter& filter) {
  require(filter.q_ES().allFinite(), "attitude q_ES finite");
  require(monoquad::common::isUnitQuaternion(filter.q_ES()), "attitude q_ES unit");
  require(filter.gyroBias_S().allFinite(), "attitude bias finite");
  require(filter.correctedRate_S().allFinite(), "attitude corrected rate finite");
  require(filter.orientationCovariance().allFinite(), "attitude covariance finite");
}
}  // namespace

// Ops: 0-5 an IMU sample (most inputs), 6 a VO orientation, 7 a VO reset notice, 8 a reset.
MONOQUAD_FUZZ_TARGET(attitude_imu) {
  FuzzInput in(data, size);
  monoquad::attitude::AttitudeFilter filter{monoquad::attitude::AttitudeParams()};
  double t = 0.0;
  for (int op = 0; op < kMaxOps && !in.done(); ++op) {
    const int kind = in.u8() % 9;
    if (kind <= 5) {
      // Mostly a small step forward; the tags also give NaN, jumps and steps back.
      t += in.number(-0.01, 0.02);
      const Eigen::Vector3d gyro(in.number(-10, 10), in.number(-10, 10), in.number(-10, 10));
      const Eigen::Vector3d accel(in.number(-30, 30), in.number(-30, 30), in.number(-30, 30));
      filter.addImu(t, gyro, accel);
    } else if (kind == 6) {
      const monoquad::common::Quat q(in.number(-1, 1), in.number(-1, 1), in.number(-1, 1), in.number(-1, 1));
      filter.addVision(t - in.number(0, 0.2), q);
    } else if (kind == 7) {
      filter.notifyVisionReset();
    } else {
      filter.reset();
    }
    if (!std::isfinite(t)) t = 0.0;  // the stream goes on after a NaN stamp
    check(filter);
  }
  return 0;
}
