// Worlds: loading the shipped worlds, image files and tiling, painted regions, lighting
// events, featureQuality, and errors that name the bad field.
#include <cmath>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "monoquad/sim/texture.h"
#include "monoquad/sim/world.h"

using monoquad::sim::World;
using monoquad::sim::WorldError;

namespace {

std::string worldPath(const std::string& name) {
  return std::string(MONOQUAD_SOURCE_DIR) + "/config/worlds/" + name + ".yaml";
}

std::string tempDir() {
  char tmpl[] = "/tmp/monoquad_world_XXXXXX";
  return mkdtemp(tmpl);
}

const char* kSmallRich =
    "texture: {generate: {kind: rich, seed: 5}, metres_per_pixel: 0.005, size: [4.0, 3.0]}\n";

void expectWorldError(const std::string& yaml, const std::string& field) {
  try {
    World::parse(yaml, "/tmp", "test.yaml");
    ADD_FAILURE() << "accepted:\n" << yaml;
  } catch (const WorldError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("test.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(field), std::string::npos) << "expected '" << field << "' in: " << msg;
  }
}

}  // namespace

TEST(World, ShippedWorldsLoad) {
  const auto def = World::load(worldPath("default"));
  EXPECT_EQ(def->texture().cols, 4000);
  EXPECT_EQ(def->texture().rows, 4000);
  EXPECT_NEAR(def->topLeft().x(), -10.0, 1e-12);
  EXPECT_NEAR(def->topLeft().y(), 10.0, 1e-12);
  // Feature-rich everywhere: a broad histogram and high quality.
  cv::Scalar mean, stddev;
  cv::meanStdDev(def->texture(), mean, stddev);
  EXPECT_GT(stddev[0], 30.0);
  int rich = 0;
  for (int i = 0; i < 100; ++i) rich += def->featureQuality(-9.5 + 0.19 * i, 9.0 - 0.18 * i) > 0.8;
  EXPECT_GE(rich, 97);

  const auto gravel = World::load(worldPath("gravel"));
  EXPECT_EQ(gravel->texture().cols, 5120);
  EXPECT_GT(gravel->featureQuality(0.3, -0.2), 0.8);
  EXPECT_NEAR(gravel->lightingGain(25.0), 0.6, 1e-12);
}

TEST(World, LowContrastLayoutOfThesisFigure63) {
  const auto w = World::load(worldPath("low_contrast"));
  const cv::Mat& tex = w->texture();
  auto texel = [&](double x, double y) {
    const Eigen::Vector2d uv = w->toTexture(x, y);
    return static_cast<int>(tex.at<std::uint8_t>(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x()))));
  };
  // Bare floor is exactly the painted grey; carpets and the runner are textured.
  for (const auto& xy : {Eigen::Vector2d(2.2, 0.0), Eigen::Vector2d(-4, 5), Eigen::Vector2d(7, -6)}) {
    EXPECT_EQ(texel(xy.x(), xy.y()), 118);
    EXPECT_LT(w->featureQuality(xy.x(), xy.y()), 0.02) << xy.transpose();
  }
  for (const auto& xy : {Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 0), Eigen::Vector2d(2.2, 2.6),
                         Eigen::Vector2d(0.7, 1.8), Eigen::Vector2d(1.2, -1.2)}) {
    EXPECT_GT(w->featureQuality(xy.x(), xy.y()), 0.8) << xy.transpose();
  }
  // Quality falls across a carpet edge (x = 1.5) within a few cells.
  EXPECT_GT(w->featureQuality(1.3, 0), 0.8);
  EXPECT_LT(w->featureQuality(1.75, 0), 0.1);
  // The faded carpet: low but non-zero contrast, low quality.
  const double q_faded = w->featureQuality(0, -4);
  EXPECT_LT(q_faded, 0.3);
  cv::Scalar mean, stddev;
  const Eigen::Vector2d a = w->toTexture(-0.9, -3.1), b = w->toTexture(0.9, -4.9);
  cv::meanStdDev(tex(cv::Rect(cv::Point(a.x(), a.y()), cv::Point(b.x(), b.y()))), mean, stddev);
  EXPECT_GT(stddev[0], 2.0);
  EXPECT_LT(stddev[0], 9.0);
  EXPECT_EQ(w->featureQuality(20, 0), 0.0);  // off the texture
}

