// What stands between the VO node's topics and vo::Odometry: it checks every CameraInfo, IMU
// orientation and image, turns images into the mono8 frame the odometry takes, and gives the
// IMU orientation at an image's stamp, interpolated between the samples around it (the caller
// holds the frame until the sample after it has come: the attitude filter's output may lag the
// camera). Bad input (no or invalid CameraInfo, an encoding or a size the camera does not have,
// NaN, time going backwards, a repeated stamp, no IMU orientation around the frame) is
// rejected with a kind and a detail, counted, and never reaches the odometry, so it can never
// give a pose. Plain C++ (no ROS): the node copies the message fields in.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "monoquad/common/input_guard.h"
#include "monoquad/common/time_buffer.h"
#include "monoquad/vo/camera.h"

namespace monoquad {
namespace vo {

// The sensor_msgs/Image fields, not copied.
struct ImageView {
  double stamp = 0;  // [s]
  int width = 0;
  int height = 0;
  std::string encoding;  // mono8, bgr8, rgb8, bgra8, rgba8
  std::size_t step = 0;  // [bytes] per row
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;  // [bytes] of data
};

struct Rejection {
  std::string kind;    // what is wrong, the same text for every input of this kind
  std::string detail;  // this input (stamp, values)
  bool first = false;  // the first of its kind: the caller logs it, later ones are counted only
};

// An image that passed: with the orientation at its stamp, ready for Odometry::process.
struct GatedFrame {
  cv::Mat mono8;         // the camera's size, CV_8UC1, its own pixels
  double stamp = 0;      // [s]
  bool restart = false;  // time jumped back (a replayed or restarted run): start a new map
};

// orientationAt(): the sample after the stamp has not come yet.
struct WaitForOrientation {};

struct FrameGateSettings {
  double max_orientation_age = 0.1;  // [s] longest IMU gap around a frame
  // [s of camera time] longest wait for the sample after a frame: the attitude filter's output
  // lags the camera (a loaded replay: 0.1 s seen), a stalled IMU must not hold frames forever.
  double max_orientation_wait = 0.5;
  double clock_restart = 1.0;        // [s] a stamp this far back is a restart, not an error
  double orientation_window = 2.0;   // [s] of IMU orientations kept
};

class FrameGate {
 public:
  explicit FrameGate(const FrameGateSettings& settings = FrameGateSettings());

  // A new CameraInfo; rejected when the VO cannot use it (the camera stays as it was).
  // A valid one that differs from the current camera replaces it (camera() changes: the
  // caller starts a new map on the new camera).
  std::optional<Rejection> setCameraInfo(const CameraInfo& info, double stamp);
  // One /imu/data orientation q_ES; `valid` false when the filter marked it unusable.
  std::optional<Rejection> addOrientation(double stamp, const Eigen::Quaterniond& q_ES, bool valid = true);
  // Checks one image against the camera and the clock; converts it to mono8.
  std::variant<GatedFrame, Rejection> gate(const ImageView& image);
  // IMU orientation q_ES at `stamp`, slerped between the samples around it. Rejected when no
  // sample precedes it or the two are more than max_orientation_age apart.
  std::variant<Eigen::Quaterniond, WaitForOrientation, Rejection> orientationAt(double stamp);
  // A frame still waiting for its orientation while the camera is `newest_image_stamp`: given
  // up (rejected) beyond max_orientation_wait, the IMU stream having stalled or lagging.
  std::optional<Rejection> checkWait(double frame_stamp, double newest_image_stamp);

  // Nullptr before the first valid CameraInfo.
  const std::shared_ptr<const Camera>& camera() const { return camera_; }
  const common::RejectCounter& rejects() const { return rejects_; }

 private:
  Rejection reject(const std::string& kind, const std::string& detail);

  FrameGateSettings settings_;
  std::shared_ptr<const Camera> camera_;
  CameraInfo info_;  // the fields camera_ was built from
  struct Slerp {
    static Eigen::Quaterniond interpolate(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double s) {
      return a.slerp(s, b);
    }
  };
  common::TimeBuffer<Eigen::Quaterniond, Slerp> orientations_;
  std::optional<double> last_image_stamp_;
  common::RejectCounter rejects_;
};

}  // namespace vo
}  // namespace monoquad
