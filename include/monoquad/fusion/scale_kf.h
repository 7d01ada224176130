// The 13-state position Kalman filter of thesis 4.4: position, velocity and acceleration of
// the sensor frame S in the earth frame E, the accelerometer bias in S and the visual scale.
//
// x = [p_ES, v_ES, a_ES, b_S, mu] with mu = 1/lambda, the inverse of the thesis' scale lambda
// (VO units per metre, pbar = lambda p, thesis 4.27). In mu the vision model pbar = lambda p
// becomes the constraint p = mu pbar, linear in the state for a given measurement, so the
// whole filter is the linear Kalman filter the thesis' title promises: no linearisation
// point, and it converges from lambda0 = 10 as fast as the data allow. The EKF on
// h(x) = lambda p with the Jacobian (4.39) linearises at the wrong scale, far from the truth
// when started at lambda0 = 10 (docs/fusion.md compares the two).
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace monoquad {
namespace fusion {

constexpr int kStateDim = 13;
// Offsets of the state blocks in x.
constexpr int kP = 0;   // p_ES [m]
constexpr int kV = 3;   // v_ES [m/s]
constexpr int kA = 6;   // a_ES [m/s^2], dynamic acceleration (gravity removed)
constexpr int kB = 9;   // b_S [m/s^2], accelerometer bias in the IMU frame
constexpr int kS = 12;  // mu = 1/lambda [m per VO unit]
// mu is kept at or above this (lambda <= 100) after each update: a documented clamp that only
// acts in transients, so that lambda = 1/mu stays positive and finite.
constexpr double kMinInverseScale = 0.01;

using StateVec = Eigen::Matrix<double, kStateDim, 1>;
using StateCov = Eigen::Matrix<double, kStateDim, kStateDim>;
using MeasJacobian = Eigen::Matrix<double, 3, kStateDim>;
// Jacobians of the optical-flow velocity (2 components) and range (1) updates.
using FlowJacobian = Eigen::Matrix<double, 2, kStateDim>;
using RangeJacobian = Eigen::Matrix<double, 1, kStateDim>;

// Noise model. The random walks are continuous-time densities.
struct KfNoise {
  double sigma_a = 0.6;      // jerk density n_a [m/s^3/sqrt(Hz)], thesis sigma_a (4.31)
  double sigma_b = 3e-3;     // bias random walk n_b [m/s^2/sqrt(s)], thesis sigma_b (4.32)
  double sigma_s = 4e-4;     // relative scale random walk [1/sqrt(s)]: sigma_mu = sigma_s mu, (4.33)
  double sigma_as = 0.08;    // accelerometer white noise per sample [m/s^2], thesis sigma_as
  double sigma_vs = 0.005;   // vision position noise [VO units], thesis sigma_vs
  double vision_mu_sigmas = 2.0;  // k of the bound mu + k sigma_mu for the vision noise
  double vision_mu_floor = 0.2;   // [m/VO unit] lower bound of that mu (1 / largest scale)
  // Once std(mu)/mu is below this, the constraint is linearised at the predicted measurement
  // p / mu instead of the measured pbar (see updateVision).
  double vision_linearise_rel_std = 0.05;
};

// Outcome of one measurement update.
struct UpdateResult {
  bool applied = false;      // false: gated out or numerically rejected, state unchanged
  double nis = 0.0;          // innovation' S^-1 innovation (chi-square, as many dof as components)
  // Per component: innovation_i^2 / S_ii (chi-square 1 dof each), the first M components.
  Eigen::Vector3d component_nis = Eigen::Vector3d::Zero();
  Eigen::Vector3d innovation = Eigen::Vector3d::Zero();  // the first components for 1- and 2-dof updates
};

// Frame management, thesis (4.25) corrected: dynamic acceleration of S in E from the raw
// accelerometer ra_S [m/s^2] (specific force, +g up at rest) and the orientation q_ES.
// a_ES = R_ES ra_S + g_E with g_E = [0, 0, -g]; zero for a vehicle at rest in any attitude.
// The thesis' |ra| (q a q^* - g_E) subtracts |ra| instead of g and flips the sign of g_E.
Eigen::Vector3d dynamicAccelerationE(const Eigen::Quaterniond& q_ES, const Eigen::Vector3d& ra_S);

// Frame management, thesis (4.26): the unscaled VO position of S rotated into E,
// pbar_ES = R_ES R_VS^T pbar_VS, i.e. through the vision-to-earth alignment R_EV = R_ES R_SV.
Eigen::Vector3d visionPositionE(const Eigen::Quaterniond& q_ES, const Eigen::Quaterniond& q_VS,
                                const Eigen::Vector3d& pbar_VS);
// The rotation R_EV = R_ES R_VS^T used by visionPositionE (for rotating covariances).
Eigen::Matrix3d visionToEarth(const Eigen::Quaterniond& q_ES, const Eigen::Quaterniond& q_VS);

class ScaleKf {
 public:
  ScaleKf() = default;
  explicit ScaleKf(const KfNoise& noise) : noise_(noise) {}

  const KfNoise& noise() const { return noise_; }
  // The bias random walk's covariance density in predict() is sigma_b^2 F_S (F_S = I unless set):
  // the fuser's adaptation to a bias step, along the axes the VO disagrees on (docs/fusion.md).
  void setBiasNoiseShape(const Eigen::Matrix3d& F_S) { bias_noise_shape_S_ = F_S; }
  const Eigen::Matrix3d& biasNoiseShape() const { return bias_noise_shape_S_; }

  // Sets the state and covariance (P symmetrised).
  void reset(const StateVec& x0, const StateCov& P0);
  const StateVec& x() const { return x_; }
  const StateCov& P() const { return P_; }

  // Time update over dt [s], thesis (4.28)-(4.35): constant acceleration between samples,
  // random walks on a, b and s; Q discretised exactly for the white-jerk model.
  void predict(double dt);

  // Accelerometer update, thesis (4.38), (4.40)-(4.42): z_as = a_ES + R_ES b_S (the output of
  // dynamicAccelerationE), R_as = sigma_as^2 I.
  UpdateResult updateAccel(const Eigen::Vector3d& z_as, const Eigen::Matrix3d& R_ES);

  // Vision update, thesis (4.39)-(4.42): z_vs = pbar_ES (VO units, in E, covariance R_vs).
  // z = lambda p + e is used as the linear constraint 0 = p - mu z + mu e: innovation
  // mu z - p, Jacobian visionJacobian(z), noise max(mu_floor, mu + k sigma_mu)^2 R_vs. The update
  // is skipped (applied = false) when the innovation's NIS exceeds `gate_nis` (Mahalanobis
  // gate on the 3-dof chi-square; <= 0 disables).
  UpdateResult updateVision(const Eigen::Vector3d& z_vs, const Eigen::Matrix3d& R_vs,
                            double gate_nis);
  UpdateResult updateVision(const Eigen::Vector3d& z_vs, double gate_nis);

  // Optical-flow velocity update (docs/flow.md; thesis 8.4.2): z = the body velocity across the
  // downward optical axis, [v_S]_xy = E^T R_ES^T v_ES (E: the first two columns of I3), noise
  // R_flow [m^2/s^2]; linear in the state for a given attitude. Gate on the 2-dof NIS.
  UpdateResult updateFlowVelocity(const Eigen::Vector2d& z_v_S, const Eigen::Matrix2d& R_flow,
                                  const Eigen::Matrix3d& R_ES, double gate_nis);
  // Range update: z = distance along the beam axis_S to the flat floor at height z_floor in E,
  // (p_z - z_floor) / c with c = -(R_ES axis_S)_z, the cosine of the beam's tilt; variance
  // var_range [m^2]. Gate on the 1-dof NIS.
  UpdateResult updateRange(double z_range, double var_range, double z_floor, const Eigen::Matrix3d& R_ES,
                           const Eigen::Vector3d& axis_S, double gate_nis);

  // Measurement models and their Jacobians (tested against numerical differentiation).
  static Eigen::Vector3d accelModel(const StateVec& x, const Eigen::Matrix3d& R_ES);
  static MeasJacobian accelJacobian(const Eigen::Matrix3d& R_ES);  // thesis (4.38)
  // The vision constraint c(x, z) = p - mu z (zero for a noise-free z) and its Jacobian
  // dc/dx = [I3, 0_{3x9}, -z]. It is (4.39) divided by -lambda: d(lambda p - z)/d[p, lambda]
  // = [lambda I3, p], and at the truth p = mu z.
  static Eigen::Vector3d visionConstraint(const StateVec& x, const Eigen::Vector3d& z_vs);
  static MeasJacobian visionJacobian(const Eigen::Vector3d& z_vs);
  static Eigen::Vector3d visionModel(const StateVec& x);  // predicted pbar = p / mu
  static Eigen::Vector2d flowModel(const StateVec& x, const Eigen::Matrix3d& R_ES);
  static FlowJacobian flowJacobian(const Eigen::Matrix3d& R_ES);
  // Nothing when the beam does not point down (c <= 0.1: no floor echo model).
  static std::optional<double> rangeModel(const StateVec& x, double z_floor, const Eigen::Matrix3d& R_ES,
                                          const Eigen::Vector3d& axis_S);
  static RangeJacobian rangeJacobian(const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& axis_S);

  double scale() const;          // lambda
  double scaleVariance() const;  // var(lambda) ~ var(mu) / mu^4 (first order)
  // Finite state, symmetric covariance with finite, positive diagonal below `max_var`.
  bool isHealthy(double max_var) const;

 private:
  // Joseph-form update x += K y, P = (I - K H) P (I - K H)^T + K R K^T, thesis (4.40)-(4.42)
  // with the identity I_13.
  template <int M>
  UpdateResult update(const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, kStateDim>& H,
                      const Eigen::Matrix<double, M, M>& R, double gate_nis);

  KfNoise noise_;
  Eigen::Matrix3d bias_noise_shape_S_ = Eigen::Matrix3d::Identity();
  StateVec x_ = StateVec::Zero();
  StateCov P_ = StateCov::Identity();
};

}  // namespace fusion
}  // namespace monoquad
