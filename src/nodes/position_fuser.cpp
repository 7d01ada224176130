// position_fuser: ROS wrapper of monoquad::fusion::PositionFuser (thesis 4.4 and 5.2).
// In: imu/data (attitude filter: q_ES, corrected gyro, raw accel), vo/pose (unscaled, frame
// frames/vision), vo/status. Out: odom (frames/world -> frames/body, twist in frames/body),
// fusion/state, TF world -> base_link at IMU rate; service fusion/reset; asks the VO for a new
// map when lost: vo/reset_request (std_msgs/Header) stamped with the IMU sample that decided it
// when the VO listens (the reset lands on the same frame whatever the load: docs/architecture.md
// "Time and lockstep"), else the service vo/reset (a VO without the topic). Relative names, so
// that a launch can push the node into a namespace. A plain node or a nodelet (ros/node.h);
// outputs go out as shared pointers (no copy to the nodelets beside it).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <mutex>
#include <utility>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>
#include <std_msgs/Header.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include "monoquad/FusionState.h"
#include "monoquad/VoStatus.h"
#include "monoquad/fusion/position_fuser.h"
#include "monoquad/ros/node.h"
#include "monoquad/ros/node_diagnostics.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/ros_params.h"
#include "monoquad/ros/stream_silence.h"

namespace monoquad {
namespace ros_nodes {
namespace {

using fusion::FuserOutput;
using fusion::FuserStatus;
using namespace ros_conv;

// The core's enums carry the message constants' values.
static_assert(static_cast<std::uint8_t>(fusion::Phase::Waiting) == monoquad::FusionState::PHASE_WAITING, "phase");
static_assert(static_cast<std::uint8_t>(fusion::Phase::Initialising) == monoquad::FusionState::PHASE_INITIALISING,
              "phase");
static_assert(static_cast<std::uint8_t>(fusion::Phase::Healthy) == monoquad::FusionState::PHASE_HEALTHY, "phase");
static_assert(static_cast<std::uint8_t>(fusion::Phase::Lost) == monoquad::FusionState::PHASE_LOST, "phase");
static_assert(static_cast<std::uint8_t>(fusion::VoStage::Paused) == monoquad::VoStatus::STAGE_PAUSED, "stage");
static_assert(static_cast<std::uint8_t>(fusion::VoStage::Initializing) == monoquad::VoStatus::STAGE_INITIALIZING,
              "stage");
static_assert(static_cast<std::uint8_t>(fusion::VoStage::Tracking) == monoquad::VoStatus::STAGE_TRACKING, "stage");
static_assert(static_cast<std::uint8_t>(fusion::VoStage::Relocalizing) == monoquad::VoStatus::STAGE_RELOCALIZING,
              "stage");
static_assert(static_cast<std::uint8_t>(fusion::VoStage::Lost) == monoquad::VoStatus::STAGE_LOST, "stage");

Eigen::Quaterniond toQuaterniond(const geometry_msgs::Quaternion& m) { return Eigen::Quaterniond(m.w, m.x, m.y, m.z); }

class PositionFuserNode {
 public:
  // The data callbacks run on the node's queue, one at a time, in the order their messages were
  // queued (two threads could swap a vo/pose and the next imu/data: a lockstep run would then
  // depend on the load, docs/architecture.md "Time and lockstep"); the timer, whose vo/reset
  // call blocks, on its own thread.
  explicit PositionFuserNode(const NodeContext& context)
      : timer_thread_(context.nh), nh_(context.nh), name_(context.name), diagnostics_(context) {
    RosParamSource source(context.pnh);
    common::ParamReader reader(source);
    fuser_ = fusion::PositionFuser(fusion::loadFuserParams(reader));
    use_vo_covariance_ = reader.getBool("use_vo_covariance", false);
    imu_timeout_ = reader.getDouble("imu_timeout", 0.2, common::Range::closed(0.01, 10.0));
    publish_tf_ = reader.getBool("publish_tf", true);
    world_frame_ = reader.requireString("frames/world");
    base_frame_ = reader.requireString("frames/body");
    vision_frame_ = reader.requireString("frames/vision");
    orientation_std_ = reader.getDouble("orientation_std", 0.01, common::Range::positive());
    angular_velocity_std_ = reader.getDouble("angular_velocity_std", 0.005, common::Range::positive());
    flow_apply_delay_ = reader.getDouble("flow/apply_delay", 0.0, common::Range::closed(0.0, 0.5));
    vo_apply_delay_ = reader.getDouble("vo_apply_delay", 0.0, common::Range::closed(0.0, 0.5));
    printParams(reader, name_);

    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 50);
    state_pub_ = nh_.advertise<monoquad::FusionState>("fusion/state", 50);
    imu_sub_ = nh_.subscribe("imu/data", 400, &PositionFuserNode::onImu, this, ros::TransportHints().tcpNoDelay());
    vo_sub_ = nh_.subscribe("vo/pose", 20, &PositionFuserNode::onVo, this, ros::TransportHints().tcpNoDelay());
    status_sub_ = nh_.subscribe("vo/status", 20, &PositionFuserNode::onVoStatus, this);
    flow_sub_ = nh_.subscribe("flow/twist", 100, &PositionFuserNode::onFlow, this, ros::TransportHints().tcpNoDelay());
    range_sub_ = nh_.subscribe("range", 50, &PositionFuserNode::onRange, this, ros::TransportHints().tcpNoDelay());
    reset_srv_ = nh_.advertiseService("fusion/reset", &PositionFuserNode::onReset, this);
    vo_reset_pub_ = nh_.advertise<std_msgs::Header>("vo/reset_request", 5);
    vo_reset_client_ = nh_.serviceClient<std_srvs::Trigger>("vo/reset");
    timer_ = timer_thread_.nh().createTimer(ros::Duration(0.05), &PositionFuserNode::onTimer, this);
    timer_thread_.start();
  }

