#include <cmath>
#include <functional>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "monoquad/common/constants.h"
#include "monoquad/common/params.h"
#include "monoquad/planning/quality.h"
#include "test_planning_helpers.h"

namespace monoquad {
namespace planning {
namespace {

using test::defaultFisheye;
using test::mountP_SC;
using test::mountR_SC;

bool projectOnly(const vo::Camera& cam, const Eigen::Vector3d& p_C, Eigen::Vector2d& px) {
  const std::optional<Eigen::Vector2d> uv = cam.project(p_C);
  if (!uv || !cam.inImage(*uv)) return false;
  px = *uv;
  return true;
}

// The planner's camera is the VO's (vo::Camera, tested in test_vo): read from config/camera.yaml.
TEST(Camera, ReadsConfigCameraYamlAndRejectsBadFields) {
  auto src = common::YamlParamSource::fromFile(std::string(MONOQUAD_SOURCE_DIR) + "/config/camera.yaml");
  common::ParamReader reader(src);
  const vo::Camera cam = cameraFromParams(reader);
  EXPECT_EQ(cam.model(), vo::Camera::Model::kEquidistant);
  EXPECT_EQ(cam.width(), 640);
  EXPECT_GT(maxViewAngle(cam), 50 * common::kDegToRad);  // ~100 deg horizontal, wider diagonal
  EXPECT_LT(maxViewAngle(cam), 80 * common::kDegToRad);
  auto bad = common::YamlParamSource::fromString("K: [365.0, 0.0, 320.8, 0.0, -365.0, 241.2, 0.0, 0.0, 1.0]");
  common::ParamReader bad_reader(bad);
  EXPECT_THROW(cameraFromParams(bad_reader), common::ParamError);
}

TEST(Attitude, RequiredAccelerationAndThrustDirection) {
  const Eigen::Vector3d p(1, 2, 3), v(0.5, 0, -0.1);
  const double dt = 0.2;
  const Eigen::Vector3d a(0.7, -0.3, 0.2);
  const Eigen::Vector3d p_next = p + v * dt + 0.5 * a * dt * dt;
  EXPECT_NEAR((requiredAcceleration(p, v, p_next, dt) - a).norm(), 0.0, 1e-12);  // (6.4)
  const double yaw = 0.6;
  const Eigen::Matrix3d R = attitudeFor(a, yaw);
  EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d thrust = a + Eigen::Vector3d(0, 0, common::kGravity);
  EXPECT_NEAR((R.col(2) - thrust.normalized()).norm(), 0.0, 1e-12);  // (6.5)
  EXPECT_NEAR(R.col(1).dot(Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0)), 0.0, 1e-12);  // (6.6)
  EXPECT_NEAR((attitudeFor(Eigen::Vector3d::Zero(), 0.0) - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

TEST(Quality, TrackProbabilityIsTheThesisCurve) {
  EXPECT_EQ(trackProbability(5, 10, 30), 0.0);
  EXPECT_EQ(trackProbability(40, 10, 30), 1.0);
  EXPECT_NEAR(trackProbability(20, 10, 30), 0.25, 1e-12);
}

// track_model "share": p_t from the textured share of the view where the caller knows it, the
// point count otherwise.
TEST(Quality, TrackProbabilityFromTheViewShare) {
  const vo::Camera cam = defaultFisheye();
  QualityParams qp;
  const QualityModel model(qp, cam, mountR_SC(), mountP_SC());
  const std::vector<MapPoint> map = test::floorPatch(-1.5, 1.5, -1.5, 1.5, 0.15, 0.01);
  const CameraPose pose = model.cameraPose(Eigen::Matrix3d::Identity(), {0, 0, 1.5});
  const Quality by_points = model.evaluate(pose, map);
  EXPECT_EQ(by_points.p_track, trackProbability(by_points.expected_points, qp.m_min, qp.m_max));
  const double mid = 0.5 * (qp.share_min + qp.share_max);
  EXPECT_NEAR(model.evaluate(pose, map, 1.0, mid).p_track, 0.25, 1e-12);
  const Quality lost = model.evaluate(pose, map, 1.0, qp.share_min);
  EXPECT_EQ(lost.p_track, 0.0);
  EXPECT_NEAR(lost.trace, 3 * qp.prior_sigma * qp.prior_sigma, 1e-9);
  EXPECT_EQ(model.evaluate(pose, map, 1.0, 1.0).p_track, 1.0);
}

// (6.14) with R_ck against H and V from central differences of the measurement model (6.11).
TEST(Quality, PointInformationMatchesNumericalDifferentiation) {
  const vo::Camera cam = defaultFisheye();
  QualityParams qp;
  qp.pixel_sigma = 0.8;
  const QualityModel model(qp, cam, mountR_SC(), mountP_SC());
  const Eigen::Matrix3d R_ES = attitudeFor(Eigen::Vector3d(0.8, -0.4, 0.3), 0.4);
  const Eigen::Vector3d p_ES(0.2, -0.1, 1.1);
  MapPoint point;
  point.p_E = {0.6, 0.3, 0.02};
  Eigen::Matrix3d A = Eigen::Matrix3d::Random();
  point.cov_E = 1e-4 * (A * A.transpose() + Eigen::Matrix3d::Identity());
  const CameraPose pose = model.cameraPose(R_ES, p_ES);
  Eigen::Matrix3d I_k;
  ASSERT_TRUE(model.pointInformation(pose, point, I_k));

  // u(p, l) = pi(R_EC^T (l - p_EC(p)))
  const auto u = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& l) {
    const CameraPose c = model.cameraPose(R_ES, p);
    Eigen::Vector2d px;
    EXPECT_TRUE(projectOnly(cam, c.R_EC.transpose() * (l - c.p_EC), px));
    return px;
  };
  Eigen::Matrix<double, 2, 3> H, V;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
    H.col(k) = (u(p_ES + e, point.p_E) - u(p_ES - e, point.p_E)) / (2 * h);
    V.col(k) = (u(p_ES, point.p_E + e) - u(p_ES, point.p_E - e)) / (2 * h);
  }
  const Eigen::Matrix2d S = V * point.cov_E * V.transpose() + qp.pixel_sigma * qp.pixel_sigma * Eigen::Matrix2d::Identity();
  const Eigen::Matrix3d I_num = H.transpose() * S.inverse() * H;
  EXPECT_NEAR((I_k - I_num).norm() / I_num.norm(), 0.0, 1e-5);
  // Rank two: a single image point tells nothing along its own ray.
  const Eigen::Vector3d ray = (point.p_E - pose.p_EC).normalized();
  EXPECT_NEAR((I_k * ray).norm() / I_k.norm(), 0.0, 1e-6);
}

// A level pinhole camera at height h over n points on a ring of radius r: Sum m m^T = n/2 rho^2
// I_2 and Sum m = 0 (m = (x, y) / z, rho = r / h), so the information is diagonal in camera axes
//   I_xy = c n a^2 / alpha (1 - beta rho^2 / (2 (alpha + beta rho^2))),  I_z = c n a^2 rho^2 / (alpha + beta rho^2)
// with a = f / h, alpha = sigma_l^2 a^2 + sigma_c^2, beta = sigma_l^2 a^2, c = p_k, plus the prior.
TEST(Quality, SymmetricPatternMatchesClosedForm) {
  const vo::Camera cam = test::plainPinhole();
  QualityParams qp;
  qp.pixel_sigma = 1.5;
  qp.prior_sigma = 2.0;
  qp.m_min = 0.0;
  qp.m_max = 1.0;  // p_t = 1
  const QualityModel model(qp, cam, mountR_SC(), mountP_SC());
  const double h = 1.2, r = 0.5, sigma_l = 0.01, f = cam.fx();
  const int n = 12;
  const Eigen::Vector3d p_ES(0.3, -0.2, h - mountP_SC().z());  // camera centre at height h
  std::vector<MapPoint> ring;
  for (int k = 0; k < n; ++k) {
    MapPoint m;
    const double phi = 2 * M_PI * k / n + 0.1;
    m.p_E = {0.3 + r * std::cos(phi), -0.2 + r * std::sin(phi), 0.0};
    m.cov_E = sigma_l * sigma_l * Eigen::Matrix3d::Identity();
    ring.push_back(m);
  }
  // fx = fy needed for the closed form.
  ASSERT_EQ(cam.fx(), cam.fy());
  const Quality q = model.evaluate(model.cameraPose(Eigen::Matrix3d::Identity(), p_ES), ring);
  const double a = f / h, rho = r / h;
  const double alpha = sigma_l * sigma_l * a * a + qp.pixel_sigma * qp.pixel_sigma, beta = sigma_l * sigma_l * a * a;
  const double p_k = std::exp(-(1 - std::cos(std::atan(rho))) / (qp.angle_sigma * qp.angle_sigma));
  const double prior = 1.0 / (qp.prior_sigma * qp.prior_sigma);
  const double I_xy = p_k * n * a * a / alpha * (1 - beta * rho * rho / (2 * (alpha + beta * rho * rho))) + prior;
  const double I_z = p_k * n * a * a * rho * rho / (alpha + beta * rho * rho) + prior;
  EXPECT_EQ(q.n_active, n);
  EXPECT_NEAR(q.expected_points, n * p_k, 1e-9);
  EXPECT_NEAR(q.P(0, 0), 1 / I_xy, 1e-9 / I_xy);
  EXPECT_NEAR(q.P(1, 1), 1 / I_xy, 1e-9 / I_xy);
  EXPECT_NEAR(q.P(2, 2), 1 / I_z, 1e-9 / I_z);
  EXPECT_NEAR(q.P(0, 1), 0.0, 1e-6 / I_xy);
  EXPECT_NEAR(q.trace, 2 / I_xy + 1 / I_z, 1e-9 * q.trace);
}

TEST(Quality, NoPointsGiveThePrior) {
  const vo::Camera cam = defaultFisheye();
  QualityParams qp;
  const QualityModel model(qp, cam, mountR_SC(), mountP_SC());
  const Quality q = model.evaluate(model.cameraPose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1)), {});
  EXPECT_NEAR(q.trace, 3 * qp.prior_sigma * qp.prior_sigma, 1e-12);
  EXPECT_EQ(q.p_track, 0.0);
}

TEST(Quality, RecognitionFallsWithViewingAngleAndScale) {
  const vo::Camera cam = defaultFisheye();
  const QualityModel model(QualityParams(), cam, mountR_SC(), mountP_SC());
  MapPoint m;
  m.first_view_E = Eigen::Vector3d(0, 0, 1);
  EXPECT_NEAR(model.recognitionProbability(m, {0, 0, 1}), 1.0, 1e-12);
  const double side = model.recognitionProbability(m, {0.5, 0, 1});
  const double far = model.recognitionProbability(m, {0, 0, 2});
  EXPECT_LT(side, 1.0);
  EXPECT_LT(model.recognitionProbability(m, {1.0, 0, 1}), side);
  EXPECT_LT(far, 1.0);
  EXPECT_LT(model.recognitionProbability(m, {0, 0, 3}), far);
  m.first_view_E.reset();  // floor normal
  EXPECT_NEAR(model.recognitionProbability(m, {0, 0, 1}), 1.0, 1e-12);
  EXPECT_NEAR(model.recognitionProbability(m, {1, 0, 1}), std::exp(-(1 - std::cos(M_PI / 4)) / (0.6 * 0.6)), 1e-12);
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const auto ranks = [](const std::vector<double>& v) {
    std::vector<int> idx(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) idx[i] = static_cast<int>(i);
    std::sort(idx.begin(), idx.end(), [&](int x, int y) { return v[x] < v[y]; });
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) r[idx[i]] = static_cast<double>(i);
    return r;
  };
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  double d2 = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d2 += (ra[i] - rb[i]) * (ra[i] - rb[i]);
  const double n = static_cast<double>(a.size());
  return 1 - 6 * d2 / (n * (n * n - 1));
}