TEST(World, TextureCoordinatesAndContains) {
  cv::Mat tex(30, 40, CV_8U, cv::Scalar(100));
  const auto w = World::fromTexture(tex, 0.01, {2.0, 1.0});
  // Texel (0, 0) covers x in [2.00, 2.01], y in [0.99, 1.00]: its centre maps to (0, 0).
  const Eigen::Vector2d c = w->toTexture(2.005, 0.995);
  EXPECT_NEAR(c.x(), 0.0, 1e-9);
  EXPECT_NEAR(c.y(), 0.0, 1e-9);
  const Eigen::Vector2d last = w->toTexture(2.395, 0.705);
  EXPECT_NEAR(last.x(), 39.0, 1e-9);
  EXPECT_NEAR(last.y(), 29.0, 1e-9);
  EXPECT_TRUE(w->contains(2.2, 0.8));
  EXPECT_FALSE(w->contains(1.99, 0.8));
  EXPECT_FALSE(w->contains(2.2, 1.01));
  EXPECT_FALSE(w->contains(2.2, 0.69));
  EXPECT_EQ(w->featureQuality(std::nan(""), 0.8), 0.0);
  EXPECT_LT(w->featureQuality(2.2, 0.8), 0.01);  // uniform
}

TEST(World, ImageFileRelativePathAndMirrorTiling) {
  const std::string dir = tempDir();
  cv::Mat img(20, 30, CV_8U);
  cv::randu(img, 0, 256);
  ASSERT_TRUE(cv::imwrite(dir + "/floor.png", img));
  {
    std::ofstream(dir + "/w.yaml") << "texture: {image: floor.png, metres_per_pixel: 0.01}\n";
    const auto w = World::load(dir + "/w.yaml");
    EXPECT_EQ(cv::norm(w->texture(), img, cv::NORM_INF), 0.0);
    EXPECT_NEAR(w->topLeft().x(), -0.15, 1e-12);  // centred on the origin by default
    EXPECT_NEAR(w->topLeft().y(), 0.10, 1e-12);
  }
  {
    std::ofstream(dir + "/t.yaml") << "texture: {image: floor.png, metres_per_pixel: 0.01, tile: [3, 2]}\n";
    const auto w = World::load(dir + "/t.yaml");
    ASSERT_EQ(w->texture().cols, 90);
    ASSERT_EQ(w->texture().rows, 40);
    cv::Mat flipped;
    cv::flip(img, flipped, 1);
    EXPECT_EQ(cv::norm(w->texture()(cv::Rect(30, 0, 30, 20)), flipped, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(w->texture()(cv::Rect(60, 0, 30, 20)), img, cv::NORM_INF), 0.0);
    cv::flip(img, flipped, 0);
    EXPECT_EQ(cv::norm(w->texture()(cv::Rect(0, 20, 30, 20)), flipped, cv::NORM_INF), 0.0);
  }
  std::remove((dir + "/floor.png").c_str());
  std::remove((dir + "/w.yaml").c_str());
  std::remove((dir + "/t.yaml").c_str());
}

TEST(World, RegionsPaintInOrder) {
  const auto w = World::parse(std::string(kSmallRich) +
                                  "regions:\n"
                                  "  - {rectangle: {min: [-2, -1.5], max: [0, 1.5]}, paint: uniform, grey: 90}\n"
                                  "  - {polygon: [[-1.5, -1], [-0.5, -1], [-1, 0]], paint: texture}\n"
                                  "  - {rectangle: {min: [0.5, -1], max: [1.5, 1]}, paint: low_contrast, contrast: 0.1}\n",
                              "/tmp");
  const auto plain = World::parse(kSmallRich, "/tmp");
  auto at = [](const std::shared_ptr<const World>& world, double x, double y) {
    const Eigen::Vector2d uv = world->toTexture(x, y);
    return static_cast<int>(world->texture().at<std::uint8_t>(static_cast<int>(uv.y() + 0.5), static_cast<int>(uv.x() + 0.5)));
  };
  EXPECT_EQ(at(w, -1.8, 1.0), 90);
  EXPECT_EQ(at(w, -1.0, -0.7), at(plain, -1.0, -0.7));  // the triangle restores the texture
  EXPECT_EQ(at(w, 1.8, 0.0), at(plain, 1.8, 0.0));      // untouched
  // Low contrast: deviations from the region mean scaled by 0.1.
  const Eigen::Vector2d a = w->toTexture(0.55, 0.95), b = w->toTexture(1.45, -0.95);
  const cv::Rect roi(cv::Point(a.x(), a.y()), cv::Point(b.x(), b.y()));
  cv::Scalar m0, s0, m1, s1;
  cv::meanStdDev(plain->texture()(roi), m0, s0);
  cv::meanStdDev(w->texture()(roi), m1, s1);
  EXPECT_NEAR(m1[0], m0[0], 1.0);
  EXPECT_NEAR(s1[0], 0.1 * s0[0], 0.6);
  // Quality: high on texture, ~0 on the uniform part, low on the low-contrast part.
  EXPECT_GT(w->featureQuality(1.8, 0.0), 0.8);
  EXPECT_LT(w->featureQuality(-1.8, 1.0), 0.02);
  EXPECT_LT(w->featureQuality(1.0, 0.0), 0.3);
}

TEST(World, LightingStepsRampsAndWindows) {
  const auto w = World::parse(std::string(kSmallRich) +
                                  "lighting:\n"
                                  "  - {start: 1.0, gain: 0.5}\n"
                                  "  - {start: 4.0, end: 6.0, gain: 2.0, ramp: 1.0}\n",
                              "/tmp");
  EXPECT_DOUBLE_EQ(w->lightingGain(0.0), 1.0);
  EXPECT_DOUBLE_EQ(w->lightingGain(0.999), 1.0);
  EXPECT_DOUBLE_EQ(w->lightingGain(1.0), 0.5);   // step
  EXPECT_DOUBLE_EQ(w->lightingGain(4.5), 0.5 * 1.5);  // half way up the ramp
  EXPECT_DOUBLE_EQ(w->lightingGain(5.5), 0.5 * 2.0);
  EXPECT_DOUBLE_EQ(w->lightingGain(6.25), 0.5 * 1.75);  // ramping back after the window
  EXPECT_DOUBLE_EQ(w->lightingGain(8.0), 0.5);
}

TEST(World, GenerationIsDeterministic) {
  const auto a = World::parse(kSmallRich, "/tmp");
  const auto b = World::parse(kSmallRich, "/tmp");
  EXPECT_EQ(cv::norm(a->texture(), b->texture(), cv::NORM_INF), 0.0);
  const auto c = World::parse("texture: {generate: {kind: rich, seed: 6}, metres_per_pixel: 0.005, size: [4.0, 3.0]}", "/tmp");
  EXPECT_GT(cv::norm(a->texture(), c->texture(), cv::NORM_L1) / a->texture().total(), 10.0);
}

TEST(World, ErrorsNameFileAndField) {
  try {
    World::load("/nonexistent/world.yaml");
    ADD_FAILURE();
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/world.yaml"), std::string::npos);
  }
  expectWorldError("texture: {generate: {kind: rich}, size: [1, 1]\n", "malformed YAML");
  expectWorldError("- a\n- b\n", "map");
  expectWorldError("regions: []\n", "texture");
  expectWorldError("texture: {generate: {kind: rich}, size: [1, 1]}", "texture/metres_per_pixel");
  expectWorldError("texture: {generate: {kind: rich}, size: [1, 1], metres_per_pixel: -0.01}", "texture/metres_per_pixel");
  expectWorldError("texture: {generate: {kind: rich}, size: [1, 1], metres_per_pixel: abc}", "texture/metres_per_pixel");
  expectWorldError("texture: {generate: {kind: marble}, size: [1, 1], metres_per_pixel: 0.01}", "texture/generate/kind");
  expectWorldError("texture: {generate: {kind: rich}, metres_per_pixel: 0.01}", "texture/size");
  expectWorldError("texture: {generate: {kind: rich}, size: [1], metres_per_pixel: 0.01}", "texture/size");
  expectWorldError("texture: {generate: {kind: rich}, size: [1000, 1000], metres_per_pixel: 0.001}", "texture/size");
  expectWorldError("texture: {metres_per_pixel: 0.01}", "texture");
  expectWorldError("texture: {image: missing.png, metres_per_pixel: 0.01}", "texture/image");
  expectWorldError("texture: {image: missing.png, generate: {kind: rich}, metres_per_pixel: 0.01}", "texture");
  const std::string ok = "texture: {generate: {kind: checker}, size: [1, 1], metres_per_pixel: 0.01}\n";
  expectWorldError(ok + "regions: [{rectangle: {min: [0, 0], max: [1, 1]}, paint: sparkle}]", "regions[0]/paint");
  expectWorldError(ok + "regions: [{rectangle: {min: [0, 0], max: [1, 1]}, paint: uniform}]", "regions[0]/grey");
  expectWorldError(ok + "regions: [{rectangle: {min: [1, 0], max: [0, 1]}, paint: uniform, grey: 3}]", "regions[0]/rectangle");
  expectWorldError(ok + "regions: [{polygon: [[0, 0], [1, 1]], paint: uniform, grey: 3}]", "regions[0]/polygon");
  expectWorldError(ok + "regions: [{rectangle: {min: [0, 0], max: [1, 1]}, paint: low_contrast, contrast: 2}]",
                   "regions[0]/contrast");
  expectWorldError(ok + "lighting: [{start: 1, gain: -1}]", "lighting[0]/gain");
  expectWorldError(ok + "lighting: [{gain: 0.5}]", "lighting[0]/start");
  expectWorldError(ok + "lighting: [{start: 2, end: 1, gain: 0.5}]", "lighting[0]/end");
  expectWorldError(ok + "feature_quality: {min_energy: 10, full_energy: 5}", "feature_quality/full_energy");
}
