// vo node: translates topics for monoquad::vo::Odometry (the semi-direct monocular VO,
// docs/vo.md) behind DESIGN.md's /vo/* contract, the same as the simulator's VO emulator.
//   in:  camera/image_raw (mono8, bgr8, rgb8, bgra8, rgba8), camera/camera_info, imu/data (the
//        orientation at each frame, slerped between the samples around its stamp: gravity at
//        initialisation, rotation prior while tracking; a frame waits for the sample after it)
//   out: vo/pose, vo/status (one per accepted frame), vo/map + vo/points (per keyframe),
//        vo/image (the frame with its tracked features, when someone listens); lockstep/ack;
//        service vo/reset and topic vo/reset_request (ros_nodes::VoResetRequests: a new map
//        from a stated frame)
// Input checks are vo::FrameGate's: bad input is logged once per kind, counted in
// VoStatus.rejected_inputs and never reaches the odometry: a rejected image with a new stamp
// gets a status without a pose.
// Lockstep (docs/architecture.md "Time and lockstep"): with `lockstep/latency` > 0 and an
// estimator publishing fusion/state, a frame's outputs are released on the first fusion/state
// stamped at or after image stamp + latency, as the emulator's, then every tick is acknowledged
// on lockstep/ack; the depth filter then runs inline (map/mapping_thread false in vo.launch)
// so a run is a function of its seed. In lockstep a frame is processed on a thread of its own
// while the ticks before its release are acknowledged (the simulator's other nodes go on
// meanwhile); a tick that releases it waits for it. Otherwise (the vehicle, a bag) a frame is
// processed in the callback and its outputs go out at once.
// A plain node or a nodelet (ros/node.h): in a manager with the camera driver an image reaches
// the VO as the driver's shared pointer, never copied; outputs go out as shared pointers.
#include <cmath>
#include <deque>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <monoquad/FusionState.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

#include <opencv2/imgproc.hpp>

#include "monoquad/ros/lockstep.h"
#include "monoquad/ros/node.h"
#include "monoquad/ros/node_diagnostics.h"
#include "monoquad/ros/ros_params.h"
#include "monoquad/ros/vo_publisher.h"
#include "monoquad/ros/vo_reset.h"
#include "monoquad/vo/frame_gate.h"
#include "monoquad/vo/odometry.h"

namespace monoquad {
namespace {

static_assert(static_cast<int>(vo::Stage::kPaused) == monoquad::VoStatus::STAGE_PAUSED &&
                  static_cast<int>(vo::Stage::kInitializing) == monoquad::VoStatus::STAGE_INITIALIZING &&
                  static_cast<int>(vo::Stage::kTracking) == monoquad::VoStatus::STAGE_TRACKING &&
                  static_cast<int>(vo::Stage::kRelocalizing) == monoquad::VoStatus::STAGE_RELOCALIZING &&
                  static_cast<int>(vo::Stage::kLost) == monoquad::VoStatus::STAGE_LOST,
              "vo::Stage must match monoquad/VoStatus");

constexpr std::size_t kMaxQueued = 100;  // frames waiting for their release tick (a stalled estimator)

// An accepted image waiting for the IMU orientation after its stamp.
struct WaitingFrame {
  vo::GatedFrame frame;
  std_msgs::Header header;
};

// One processed frame waiting for its release.
struct FrameOutput {
  double stamp = 0;
  vo::FrameResult result;
  std::vector<ros_nodes::MapPointOut> map;  // keyframes only
  bool processed = false;                    // by the odometry (else a rejected frame's status)
  std::uint32_t frame_count = 0;
};

class VoNode {
 public:
  // Every VO callback on the VO's own thread (ros_nodes::OwnThread): a frame takes tens of ms.
  explicit VoNode(const ros_nodes::NodeContext& context)
      : thread_(context.nh), nh_(thread_.nh()), diagnostics_(context) {
    ros_nodes::RosParamSource source(context.pnh);
    common::ParamReader reader(source);
    settings_ = vo::OdometrySettings::fromParams(reader);
    settings_.T_SC = ros_nodes::loadAirframeParams(reader).T_S_camera;
    vo::FrameGateSettings gate;
    gate.max_orientation_age = reader.getDouble("max_orientation_age", gate.max_orientation_age, common::Range::positive());
    gate.max_orientation_wait =
        reader.getDouble("max_orientation_wait", gate.max_orientation_wait, common::Range::positive());
    gate_ = vo::FrameGate(gate);
    latency_ = reader.getDouble("lockstep/latency", 0.0, common::Range::closed(0.0, 1.0));
    const std::string vision_frame = reader.requireString("frames/vision");
    ros_nodes::printParams(reader, context.name);
    if (latency_ > 0 && settings_.mapping_thread) {
      ROS_WARN("vo: lockstep/latency > 0 with map/mapping_thread true: the depth filter's timing depends on the "
               "load, so lockstep runs are not repeatable");
    }
    publisher_ = std::make_unique<ros_nodes::VoPublisher>(nh_, vision_frame);
    image_pub_ = nh_.advertise<sensor_msgs::Image>("vo/image", 1);
    lockstep_ = std::make_unique<ros_nodes::LockstepAck>(nh_, true, context.name);
    const auto hints = ros::TransportHints().tcpNoDelay();
    info_sub_ = nh_.subscribe("camera/camera_info", 10, &VoNode::onCameraInfo, this, hints);
    imu_sub_ = nh_.subscribe("imu/data", 200, &VoNode::onImu, this, hints);
    image_sub_ = nh_.subscribe("camera/image_raw", 4, &VoNode::onImage, this, hints);
    // Outside lockstep nothing waits for a tick: no 400 Hz wake-ups of this thread for it.
    if (latency_ > 0) tick_sub_ = nh_.subscribe("fusion/state", 100, &VoNode::onTick, this, hints);
    resets_ = std::make_unique<ros_nodes::VoResetRequests>(nh_, "vo");
    thread_.start();
  }

