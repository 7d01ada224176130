#include "monoquad/sim/imu_model.h"

#include <cmath>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace sim {

using common::kDegToRad;
using common::kGravity;

namespace {
constexpr double kBits = 16.0;  // MPU6050 ADC
}

ImuParams ImuParams::defaults() {
  ImuParams p;
  p.gyro.noise_density = 0.005 * kDegToRad;
  p.gyro.bias_random_walk = 4e-5;  // [rad/s^2/sqrt(Hz)]: a few deg/h of bias wander per minute
  p.gyro.turn_on_bias_sigma = 0.2 * kDegToRad;
  p.gyro.range = 1000.0 * kDegToRad;
  p.gyro.resolution = 2.0 * p.gyro.range / std::pow(2.0, kBits);
  p.accel.noise_density = 400e-6 * kGravity;
  p.accel.bias_random_walk = 1e-3;  // [m/s^3/sqrt(Hz)]
  p.accel.turn_on_bias_sigma = 0.05;
  p.accel.range = 8.0 * kGravity;
  p.accel.resolution = 2.0 * p.accel.range / std::pow(2.0, kBits);
  return p;
}

namespace {
// `unit` converts the parameter's unit to SI (deg -> rad for the gyro, 1 for the accel).
ImuAxisParams readAxis(common::ParamReader& r, const std::string& group, const ImuAxisParams& d, double unit) {
  using common::Range;
  ImuAxisParams p;
  p.noise_density = r.getDouble(group + "/noise_density", d.noise_density / unit, Range::nonNegative()) * unit;
  p.bias_random_walk = r.getDouble(group + "/bias_random_walk", d.bias_random_walk / unit, Range::nonNegative()) * unit;
  p.turn_on_bias_sigma = r.getDouble(group + "/turn_on_bias", d.turn_on_bias_sigma / unit, Range::nonNegative()) * unit;
  p.scale_factor_sigma = r.getDouble(group + "/scale_factor", d.scale_factor_sigma, Range::closed(0.0, 0.2));
  p.misalignment_sigma = r.getDouble(group + "/misalignment_deg", d.misalignment_sigma / kDegToRad,
                                     Range::closed(0.0, 5.0)) * kDegToRad;
  p.range = r.getDouble(group + "/range", d.range / unit, Range::positive()) * unit;
  const double bits = r.getDouble(group + "/bits", kBits, Range::closed(0.0, 32.0));
  p.resolution = bits > 0.0 ? 2.0 * p.range / std::pow(2.0, bits) : 0.0;
  return p;
}
}  // namespace

ImuParams ImuParams::fromParams(common::ParamReader& reader) {
  const ImuParams d = defaults();
  ImuParams p;
  p.rate = reader.getInt("rate", d.rate, common::Range::closed(10, 10000));
  p.gyro = readAxis(reader, "gyro", d.gyro, kDegToRad);
  p.accel = readAxis(reader, "accel", d.accel, 1.0);
  return p;
}

ImuModel::ImuModel(const ImuParams& params, std::uint64_t seed) : params_(params) {
  std::seed_seq seq{seed, std::uint64_t{0x1e4}};
  rng_.seed(seq);
  init(gyro_, params.gyro);
  init(accel_, params.accel);
}

void ImuModel::init(Axis3& a, const ImuAxisParams& p) {
  a.p = p;
  Eigen::Matrix3d misalignment = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    a.bias(i) = p.turn_on_bias_mean(i) + p.turn_on_bias_sigma * normal_(rng_);
    for (int j = 0; j < 3; ++j) {
      if (i != j) misalignment(i, j) = p.misalignment_sigma * normal_(rng_);
    }
  }
  Eigen::Vector3d scale;
  for (int i = 0; i < 3; ++i) scale(i) = 1.0 + p.scale_factor_sigma * normal_(rng_);
  a.gain = scale.asDiagonal() * misalignment;
}

Eigen::Vector3d ImuModel::sense(Axis3& a, const Eigen::Vector3d& truth) {
  // Discrete white noise of density N at rate fs has sigma N sqrt(fs).
  const double sigma = a.p.noise_density * std::sqrt(static_cast<double>(params_.rate));
  Eigen::Vector3d y = a.gain * truth + a.bias;
  for (int i = 0; i < 3; ++i) {
    y(i) += sigma * normal_(rng_);
    y(i) = std::min(std::max(y(i), -a.p.range), a.p.range);
    if (a.p.resolution > 0.0) y(i) = std::round(y(i) / a.p.resolution) * a.p.resolution;
  }
  return y;
}

ImuSample ImuModel::measure(double t, const Eigen::Vector3d& omega_I, const Eigen::Vector3d& f_I) {
  ImuSample s;
  s.t = t;
  s.gyro = sense(gyro_, omega_I);
  s.accel = sense(accel_, f_I);
  const double sqrt_dt = std::sqrt(1.0 / params_.rate);
  for (Axis3* a : {&gyro_, &accel_}) {
    for (int i = 0; i < 3; ++i) a->bias(i) += a->p.bias_random_walk * sqrt_dt * normal_(rng_);
  }
  return s;
}

}  // namespace sim
}  // namespace monoquad
