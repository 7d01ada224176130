// flow node: flow_camera/image_raw (+ camera_info for the intrinsics), imu/data (the attitude
// filter's bias-corrected gyro) and range in; flow/twist (geometry_msgs/TwistWithCovarianceStamped,
// body frame, stamped at the middle of the frame interval, only when the quality suffices) and
// flow/status (monoquad/FlowStatus, every frame) out. The flow itself is
// monoquad::flow::OpticalFlow (docs/flow.md). A plain node or a nodelet (ros/node.h).
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>

#include "monoquad/FlowStatus.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/flow/optical_flow.h"
#include "monoquad/ros/node.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/ros_params.h"

namespace monoquad {
namespace ros_nodes {
namespace {

using namespace ros_conv;
using flow::FlowResult;
using flow::FlowStatus;

static_assert(static_cast<int>(FlowStatus::Ok) == monoquad::FlowStatus::OK &&
                  static_cast<int>(FlowStatus::FirstFrame) == monoquad::FlowStatus::FIRST_FRAME &&
                  static_cast<int>(FlowStatus::LowQuality) == monoquad::FlowStatus::LOW_QUALITY &&
                  static_cast<int>(FlowStatus::NoRange) == monoquad::FlowStatus::NO_RANGE &&
                  static_cast<int>(FlowStatus::BadInput) == monoquad::FlowStatus::BAD_INPUT,
              "flow::FlowStatus and monoquad/FlowStatus disagree");

// [s] IMU samples kept for the gyro means (several frame intervals).
constexpr double kGyroHistory = 0.5;

class FlowNode {
 public:
  explicit FlowNode(const NodeContext& context) : name_(context.name) {
    loadParams(context);
    ros::NodeHandle nh = context.nh;
    twist_pub_ = nh.advertise<geometry_msgs::TwistWithCovarianceStamped>("flow/twist", 100);
    status_pub_ = nh.advertise<monoquad::FlowStatus>("flow/status", 100);
    const auto hints = ros::TransportHints().tcpNoDelay();
    info_sub_ = nh.subscribe("flow_camera/camera_info", 4, &FlowNode::onInfo, this, hints);
    image_sub_ = nh.subscribe("flow_camera/image_raw", 4, &FlowNode::onImage, this, hints);
    imu_sub_ = nh.subscribe("imu/data", 400, &FlowNode::onImu, this, hints);
    range_sub_ = nh.subscribe("range", 50, &FlowNode::onRange, this, hints);
  }

 private:
  void loadParams(const NodeContext& context) {
    RosParamSource source(context.pnh);
    common::ParamReader reader(source);
    params_ = flow::FlowParams::fromParams(reader);
    params_.R_SC = loadAirframeParams(reader).T_S_camera.linear();
    max_range_age_ = reader.getDouble("max_range_age", 0.2, common::Range::positive());
    body_frame_ = reader.requireString("frames/body");
    printParams(reader, name_);
  }

  void reject(const std::string& kind, const std::string& what) {
    ++bad_input_count_;
    if (rejects_.reject(kind)) ROS_WARN_STREAM(name_ << ": " << what << " (" << kind << "); further ones are counted on flow/status");
  }

  void onInfo(const sensor_msgs::CameraInfo::ConstPtr& msg) {
    if (flow_) return;
    flow::FlowParams p = params_;
    p.camera = flow::Intrinsics{msg->K[0], msg->K[4], msg->K[2], msg->K[5], static_cast<int>(msg->width),
                                static_cast<int>(msg->height)};
    try {
      flow_ = std::make_unique<flow::OpticalFlow>(p);
    } catch (const std::invalid_argument& e) {
      reject("bad_camera_info", std::string("flow_camera/camera_info unusable: ") + e.what());
    }
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& msg) {
    const double t = msg->header.stamp.toSec();
    const Eigen::Vector3d w = toEigen(msg->angular_velocity);
    if (!std::isfinite(t) || !w.allFinite() || msg->angular_velocity_covariance[0] < 0.0) {
      reject("bad_imu", "imu/data sample without a valid rate dropped");
      return;
    }
    if (!gyro_.empty() && t <= gyro_.back().t) return;  // duplicates: the newest stands
    gyro_.push_back({t, w});
    while (gyro_.size() > 1 && gyro_.front().t < t - kGyroHistory) gyro_.pop_front();
    if (pending_ && t >= pending_->header.stamp.toSec()) {
      const sensor_msgs::Image::ConstPtr frame = pending_;
      pending_.reset();
      process(*frame);
    }
  }

  void onRange(const sensor_msgs::Range::ConstPtr& msg) {
    // REP 117: +-Inf (nothing in the span) and NaN are no reading; the old one ages out.
    if (!std::isfinite(msg->range)) return;
    range_ = msg->range;
    range_t_ = msg->header.stamp.toSec();
  }