  ~VoNode() { thread_.stop(); }

 private:
  void log(const vo::Rejection& r) {
    if (r.first) ROS_WARN_STREAM("vo: dropped " << r.kind << " (" << r.detail << "); further ones are counted only");
  }

  void onCameraInfo(const sensor_msgs::CameraInfo::ConstPtr& msg) {
    vo::CameraInfo info;
    info.width = static_cast<int>(msg->width);
    info.height = static_cast<int>(msg->height);
    std::copy(msg->K.begin(), msg->K.end(), info.K.begin());
    info.distortion_model = msg->distortion_model;
    info.D = msg->D;
    if (const auto r = gate_.setCameraInfo(info, msg->header.stamp.toSec())) log(*r);
    if (gate_.camera() && early_image_) handleImage(std::exchange(early_image_, nullptr));
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& msg) {
    const auto& q = msg->orientation;
    if (const auto r = gate_.addOrientation(msg->header.stamp.toSec(), Eigen::Quaterniond(q.w, q.x, q.y, q.z),
                                            msg->orientation_covariance[0] >= 0.0)) {
      log(*r);
    }
    processWaiting();
  }

  // A frame and its CameraInfo come on two connections in any order: the first frame waits for
  // the first CameraInfo (a newer frame replaces it), so the run does not depend on the order.
  void onImage(const sensor_msgs::Image::ConstPtr& msg) {
    if (gate_.camera()) {
      handleImage(msg);
      return;
    }
    if (early_image_) handleImage(early_image_);  // rejected: no CameraInfo in time
    early_image_ = msg;
  }

  void handleImage(const sensor_msgs::Image::ConstPtr& msg) {
    vo::ImageView view;
    view.stamp = msg->header.stamp.toSec();
    view.width = static_cast<int>(msg->width);
    view.height = static_cast<int>(msg->height);
    view.encoding = msg->encoding;
    view.step = msg->step;
    view.data = msg->data.data();
    view.size = msg->data.size();
    auto gated = gate_.gate(view);
    if (const auto* r = std::get_if<vo::Rejection>(&gated)) {
      log(*r);
      rejectFrame(view.stamp);
      return;
    }
    vo::GatedFrame& frame = std::get<vo::GatedFrame>(gated);
    if (frame.restart) {
      ROS_WARN("vo: image time jumped back to %.3f s (a restart or a replay): new map", frame.stamp);
      collect();
      if (odometry_) odometry_->reset();
      waiting_.clear();
      queue_.clear();
      lockstep_->restart();
      resets_->clear();
      last_stamp_.reset();
    }
    waiting_.push_back(WaitingFrame{std::move(frame), msg->header});
    processWaiting();
  }

