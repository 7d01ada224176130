// The sonar range finder model (sim/include/monoquad/sim/range_sensor.h).
#include <cmath>

#include <gtest/gtest.h>

#include "monoquad/common/params.h"
#include "monoquad/common/rotation.h"
#include "monoquad/sim/range_sensor.h"

using namespace monoquad;
using namespace monoquad::sim;

TEST(RangeSensor, TrueRangeAlongTheTiltedBeam) {
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  EXPECT_NEAR(*RangeSensor::trueRange(Eigen::Vector3d(1, 2, 1.5), level, Eigen::Vector3d(0, 0, -1)), 1.5, 1e-12);
  const Eigen::Quaterniond tilted(common::fromRollPitchYaw(0.2, 0.0, 0.0));
  EXPECT_NEAR(*RangeSensor::trueRange(Eigen::Vector3d(0, 0, 1.5), tilted, Eigen::Vector3d(0, 0, -1)),
              1.5 / std::cos(0.2), 1e-12);
  EXPECT_FALSE(RangeSensor::trueRange(Eigen::Vector3d(0, 0, 1.5), level, Eigen::Vector3d(0, 0, 1)));
}

TEST(RangeSensor, RateNoiseAndDropouts) {
  RangeSensorParams p;
  p.rate = 40.0;
  p.dropout_probability = 0.1;
  RangeSensor sonar(p, 7);
  int readings = 0, valid = 0;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < 400 * 100; ++k) {  // 100 s of 400 Hz IMU steps
    const auto r = sonar.sample(k / 400.0, Eigen::Vector3d(0, 0, 2.0), Eigen::Quaterniond::Identity());
    if (!r) continue;
    ++readings;
    if (!r->range) continue;
    ++valid;
    sum += *r->range - 2.0;
    sum2 += std::pow(*r->range - 2.0, 2);
  }
  EXPECT_EQ(readings, 4000);
  EXPECT_NEAR(1.0 - static_cast<double>(valid) / readings, 0.1, 0.02);
  const double expected_std = p.noise_std + p.noise_rel_std * 2.0;
  EXPECT_NEAR(std::sqrt(sum2 / valid), expected_std, 0.1 * expected_std);
  EXPECT_NEAR(sum / valid, 0.0, 0.1 * expected_std);
}

TEST(RangeSensor, OutsideTheSpanAndSteepTiltGiveNoReading) {
  RangeSensorParams p;
  p.dropout_probability = 0.0;
  RangeSensor sonar(p, 1);
  auto r = sonar.sample(0.0, Eigen::Vector3d(0, 0, 0.1), Eigen::Quaterniond::Identity());
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->range);
  EXPECT_TRUE(r->too_close);
  r = sonar.sample(0.1, Eigen::Vector3d(0, 0, 6.0), Eigen::Quaterniond::Identity());
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->range);
  EXPECT_FALSE(r->too_close);
  r = sonar.sample(0.2, Eigen::Vector3d(0, 0, 1.0), Eigen::Quaterniond(common::fromRollPitchYaw(0.7, 0.0, 0.0)));
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->range);
}

TEST(RangeSensor, ParamsValidated) {
  const auto ok = common::YamlParamSource::fromString("rate: 30\nmin_range: 0.3\nmax_range: 4.0\n");
  common::ParamReader reader(ok);
  EXPECT_DOUBLE_EQ(RangeSensorParams::fromParams(reader).rate, 30.0);
  const auto bad = common::YamlParamSource::fromString("min_range: 2.0\nmax_range: 1.0\n");
  common::ParamReader bad_reader(bad);
  EXPECT_THROW(RangeSensorParams::fromParams(bad_reader), common::ParamError);
}
