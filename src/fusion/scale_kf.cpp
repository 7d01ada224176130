#include "monoquad/fusion/scale_kf.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace fusion {

// thesis (4.25), sign and magnitude corrected (see docs/fusion.md): R_ES ra_S is the specific
// force in E, gravity g_E = [0, 0, -g] is added back.
Eigen::Vector3d dynamicAccelerationE(const Eigen::Quaterniond& q_ES, const Eigen::Vector3d& ra_S) {
  return q_ES * ra_S - Eigen::Vector3d(0.0, 0.0, common::kGravity);
}

// thesis (4.26)
Eigen::Vector3d visionPositionE(const Eigen::Quaterniond& q_ES, const Eigen::Quaterniond& q_VS,
                                const Eigen::Vector3d& pbar_VS) {
  return q_ES * (q_VS.conjugate() * pbar_VS);
}

Eigen::Matrix3d visionToEarth(const Eigen::Quaterniond& q_ES, const Eigen::Quaterniond& q_VS) {
  return q_ES.toRotationMatrix() * q_VS.toRotationMatrix().transpose();
}

void ScaleKf::reset(const StateVec& x0, const StateCov& P0) {
  x_ = x0;
  P_ = 0.5 * (P0 + P0.transpose());
}

// thesis (4.28)-(4.35). A is the constant-acceleration transition per axis; it is applied to P
// by row and column operations instead of two dense 13x13 products (A is 1 on the diagonal
// plus 9 off-diagonal terms). Q is the exact discretisation of the white-jerk model
// (Van Loan), which is W Q W^T of (4.35) for a finite dt.
void ScaleKf::predict(double dt) {
  if (!(dt > 0.0)) return;
  const double h2 = 0.5 * dt * dt;
  x_.segment<3>(kP) += dt * x_.segment<3>(kV) + h2 * x_.segment<3>(kA);
  x_.segment<3>(kV) += dt * x_.segment<3>(kA);

  // P <- A P: rows, then P <- P A^T: columns. p uses the old v and a, so it goes first.
  for (int i = 0; i < 3; ++i) {
    P_.row(kP + i) += dt * P_.row(kV + i) + h2 * P_.row(kA + i);
    P_.row(kV + i) += dt * P_.row(kA + i);
  }
  for (int i = 0; i < 3; ++i) {
    P_.col(kP + i) += dt * P_.col(kV + i) + h2 * P_.col(kA + i);
    P_.col(kV + i) += dt * P_.col(kA + i);
  }

  const double q = noise_.sigma_a * noise_.sigma_a;
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  const double qpp = q * dt3 * dt2 / 20.0, qpv = q * dt2 * dt2 / 8.0, qpa = q * dt3 / 6.0;
  const double qvv = q * dt3 / 3.0, qva = q * dt2 / 2.0, qaa = q * dt;
  const Eigen::Matrix3d Qb = (noise_.sigma_b * noise_.sigma_b * dt) * bias_noise_shape_S_;
  for (int i = 0; i < 3; ++i) {
    P_(kP + i, kP + i) += qpp;
    P_(kP + i, kV + i) += qpv;
    P_(kV + i, kP + i) += qpv;
    P_(kP + i, kA + i) += qpa;
    P_(kA + i, kP + i) += qpa;
    P_(kV + i, kV + i) += qvv;
    P_(kV + i, kA + i) += qva;
    P_(kA + i, kV + i) += qva;
    P_(kA + i, kA + i) += qaa;
  }
  P_.block<3, 3>(kB, kB) += Qb;
  const double sigma_mu = noise_.sigma_s * x_[kS];
  P_(kS, kS) += sigma_mu * sigma_mu * dt;
}

Eigen::Vector3d ScaleKf::accelModel(const StateVec& x, const Eigen::Matrix3d& R_ES) {
  return x.segment<3>(kA) + R_ES * x.segment<3>(kB);
}

// thesis (4.38)
MeasJacobian ScaleKf::accelJacobian(const Eigen::Matrix3d& R_ES) {
  MeasJacobian H = MeasJacobian::Zero();
  H.block<3, 3>(0, kA).setIdentity();
  H.block<3, 3>(0, kB) = R_ES;
  return H;
}

Eigen::Vector3d ScaleKf::visionModel(const StateVec& x) { return x.segment<3>(kP) / x[kS]; }

Eigen::Vector3d ScaleKf::visionConstraint(const StateVec& x, const Eigen::Vector3d& z_vs) {
  return x.segment<3>(kP) - x[kS] * z_vs;
}

// thesis (4.39) in the inverse scale (see the header).
MeasJacobian ScaleKf::visionJacobian(const Eigen::Vector3d& z_vs) {
  MeasJacobian H = MeasJacobian::Zero();
  H.block<3, 3>(0, kP).setIdentity();
  H.col(kS) = -z_vs;
  return H;
}

UpdateResult ScaleKf::updateAccel(const Eigen::Vector3d& z_as, const Eigen::Matrix3d& R_ES) {
  const Eigen::Matrix3d R = noise_.sigma_as * noise_.sigma_as * Eigen::Matrix3d::Identity();
  return update<3>(z_as - accelModel(x_, R_ES), accelJacobian(R_ES), R, 0.0);
}

