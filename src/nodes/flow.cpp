// flow node: flow_camera/image_raw (+ camera_info for the intrinsics), imu/data (the attitude
// filter's bias-corrected gyro) and range in; flow/twist (geometry_msgs/TwistWithCovarianceStamped,
// body frame, stamped at the middle of the frame interval, only when the quality suffices) and
// flow/status (monoquad/FlowStatus, every frame) out. The flow itself is
// monoquad::flow::OpticalFlow (docs/flow.md). A plain node or a nodelet (ros/node.h).
// Lockstep (docs/architecture.md "Time and lockstep"): with `lockstep/latency` > 0 and an
// estimator publishing fusion/state, a frame is processed and its outputs released on the first
// fusion/state stamped at or after frame stamp + latency, then every tick is acknowledged on
// lockstep/ack; a frame due whose IMU sample has not come holds the tick. Processing at the
// release, not on arrival: by a later tick, what was sent before the frame's tick ended (the
// range it takes, the camera_info) is in whatever the order the connections are read in.
// Otherwise (the vehicle, a bag) a frame is processed once its inputs are in and its outputs go
// out at once. A frame uses the newest range stamped before it.
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>

#include "monoquad/FlowStatus.h"
#include "monoquad/FusionState.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/flow/optical_flow.h"
#include "monoquad/ros/lockstep.h"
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

