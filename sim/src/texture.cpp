#include "monoquad/sim/texture.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace monoquad {
namespace sim {

const std::vector<std::string>& TextureSpec::kinds() {
  static const std::vector<std::string> k{"rich", "checker", "markers"};
  return k;
}

namespace {

// Adds smooth noise of feature size `size_px` and standard deviation `amplitude` [DN]: a
// coarse grid of Gaussian samples upsampled bicubically, so every scale is band-limited.
void addNoiseOctave(cv::Mat& img, double size_px, double amplitude, cv::RNG& rng) {
  const int gw = std::max(2, static_cast<int>(std::ceil(img.cols / size_px)) + 1);
  const int gh = std::max(2, static_cast<int>(std::ceil(img.rows / size_px)) + 1);
  cv::Mat grid(gh, gw, CV_32F);
  rng.fill(grid, cv::RNG::NORMAL, 0.0, amplitude);
  cv::Mat up;
  cv::resize(grid, up, img.size(), 0, 0, size_px >= 2 ? cv::INTER_CUBIC : cv::INTER_NEAREST);
  img += up;
}

// The feature-rich floor: coarse and medium noise for texture at every height, random filled
// shapes (corners and edges for a feature tracker), line segments, then fine noise on top so
// no shape is flat inside.
cv::Mat generateRich(const TextureSpec& s) {
  cv::RNG rng(s.seed);
  cv::Mat img(s.height, s.width, CV_32F, cv::Scalar(128.0));
  const double f_px = std::max(1.0, s.feature_size / s.metres_per_pixel);
  for (int octave = 6; octave >= 3; --octave) addNoiseOctave(img, f_px * (1 << octave), 14.0, rng);
  const double area_m2 = s.width * s.height * s.metres_per_pixel * s.metres_per_pixel;
  const double f_m = std::max(s.feature_size, s.metres_per_pixel);
  // About one shape per (5 feature sizes)^2, at least a few.
  const int n_shapes = std::max(8, static_cast<int>(area_m2 / (25.0 * f_m * f_m) * 0.6));
  for (int i = 0; i < n_shapes; ++i) {
    // Draws in statements of their own: the order of a call's arguments is unspecified (x86-64's
    // GCC evaluates them last first, arm64's first to last), and the floor must be the same on both.
    const int c_y = rng.uniform(0, s.height);
    const cv::Point c(rng.uniform(0, s.width), c_y);
    // Log-uniform sizes from 1 to 8 feature sizes.
    const double r = f_px * std::exp(rng.uniform(0.0, std::log(8.0)));
    const cv::Scalar grey(rng.uniform(10.0, 245.0));
    switch (rng.uniform(0, 4)) {
      case 0:
        cv::circle(img, c, std::max(1, static_cast<int>(r)), grey, cv::FILLED);
        break;
      case 1: {
        const double angle_deg = rng.uniform(0.0, 180.0);
        const double aspect = rng.uniform(0.3, 1.0);
        const cv::RotatedRect box(c, cv::Size2f(2 * r, 2 * r * aspect), angle_deg);
        cv::Point2f corners[4];
        box.points(corners);
        std::vector<cv::Point> poly(corners, corners + 4);
        cv::fillConvexPoly(img, poly, grey);
        break;
      }
      case 2: {
        std::vector<cv::Point> tri;
        for (int k = 0; k < 3; ++k) {
          const double a = rng.uniform(0.0, 2 * CV_PI);
          tri.emplace_back(c.x + static_cast<int>(r * std::cos(a)), c.y + static_cast<int>(r * std::sin(a)));
        }
        cv::fillConvexPoly(img, tri, grey);
        break;
      }
      default: {
        const double a = rng.uniform(0.0, 2 * CV_PI), len = 3 * r;
        const cv::Point d(static_cast<int>(len * std::cos(a)), static_cast<int>(len * std::sin(a)));
        cv::line(img, c - d, c + d, grey, std::max(1, static_cast<int>(r / 4)));
        break;
      }
    }
  }
  // Soften the aliased shape edges (sub-texel anti-aliasing), then the fine grain.
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
  addNoiseOctave(img, f_px * 2, 12.0, rng);
  addNoiseOctave(img, f_px, 12.0, rng);
  cv::Mat out;
  img.convertTo(out, CV_8U, s.contrast, 128.0 * (1.0 - s.contrast));
  return out;
}

cv::Mat generateChecker(const TextureSpec& s) {
  const double side_px = s.feature_size / s.metres_per_pixel;
  const double a = 127.0 * s.contrast;
  cv::Mat out(s.height, s.width, CV_8U);
  for (int v = 0; v < s.height; ++v) {
    auto* row = out.ptr<std::uint8_t>(v);
    const int cy = static_cast<int>(std::floor((v + 0.5) / side_px));
    for (int u = 0; u < s.width; ++u) {
      const int cx = static_cast<int>(std::floor((u + 0.5) / side_px));
      row[u] = cv::saturate_cast<std::uint8_t>(((cx + cy) & 1) ? 128.0 + a : 128.0 - a);
    }
  }
  return out;
}

constexpr double kMarkerBackground = 40.0;
constexpr double kMarkerPeak = 200.0;  // above the background, at contrast 1

cv::Mat generateMarkers(const TextureSpec& s) {
  cv::Mat img(s.height, s.width, CV_32F, cv::Scalar(kMarkerBackground));
  const double sigma_px = s.marker_sigma / s.metres_per_pixel;
  const int reach = static_cast<int>(std::ceil(4 * sigma_px));
  for (const cv::Point2d& c : markerCentres(s)) {
    for (int v = std::max(0, static_cast<int>(c.y) - reach); v <= std::min(s.height - 1, static_cast<int>(c.y) + reach); ++v) {
      for (int u = std::max(0, static_cast<int>(c.x) - reach); u <= std::min(s.width - 1, static_cast<int>(c.x) + reach); ++u) {
        const double r2 = (u - c.x) * (u - c.x) + (v - c.y) * (v - c.y);
        img.at<float>(v, u) += static_cast<float>(kMarkerPeak * s.contrast * std::exp(-0.5 * r2 / (sigma_px * sigma_px)));
      }
    }
  }
  cv::Mat out;
  img.convertTo(out, CV_8U);
  return out;
}

}  // namespace

std::vector<cv::Point2d> markerCentres(const TextureSpec& s) {
  std::vector<cv::Point2d> centres;
  const double pitch_px = s.feature_size / s.metres_per_pixel;
  if (!(pitch_px > 0)) return centres;
  // Centres at (i + 0.5) pitches from the texture's edge; texel u covers [u - 0.5, u + 0.5].
  for (double y = 0.5 * pitch_px - 0.5; y < s.height - 0.5; y += pitch_px) {
    for (double x = 0.5 * pitch_px - 0.5; x < s.width - 0.5; x += pitch_px) centres.emplace_back(x, y);
  }
  return centres;
}

cv::Mat generateTexture(const TextureSpec& spec) {
  if (spec.width < 1 || spec.height < 1) {
    throw std::invalid_argument("texture size must be positive, got " + std::to_string(spec.width) +
                                " x " + std::to_string(spec.height));
  }
  if (!(spec.metres_per_pixel > 0) || !(spec.feature_size > 0) || !(spec.marker_sigma > 0) ||
      !(spec.contrast >= 0 && spec.contrast <= 1)) {
    throw std::invalid_argument(
        "texture metres_per_pixel, feature_size, marker_sigma must be positive, contrast in [0, 1]");
  }
  if (spec.kind == "rich") return generateRich(spec);
  if (spec.kind == "checker") return generateChecker(spec);
  if (spec.kind == "markers") return generateMarkers(spec);
  throw std::invalid_argument("unknown texture kind '" + spec.kind + "' (rich, checker, markers)");
}

TexturePyramid::TexturePyramid(const cv::Mat& texture_u8, float border_grey, int max_levels)
    : border_(border_grey) {
  CV_Assert(texture_u8.type() == CV_8UC1 && !texture_u8.empty());
  const std::uint8_t border = cv::saturate_cast<std::uint8_t>(border_grey);
  cv::Mat current = texture_u8;
  for (int k = 0; k < max_levels; ++k) {
    Level L;
    cv::copyMakeBorder(current, L.padded, kPad, kPad, kPad, kPad, cv::BORDER_CONSTANT, cv::Scalar(border));
    L.data = L.padded.ptr<std::uint8_t>(0);
    L.step = L.padded.step[0];
    L.scale = std::ldexp(1.f, -k);
    // Bilinear reads (ix, iy) to (ix + 1, iy + 1).
    L.max_x = static_cast<float>(L.padded.cols - 1);
    L.max_y = static_cast<float>(L.padded.rows - 1);
    levels_.push_back(L);
    if (std::min(current.cols, current.rows) <= 4) break;
    cv::Mat next;
    cv::pyrDown(current, next);
    current = next;
  }
  max_level_ = static_cast<float>(levels_.size() - 1);
}

}  // namespace sim
}  // namespace monoquad
