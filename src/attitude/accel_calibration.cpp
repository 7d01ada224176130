#include "monoquad/attitude/accel_calibration.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace monoquad {
namespace attitude {

namespace {

constexpr int kBiasParams = 3;
constexpr int kDiagonalParams = 3;
constexpr int kMisalignmentParams = 3;
// The lower off-diagonal entries of K, in parameter order.
constexpr int kOffDiagonal[kMisalignmentParams][2] = {{1, 0}, {2, 0}, {2, 1}};

// Levenberg-Marquardt damping: start small (Gauss-Newton converges in a few steps from the
// identity for real sensors), grow on a rejected step, shrink on an accepted one.
constexpr double kInitialDamping = 1e-6;
constexpr double kDampingUp = 10.0;
constexpr double kDampingDown = 0.1;
constexpr double kMaxDamping = 1e12;
// J^T J's smallest to largest eigenvalue below this: the parameters are not observable.
constexpr double kMinConditionRatio = 1e-12;

double sumOfSquares(const Eigen::VectorXd& r) { return r.squaredNorm(); }

Eigen::VectorXd residualsOf(const AccelModel& model, const std::vector<Eigen::Vector3d>& f, double g) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(f.size()));
  for (std::size_t i = 0; i < f.size(); ++i) r(static_cast<Eigen::Index>(i)) = accelResidual(model, f[i], g);
  return r;
}

}  // namespace

Eigen::Matrix3d AccelModel::scaleMatrix() const { return inverse_scale.inverse(); }

int accelParameterCount(bool misalignment) {
  return kBiasParams + kDiagonalParams + (misalignment ? kMisalignmentParams : 0);
}

double accelResidual(const AccelModel& model, const Eigen::Vector3d& f, double gravity) {
  return model.correct(f).norm() - gravity;
}

// r = |u| - g, u = K d, d = f - b: dr/du = u^T / |u|; dr/db = -u^T K / |u|;
// dr/dK_ij = u_i d_j / |u|.
Eigen::RowVectorXd accelResidualJacobian(const AccelModel& model, const Eigen::Vector3d& f, bool misalignment) {
  const Eigen::Vector3d d = f - model.bias;
  const Eigen::Vector3d u = model.inverse_scale * d;
  const Eigen::Vector3d n = u / u.norm();
  Eigen::RowVectorXd j(accelParameterCount(misalignment));
  j.head<kBiasParams>() = -n.transpose() * model.inverse_scale;
  for (int k = 0; k < kDiagonalParams; ++k) j(kBiasParams + k) = n(k) * d(k);
  if (misalignment) {
    for (int k = 0; k < kMisalignmentParams; ++k) {
      j(kBiasParams + kDiagonalParams + k) = n(kOffDiagonal[k][0]) * d(kOffDiagonal[k][1]);
    }
  }
  return j;
}

Eigen::VectorXd accelParameters(const AccelModel& model, bool misalignment) {
  Eigen::VectorXd x(accelParameterCount(misalignment));
  x.head<kBiasParams>() = model.bias;
  x.segment<kDiagonalParams>(kBiasParams) = model.inverse_scale.diagonal();
  if (misalignment) {
    for (int k = 0; k < kMisalignmentParams; ++k) {
      x(kBiasParams + kDiagonalParams + k) = model.inverse_scale(kOffDiagonal[k][0], kOffDiagonal[k][1]);
    }
  }
  return x;
}

AccelModel accelModelFromParameters(const Eigen::VectorXd& x) {
  AccelModel m;
  m.bias = x.head<kBiasParams>();
  m.inverse_scale = x.segment<kDiagonalParams>(kBiasParams).asDiagonal();
  if (x.size() == accelParameterCount(true)) {
    for (int k = 0; k < kMisalignmentParams; ++k) {
      m.inverse_scale(kOffDiagonal[k][0], kOffDiagonal[k][1]) = x(kBiasParams + kDiagonalParams + k);
    }
  }
  return m;
}

std::string missingGravityDirections(const std::vector<Eigen::Vector3d>& f, double limit) {
  static const char* const kAxis = "xyz";
  std::string missing;
  for (int a = 0; a < 3; ++a) {
    const bool up = std::any_of(f.begin(), f.end(), [&](const Eigen::Vector3d& v) { return v(a) > limit; });
    const bool down = std::any_of(f.begin(), f.end(), [&](const Eigen::Vector3d& v) { return v(a) < -limit; });
    for (const auto& [seen, sign] : {std::pair{up, '+'}, {down, '-'}}) {
      if (seen) continue;
      if (!missing.empty()) missing += ' ';
      missing += sign;
      missing += kAxis[a];
    }
  }
  return missing;
}