  // A frame waits for the IMU sample with its stamp: its gyro interval must be complete.
  void onImage(const sensor_msgs::Image::ConstPtr& msg) {
    if (!flow_) return;
    if (pending_) process(*pending_);  // the IMU fell behind: use what there is
    pending_.reset();
    if (!gyro_.empty() && gyro_.back().t >= msg->header.stamp.toSec()) {
      process(*msg);
    } else {
      pending_ = msg;
    }
  }

  // Mean body rate over (t0, t1]; the nearest sample when none falls inside.
  Eigen::Vector3d meanRate(double t0, double t1) const {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& s : gyro_) {
      if (s.t > t0 && s.t <= t1) {
        sum += s.w;
        ++n;
      }
    }
    return n > 0 ? Eigen::Vector3d(sum / n) : gyro_.back().w;
  }

  void process(const sensor_msgs::Image& msg) {
    const double t = msg.header.stamp.toSec();
    if (msg.encoding != "mono8" || msg.step != msg.width || msg.data.size() != msg.step * msg.height) {
      reject("bad_image", "flow_camera/image_raw not a packed mono8 image");
      FlowResult bad;
      bad.status = FlowStatus::BadInput;
      publishStatus(msg.header.stamp, bad, std::nullopt, 0.0);
      return;
    }
    if (gyro_.empty()) return;
    const cv::Mat image(msg.height, msg.width, CV_8UC1, const_cast<std::uint8_t*>(msg.data.data()), msg.step);
    const std::optional<double> range =
        range_t_ && std::abs(t - *range_t_) <= max_range_age_ ? std::optional<double>(range_) : std::nullopt;
    const Eigen::Vector3d gyro = last_frame_t_ ? meanRate(*last_frame_t_, t) : gyro_.back().w;  // first: unused
    const auto start = std::chrono::steady_clock::now();
    const FlowResult r = flow_->update(image, t, gyro, range);
    const double cost = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r.status == FlowStatus::BadInput) {
      reject("bad_frame", "flow frame rejected (size, stamp not after the previous one, non-finite gyro)");
    } else {
      last_frame_t_ = t;
    }
    publishStatus(msg.header.stamp, r, range, cost);
    if (!r.v_S) return;
    geometry_msgs::TwistWithCovarianceStamped out;
    out.header.stamp = ros::Time(t - 0.5 * r.dt);  // the mean velocity of the interval
    out.header.frame_id = body_frame_;
    out.twist.twist.linear = toVector3Msg(*r.v_S);
    out.twist.twist.angular = toVector3Msg(gyro);  // the gyro's mean over the interval, not measured by the flow
    setCovarianceBlock(out.twist.covariance, r.cov_v_S, 0);
    setCovarianceBlock(out.twist.covariance, Eigen::Matrix3d(flow::kUnobservedVariance * Eigen::Matrix3d::Identity()), 3);
    twist_pub_.publish(out);
  }

  void publishStatus(const ros::Time& stamp, const FlowResult& r, std::optional<double> range, double cost) {
    monoquad::FlowStatus s;
    s.header.stamp = stamp;
    s.header.frame_id = body_frame_;
    s.status = static_cast<std::uint8_t>(r.status);
    s.quality = static_cast<float>(r.quality);
    s.tracked = static_cast<std::uint16_t>(r.tracked);
    s.inliers = static_cast<std::uint16_t>(r.inliers);
    s.range = range ? static_cast<float>(*range) : std::numeric_limits<float>::quiet_NaN();
    s.flow_x = static_cast<float>(r.flow_px.x());
    s.flow_y = static_cast<float>(r.flow_px.y());
    s.rotation_x = static_cast<float>(r.rotation_px.x());
    s.rotation_y = static_cast<float>(r.rotation_px.y());
    s.dt = static_cast<float>(r.dt);
    s.process_time = static_cast<float>(cost);
    s.bad_input_count = bad_input_count_;
    status_pub_.publish(s);
  }

  struct GyroSample {
    double t;
    Eigen::Vector3d w;
  };

  std::string name_;
  flow::FlowParams params_;
  double max_range_age_ = 0.2;
  std::string body_frame_;
  std::unique_ptr<flow::OpticalFlow> flow_;  // from the first camera_info
  std::deque<GyroSample> gyro_;
  sensor_msgs::Image::ConstPtr pending_;
  std::optional<double> last_frame_t_;
  double range_ = 0.0;
  std::optional<double> range_t_;
  std::uint32_t bad_input_count_ = 0;
  common::RejectCounter rejects_;
  ros::Publisher twist_pub_, status_pub_;
  ros::Subscriber info_sub_, image_sub_, imu_sub_, range_sub_;
};

}  // namespace
}  // namespace ros_nodes
}  // namespace monoquad

MONOQUAD_NODE(monoquad::ros_nodes::FlowNode, FlowNodelet, "flow")
