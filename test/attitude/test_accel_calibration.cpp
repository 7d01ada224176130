// Accelerometer calibration from static poses: synthetic sensors with a known bias, scale and
// misalignment, the refusal of degenerate pose sets, the Jacobian against numerical
// differences, and the stillness detector on a synthetic stream.
#include <limits>
#include <utility>
#include <random>

#include <gtest/gtest.h>

#include "monoquad/attitude/accel_calibration.h"
#include "monoquad/common/constants.h"
#include "monoquad/common/random.h"
#include "monoquad/common/rotation.h"

using namespace monoquad;
using namespace monoquad::attitude;
using common::kDegToRad;
using common::kGravity;

namespace {

// The reading at rest of a sensor with orientation R_ES: f = S R_ES^T [0, 0, g] + b + noise.
Eigen::Vector3d reading(const AccelModel& truth, const Eigen::Matrix3d& R_ES, double noise, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise);
  const Eigen::Vector3d a = R_ES.transpose() * Eigen::Vector3d(0, 0, kGravity);
  return truth.scaleMatrix() * a + truth.bias + common::randomVector3(n, rng);
}

// The six poses: each axis up, then down.
std::vector<Eigen::Matrix3d> sixPoses() {
  return {common::fromRollPitchYaw(0, 0, 0),           common::fromRollPitchYaw(180 * kDegToRad, 0, 0),
          common::fromRollPitchYaw(90 * kDegToRad, 0, 0), common::fromRollPitchYaw(-90 * kDegToRad, 0, 0),
          common::fromRollPitchYaw(0, 90 * kDegToRad, 0), common::fromRollPitchYaw(0, -90 * kDegToRad, 0)};
}

// Six more towards corners of the cube (gravity on all three axes at once): the misalignment's
// terms couple two axes, so some pose must load both (tilts about one axis only leave K10,
// the x-to-y coupling, unobservable).
std::vector<Eigen::Matrix3d> twelvePoses() {
  std::vector<Eigen::Matrix3d> poses = sixPoses();
  for (const auto& [roll, pitch] : {std::pair{45.0, 35.0}, {-45.0, -35.0}, {135.0, 35.0},
                                    {-135.0, -35.0}, {45.0, -35.0}, {-45.0, 35.0}}) {
    poses.push_back(common::fromRollPitchYaw(roll * kDegToRad, pitch * kDegToRad, 0));
  }
  return poses;
}

AccelModel diagonalTruth() {
  AccelModel m;
  m.bias = Eigen::Vector3d(0.12, -0.08, 0.20);
  m.inverse_scale = Eigen::Vector3d(1 / 1.02, 1 / 0.97, 1 / 1.01).asDiagonal();
  return m;
}

std::vector<Eigen::Vector3d> readings(const AccelModel& truth, const std::vector<Eigen::Matrix3d>& poses,
                                      double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::Vector3d> f;
  for (const auto& R : poses) f.push_back(reading(truth, R, noise, rng));
  return f;
}

// The mean of 2 s at 400 Hz of a 0.05 m/s^2 noise: 0.05 / sqrt(800).
constexpr double kMeanNoise = 0.0018;

}  // namespace

TEST(AccelCalibration, RecoversBiasAndScaleFromSixNoisyPoses) {
  const AccelModel truth = diagonalTruth();
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto result = calibrateAccelerometer(readings(truth, sixPoses(), kMeanNoise, seed));
    ASSERT_TRUE(result.calibration) << result.error;
    const AccelCalibration& c = *result.calibration;
    // Six poses, six parameters: the noise goes straight into b and s (about noise / 2).
    EXPECT_LT((c.model.bias - truth.bias).cwiseAbs().maxCoeff(), 0.005) << "seed " << seed;
    EXPECT_LT((c.model.scale() - truth.scale()).cwiseAbs().maxCoeff(), 0.001) << "seed " << seed;
    EXPECT_LT(c.rms_residual, 1e-6);  // exactly determined
  }
}

TEST(AccelCalibration, ExactReadingsGiveTheTruthToRoundOff) {
  const AccelModel truth = diagonalTruth();
  const auto result = calibrateAccelerometer(readings(truth, twelvePoses(), 0.0, 1));
  ASSERT_TRUE(result.calibration) << result.error;
  EXPECT_LT((result.calibration->model.bias - truth.bias).norm(), 1e-9);
  EXPECT_LT((result.calibration->model.scale() - truth.scale()).norm(), 1e-9);
  EXPECT_LT(result.calibration->max_residual, 1e-9);
}

