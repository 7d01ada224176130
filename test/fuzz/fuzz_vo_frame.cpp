// Images, CameraInfo and IMU orientations into the VO front end (vo::FrameGate, then
// vo::Odometry on what passes, as the vo node does): any stream, no crash, and a pose the
// odometry gives is finite.
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "fuzz_input.h"
#include "monoquad/vo/frame_gate.h"
#include "monoquad/vo/odometry.h"

using monoquad::fuzz::FuzzInput;
using monoquad::fuzz::require;
namespace vo = monoquad::vo;

namespace {
constexpr int kMaxOps = 60;           // frames are the costly part: a few dozen per input
constexpr std::size_t kMaxBytes = 1 << 18;  // image buffer cap (absurd sizes are claimed, not allocated)
const char* const kEncodings[] = {"mono8", "bgr8", "rgb8", "bgra8", "rgba8", "mono16", "", "8UC3"};

vo::CameraInfo cameraInfo(FuzzInput& in) {
  vo::CameraInfo info;
  // Mostly a small camera; else any 32-bit value (the node casts CameraInfo's uint32 to int).
  info.width = in.flag() ? 8 + in.u8() : static_cast<int>(in.u32());
  info.height = in.flag() ? 8 + in.u8() : static_cast<int>(in.u32());
  const double fx = in.number(1, 400), fy = in.number(1, 400);
  info.K = {fx, in.number(-1, 1), in.number(0, 300), 0, fy, in.number(0, 300), 0, 0, in.number(0, 2)};
  const int model = in.u8() % 3;
  info.distortion_model = model == 0 ? "equidistant" : model == 1 ? "plumb_bob" : "rational_polynomial";
  const int n = in.u8() % 9;
  for (int i = 0; i < n; ++i) info.D.push_back(in.number(-0.5, 0.5));
  return info;
}

// Pixels: a texture shifted by (dx, dy) (so short seeds move the camera), bytes of the input
// over it where the flag says so.
std::vector<std::uint8_t> pixels(FuzzInput& in, std::size_t step, int height, int channels) {
  const std::size_t n = std::min(kMaxBytes, step * static_cast<std::size_t>(std::max(height, 0)));
  std::vector<std::uint8_t> buf(n);
  const int dx = in.u8() % 32, dy = in.u8() % 32;
  const std::size_t row = std::max<std::size_t>(step, 1);
  for (std::size_t i = 0; i < n; ++i) {
    const int x = static_cast<int>((i % row) / std::max(channels, 1)) + dx;
    const int y = static_cast<int>(i / row) + dy;
    buf[i] = static_cast<std::uint8_t>(((x * 7 + y * 13) ^ (x * y)) * 37 + ((x / 5 + y / 3) % 2) * 90);
  }
  if (in.flag()) {
    const std::size_t m = std::min<std::size_t>(n, in.u16());
    for (std::size_t i = 0; i < m; ++i) buf[i] = in.u8();
  }
  return buf;
}
}  // namespace

// Ops: 0 a CameraInfo, 1-3 an orientation, 4-7 an image.
MONOQUAD_FUZZ_TARGET(vo_frame) {
  FuzzInput in(data, size);
  vo::FrameGate gate;
  vo::OdometrySettings settings;
  settings.mapping_thread = false;  // one thread: the fuzzer's input alone decides the run
  std::unique_ptr<vo::Odometry> odometry;
  std::shared_ptr<const vo::Camera> odometry_camera;
  double t = 0.0;
  for (int op = 0; op < kMaxOps && !in.done(); ++op) {
    const int kind = in.u8() % 8;
    if (kind == 0) {
      gate.setCameraInfo(cameraInfo(in), t);
    } else if (kind <= 3) {
      const Eigen::Quaterniond q(in.number(-1, 1), in.number(-1, 1), in.number(-1, 1), in.number(-1, 1));
      gate.addOrientation(t + in.number(-0.1, 0.1), q, in.u8() % 8 != 0);
    } else {
      t += in.number(-0.05, 0.1);
      if (!std::isfinite(t)) t = 0.0;
      vo::ImageView view;
      view.stamp = in.flag() ? t : in.number(-1e9, 1e10);
      const auto& camera = gate.camera();
      const bool sized = camera && in.u8() % 4 != 0;
      view.width = sized ? camera->width() : in.u16() - 100;
      view.height = sized ? camera->height() : in.u16() - 100;
      view.encoding = kEncodings[in.u8() % 8];
      const int channels = view.encoding == "mono8" ? 1 : view.encoding == "bgra8" || view.encoding == "rgba8" ? 4 : 3;
      view.step = in.flag() ? static_cast<std::size_t>(std::max(view.width, 0)) * channels : in.u16();
      const std::vector<std::uint8_t> buf = pixels(in, view.step, view.height, channels);
      view.data = buf.data();
      view.size = in.u8() % 8 == 0 ? in.u16() % (buf.size() + 1) : buf.size();
      auto gated = gate.gate(view);
      auto* frame = std::get_if<vo::GatedFrame>(&gated);
      if (!frame) continue;
      require(!frame->mono8.empty() && frame->mono8.type() == CV_8UC1, "gated frame is mono8");
      auto q = gate.orientationAt(frame->stamp);
      if (!std::holds_alternative<Eigen::Quaterniond>(q)) continue;
      if (!odometry || odometry_camera != gate.camera()) {
        odometry_camera = gate.camera();
        odometry = std::make_unique<vo::Odometry>(*odometry_camera, settings);
      }
      if (frame->restart) odometry->reset();
      const vo::FrameResult r = odometry->process(frame->mono8, frame->stamp, std::get<Eigen::Quaterniond>(q));
      if (r.T_VS) {
        require(r.T_VS->matrix().allFinite(), "VO pose finite");
        require(r.covariance.allFinite(), "VO covariance finite");
      }
    }
  }
  return 0;
}
