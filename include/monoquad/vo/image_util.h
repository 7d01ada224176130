// Pixel access of the VO's inner loops.
#pragma once

#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>

namespace monoquad {
namespace vo {

// Bilinear samples of a Rows x Cols patch at unit spacing whose first sample is at (u, v),
// row-major into `out`. The samples share one fractional offset, so the four weights are
// computed once and the loop runs on integer pixel rows (the compiler vectorises it). The
// caller keeps the patch at least one pixel inside the image. Pixel centres are at integers.
template <int Rows, int Cols>
inline void interpolatePatch(const cv::Mat& img, float u, float v, float* out) {
  const int x = static_cast<int>(std::floor(u)), y = static_cast<int>(std::floor(v));
  const float ax = u - x, ay = v - y;
  const float w00 = (1.f - ax) * (1.f - ay), w01 = ax * (1.f - ay), w10 = (1.f - ax) * ay, w11 = ax * ay;
  const std::size_t step = img.step;
  const std::uint8_t* p = img.ptr<std::uint8_t>(y) + x;
  for (int r = 0; r < Rows; ++r, p += step) {
    const std::uint8_t* q = p + step;
    for (int c = 0; c < Cols; ++c) out[r * Cols + c] = w00 * p[c] + w01 * p[c + 1] + w10 * q[c] + w11 * q[c + 1];
  }
}

// Whether a patch reaching `half` pixels around (u, v), plus one for interpolation and the
// gradient, fits in the image.
inline bool patchInside(const cv::Mat& img, float u, float v, float half) {
  return u - half >= 1.f && v - half >= 1.f && u + half < img.cols - 2.f && v + half < img.rows - 2.f;
}

}  // namespace vo
}  // namespace monoquad
