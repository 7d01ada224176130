#include "monoquad/vo/frame.h"

#include <atomic>
#include <cstdint>
#include <cmath>
#include <stdexcept>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace monoquad {
namespace vo {

namespace {
std::atomic<std::uint64_t> next_frame_id{0};

// Border index of cv::BORDER_REFLECT_101 (...2 1 | 0 1 2 ... n-1 | n-2 n-3...).
int reflect101(int i, int n) { return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i); }

}  // namespace

void pyrDown(const cv::Mat& src, cv::Mat& dst) {
  const int w = src.cols, h = src.rows, dw = (w + 1) / 2;
  dst.create((h + 1) / 2, dw, CV_8UC1);
  // Column sums of the five source rows, split into even and odd columns (unit-stride loops
  // below), one reflected column padded on either side of each.
  std::vector<std::uint16_t> buffer(3 * (dw + 2) + w);
  std::uint16_t* __restrict v = buffer.data();
  std::uint16_t* __restrict even = v + w + 1;          // even[j] = v[2j], j = -1 .. dw
  std::uint16_t* __restrict odd = even + dw + 2 + 1;   // odd[j] = v[2j + 1], j = -1 .. dw
  for (int y = 0; y < dst.rows; ++y) {
    const std::uint8_t* __restrict r0 = src.ptr<std::uint8_t>(reflect101(2 * y - 2, h));
    const std::uint8_t* __restrict r1 = src.ptr<std::uint8_t>(reflect101(2 * y - 1, h));
    const std::uint8_t* __restrict r2 = src.ptr<std::uint8_t>(2 * y);
    const std::uint8_t* __restrict r3 = src.ptr<std::uint8_t>(reflect101(2 * y + 1, h));
    const std::uint8_t* __restrict r4 = src.ptr<std::uint8_t>(reflect101(2 * y + 2, h));
    for (int x = 0; x < w; ++x) {
      v[x] = static_cast<std::uint16_t>(r0[x] + r4[x] + 4 * (r1[x] + r3[x]) + 6 * r2[x]);
    }
    for (int j = 0; j < dw; ++j) even[j] = v[2 * j];
    for (int j = 0; 2 * j + 1 < w; ++j) odd[j] = v[2 * j + 1];
    // Reflected borders: v[-1] = v[1], v[-2] = v[2], v[w] = v[w - 2], v[w + 1] = v[w - 3].
    odd[-1] = v[1];
    even[-1] = v[2];
    if (w % 2 == 0) {
      even[dw] = v[w - 2];
    } else {
      odd[dw - 1] = v[w - 2];
      even[dw] = v[w - 3];
    }
    std::uint8_t* __restrict out = dst.ptr<std::uint8_t>(y);
    for (int j = 0; j < dw; ++j) {
      out[j] = static_cast<std::uint8_t>((even[j - 1] + even[j + 1] + 4 * (odd[j - 1] + odd[j]) + 6 * even[j] + 128) >> 8);
    }
  }
}

std::vector<cv::Mat> buildPyramid(const cv::Mat& image_u8, int levels) {
  std::vector<cv::Mat> pyramid(levels);
  pyramid[0] = image_u8;
  for (int k = 1; k < levels; ++k) pyrDown(pyramid[k - 1], pyramid[k]);
  return pyramid;
}

Frame::Frame(std::shared_ptr<const Camera> camera, const cv::Mat& image, double stamp, int levels)
    : id_(next_frame_id++), stamp_(stamp), camera_(std::move(camera)) {
  if (image.type() != CV_8UC1 || image.cols != camera_->width() || image.rows != camera_->height()) {
    throw std::invalid_argument("Frame: the image must be mono8 of the camera's size");
  }
  // Own copy: callers reuse their image buffers, and keyframes live on.
  pyramid_ = buildPyramid(image.clone(), levels);
}

std::optional<Eigen::Vector2d> Frame::visible(const Eigen::Vector3d& p_V, double border) const {
  const auto px = camera_->project(T_CV * p_V);
  if (!px || !camera_->inImage(*px, border)) return std::nullopt;
  return px;
}

FeatureDetector::FeatureDetector(const DetectorSettings& settings, int width, int height)
    : settings_(settings),
      cols_((width + settings.cell_size - 1) / settings.cell_size),
      rows_((height + settings.cell_size - 1) / settings.cell_size) {}