  ~PositionFuserNode() { timer_thread_.stop(); }

 private:
  void onImu(const sensor_msgs::Imu::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    imu_silence_.heard(msg->header.stamp);
    last_arrival_stamp_ = msg->header.stamp;
    imu_silent_reported_ = false;
    takeRangesBefore(msg->header.stamp.toSec());
    takeFlowDueBy(msg->header.stamp.toSec());
    takeVoDueBy(msg->header.stamp.toSec());
    // The attitude filter repeats its last output, marked "disregard" (sensor_msgs/Imu
    // covariance[0] = -1), for a raw sample it rejected: it keeps the lockstep, it is no
    // measurement. Answered with the state, never integrated.
    if (msg->linear_acceleration_covariance[0] < 0.0 || msg->orientation_covariance[0] < 0.0) {
      reject("imu_marked_disregard", "imu/data marked as no measurement (covariance[0] = -1)");
      publishState(msg->header.stamp);
      takeCoreOutput();
      return;
    }
    fusion::ImuSample imu;
    imu.t = msg->header.stamp.toSec();
    imu.q_ES = toQuaterniond(msg->orientation);
    imu.gyro_S = toEigen(msg->angular_velocity);
    imu.accel_S = toEigen(msg->linear_acceleration);
    const bool accepted = fuser_.addImu(imu);
    if (accepted) {
      last_imu_ = msg;
      publishOdom();
    }
    publishState(msg->header.stamp);
    takeCoreOutput();
  }

  void onVo(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!msg->header.frame_id.empty() && msg->header.frame_id != vision_frame_) {
      reject("vo_pose_wrong_frame", "vo/pose in frame '" + msg->header.frame_id + "', not frames/vision '" +
                                        vision_frame_ + "'");
      return;
    }
    fusion::VoSample vo;
    vo.t = msg->header.stamp.toSec();
    vo.pbar_VS = toEigen(msg->pose.pose.position);
    vo.q_VS = toQuaterniond(msg->pose.pose.orientation);
    if (use_vo_covariance_) {
      const Eigen::Matrix3d cov = covarianceBlock(msg->pose.covariance);  // position block
      vo.has_cov = true;
      vo.cov_VS = 0.5 * (cov + cov.transpose());
    }
    handOver(vo_apply_delay_, waiting_vo_, kMaxWaitingVo, vo, [this](const fusion::VoSample& s) { fuser_.addVo(s); });
  }

  void onVoStatus(const monoquad::VoStatus::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->stage > monoquad::VoStatus::STAGE_LOST) {
      reject("vo_status_bad_stage", "vo/status with unknown stage " + std::to_string(msg->stage));
      return;
    }
    handOver(vo_apply_delay_, waiting_vo_status_, kMaxWaitingVo, msg,
             [this](const monoquad::VoStatus::ConstPtr& s) { addVoStatus(*s); });
  }

  void addVoStatus(const monoquad::VoStatus& msg) {
    fuser_.addVoStatus(msg.header.stamp.toSec(), static_cast<fusion::VoStage>(msg.stage), msg.reset_count,
                       msg.scene_depth);
  }

