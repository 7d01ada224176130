// Ground textures: procedural generation (seeded, so a world is reproducible without image
// files) and the mip pyramid the camera renderer samples from.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace monoquad {
namespace sim {

struct TextureSpec {
  // "rich": feature-rich floor (multi-scale noise, random blobs, lines and corners);
  // "checker": squares of side `feature_size`;
  // "markers": isolated Gaussian dots of sigma `marker_sigma` every `feature_size` metres on a
  //            uniform background (test targets with a known centre).
  std::string kind = "rich";
  std::uint64_t seed = 1;
  int width = 0, height = 0;      // [px]
  double metres_per_pixel = 0.005;
  double feature_size = 0.02;     // [m] rich: smallest feature; checker: square; markers: pitch
  double marker_sigma = 0.01;     // [m]
  double contrast = 1.0;          // deviation from mid grey, scaled (1 = full range)

  static const std::vector<std::string>& kinds();
};

// CV_8UC1 texture; throws std::invalid_argument for an unknown kind or bad size.
cv::Mat generateTexture(const TextureSpec& spec);

// For the "markers" kind: texel coordinates (u, v) of each dot centre (pixel-centre
// convention of World::toTexture).
std::vector<cv::Point2d> markerCentres(const TextureSpec& spec);

// Mip pyramid by cv::pyrDown: the texel (i, j) of level k is centred on level-0 coordinates
// (2^k i, 2^k j), so a level-0 coordinate u maps to u / 2^k on level k. Each level is padded
// with the border grey, so sampling fades to it outside the texture instead of clamping.
class TexturePyramid {
 public:
  static constexpr int kPad = 2;

  TexturePyramid() = default;
  TexturePyramid(const cv::Mat& texture_u8, float border_grey, int max_levels = 16);

  int levels() const { return static_cast<int>(levels_.size()); }
  const cv::Mat& level(int k) const { return levels_[k].padded; }

  // Bilinear sample of level k at level-0 coordinates (u, v).
  float sample(int k, float u, float v) const {
    const Level& L = levels_[k];
    const float x = u * L.scale + kPad, y = v * L.scale + kPad;
    if (!(x >= 0.f && y >= 0.f && x < L.max_x && y < L.max_y)) return border_;
    const int ix = static_cast<int>(x), iy = static_cast<int>(y);
    const float fx = x - ix, fy = y - iy;
    const std::uint8_t* p = L.data + static_cast<std::size_t>(iy) * L.step + ix;
    const float top = p[0] + fx * (static_cast<float>(p[1]) - p[0]);
    const float bottom = p[L.step] + fx * (static_cast<float>(p[L.step + 1]) - p[L.step]);
    return top + fy * (bottom - top);
  }

  // Blends the two levels around the continuous `level` over a band `blend` levels wide
  // centred on each switch (1: trilinear; smaller: most pixels read one level, still
  // continuous in level, so nothing pops as the footprint changes).
  float sampleBlended(float u, float v, float level, float blend) const {
    if (level <= 0.f) return sample(0, u, v);
    if (level >= max_level_) return sample(levels() - 1, u, v);
    const int k = static_cast<int>(level);
    float f = (level - k - 0.5f) / blend + 0.5f;
    if (f <= 0.f) return sample(k, u, v);
    if (f >= 1.f) return sample(k + 1, u, v);
    const float a = sample(k, u, v);
    return a + f * (sample(k + 1, u, v) - a);
  }

  float sampleNearest(float u, float v, float level) const {
    const int k = level <= 0.f ? 0 : (level >= max_level_ ? levels() - 1 : static_cast<int>(level + 0.5f));
    return sample(k, u, v);
  }

 private:
  struct Level {
    cv::Mat padded;
    const std::uint8_t* data = nullptr;
    std::size_t step = 0;
    float scale = 1.f;         // 2^-k
    float max_x = 0, max_y = 0;  // exclusive bounds of the padded bilinear footprint
  };
  std::vector<Level> levels_;
  float border_ = 128.f;
  float max_level_ = 0.f;
};

}  // namespace sim
}  // namespace monoquad