std::optional<std::string> checkAccelPoses(const std::vector<Eigen::Vector3d>& f,
                                           const AccelCalibrationSettings& settings) {
  const int minimum = accelParameterCount(settings.misalignment);
  if (static_cast<int>(f.size()) < minimum) {
    std::ostringstream s;
    s << "accelerometer calibration needs at least " << minimum << " static poses"
      << (settings.misalignment ? " with misalignment" : "") << ", got " << f.size();
    return s.str();
  }
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f[i].allFinite()) {
      std::ostringstream s;
      s << "accelerometer calibration: pose " << i << " is not finite";
      return s.str();
    }
  }
  const std::string missing = missingGravityDirections(f, settings.min_axis_fraction * settings.gravity);
  if (!missing.empty()) {
    std::ostringstream s;
    s << "accelerometer calibration: the poses do not span both directions of every axis; no pose with "
      << missing << " pointing up (that axis reading beyond " << settings.min_axis_fraction
      << " g with that sign). Hold the sensor with each axis up and down (six poses).";
    return s.str();
  }
  return std::nullopt;
}

AccelCalibrationResult calibrateAccelerometer(const std::vector<Eigen::Vector3d>& f,
                                              const AccelCalibrationSettings& settings) {
  AccelCalibrationResult result;
  if (auto why = checkAccelPoses(f, settings)) {
    result.error = *why;
    return result;
  }
  const int p = accelParameterCount(settings.misalignment);
  const auto n = static_cast<Eigen::Index>(f.size());
  const double g = settings.gravity;

  AccelModel model;  // b = 0, K = I: a sensor within a few percent of its datasheet
  Eigen::VectorXd r = residualsOf(model, f, g);
  double cost = sumOfSquares(r);
  double damping = kInitialDamping;
  int iterations = 0;
  for (; iterations < settings.max_iterations; ++iterations) {
    Eigen::MatrixXd J(n, p);
    for (Eigen::Index i = 0; i < n; ++i) J.row(i) = accelResidualJacobian(model, f[static_cast<std::size_t>(i)], settings.misalignment);
    const Eigen::MatrixXd H = J.transpose() * J;
    const Eigen::VectorXd grad = J.transpose() * r;
    const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(eig(0) > kMinConditionRatio * eig(p - 1))) {
      result.error = "accelerometer calibration: the poses leave bias and scale unobservable (singular normal "
                     "equations); use poses with each axis up and down";
      return result;
    }
    bool accepted = false;
    Eigen::VectorXd step;
    while (damping < kMaxDamping) {
      Eigen::MatrixXd A = H;
      A.diagonal() += damping * H.diagonal();
      step = -A.ldlt().solve(grad);
      const AccelModel trial = accelModelFromParameters(accelParameters(model, settings.misalignment) + step);
      const Eigen::VectorXd r_trial = residualsOf(trial, f, g);
      const double c = sumOfSquares(r_trial);
      if (std::isfinite(c) && c <= cost) {
        model = trial;
        r = r_trial;
        cost = c;
        damping = std::max(damping * kDampingDown, kInitialDamping);
        accepted = true;
        break;
      }
      damping *= kDampingUp;
    }
    if (!accepted || step.norm() < settings.tolerance) break;
  }

  AccelCalibration cal;
  cal.model = model;
  cal.residuals = r;
  cal.rms_residual = std::sqrt(cost / static_cast<double>(n));
  cal.max_residual = r.cwiseAbs().maxCoeff();
  cal.iterations = iterations;
  result.calibration = cal;
  return result;
}

void StillnessDetector::restart(double t) {
  start_ = t;
  n_ = 0;
  mean_.setZero();
  m2_.setZero();
}

StillnessDetector::Event StillnessDetector::add(double t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) {
  if (!(gyro.norm() < settings_.max_gyro_norm) || !accel.allFinite()) {
    still_ = false;
    stretch_used_ = false;
    return Event::kMoving;
  }
  if (!still_) {
    still_ = true;
    restart(t);
  }
  ++n_;
  const Eigen::Vector3d delta = accel - mean_;
  mean_ += delta / n_;
  m2_ += delta.cwiseProduct(accel - mean_);
  const double variance = n_ > 1 ? m2_.sum() / (n_ - 1) : 0.0;
  if (variance > settings_.max_accel_variance) {
    // Shaken without turning: moving as well; the stretch starts again here.
    stretch_used_ = false;
    restart(t);
    return Event::kMoving;
  }
  if (stretch_used_) return Event::kNone;
  if (t - start_ < settings_.hold_time) return Event::kSettling;
  stretch_used_ = true;
  const Eigen::Vector3d dir = mean_.normalized();
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const double cos_angle = std::clamp(dir.dot(poses_[i].mean_specific_force.normalized()), -1.0, 1.0);
    if (std::acos(cos_angle) < settings_.min_pose_angle) {
      same_pose_index_ = static_cast<int>(i);
      return Event::kSamePose;
    }
  }
  StaticPose pose;
  pose.mean_specific_force = mean_;
  pose.accel_variance = variance;
  pose.samples = n_;
  pose.start_time = start_;
  pose.end_time = t;
  poses_.push_back(pose);
  return Event::kPoseTaken;
}

}  // namespace attitude
}  // namespace monoquad
