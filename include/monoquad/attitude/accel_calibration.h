// Accelerometer calibration from static poses (issue 14): the thesis' attitude filter assumes a
// calibrated accelerometer (chapter 4.3: the gravity objective compares the normalised reading
// with the reference field). A MEMS accelerometer reads f = S a + b with a the true specific
// force, S a per-axis scale (optionally with a small misalignment) and b a bias. At rest |a| = g
// whatever the orientation, so the mean readings of N static poses in different orientations
// fix b and S: minimise sum_i (|K (f_i - b)| - g)^2 over b and K = S^-1 (Gauss-Newton with
// Levenberg-Marquardt damping). K is lower triangular: a rotation of the sensor axes leaves
// every |.| unchanged, so only 6 of its 9 entries are observable; lower triangular keeps the
// sensor's x axis and its x-y plane.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace attitude {

struct AccelCalibrationSettings {
  double gravity = common::kGravity;  // [m/s^2] |a| at rest (the local g, if known better)
  bool misalignment = false;          // also estimate K's 3 off-diagonal terms (needs N >= 9)
  // Every axis must see gravity both ways: some pose with f_j > +min_axis_fraction g and one
  // with f_j < -min_axis_fraction g; otherwise its bias and scale cannot be told apart.
  double min_axis_fraction = 0.5;
  int max_iterations = 50;
  double tolerance = 1e-12;  // stop when the step's norm falls below this (parameters ~1)
};

// The parameters: b [m/s^2] and K = S^-1 (lower triangular; diagonal without misalignment).
struct AccelModel {
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inverse_scale = Eigen::Matrix3d::Identity();  // K

  // S = K^-1: f = S a + b.
  Eigen::Matrix3d scaleMatrix() const;
  // Per-axis scale factors, diag(S) (1: perfect).
  Eigen::Vector3d scale() const { return scaleMatrix().diagonal(); }
  // a = K (f - b): the corrected specific force.
  Eigen::Vector3d correct(const Eigen::Vector3d& f) const { return inverse_scale * (f - bias); }
};

struct AccelCalibration {
  AccelModel model;
  Eigen::VectorXd residuals;  // [m/s^2] |K (f_i - b)| - g per pose
  double rms_residual = 0;    // [m/s^2]
  double max_residual = 0;    // [m/s^2] largest |residual|
  int iterations = 0;
};

struct AccelCalibrationResult {
  std::optional<AccelCalibration> calibration;
  std::string error;  // why the pose set was refused (calibration empty)
};

// Number of estimated parameters: 6 (b, diag K), 9 with misalignment.
int accelParameterCount(bool misalignment);

// Residual r = |K (f - b)| - g of one pose and its derivative with respect to the parameter
// vector x = [b; K00 K11 K22; K10 K20 K21] (the last 3 only with misalignment).
double accelResidual(const AccelModel& model, const Eigen::Vector3d& f, double gravity);
Eigen::RowVectorXd accelResidualJacobian(const AccelModel& model, const Eigen::Vector3d& f, bool misalignment);

// x <-> model, in the order above.
Eigen::VectorXd accelParameters(const AccelModel& model, bool misalignment);
AccelModel accelModelFromParameters(const Eigen::VectorXd& x);

// The axis directions no reading points along by more than `limit` [m/s^2] (those that never
// pointed up), as "+x -z"; empty when every axis saw gravity both ways.
std::string missingGravityDirections(const std::vector<Eigen::Vector3d>& mean_specific_force, double limit);

// Why a set of mean static readings [m/s^2] cannot be calibrated (too few poses, an axis
// without gravity in both directions, non-finite values); empty when it can.
std::optional<std::string> checkAccelPoses(const std::vector<Eigen::Vector3d>& mean_specific_force,
                                           const AccelCalibrationSettings& settings);

// Estimates b and K from the mean specific force of N static poses. Refuses (error set) a set
// checkAccelPoses rejects, or one whose normal equations are singular.
AccelCalibrationResult calibrateAccelerometer(const std::vector<Eigen::Vector3d>& mean_specific_force,
                                              const AccelCalibrationSettings& settings = {});

// Finds the static poses in an IMU stream: a pose is a stretch of at least `hold_time` in which
// every gyro sample is below `max_gyro_norm` and the accelerometer's variance (trace of its
// covariance) over the stretch stays below `max_accel_variance`. A pose is taken once; the
// next one needs motion in between and a mean direction at least `min_pose_angle` away from
// every pose taken so far.
struct StillnessSettings {
  double max_gyro_norm = 0.05;        // [rad/s]
  double max_accel_variance = 0.02;   // [(m/s^2)^2] trace of the covariance
  double hold_time = 2.0;             // [s]
  double min_pose_angle = 0.5;        // [rad] between the mean directions of two poses (~29 deg)
};

struct StaticPose {
  Eigen::Vector3d mean_specific_force;  // [m/s^2]
  double accel_variance = 0;            // [(m/s^2)^2] trace of the covariance
  int samples = 0;
  double start_time = 0, end_time = 0;  // [s]
};

class StillnessDetector {
 public:
  explicit StillnessDetector(const StillnessSettings& settings) : settings_(settings) {}

  enum class Event { kNone, kMoving, kSettling, kPoseTaken, kSamePose };
  // One IMU sample (t [s], gyro [rad/s], specific force [m/s^2]). kPoseTaken: poses().back()
  // is new; kSamePose: a still stretch too close to an earlier pose (index in samePoseIndex()).
  Event add(double t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel);

  const std::vector<StaticPose>& poses() const { return poses_; }
  int samePoseIndex() const { return same_pose_index_; }

 private:
  void restart(double t);

  StillnessSettings settings_;
  std::vector<StaticPose> poses_;
  // The current still stretch: Welford running mean and scatter of the accelerometer.
  bool still_ = false;
  bool stretch_used_ = false;  // this stretch already gave its pose (or was refused)
  double start_ = 0;
  int n_ = 0;
  Eigen::Vector3d mean_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d m2_ = Eigen::Vector3d::Zero();
  int same_pose_index_ = -1;
};

}  // namespace attitude
}  // namespace monoquad
