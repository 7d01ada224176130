// Frame and detector: pyramid geometry, one feature per grid cell, corners on the rendered
// rich floor, edgelets (with their gradient direction) where a cell only has an edge.
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "monoquad/vo/frame.h"
#include "vo_test_util.h"

using namespace monoquad::vo;

namespace {
std::shared_ptr<const Camera> camera() { return std::make_shared<const Camera>(test::defaultCamera()); }
}  // namespace

TEST(Frame, PyramidHalvesEachLevel) {
  const cv::Mat img(480, 640, CV_8UC1, cv::Scalar(100));
  Frame frame(camera(), img, 0.0, 4);
  ASSERT_EQ(frame.pyramid().size(), 4u);
  EXPECT_EQ(frame.pyramid()[3].cols, 80);
  EXPECT_EQ(frame.pyramid()[3].rows, 60);
  EXPECT_THROW(Frame(camera(), cv::Mat(100, 100, CV_8UC1), 0.0, 4), std::invalid_argument);
}

TEST(Frame, PyrDownGivesOpenCvsPixels) {
  // A rendered floor and random images of even and odd sizes (the borders reflect).
  test::Scene scene;
  std::vector<cv::Mat> images{scene.render(test::downwardPose({0.2, -0.1, 1.2}, 0.05, -0.03, 0.3))};
  cv::RNG rng(3);
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(37, 23), cv::Size(6, 5)}) {
    cv::Mat noise(size, CV_8UC1);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    images.push_back(noise);
  }
  for (const cv::Mat& img : images) {
    cv::Mat mine, theirs;
    pyrDown(img, mine);
    cv::pyrDown(img, theirs);
    ASSERT_EQ(mine.size(), theirs.size());
    EXPECT_EQ(cv::norm(mine, theirs, cv::NORM_INF), 0.0) << img.size();
  }
}

TEST(Frame, DetectsCornersInMostCellsOfTheRichFloor) {
  test::Scene scene;
  const auto T_WC = test::downwardPose({0.2, -0.1, 1.2}, 0.05, -0.03, 0.3);
  Frame frame(camera(), scene.render(T_WC), 0.0, 4);
  DetectorSettings settings;
  FeatureDetector detector(settings, 640, 480);
  detector.detect(frame);
  int corners = 0;
  std::set<int> cells;
  for (const Feature& f : frame.features) {
    EXPECT_TRUE(cells.insert(detector.cellOf(f.px)).second) << "two features in one cell";
    EXPECT_TRUE(frame.camera().inImage(f.px, settings.border));
    EXPECT_NEAR((f.f - frame.camera().unproject(f.px)).norm(), 0.0, 1e-12);
    if (f.type == FeatureType::kCorner) ++corners;
  }
  EXPECT_GT(corners, 0.8 * detector.cellCount());
  // A second pass adds nothing: every cell is taken.
  const std::size_t n = frame.features.size();
  detector.detect(frame);
  EXPECT_EQ(frame.features.size(), n);
}

TEST(Frame, EdgeletsWhereACellHasOnlyAnEdge) {
  // Smooth vertical step edges at x = 100 and x = 420: no corners, gradient along +x / -x.
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(60));
  img(cv::Rect(100, 0, 320, 480)).setTo(160);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  Frame frame(camera(), img, 0.0, 4);
  FeatureDetector detector(DetectorSettings{}, 640, 480);
  detector.detect(frame);
  ASSERT_FALSE(frame.features.empty());
  for (const Feature& f : frame.features) {
    EXPECT_EQ(f.type, FeatureType::kEdgelet);
    EXPECT_NEAR(std::abs(f.grad.x()), 1.0, 1e-6);
    EXPECT_TRUE(std::abs(f.px.x() - 100) <= 1.5 || std::abs(f.px.x() - 420) <= 1.5) << f.px.x();
  }
  // Uniform image: nothing at all.
  Frame flat(camera(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)), 0.0, 4);
  detector.detect(flat);
  EXPECT_TRUE(flat.features.empty());
}