  // Processes the frames whose IMU orientation is in, oldest first; gives up on those that
  // waited too long.
  void processWaiting() {
    while (!waiting_.empty()) {
      WaitingFrame& w = waiting_.front();
      auto q = gate_.orientationAt(w.frame.stamp);
      if (std::holds_alternative<vo::WaitForOrientation>(q)) {
        const auto r = gate_.checkWait(w.frame.stamp, waiting_.back().frame.stamp);
        if (!r) return;
        q = *r;
      }
      if (const auto* r = std::get_if<vo::Rejection>(&q)) {
        log(*r);
        rejectFrame(w.frame.stamp);
      } else {
        process(w, std::get<Eigen::Quaterniond>(q));
      }
      waiting_.pop_front();
    }
  }

  // Still one status per frame (a lockstep simulator waits for it), without a pose; none for
  // a stamp that is not new (the consumers drop those).
  void rejectFrame(double stamp) {
    collect();
    if (!std::isfinite(stamp) || (last_stamp_ && stamp <= *last_stamp_)) return;
    FrameOutput out;
    out.stamp = stamp;
    out.result.stage = odometry_ ? odometry_->stage() : vo::Stage::kPaused;
    out.result.reset_count = odometry_ ? odometry_->resetCount() : 0;
    emit(std::move(out));
  }

  // Runs the odometry on a frame (in lockstep on the worker thread: it touches only the
  // odometry and what it is given).
  FrameOutput track(const WaitingFrame& w, const Eigen::Quaterniond& q_ES, bool reset, bool draw) {
    if (reset) odometry_->reset();
    FrameOutput out;
    out.stamp = w.frame.stamp;
    out.processed = true;
    out.result = odometry_->process(w.frame.mono8, w.frame.stamp, q_ES);
    if (out.result.keyframe) out.map = mapPoints();
    if (draw) publishImage(w.header, w.frame.mono8);
    return out;
  }

  void process(const WaitingFrame& w, const Eigen::Quaterniond& q_ES) {
    collect();
    if (!odometry_ || odometry_camera_ != gate_.camera()) {
      if (odometry_) ROS_WARN("vo: camera_info changed: new map on the new camera");
      odometry_camera_ = gate_.camera();
      odometry_ = std::make_unique<vo::Odometry>(*odometry_camera_, settings_);
      ROS_INFO("vo: camera %d x %d, %s", odometry_camera_->width(), odometry_camera_->height(),
               odometry_camera_->model() == vo::Camera::Model::kEquidistant ? "equidistant" : "plumb_bob");
    }
    const bool reset = resets_->dueAt(w.frame.stamp);
    const bool draw = image_pub_.getNumSubscribers() > 0;
    if (!lockstep()) {
      emit(track(w, q_ES, reset, draw));
      return;
    }
    job_stamp_ = w.frame.stamp;
    job_ = std::async(std::launch::async, [this, w, q_ES, reset, draw] { return track(w, q_ES, reset, draw); });
  }

  bool lockstep() const { return latency_ > 0 && tick_sub_.getNumPublishers() > 0; }

  // Waits for the frame on the worker, if any, and queues its outputs (in frame order: every
  // other use of the odometry or the output queue comes after this).
  void collect() {
    if (job_.valid()) emit(job_.get());
  }

  // Publishes a frame's outputs now, or queues them for their lockstep tick.
  void emit(FrameOutput out) {
    last_stamp_ = out.stamp;
    if (out.processed) ++frame_count_;
    out.frame_count = frame_count_;
    if (!lockstep()) {
      publish(out);
      return;
    }
    if (queue_.size() >= kMaxQueued) {
      if (node_rejects_.reject("frame output never released")) {
        ROS_WARN("vo: %zu frames wait for a fusion/state tick that does not come: dropping the oldest (counted)",
                 queue_.size());
      }
      queue_.pop_front();
    }
    queue_.push_back(std::move(out));
  }

  // Releases what is due at the tick (the estimator finished this IMU sample), then acks it.
  void onTick(const monoquad::FusionState::ConstPtr& msg) {
    if (!lockstep_->accept(msg->header.stamp)) return;  // a repeated state (the fuser's IMU watchdog)
    const double t = msg->header.stamp.toSec();
    if (job_.valid() && job_stamp_ + latency_ <= t) collect();
    while (!queue_.empty() && queue_.front().stamp + latency_ <= t) {
      publish(queue_.front());
      queue_.pop_front();
    }
    lockstep_->ack(msg->header.stamp);
  }

