// quad_sim's flow sensors (docs/flow.md): the PX4Flow-like pair of a downward sonar range
// finder (range, sensor_msgs/Range) and a narrow, low-resolution, high-rate downward flow camera
// (flow_camera/image_raw + flow_camera/camera_info), both sampled on the IMU clock from the true
// state. Off unless flow_sensors/enabled; their own random streams, so switching them on
// changes none of the other sensors' draws. Parameters config/flow_sensors.yaml under quad_sim's
// "flow_sensors/" namespace.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Range.h>

#include "monoquad/common/params.h"
#include "monoquad/sim/camera_model.h"
#include "monoquad/sim/camera_renderer.h"
#include "monoquad/sim/range_sensor.h"
#include "monoquad/sim/simulation.h"
#include "monoquad/sim/world.h"
#include "monoquad/ros/ros_params.h"

namespace monoquad {
namespace sim_nodes {

struct FlowSensorsConfig {
  sim::RangeSensorParams range;
  sim::CameraModel camera;
  sim::RenderSettings render;
  std::string range_frame;  // frame id of the range messages

  // nothing when flow_sensors/enabled is false; throws common::ParamError.
  static std::optional<FlowSensorsConfig> load(const common::ParamSource& source) {
    common::ParamReader reader(source, "flow_sensors");
    if (!reader.getBool("enabled", false)) return std::nullopt;
    common::ParamReader range_reader(source, "flow_sensors/range");
    common::ParamReader camera_reader(source, "flow_sensors/flow_camera");
    FlowSensorsConfig c;
    c.range_frame = reader.requireString("range_frame");
    c.range = sim::RangeSensorParams::fromParams(range_reader);
    c.camera = sim::CameraModel::fromParams(camera_reader);
    c.render = sim::RenderSettings::fromParams(camera_reader);
    for (const common::ParamReader* r : {&reader, &range_reader, &camera_reader}) ros_nodes::printParams(*r);
    return c;
  }
};

class FlowSensors {
 public:
  // Seed offsets: streams of their own, apart from the main camera's and the IMU's.
  static constexpr std::uint64_t kRangeSeed = 0x52414e47, kCameraSeed = 0x464c4f57;

  FlowSensors(const FlowSensorsConfig& c, std::shared_ptr<const sim::World> world, std::uint64_t seed,
              sensor_msgs::CameraInfo info, ros::NodeHandle& nh)
      : range_(c.range, seed + kRangeSeed),
        renderer_(c.camera, std::move(world), c.render, seed + kCameraSeed),
        info_(std::move(info)),
        period_(1.0 / c.render.frame_rate) {
    range_msg_.header.frame_id = c.range_frame;
    range_msg_.radiation_type = sensor_msgs::Range::ULTRASOUND;
    range_msg_.field_of_view = static_cast<float>(c.range.field_of_view);
    range_msg_.min_range = static_cast<float>(c.range.min_range);
    range_msg_.max_range = static_cast<float>(c.range.max_range);
    range_pub_ = nh.advertise<sensor_msgs::Range>("range", 10);
    image_pub_ = nh.advertise<sensor_msgs::Image>("flow_camera/image_raw", 4);
    info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("flow_camera/camera_info", 4);
  }

  // At each IMU sample (before it is published, so a frame's gyro interval is complete when the
  // IMU sample with its stamp arrives): a range reading and a flow frame when due. The flow
  // camera is small (64 x 64): rendered at once, at the sample's pose, stamped with its time.
  void onImuSample(double t, const sim::TruthSample& s, const Eigen::Isometry3d& T_S_C) {
    if (const auto r = range_.sample(t, s.p_ES, s.q_ES)) {
      range_msg_.header.stamp = ros::Time(t);
      // REP 117: -Inf nearer than the span, +Inf no echo.
      range_msg_.range = r->range ? static_cast<float>(*r->range)
                                  : (r->too_close ? -std::numeric_limits<float>::infinity()
                                                  : std::numeric_limits<float>::infinity());
      range_pub_.publish(range_msg_);
    }
    constexpr double kSlack = 5e-7;  // [s] the IMU clock's sums of periods land on either side
    if (next_frame_ && t < *next_frame_ - kSlack) return;
    next_frame_ = next_frame_.value_or(t) + period_;
    cv::Mat image;
    renderer_.render({sim::bodyPose(s) * T_S_C}, t, image);
    sensor_msgs::Image msg;
    msg.header.stamp = ros::Time(t);
    msg.header.frame_id = info_.header.frame_id;
    msg.height = image.rows;
    msg.width = image.cols;
    msg.encoding = "mono8";
    msg.step = image.cols;
    msg.data.assign(image.data, image.data + image.total());
    image_pub_.publish(msg);
    info_.header.stamp = msg.header.stamp;
    info_pub_.publish(info_);
  }

 private:
  sim::RangeSensor range_;
  sim::CameraRenderer renderer_;
  sensor_msgs::CameraInfo info_;
  sensor_msgs::Range range_msg_;
  double period_;
  std::optional<double> next_frame_;
  ros::Publisher range_pub_, image_pub_, info_pub_;
};

}  // namespace sim_nodes
}  // namespace monoquad
