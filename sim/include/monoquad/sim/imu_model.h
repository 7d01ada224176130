// MPU6050-class IMU model: ideal specific force and body rate in, sampled measurement out,
// with white noise, bias random walk, turn-on bias, scale factor, misalignment, range
// saturation and quantisation. Noise is drawn from std::mt19937_64 seeded by the caller.
#pragma once

#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "monoquad/common/params.h"

namespace monoquad {
namespace sim {

struct ImuAxisParams {
  double noise_density = 0.0;      // white noise [unit/sqrt(Hz)]: rad/s/sqrt(Hz), m/s^2/sqrt(Hz)
  double bias_random_walk = 0.0;   // bias rate random walk [unit/s/sqrt(Hz)]
  double turn_on_bias_sigma = 0.0; // constant bias drawn once per axis [unit]
  // Mean of that draw [unit]: a known bias (with sigma 0, exactly this), as a test or a run
  // with a measured sensor needs. Set in code; not a node parameter.
  Eigen::Vector3d turn_on_bias_mean = Eigen::Vector3d::Zero();
  double scale_factor_sigma = 0.0; // relative scale error drawn once per axis [-]
  double misalignment_sigma = 0.0; // axis misalignment drawn once per off-diagonal term [rad]
  double range = 0.0;              // saturation +-range [unit]
  double resolution = 0.0;         // quantisation step (LSB) [unit]; 0 = none
};

struct ImuParams {
  int rate = 400;  // [Hz]
  ImuAxisParams gyro;   // [rad/s]
  ImuAxisParams accel;  // [m/s^2]

  // MPU6050-class defaults: gyro 0.005 deg/s/sqrt(Hz), accel 400 ug/sqrt(Hz), +-1000 deg/s and
  // +-8 g over 16 bits.
  static ImuParams defaults();
  // Reads rate and gyro/..., accel/... in datasheet units: gyro in deg/s (noise_density
  // deg/s/sqrt(Hz), bias_random_walk deg/s^2/sqrt(Hz), turn_on_bias deg/s, range deg/s), accel
  // in m/s^2; scale_factor and misalignment (rad) as sigmas. Resolution = 2 range / 2^16.
  static ImuParams fromParams(common::ParamReader& reader);
};

struct ImuSample {
  double t = 0.0;                                      // [s]
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();      // [rad/s], imu axes
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();     // [m/s^2], imu axes
};

class ImuModel {
 public:
  ImuModel(const ImuParams& params, std::uint64_t seed);

  // Measurement of one sample at time t from the true body rate and specific force in imu
  // axes; then advances the bias random walk by one sample period.
  ImuSample measure(double t, const Eigen::Vector3d& omega_I, const Eigen::Vector3d& f_I);

  const Eigen::Vector3d& gyroBias() const { return gyro_.bias; }    // current bias [rad/s]
  const Eigen::Vector3d& accelBias() const { return accel_.bias; }  // [m/s^2]
  const ImuParams& params() const { return params_; }

 private:
  struct Axis3 {
    ImuAxisParams p;
    Eigen::Vector3d bias = Eigen::Vector3d::Zero();
    Eigen::Matrix3d gain = Eigen::Matrix3d::Identity();  // scale factor x misalignment
  };
  void init(Axis3& a, const ImuAxisParams& p);
  Eigen::Vector3d sense(Axis3& a, const Eigen::Vector3d& truth);

  ImuParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Axis3 gyro_, accel_;
};

}  // namespace sim
}  // namespace monoquad