UpdateResult ScaleKf::updateVision(const Eigen::Vector3d& z_vs, const Eigen::Matrix3d& R_vs,
                                   double gate_nis) {
  // The constraint's noise is mu e. Its variance is taken at an upper bound of mu,
  // mu + k sigma_mu, not at the estimate: started far below the truth (lambda0 = 10), the
  // estimate would make the VO look several times more precise in metres than it is and the
  // filter would lock onto a wrong scale. The bound tends to mu as the scale converges.
  // The floor keeps the constraint from becoming noise-free as mu -> 0, the degenerate
  // solution p = mu pbar = 0 that a motionless vehicle cannot rule out.
  const double mu_hi = std::max(noise_.vision_mu_floor,
                                std::abs(x_[kS]) + noise_.vision_mu_sigmas * std::sqrt(P_(kS, kS)));
  const double mu2 = mu_hi * mu_hi;
  // Linearised at the measured pbar, the gain is correlated with the measurement noise
  // (errors in variables): every update then pulls mu down by about P_mu tr(R S^-1), so lambda
  // creeps upward whenever the motion carries no scale information (hover; docs/fusion.md).
  // Once the scale is known to a few per cent the predicted measurement p / mu is an accurate
  // linearisation point and carries no noise; before that (lambda0 = 10, p = 0) only the
  // measurement carries the scale information.
  const bool scale_known = std::sqrt(P_(kS, kS)) < noise_.vision_linearise_rel_std * std::abs(x_[kS]);
  const Eigen::Vector3d z_lin = scale_known ? visionModel(x_) : z_vs;
  UpdateResult r = update<3>(-visionConstraint(x_, z_vs), visionJacobian(z_lin), mu2 * R_vs, gate_nis);
  if (x_[kS] < kMinInverseScale) x_[kS] = kMinInverseScale;
  return r;
}

UpdateResult ScaleKf::updateVision(const Eigen::Vector3d& z_vs, double gate_nis) {
  const Eigen::Matrix3d R = noise_.sigma_vs * noise_.sigma_vs * Eigen::Matrix3d::Identity();
  return updateVision(z_vs, R, gate_nis);
}

Eigen::Vector2d ScaleKf::flowModel(const StateVec& x, const Eigen::Matrix3d& R_ES) {
  return (R_ES.transpose() * x.segment<3>(kV)).head<2>();
}

FlowJacobian ScaleKf::flowJacobian(const Eigen::Matrix3d& R_ES) {
  FlowJacobian H = FlowJacobian::Zero();
  H.block<2, 3>(0, kV) = R_ES.transpose().topRows<2>();
  return H;
}

namespace {
// Below this cosine of the beam's tilt the range is not modelled (a sonar would see no echo).
constexpr double kMinBeamCosine = 0.1;
double beamCosine(const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& axis_S) { return -(R_ES * axis_S).z(); }
}  // namespace

std::optional<double> ScaleKf::rangeModel(const StateVec& x, double z_floor, const Eigen::Matrix3d& R_ES,
                                          const Eigen::Vector3d& axis_S) {
  const double c = beamCosine(R_ES, axis_S);
  if (c <= kMinBeamCosine) return std::nullopt;
  return (x[kP + 2] - z_floor) / c;
}

RangeJacobian ScaleKf::rangeJacobian(const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& axis_S) {
  RangeJacobian H = RangeJacobian::Zero();
  H(0, kP + 2) = 1.0 / beamCosine(R_ES, axis_S);
  return H;
}

UpdateResult ScaleKf::updateFlowVelocity(const Eigen::Vector2d& z_v_S, const Eigen::Matrix2d& R_flow,
                                         const Eigen::Matrix3d& R_ES, double gate_nis) {
  return update<2>(z_v_S - flowModel(x_, R_ES), flowJacobian(R_ES), R_flow, gate_nis);
}

UpdateResult ScaleKf::updateRange(double z_range, double var_range, double z_floor, const Eigen::Matrix3d& R_ES,
                                  const Eigen::Vector3d& axis_S, double gate_nis) {
  const std::optional<double> h = rangeModel(x_, z_floor, R_ES, axis_S);
  if (!h) return UpdateResult{};
  return update<1>(Eigen::Matrix<double, 1, 1>(z_range - *h), rangeJacobian(R_ES, axis_S),
                   Eigen::Matrix<double, 1, 1>(var_range), gate_nis);
}

// thesis (4.40)-(4.42), K 13xM (M = 3 for the thesis' measurements) and I_13. The Joseph form
// is evaluated without forming the 13x13 (I - K H): with M = I - K H, M P M^T = M P - (M P H^T) K^T.
template <int M>
UpdateResult ScaleKf::update(const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, kStateDim>& H,
                             const Eigen::Matrix<double, M, M>& R, double gate_nis) {
  UpdateResult result;
  result.innovation.head<M>() = y;
  const Eigen::Matrix<double, kStateDim, M> PHt = P_ * H.transpose();
  const Eigen::Matrix<double, M, M> S = H * PHt + R;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success || !y.allFinite()) return result;
  result.nis = y.dot(llt.solve(y));
  result.component_nis.head<M>() = y.array().square() / S.diagonal().array();
  if (gate_nis > 0.0 && !(result.nis <= gate_nis)) return result;

  const Eigen::Matrix<double, kStateDim, M> K = llt.solve(PHt.transpose()).transpose();
  x_ += K * y;
  const StateCov MP = P_ - K * PHt.transpose();
  const Eigen::Matrix<double, kStateDim, M> MPHt = MP * H.transpose();
  P_ = MP - MPHt * K.transpose() + K * R * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  result.applied = true;
  return result;
}

double ScaleKf::scale() const { return 1.0 / x_[kS]; }

double ScaleKf::scaleVariance() const {
  const double mu2 = x_[kS] * x_[kS];
  return P_(kS, kS) / (mu2 * mu2);
}

bool ScaleKf::isHealthy(double max_var) const {
  if (!x_.allFinite() || !P_.allFinite()) return false;
  for (int i = 0; i < kStateDim; ++i) {
    if (!(P_(i, i) > 0.0) || P_(i, i) > max_var) return false;
  }
  return true;
}

}  // namespace fusion
}  // namespace monoquad