TEST(AccelCalibration, ResidualReportsTheNoiseOfAnOverdeterminedSet) {
  const AccelModel truth = diagonalTruth();
  const double noise = 0.01;
  const auto result = calibrateAccelerometer(readings(truth, twelvePoses(), noise, 3));
  ASSERT_TRUE(result.calibration) << result.error;
  const AccelCalibration& c = *result.calibration;
  EXPECT_GT(c.rms_residual, 0.1 * noise);
  EXPECT_LT(c.rms_residual, 2 * noise);
  EXPECT_LE(c.max_residual, 4 * noise);
  EXPECT_EQ(c.residuals.size(), 12);
  EXPECT_LT((c.model.bias - truth.bias).cwiseAbs().maxCoeff(), 0.02);
}

TEST(AccelCalibration, RecoversMisalignment) {
  AccelModel truth = diagonalTruth();
  truth.inverse_scale(1, 0) = 0.01;
  truth.inverse_scale(2, 0) = -0.015;
  truth.inverse_scale(2, 1) = 0.008;
  AccelCalibrationSettings settings;
  settings.misalignment = true;
  const auto result = calibrateAccelerometer(readings(truth, twelvePoses(), kMeanNoise, 7), settings);
  ASSERT_TRUE(result.calibration) << result.error;
  const AccelModel& m = result.calibration->model;
  EXPECT_LT((m.bias - truth.bias).cwiseAbs().maxCoeff(), 0.005);
  EXPECT_LT((m.inverse_scale - truth.inverse_scale).cwiseAbs().maxCoeff(), 0.001);
  // Corrected readings of a new pose have the norm g.
  std::mt19937 rng(11);
  const Eigen::Vector3d f = reading(truth, common::fromRollPitchYaw(0.3, -0.7, 1.1), 0.0, rng);
  EXPECT_NEAR(m.correct(f).norm(), kGravity, 0.003);
}

TEST(AccelCalibration, MisalignmentNeedsNinePoses) {
  AccelCalibrationSettings settings;
  settings.misalignment = true;
  const auto result = calibrateAccelerometer(readings(diagonalTruth(), sixPoses(), 0.0, 1), settings);
  EXPECT_FALSE(result.calibration);
  EXPECT_NE(result.error.find("at least 9"), std::string::npos) << result.error;
}

TEST(AccelCalibration, RefusesPosesThatDoNotSpanBothDirectionsOfEveryAxis) {
  // Seven poses, none with z down (the sensor never upside down): b_z and s_z not separable.
  std::vector<Eigen::Matrix3d> poses = sixPoses();
  poses.erase(poses.begin() + 1);
  poses.push_back(common::fromRollPitchYaw(30 * kDegToRad, 20 * kDegToRad, 0));
  poses.push_back(common::fromRollPitchYaw(-30 * kDegToRad, -20 * kDegToRad, 0));
  const auto result = calibrateAccelerometer(readings(diagonalTruth(), poses, kMeanNoise, 1));
  EXPECT_FALSE(result.calibration);
  EXPECT_NE(result.error.find("both directions"), std::string::npos) << result.error;
  EXPECT_NE(result.error.find("-z"), std::string::npos) << result.error;
  EXPECT_EQ(result.error.find("+x"), std::string::npos) << result.error;
}

TEST(AccelCalibration, RefusesTooFewAndNonFinitePoses) {
  auto f = readings(diagonalTruth(), sixPoses(), 0.0, 1);
  f.pop_back();
  EXPECT_NE(calibrateAccelerometer(f).error.find("at least 6"), std::string::npos);
  f = readings(diagonalTruth(), sixPoses(), 0.0, 1);
  f[2].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(calibrateAccelerometer(f).error.find("not finite"), std::string::npos);
}

TEST(AccelCalibration, JacobianMatchesNumericalDifferences) {
  AccelModel model = diagonalTruth();
  model.inverse_scale(1, 0) = 0.02;
  model.inverse_scale(2, 0) = -0.01;
  model.inverse_scale(2, 1) = 0.03;
  const Eigen::Vector3d f(3.1, -6.2, 7.3);
  for (bool misalignment : {false, true}) {
    AccelModel m = model;
    if (!misalignment) m.inverse_scale = Eigen::Matrix3d(m.inverse_scale.diagonal().asDiagonal());
    const Eigen::VectorXd x = accelParameters(m, misalignment);
    ASSERT_EQ(x.size(), accelParameterCount(misalignment));
    const Eigen::RowVectorXd J = accelResidualJacobian(m, f, misalignment);
    const double h = 1e-6;
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      Eigen::VectorXd xp = x, xm = x;
      xp(k) += h;
      xm(k) -= h;
      const double numeric = (accelResidual(accelModelFromParameters(xp), f, kGravity) -
                              accelResidual(accelModelFromParameters(xm), f, kGravity)) / (2 * h);
      EXPECT_NEAR(J(k), numeric, 1e-7) << "parameter " << k << (misalignment ? " (misalignment)" : "");
    }
  }
}

