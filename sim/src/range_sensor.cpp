#include "monoquad/sim/range_sensor.h"

#include <algorithm>
#include <cmath>

namespace monoquad {
namespace sim {

RangeSensorParams RangeSensorParams::fromParams(common::ParamReader& reader) {
  using common::Range;
  RangeSensorParams p;
  p.rate = reader.getDouble("rate", p.rate, Range::closed(1.0, 400.0));
  p.min_range = reader.getDouble("min_range", p.min_range, Range::nonNegative());
  p.max_range = reader.getDouble("max_range", p.max_range, Range::positive());
  if (!(p.max_range > p.min_range)) throw common::ParamError(reader.prefix() + "/max_range: must exceed min_range");
  p.noise_std = reader.getDouble("noise_std", p.noise_std, Range::nonNegative());
  p.noise_rel_std = reader.getDouble("noise_rel_std", p.noise_rel_std, Range::closed(0.0, 0.5));
  p.dropout_probability = reader.getDouble("dropout_probability", p.dropout_probability, Range::closed(0.0, 1.0));
  p.max_incidence = reader.getDouble("max_incidence", p.max_incidence, Range::closed(0.0, 1.5));
  p.field_of_view = reader.getDouble("field_of_view", p.field_of_view, Range::closed(0.0, 3.0));
  const std::vector<double> axis = reader.getDoubleList("axis_S", {0.0, 0.0, -1.0}, 3);
  p.axis_S = Eigen::Vector3d(axis[0], axis[1], axis[2]);
  if (!(p.axis_S.norm() > 0.5)) throw common::ParamError(reader.prefix() + "/axis_S: must be a direction");
  p.axis_S.normalize();
  return p;
}

RangeSensor::RangeSensor(const RangeSensorParams& params, std::uint64_t seed) : params_(params), rng_(seed) {}

std::optional<double> RangeSensor::trueRange(const Eigen::Vector3d& p_ES, const Eigen::Quaterniond& q_ES,
                                             const Eigen::Vector3d& axis_S) {
  const Eigen::Vector3d d_E = q_ES * axis_S;
  if (!(d_E.z() < 0.0) || p_ES.z() < 0.0) return std::nullopt;
  return p_ES.z() / -d_E.z();
}

std::optional<RangeReading> RangeSensor::sample(double t, const Eigen::Vector3d& p_ES, const Eigen::Quaterniond& q_ES) {
  if (!next_t_) next_t_ = t;
  // Half a microsecond of slack: the IMU clock's sums of periods land on the due time from either side.
  constexpr double kSlack = 5e-7;
  if (t < *next_t_ - kSlack) return std::nullopt;
  *next_t_ += 1.0 / params_.rate;
  RangeReading r;
  r.t = t;
  // The draws happen every time, in a fixed order, so a dropout does not shift the stream.
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double noise = n01(rng_);
  const bool dropout = u01(rng_) < params_.dropout_probability;
  const std::optional<double> truth = trueRange(p_ES, q_ES, params_.axis_S);
  if (!truth || dropout) return r;
  const double incidence = std::acos(std::min(1.0, -(q_ES * params_.axis_S).z()));
  if (incidence > params_.max_incidence) return r;
  const double measured = *truth + (params_.noise_std + params_.noise_rel_std * *truth) * noise;
  if (measured < params_.min_range) {
    r.too_close = true;
    return r;
  }
  if (measured > params_.max_range) return r;
  r.range = measured;
  return r;
}

}  // namespace sim
}  // namespace monoquad
