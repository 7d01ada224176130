// Downward sonar range finder (the PX4Flow's ultrasonic sensor, thesis 3.5.4): the distance
// along its axis to the floor z = 0, sampled at its own rate, with noise growing with the
// range, a valid span, and dropouts (no echo: soft floors, steep tilt). Its own random stream,
// so switching it on changes no other sensor's draws.
#pragma once

#include <cstdint>
#include <optional>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/common/params.h"

namespace monoquad {
namespace sim {

struct RangeSensorParams {
  double rate = 40.0;             // [Hz] 20-50 for a sonar
  double min_range = 0.3;         // [m] closer: no valid reading
  double max_range = 5.0;         // [m] farther: no echo
  double noise_std = 0.005;       // [m] white noise ...
  double noise_rel_std = 0.005;   // ... plus this fraction of the range
  double dropout_probability = 0.02;  // a reading without an echo
  double max_incidence = 0.5;     // [rad] beam to floor-normal angle beyond which no echo returns
  double field_of_view = 0.5;     // [rad] beam width (sensor_msgs/Range field_of_view)
  Eigen::Vector3d axis_S = Eigen::Vector3d(0.0, 0.0, -1.0);  // beam direction in the body frame

  // Reads the names above (axis_S as a 3-list), validated; throws common::ParamError.
  static RangeSensorParams fromParams(common::ParamReader& reader);
};

struct RangeReading {
  double t = 0.0;                 // [s]
  std::optional<double> range;    // [m]; nothing: no echo or outside [min_range, max_range]
  bool too_close = false;         // no reading because the floor is nearer than min_range
};

class RangeSensor {
 public:
  RangeSensor(const RangeSensorParams& params, std::uint64_t seed);

  // True distance along the beam from p_ES (sensor at the body origin) to the floor z = 0;
  // nothing when the beam does not point down.
  static std::optional<double> trueRange(const Eigen::Vector3d& p_ES, const Eigen::Quaterniond& q_ES,
                                         const Eigen::Vector3d& axis_S);

  // A reading when one is due at time t (at `rate`, from the first call), else nothing.
  std::optional<RangeReading> sample(double t, const Eigen::Vector3d& p_ES, const Eigen::Quaterniond& q_ES);

  const RangeSensorParams& params() const { return params_; }

 private:
  RangeSensorParams params_;
  std::mt19937_64 rng_;
  std::optional<double> next_t_;
};

}  // namespace sim
}  // namespace monoquad