// Thesis 6.5, figures 6.4 to 6.6, on a synthetic 3 m carpet: the predicted Tr(P*) at the
// current pose rises past the carpet's edge and with height.
TEST(Quality, TrendsOfThesisSection6_5) {
  const vo::Camera cam = defaultFisheye();
  QualityParams qp;
  const QualityModel model(qp, cam, mountR_SC(), mountP_SC());
  // Mapped from the flight height: first views 1 m above each point.
  const std::vector<MapPoint> carpet = test::floorPatch(-1.5, 1.5, -1.5, 1.5, 0.15, 0.01, 1, 1.0);
  std::vector<double> past_edge, trace;
  for (int i = 0; i <= 60; ++i) {  // horizontal spiral towards and past x = 1.5
    const double s = i / 60.0;
    const double rad = 0.1 + 0.15 * std::sin(8 * M_PI * s);
    const Eigen::Vector3d p(0.5 + 2.5 * s + rad * std::cos(8 * M_PI * s), rad * std::sin(8 * M_PI * s), 1.0);
    past_edge.push_back(p.x() - 1.5);
    trace.push_back(model.evaluate(model.cameraPose(Eigen::Matrix3d::Identity(), p), carpet).trace);
  }
  EXPECT_GE(spearman(past_edge, trace), 0.8);
  std::vector<double> height, trace_h;
  for (int i = 0; i <= 40; ++i) {  // vertical helix over the centre, up from the flight height
    const double z = 1.0 + 2.0 * i / 40.0;
    const Eigen::Vector3d p(0.3 * std::cos(i * 0.5), 0.3 * std::sin(i * 0.5), z);
    height.push_back(z);
    trace_h.push_back(model.evaluate(model.cameraPose(Eigen::Matrix3d::Identity(), p), carpet).trace);
    EXPECT_TRUE(std::isfinite(trace_h.back()));
  }
  EXPECT_GE(spearman(height, trace_h), 0.8);
}

}  // namespace
}  // namespace planning
}  // namespace monoquad