  // With vo_apply_delay (lockstep runs with the VO emulator), as flow/apply_delay below: VO
  // poses and statuses are handed to the fuser at the first IMU sample stamped at least the delay
  // after them, in stamp order, a frame's pose before its status (the order the VO sends them).
  void takeVoDueBy(double t) {
    const auto due = [&](double stamp) { return stamp + vo_apply_delay_ <= t + kSameStamp; };
    while (true) {
      const bool pose = !waiting_vo_.empty() && due(waiting_vo_.front().t);
      const bool status = !waiting_vo_status_.empty() && due(waiting_vo_status_.front()->header.stamp.toSec());
      if (pose && (!status || waiting_vo_.front().t <= waiting_vo_status_.front()->header.stamp.toSec() + kSameStamp)) {
        fuser_.addVo(waiting_vo_.front());
        waiting_vo_.pop_front();
      } else if (status) {
        addVoStatus(*waiting_vo_status_.front());
        waiting_vo_status_.pop_front();
      } else {
        return;
      }
    }
  }

  // flow/twist (docs/flow.md): the body velocity across the optical axis, S x and y.
  void onFlow(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!msg->header.frame_id.empty() && msg->header.frame_id != base_frame_) {
      reject("flow_wrong_frame", "flow/twist in frame '" + msg->header.frame_id + "', not frames/body '" + base_frame_ + "'");
      return;
    }
    fusion::FlowSample flow;
    flow.t = msg->header.stamp.toSec();
    flow.v_S = toEigen(msg->twist.twist.linear).head<2>();
    flow.cov = covarianceBlock(msg->twist.covariance).topLeftCorner<2, 2>();
    handOver(flow_apply_delay_, waiting_flow_, kMaxWaitingFlow, flow,
             [this](const fusion::FlowSample& s) { fuser_.addFlow(s); });
  }

  // Without a delay an input goes to the fuser at once; with one it waits for its IMU sample
  // (take*DueBy), bounded: with no IMU the oldest go.
  template <class T, class Add>
  void handOver(double delay, std::deque<T>& waiting, std::size_t max, const T& input, const Add& add) {
    if (delay <= 0.0) {
      add(input);
      takeCoreOutput();
      return;
    }
    if (waiting.size() >= max) waiting.pop_front();
    waiting.push_back(input);
  }

  // With flow/apply_delay (lockstep runs): a flow sample is handed to the fuser at the first IMU
  // sample stamped at least the delay after it, not on arrival. The flow node releases it at a
  // tick k, and the fuser may read imu/data k + 1 before it (two connections, docs/architecture.md
  // "Time and lockstep"); imu/data k + 2 is sent only after the fuser answered k + 1. One that
  // comes later than that (a longer frame interval, a VO latency fault) goes in at the next one.
  void takeFlowDueBy(double t) {
    while (!waiting_flow_.empty() && waiting_flow_.front().t + flow_apply_delay_ <= t + kSameStamp) {
      fuser_.addFlow(waiting_flow_.front());
      waiting_flow_.pop_front();
    }
  }

  // range (sensor_msgs/Range): +-Inf (REP 117: nothing in the span) and NaN are no reading.
  // Handed to the fuser at the first IMU sample stamped after it: a reading and the IMU sample
  // of its stamp come on two connections in any order, and the state published for that
  // sample must not depend on which came first (docs/architecture.md "Time and lockstep").
  void onRange(const sensor_msgs::Range::ConstPtr& msg) {
    if (!std::isfinite(msg->range)) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (waiting_ranges_.size() >= kMaxWaitingRanges) waiting_ranges_.pop_front();  // no IMU: the oldest goes
    waiting_ranges_.push_back(fusion::RangeSample{msg->header.stamp.toSec(), msg->range});
  }

  void takeRangesBefore(double t) {
    while (!waiting_ranges_.empty() && waiting_ranges_.front().t < t) {
      fuser_.addRange(waiting_ranges_.front());
      waiting_ranges_.pop_front();
    }
  }

  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    fuser_.reset();
    takeCoreOutput();
    res.success = true;
    res.message = "position fuser reset; waiting for the VO to re-initialise";
    return true;
  }

  // IMU watchdog and the vo/reset service call, outside the data callbacks (the call blocks).
  void onTimer(const ros::TimerEvent&) {
    bool call_reset = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // Silence on both clocks (ros_nodes::StreamSilence: a paused bag or a late /clock is no
      // IMU failure).
      const double silence = imu_silence_.silence();
      if (imu_silence_.heardYet() && silence > imu_timeout_ && !imu_silent_reported_) {
        imu_silent_reported_ = true;
        fuser_.reportImuTimeout(silence);
        ROS_WARN("position_fuser: no imu/data for %.2f s", silence);
        // Stamped with the last IMU sample, not now: /fusion/state is the lockstep
        // simulator's acknowledgement, and a later stamp would let it run ahead unprocessed.
        publishState(last_arrival_stamp_);
      }
      takeCoreOutput();
      call_reset = std::exchange(vo_reset_by_service_, false);
    }
    if (!call_reset) return;
    std_srvs::Trigger srv;
    if (vo_reset_client_.exists() && vo_reset_client_.call(srv) && srv.response.success) {
      ROS_INFO("position_fuser: vo/reset called");
    } else {
      ROS_WARN_THROTTLE(5.0, "position_fuser: vo/reset unavailable or failed; waiting for the VO");
    }
  }

  // Takes what the core produced for the node after an input: its log messages and a vo/reset
  // request, sent stamped with the last IMU sample in (a request the data callbacks raise gets
  // the stamp of the sample it was decided at, the same in every lockstep run).
  void takeCoreOutput() {
    for (const auto& m : fuser_.takeLogMessages()) ROS_WARN_STREAM("position_fuser: " << m);
    if (!fuser_.takeVoResetRequest()) return;
    if (vo_reset_pub_.getNumSubscribers() == 0) {
      vo_reset_by_service_ = true;
      return;
    }
    std_msgs::HeaderPtr request(new std_msgs::Header);
    request->stamp = last_arrival_stamp_;
    request->frame_id = name_;
    vo_reset_pub_.publish(request);
    ROS_INFO("position_fuser: vo/reset_request sent: a new map from the first frame after %.3f s",
             request->stamp.toSec());
  }

  // The node's own rejects, as the core's: logged the first time of a kind, then counted
  // (FusionState.bad_input_count).
  void reject(const std::string& kind, const std::string& detail) {
    if (node_rejects_.reject(kind)) {
      ROS_WARN_STREAM("position_fuser: dropped input (" << kind << "): " << detail << "; further ones are only counted");
    }
  }

  void publishOdom() {
    const FuserOutput out = fuser_.output();
    if (!out.valid) return;
    if (!out.p_ES.allFinite() || !out.v_ES.allFinite() || !out.cov_p.allFinite() || !out.cov_v.allFinite()) {
      reject("non_finite_output", "non-finite estimate not published");
      return;
    }
    nav_msgs::OdometryPtr odom_ptr(new nav_msgs::Odometry);
    nav_msgs::Odometry& odom = *odom_ptr;
    odom.header.stamp = last_imu_->header.stamp;
    odom.header.frame_id = world_frame_;
    odom.child_frame_id = base_frame_;
    odom.pose.pose = toPoseMsg(out.p_ES, out.q_ES);
    const bool imu_has_orientation_cov = last_imu_->orientation_covariance[0] > 0.0;
    const bool imu_has_rate_cov = last_imu_->angular_velocity_covariance[0] > 0.0;
    setCovarianceBlock(odom.pose.covariance, out.cov_p);
    setCovarianceBlock(odom.pose.covariance,
                       imu_has_orientation_cov ? covarianceBlock(last_imu_->orientation_covariance)
                                               : diagonalCovariance(orientation_std_),
                       3);
    // REP-105: the twist is expressed in child_frame_id (base_link).
    const Eigen::Matrix3d R_ES = out.q_ES.toRotationMatrix();
    const Eigen::Vector3d v_S = R_ES.transpose() * out.v_ES;
    const Eigen::Matrix3d cov_v_S = R_ES.transpose() * out.cov_v * R_ES;
    odom.twist.twist.linear = toVector3Msg(v_S);
    odom.twist.twist.angular = last_imu_->angular_velocity;
    setCovarianceBlock(odom.twist.covariance, cov_v_S);
    setCovarianceBlock(odom.twist.covariance,
                       imu_has_rate_cov ? covarianceBlock(last_imu_->angular_velocity_covariance)
                                        : diagonalCovariance(angular_velocity_std_),
                       3);
    odom_pub_.publish(odom_ptr);

    if (publish_tf_) {
      geometry_msgs::TransformStamped tf;
      tf.header = odom.header;
      tf.child_frame_id = base_frame_;
      tf.transform = toTransformMsg(odom.pose.pose);
      tf_broadcaster_.sendTransform(tf);
    }
  }

  void publishState(const ros::Time& stamp) {
    const FuserStatus s = fuser_.status();
    monoquad::FusionStatePtr msg_ptr(new monoquad::FusionState);
    monoquad::FusionState& msg = *msg_ptr;
    msg.header.stamp = stamp;
    msg.header.frame_id = world_frame_;
    msg.phase = static_cast<std::uint8_t>(s.phase);
    const bool finite = std::isfinite(s.scale) && std::isfinite(s.scale_variance) && s.accel_bias.allFinite() &&
                        std::isfinite(s.position_std);
    msg.scale = finite ? s.scale : 0.0;
    msg.scale_variance = finite ? s.scale_variance : 0.0;
    msg.accel_bias = toVector3Msg(finite ? s.accel_bias : Eigen::Vector3d(Eigen::Vector3d::Zero()));
    msg.position_std = finite ? s.position_std : 0.0;
    msg.time_since_vo = s.time_since_vo;
    msg.vo_latency = s.vo_latency;
    msg.origin_reset_count = s.origin_reset_count;
    msg.vo_rejected_count = s.vo_rejected_count;
    msg.bad_input_count = s.bad_input_count + static_cast<std::uint32_t>(node_rejects_.total());
    msg.phase_reason = s.phase_reason;
    msg.scale_rel_std = finite && std::isfinite(s.scale_rel_std) ? s.scale_rel_std : 0.0;
    msg.scale_rel_std_needed = s.scale_rel_std_needed;
    msg.mean_vision_nis = s.mean_vision_nis;
    msg.max_mean_nis = s.max_mean_nis;
    msg.converged_for = s.converged_for;
    msg.last_vision_nis = s.last_vision_nis;
    msg.vo_softened_count = s.vo_softened_count;
    msg.consecutive_good_vo = static_cast<std::uint32_t>(s.consecutive_good_vo);
    msg.init_good_count = static_cast<std::uint32_t>(s.init_good_count);
    msg.vo_stage = static_cast<std::uint8_t>(s.vo_stage);
    msg.scale_handed_over = s.scale_handed_over;
    msg.handover_count = s.handover_count;
    msg.flow_healthy = s.flow_healthy;
    msg.flow_bridging = s.flow_bridging;
    msg.scale_converged = s.scale_converged;
    msg.flow_applied_count = s.flow_applied_count;
    msg.flow_rejected_count = s.flow_rejected_count;
    msg.range_applied_count = s.range_applied_count;
    msg.last_flow_nis = s.last_flow_nis;
    state_pub_.publish(msg_ptr);
  }

  OwnThread timer_thread_;  // first: destroyed after everything its timer uses
  ros::NodeHandle nh_;
  std::string name_;
  NodeDiagnostics diagnostics_;
  std::mutex mutex_;
  fusion::PositionFuser fuser_;
  common::RejectCounter node_rejects_;
  bool use_vo_covariance_ = false;
  double imu_timeout_ = 0.2;
  ros::Time last_arrival_stamp_;  // stamp of the newest /imu/data received
  bool publish_tf_ = true;
  std::string world_frame_, base_frame_, vision_frame_;
  double orientation_std_ = 0.01, angular_velocity_std_ = 0.005;
  ros_nodes::StreamSilence imu_silence_;
  bool imu_silent_reported_ = false;
  sensor_msgs::ImuConstPtr last_imu_;  // the last one integrated
  static constexpr std::size_t kMaxWaitingRanges = 50;
  std::deque<fusion::RangeSample> waiting_ranges_;  // range readings waiting for an IMU sample after them
  double flow_apply_delay_ = 0.0;  // [s] 0: flow samples handed to the fuser on arrival
  static constexpr std::size_t kMaxWaitingFlow = 100;
  static constexpr double kSameStamp = 1e-6;  // [s] stamps this close are the same sample
  std::deque<fusion::FlowSample> waiting_flow_;  // flow samples waiting for their IMU sample
  double vo_apply_delay_ = 0.0;  // [s] 0: VO poses and statuses handed to the fuser on arrival
  static constexpr std::size_t kMaxWaitingVo = 50;
  std::deque<fusion::VoSample> waiting_vo_;
  std::deque<monoquad::VoStatus::ConstPtr> waiting_vo_status_;

  ros::Publisher odom_pub_, state_pub_;
  ros::Subscriber imu_sub_, vo_sub_, status_sub_, flow_sub_, range_sub_;
  ros::ServiceServer reset_srv_;
  ros::Publisher vo_reset_pub_;
  ros::ServiceClient vo_reset_client_;
  bool vo_reset_by_service_ = false;  // the VO does not listen on vo/reset_request: the timer calls vo/reset
  ros::Timer timer_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
};

}  // namespace
}  // namespace ros_nodes
}  // namespace monoquad

MONOQUAD_NODE(monoquad::ros_nodes::PositionFuserNode, PositionFuserNodelet, "position_fuser")