TEST(AccelCalibration, ParametersRoundTrip) {
  AccelModel m = diagonalTruth();
  m.inverse_scale(2, 1) = 0.05;
  const AccelModel back = accelModelFromParameters(accelParameters(m, true));
  EXPECT_EQ(back.bias, m.bias);
  EXPECT_EQ(back.inverse_scale, m.inverse_scale);
}

// A hand-held session at 400 Hz: 3 s still in each of the six poses with 1 s of turning between,
// a repeat of the first pose, and a shake without rotation.
TEST(StillnessDetector, TakesOnePosePerStillStretch) {
  const AccelModel truth = diagonalTruth();
  std::mt19937 rng(5);
  std::normal_distribution<double> gyro_noise(0.0, 0.003);
  StillnessDetector detector(StillnessSettings{});
  const double dt = 1.0 / 400;
  double t = 0;
  int taken = 0, same = 0;
  auto hold = [&](const Eigen::Matrix3d& R, double seconds, double shake) {
    std::normal_distribution<double> s(0.0, shake);
    for (double end = t + seconds; t < end; t += dt) {
      const Eigen::Vector3d w = common::randomVector3(gyro_noise, rng);
      const Eigen::Vector3d f = reading(truth, R, 0.05, rng) + common::randomVector3(s, rng);
      const auto e = detector.add(t, w, f);
      taken += e == StillnessDetector::Event::kPoseTaken;
      same += e == StillnessDetector::Event::kSamePose;
    }
  };
  auto turn = [&](double seconds) {
    for (double end = t + seconds; t < end; t += dt) {
      detector.add(t, Eigen::Vector3d(0.8, 0.2, 0), Eigen::Vector3d(1, 2, 9));
    }
  };
  const auto poses = sixPoses();
  for (const auto& R : poses) {
    hold(R, 3.0, 0.0);
    turn(1.0);
  }
  EXPECT_EQ(taken, 6);
  hold(poses[0], 3.0, 0.0);
  EXPECT_EQ(same, 1);
  EXPECT_EQ(detector.samePoseIndex(), 0);
  turn(1.0);
  hold(common::fromRollPitchYaw(45 * kDegToRad, 0, 0), 3.0, 1.0);  // shaken: never still
  EXPECT_EQ(taken, 6);
  ASSERT_EQ(detector.poses().size(), 6u);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Vector3d expected = truth.scaleMatrix() * poses[i].transpose() * Eigen::Vector3d(0, 0, kGravity) + truth.bias;
    EXPECT_LT((detector.poses()[i].mean_specific_force - expected).norm(), 0.02) << "pose " << i;
    EXPECT_GE(detector.poses()[i].end_time - detector.poses()[i].start_time, 2.0 - 1e-9);
  }
  // The detector's poses calibrate the sensor.
  std::vector<Eigen::Vector3d> f;
  for (const auto& p : detector.poses()) f.push_back(p.mean_specific_force);
  const auto result = calibrateAccelerometer(f);
  ASSERT_TRUE(result.calibration) << result.error;
  EXPECT_LT((result.calibration->model.bias - truth.bias).cwiseAbs().maxCoeff(), 0.01);
}

TEST(AccelCalibration, RefusesAnUnobservableMisalignment) {
  // Tilts about x or y alone never load x and y together: the x-to-y coupling K10 is invisible.
  std::vector<Eigen::Matrix3d> poses = sixPoses();
  for (double roll : {45.0, -45.0, 135.0}) poses.push_back(common::fromRollPitchYaw(roll * kDegToRad, 0, 0));
  for (double pitch : {45.0, -45.0, 135.0}) poses.push_back(common::fromRollPitchYaw(0, pitch * kDegToRad, 0));
  AccelCalibrationSettings settings;
  settings.misalignment = true;
  const auto result = calibrateAccelerometer(readings(diagonalTruth(), poses, 0.0, 1), settings);
  EXPECT_FALSE(result.calibration);
  EXPECT_NE(result.error.find("unobservable"), std::string::npos) << result.error;
}