// [s] IMU samples kept for the gyro means (several frame intervals), range readings for the frames.
constexpr double kGyroHistory = 0.5;
constexpr double kRangeHistory = 0.5;
constexpr double kSameStamp = 1e-6;  // [s] stamps this close are the same sample
// Frames waiting for a tick that does not come (no estimator any more): bounded.
constexpr std::size_t kMaxQueued = 50;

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
    lockstep_ = std::make_unique<LockstepAck>(nh, true, name_);
    // Outside lockstep nothing waits for a tick.
    if (latency_ > 0) tick_sub_ = nh.subscribe("fusion/state", 100, &FlowNode::onTick, this, hints);
  }

 private:
  struct GyroSample {
    double t;
    Eigen::Vector3d w;
  };
  struct RangeSample {
    double t;
    double range;
  };
  struct FrameOutput {
    monoquad::FlowStatus status;
    std::optional<geometry_msgs::TwistWithCovarianceStamped> twist;
  };

  void loadParams(const NodeContext& context) {
    RosParamSource source(context.pnh);
    common::ParamReader reader(source);
    params_ = flow::FlowParams::fromParams(reader);
    const Eigen::Isometry3d T_S_camera = loadAirframeParams(reader).T_S_camera;
    params_.R_SC = T_S_camera.linear();
    params_.p_SC = T_S_camera.translation();
    max_range_age_ = reader.getDouble("max_range_age", 0.2, common::Range::positive());
    latency_ = reader.getDouble("lockstep/latency", 0.0, common::Range::closed(0.0, 0.1));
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
    processFrames();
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
    processFrames();
  }

  void onRange(const sensor_msgs::Range::ConstPtr& msg) {
    // REP 117: +-Inf (nothing in the span) and NaN are no reading; the old one ages out.
    const double t = msg->header.stamp.toSec();
    if (!std::isfinite(msg->range) || !std::isfinite(t)) return;
    if (!ranges_.empty() && t <= ranges_.back().t) {
      if (t < ranges_.back().t - kRangeHistory) ranges_.clear();  // the clock went back: a restart
      else return;
    }
    ranges_.push_back({t, msg->range});
    while (ranges_.size() > 1 && ranges_.front().t < t - kRangeHistory) ranges_.pop_front();
  }

  // The newest reading stamped before the frame (not at it: that one may still be on its way)
  // and no older than max_range_age.
  std::optional<double> rangeFor(double t) const {
    for (auto it = ranges_.rbegin(); it != ranges_.rend(); ++it) {
      if (it->t < t - kSameStamp) {
        return t - it->t <= max_range_age_ ? std::optional<double>(it->range) : std::nullopt;
      }
    }
    return std::nullopt;
  }

  // A frame waits for the IMU sample with its stamp (its gyro interval must be complete) and,
  // the first one, for the camera_info (another connection: either may come first).
  void onImage(const sensor_msgs::Image::ConstPtr& msg) {
    if (!flow_) frames_.clear();  // no intrinsics yet: only the newest frame waits for them
    if (frames_.size() >= kMaxQueued) {
      if (rejects_.reject("frame_never_released")) {
        ROS_WARN_STREAM(name_ << ": " << frames_.size() << " frames wait for a fusion/state tick that does not come: "
                              "dropping the oldest (counted)");
      }
      frames_.pop_front();
    }
    frames_.push_back(msg);
    processFrames();
  }

  bool imuReached(const sensor_msgs::Image& frame) const {
    return !gyro_.empty() && gyro_.back().t >= frame.header.stamp.toSec();
  }

  void processFrames() {
    if (lockstep()) {
      releaseTicks();
      return;
    }
    // A frame whose IMU sample has not come when the next frame does: the IMU fell behind, use what there is.
    while (flow_ && !frames_.empty() && (imuReached(*frames_.front()) || frames_.size() > 1)) {
      if (const auto out = process(*frames_.front())) publish(*out);
      frames_.pop_front();
    }
  }

  // Mean body rate over (t0, t1]; the newest sample at or before t1 when none falls inside.
  Eigen::Vector3d meanRate(double t0, double t1) const {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    const GyroSample* before = &gyro_.front();
    for (const auto& s : gyro_) {
      if (s.t <= t1) before = &s;
      if (s.t > t0 && s.t <= t1) {
        sum += s.w;
        ++n;
      }
    }
    return n > 0 ? Eigen::Vector3d(sum / n) : before->w;
  }

  std::optional<FrameOutput> process(const sensor_msgs::Image& msg) {
    const double t = msg.header.stamp.toSec();
    if (msg.encoding != "mono8" || msg.step != msg.width || msg.data.size() != msg.step * msg.height) {
      reject("bad_image", "flow_camera/image_raw not a packed mono8 image");
      FlowResult bad;
      bad.status = FlowStatus::BadInput;
      FrameOutput out;
      out.status = makeStatus(msg.header.stamp, bad, std::nullopt, 0.0);
      return out;
    }
    if (gyro_.empty()) return std::nullopt;
    const cv::Mat image(msg.height, msg.width, CV_8UC1, const_cast<std::uint8_t*>(msg.data.data()), msg.step);
    const std::optional<double> range = rangeFor(t);
    // The first frame's gyro is unused (no interval yet).
    const Eigen::Vector3d gyro = meanRate(last_frame_t_.value_or(t), t);
    const auto start = std::chrono::steady_clock::now();
    const FlowResult r = flow_->update(image, t, gyro, range);
    const double cost = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r.status == FlowStatus::BadInput) {
      reject("bad_frame", "flow frame rejected (size, stamp not after the previous one, non-finite gyro)");
    } else {
      last_frame_t_ = t;
    }
    FrameOutput out;
    out.status = makeStatus(msg.header.stamp, r, range, cost);
    if (r.v_S) {
      geometry_msgs::TwistWithCovarianceStamped twist;
      twist.header.stamp = ros::Time(t - 0.5 * r.dt);  // the mean velocity of the interval
      twist.header.frame_id = body_frame_;
      twist.twist.twist.linear = toVector3Msg(*r.v_S);
      twist.twist.twist.angular = toVector3Msg(gyro);  // the gyro's mean over the interval, not measured by the flow
      setCovarianceBlock(twist.twist.covariance, r.cov_v_S, 0);
      setCovarianceBlock(twist.twist.covariance, Eigen::Matrix3d(flow::kUnobservedVariance * Eigen::Matrix3d::Identity()), 3);
      out.twist = twist;
    }
    return out;
  }

  bool lockstep() const { return latency_ > 0 && tick_sub_.getNumPublishers() > 0; }

  void publish(const FrameOutput& out) {
    status_pub_.publish(out.status);
    if (out.twist) twist_pub_.publish(*out.twist);
  }

  void onTick(const monoquad::FusionState::ConstPtr& msg) {
    if (!lockstep_->take(msg->header.stamp)) return;  // a repeated state (the fuser's IMU watchdog)
    releaseTicks();
  }

  // A tick processes and publishes the frames due by its stamp; one still waiting for its IMU
  // sample holds the tick (and with it the simulator). A frame due without a camera_info (it
  // came in the frame's tick, so it never will) is dropped.
  void releaseTicks() {
    lockstep_->releaseTicks([this](double t) {
      while (!frames_.empty() && frames_.front()->header.stamp.toSec() + latency_ <= t + kSameStamp) {
        if (flow_ && !imuReached(*frames_.front())) return false;
        if (!flow_) {
          reject("no_camera_info", "flow frame due before any flow_camera/camera_info: dropped");
        } else if (const auto out = process(*frames_.front())) {
          publish(*out);
        }
        frames_.pop_front();
      }
      return true;
    });
  }

  monoquad::FlowStatus makeStatus(const ros::Time& stamp, const FlowResult& r, std::optional<double> range,
                                  double cost) {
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
    return s;
  }


  std::string name_;
  flow::FlowParams params_;
  double max_range_age_ = 0.2;
  std::string body_frame_;
  std::unique_ptr<flow::OpticalFlow> flow_;  // from the first camera_info
  std::deque<GyroSample> gyro_;
  std::deque<sensor_msgs::Image::ConstPtr> frames_;  // waiting for their inputs (lockstep: for their tick)
  std::optional<double> last_frame_t_;
  std::deque<RangeSample> ranges_;
  double latency_ = 0.0;  // [s] lockstep release after the frame stamp; 0: no lockstep
  std::unique_ptr<LockstepAck> lockstep_;
  std::uint32_t bad_input_count_ = 0;
  common::RejectCounter rejects_;
  ros::Publisher twist_pub_, status_pub_;
  ros::Subscriber info_sub_, image_sub_, imu_sub_, range_sub_, tick_sub_;
};

}  // namespace
}  // namespace ros_nodes
}  // namespace monoquad

MONOQUAD_NODE(monoquad::ros_nodes::FlowNode, FlowNodelet, "flow")