int FeatureDetector::cellOf(const Eigen::Vector2d& px) const {
  const int c = std::clamp(static_cast<int>((px.x() + 0.5) / settings_.cell_size), 0, cols_ - 1);
  const int r = std::clamp(static_cast<int>((px.y() + 0.5) / settings_.cell_size), 0, rows_ - 1);
  return r * cols_ + c;
}

void FeatureDetector::detect(Frame& frame) const {
  std::vector<Eigen::Vector2d> occupied;
  occupied.reserve(frame.features.size());
  for (const Feature& f : frame.features) occupied.push_back(f.px);
  for (Feature& f : detect(static_cast<const Frame&>(frame), occupied)) frame.features.push_back(std::move(f));
}

std::vector<Feature> FeatureDetector::detect(const Frame& frame, const std::vector<Eigen::Vector2d>& occupied_px) const {
  std::vector<bool> occupied(cellCount(), false);
  for (const Eigen::Vector2d& px : occupied_px) occupied[cellOf(px)] = true;

  std::vector<Feature> best(cellCount());
  std::vector<cv::KeyPoint> keypoints;
  const auto& pyramid = frame.pyramid();
  for (int level = 0; level < static_cast<int>(pyramid.size()); ++level) {
    const cv::Mat& img = pyramid[level];
    const double scale = std::ldexp(1.0, level);
    keypoints.clear();
    cv::FAST(img, keypoints, settings_.fast_threshold, true);
    const int b = settings_.border;
    for (const cv::KeyPoint& kp : keypoints) {
      if (kp.pt.x < b || kp.pt.y < b || kp.pt.x >= img.cols - b || kp.pt.y >= img.rows - b) continue;
      if (kp.response < settings_.min_corner_score) continue;
      const Eigen::Vector2d px(kp.pt.x * scale, kp.pt.y * scale);
      const int cell = cellOf(px);
      if (occupied[cell] || kp.response <= best[cell].score) continue;
      Feature& f = best[cell];
      f.type = FeatureType::kCorner;
      f.px = px;
      f.level = level;
      f.score = kp.response;
    }
  }

  // Edgelets on level 0 in cells still without a feature: the strongest central-difference
  // gradient of the cell.
  const cv::Mat& img = pyramid[0];
  const int b = settings_.border, cs = settings_.cell_size;
  const float min_g2 = static_cast<float>(settings_.min_edgelet_gradient * settings_.min_edgelet_gradient);
  for (int cell = 0; cell < cellCount(); ++cell) {
    if (occupied[cell] || best[cell].score > 0) continue;
    const int c0 = (cell % cols_) * cs, r0 = (cell / cols_) * cs;
    const int x_end = std::min(c0 + cs, img.cols - b), y_end = std::min(r0 + cs, img.rows - b);
    float g2_best = min_g2;
    int bx = -1, by = -1;
    float gx_best = 0, gy_best = 0;
    for (int y = std::max(r0, b); y < y_end; ++y) {
      const std::uint8_t* row = img.ptr<std::uint8_t>(y);
      const std::uint8_t* up = img.ptr<std::uint8_t>(y - 1);
      const std::uint8_t* down = img.ptr<std::uint8_t>(y + 1);
      for (int x = std::max(c0, b); x < x_end; ++x) {
        const float gx = 0.5f * (row[x + 1] - row[x - 1]), gy = 0.5f * (down[x] - up[x]);
        const float g2 = gx * gx + gy * gy;
        if (g2 > g2_best) {
          g2_best = g2;
          bx = x;
          by = y;
          gx_best = gx;
          gy_best = gy;
        }
      }
    }
    if (bx < 0) continue;
    Feature& f = best[cell];
    f.type = FeatureType::kEdgelet;
    f.px = Eigen::Vector2d(bx, by);
    f.level = 0;
    f.score = std::sqrt(g2_best);
    f.grad = Eigen::Vector2d(gx_best, gy_best) / f.score;
  }

  std::vector<Feature> out;
  for (Feature& f : best) {
    if (f.score <= 0) continue;
    f.f = frame.camera().unproject(f.px);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace vo
}  // namespace monoquad
