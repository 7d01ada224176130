#include "monoquad/vo/frame_gate.h"

#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "monoquad/common/rotation.h"

namespace monoquad {
namespace vo {
namespace {

constexpr double kSameStamp = 1e-9;  // [s] stamps closer than this are one instant

std::string stampText(double t) {
  std::ostringstream s;
  s.precision(9);
  s << "stamp " << t;
  return s.str();
}

// Channels of a supported encoding and the conversion to mono8 (-1: already mono8).
std::optional<std::pair<int, int>> encodingLayout(const std::string& encoding) {
  if (encoding == "mono8") return std::make_pair(1, -1);
  if (encoding == "bgr8") return std::make_pair(3, static_cast<int>(cv::COLOR_BGR2GRAY));
  if (encoding == "rgb8") return std::make_pair(3, static_cast<int>(cv::COLOR_RGB2GRAY));
  if (encoding == "bgra8") return std::make_pair(4, static_cast<int>(cv::COLOR_BGRA2GRAY));
  if (encoding == "rgba8") return std::make_pair(4, static_cast<int>(cv::COLOR_RGBA2GRAY));
  return std::nullopt;
}

bool sameInfo(const CameraInfo& a, const CameraInfo& b) {
  return a.width == b.width && a.height == b.height && a.K == b.K && a.distortion_model == b.distortion_model &&
         a.D == b.D;
}

}  // namespace

FrameGate::FrameGate(const FrameGateSettings& settings)
    : settings_(settings), orientations_(settings.orientation_window) {}

Rejection FrameGate::reject(const std::string& kind, const std::string& detail) {
  const bool first = rejects_.reject(kind);
  return Rejection{kind, detail, first};
}

std::optional<Rejection> FrameGate::setCameraInfo(const CameraInfo& info, double stamp) {
  if (camera_ && sameInfo(info, info_)) return std::nullopt;
  try {
    camera_ = std::make_shared<const Camera>(Camera::fromInfo(info));
    info_ = info;
  } catch (const CameraError& e) {
    return reject("camera_info the VO cannot use", std::string(e.what()) + ", " + stampText(stamp));
  }
  return std::nullopt;
}

std::optional<Rejection> FrameGate::addOrientation(double stamp, const Eigen::Quaterniond& q_ES, bool valid) {
  if (!valid || !std::isfinite(stamp) || !q_ES.coeffs().allFinite() ||
      std::abs(q_ES.norm() - 1.0) > common::kUnitQuaternionTolerance) {
    return reject("imu/data without a valid orientation", stampText(stamp));
  }
  if (!orientations_.empty()) {
    const double newest = orientations_.newest().t;
    if (stamp < newest - settings_.clock_restart) {
      orientations_.clear();  // the clock restarted; the images follow on their own
    } else if (stamp <= newest) {
      return reject(stamp == newest ? "imu/data repeated stamp" : "imu/data time going backwards", stampText(stamp));
    }
  }
  orientations_.insert(stamp, q_ES.normalized());
  return std::nullopt;
}

std::variant<GatedFrame, Rejection> FrameGate::gate(const ImageView& image) {
  const std::string at = stampText(image.stamp);
  if (!std::isfinite(image.stamp)) return reject("image stamp not finite", at);
  if (!camera_) return reject("image before any valid camera_info", at);
  if (image.width != camera_->width() || image.height != camera_->height()) {
    return reject("image size differs from camera_info",
                  std::to_string(image.width) + " x " + std::to_string(image.height) + " against " +
                      std::to_string(camera_->width()) + " x " + std::to_string(camera_->height()) + ", " + at);
  }
  const auto layout = encodingLayout(image.encoding);
  if (!layout) return reject("unsupported image encoding", "'" + image.encoding + "' (mono8, bgr8, rgb8, bgra8, rgba8), " + at);
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * layout->first;
  if (image.data == nullptr || image.step < row_bytes || image.size < image.step * image.height) {
    return reject("image data shorter than its size", std::to_string(image.size) + " bytes, step " +
                                                          std::to_string(image.step) + ", " + at);
  }
  GatedFrame out;
  if (last_image_stamp_) {
    if (image.stamp < *last_image_stamp_ - settings_.clock_restart) {
      // Orientations restart on their own clock (addOrientation); a frame before the first
      // new one is rejected below.
      out.restart = true;
    } else if (image.stamp <= *last_image_stamp_) {
      return reject(image.stamp == *last_image_stamp_ ? "image repeated stamp" : "image time going backwards", at);
    }
  }
  // The message's memory is borrowed for the call only: the odometry keeps its frames.
  const cv::Mat view(image.height, image.width, CV_8UC(layout->first), const_cast<std::uint8_t*>(image.data),
                     image.step);
  if (layout->second < 0) {
    out.mono8 = view.clone();
  } else {
    cv::cvtColor(view, out.mono8, layout->second);
  }
  out.stamp = image.stamp;
  last_image_stamp_ = image.stamp;
  return out;
}

std::variant<Eigen::Quaterniond, WaitForOrientation, Rejection> FrameGate::orientationAt(double stamp) {
  const std::string at = stampText(stamp);
  if (orientations_.empty() || orientations_.newest().t < stamp) return WaitForOrientation{};
  const auto before = orientations_.latestAtOrBefore(stamp);
  if (!before) return reject("image before the first imu/data orientation", at);
  const auto after = orientations_.between(stamp - kSameStamp, orientations_.newest().t);
  const double gap = (after.empty() ? before->t : after.front().t) - before->t;
  if (gap > settings_.max_orientation_age) {
    return reject("image in an imu/data gap", "samples " + std::to_string(gap) + " s apart around it, " + at);
  }
  return orientations_.interpolate(stamp).value();
}

std::optional<Rejection> FrameGate::checkWait(double frame_stamp, double newest_image_stamp) {
  if (newest_image_stamp - frame_stamp <= settings_.max_orientation_wait) return std::nullopt;
  return reject("image without an imu/data orientation after it",
                "waited " + std::to_string(newest_image_stamp - frame_stamp) + " s of camera time, " + stampText(frame_stamp));
}

}  // namespace vo
}  // namespace monoquad