  std::vector<ros_nodes::MapPointOut> mapPoints() const {
    std::vector<ros_nodes::MapPointOut> out;
    for (const auto& p : odometry_->map().points()) {
      out.push_back({p->id, p->p_V, p->cov, static_cast<std::uint32_t>(p->observations.size())});
    }
    return out;
  }

  void publish(const FrameOutput& out) {
    const vo::FrameResult& r = out.result;
    if (r.T_VS) publisher_->publishPose(out.stamp, *r.T_VS, r.covariance);
    if (r.keyframe) publisher_->publishMap(out.stamp, out.map);
    monoquad::VoStatus status;
    status.stage = static_cast<std::uint8_t>(r.stage);
    status.tracking_quality = static_cast<float>(r.tracking_quality);
    status.n_tracked_features = static_cast<std::uint32_t>(r.n_tracked);
    status.n_map_points = static_cast<std::uint32_t>(r.n_map_points);
    status.n_keyframes = static_cast<std::uint32_t>(r.n_keyframes);
    status.scene_depth = static_cast<float>(r.scene_depth);
    status.processing_time = static_cast<float>(r.times.total);
    status.frame_count = out.frame_count;
    status.reset_count = r.reset_count;
    status.rejected_inputs = static_cast<std::uint32_t>(gate_.rejects().total() + node_rejects_.total());
    publisher_->publishStatus(out.stamp, status);
  }

  // The frame in colour with its features: green corners and yellow edgelets with a map point,
  // grey without one.
  void publishImage(const std_msgs::Header& header, const cv::Mat& mono8) {
    cv::Mat bgr;
    cv::cvtColor(mono8, bgr, cv::COLOR_GRAY2BGR);
    if (const auto& frame = odometry_->lastFrame()) {
      for (const vo::Feature& f : frame->features) {
        const cv::Point c(static_cast<int>(std::lround(f.px.x())), static_cast<int>(std::lround(f.px.y())));
        const cv::Scalar colour = !f.point ? cv::Scalar(160, 160, 160)
                                  : f.type == vo::FeatureType::kCorner ? cv::Scalar(0, 220, 0)
                                                                       : cv::Scalar(0, 220, 220);
        cv::circle(bgr, c, 3 << f.level, colour, 1, cv::LINE_AA);
      }
    }
    sensor_msgs::ImagePtr msg(new sensor_msgs::Image);
    msg->header = header;
    msg->height = static_cast<std::uint32_t>(bgr.rows);
    msg->width = static_cast<std::uint32_t>(bgr.cols);
    msg->encoding = "bgr8";
    msg->step = static_cast<std::uint32_t>(bgr.cols * 3);
    msg->data.assign(bgr.datastart, bgr.dataend);
    image_pub_.publish(msg);
  }

  ros_nodes::OwnThread thread_;  // first: destroyed after everything its callbacks use
  ros::NodeHandle nh_;
  ros_nodes::NodeDiagnostics diagnostics_;
  vo::OdometrySettings settings_;
  vo::FrameGate gate_;
  double latency_ = 0;
  std::shared_ptr<const vo::Camera> odometry_camera_;
  std::unique_ptr<vo::Odometry> odometry_;
  sensor_msgs::Image::ConstPtr early_image_;  // the first frame, until the first CameraInfo
  std::deque<WaitingFrame> waiting_;
  std::deque<FrameOutput> queue_;
  std::unique_ptr<ros_nodes::LockstepAck> lockstep_;
  std::optional<double> last_stamp_;  // of the newest frame given a status
  std::uint32_t frame_count_ = 0;
  common::RejectCounter node_rejects_;  // what the gate does not see
  std::unique_ptr<ros_nodes::VoPublisher> publisher_;
  ros::Publisher image_pub_;
  ros::Subscriber info_sub_, imu_sub_, image_sub_, tick_sub_;
  std::unique_ptr<ros_nodes::VoResetRequests> resets_;
  // The frame on the worker thread (lockstep); last, so that it is joined before the rest goes.
  std::future<FrameOutput> job_;
  double job_stamp_ = 0;
};

}  // namespace
}  // namespace monoquad

MONOQUAD_NODE(monoquad::VoNode, VoNodelet, "vo")
