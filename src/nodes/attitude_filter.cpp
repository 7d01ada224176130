// attitude_filter node: /imu/data_raw (+ /vo/pose heading, /vo/status resets) in, /imu/data
// out, one message per raw sample with the raw sample's stamp (the lockstep simulator relies
// on it). The filter itself is monoquad::attitude::AttitudeFilter. A plain node or a nodelet
// (ros/node.h); the output goes out as a shared pointer (no copy to the nodelets beside it).
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <tf2_ros/transform_broadcaster.h>

#include "monoquad/VoStatus.h"
#include "monoquad/attitude/attitude_filter.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/ros/node.h"
#include "monoquad/ros/node_diagnostics.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/ros_params.h"

namespace monoquad {
namespace ros_nodes {
namespace {

using attitude::AttitudeFilter;

constexpr double kNoEstimate = -1.0;  // sensor_msgs/Imu covariance[0]: disregard the field
using namespace ros_conv;

class AttitudeFilterNode {
 public:
  explicit AttitudeFilterNode(const NodeContext& context)
      : name_(context.name), filter_(loadParams(context)), diagnostics_(context) {
    ros::NodeHandle nh = context.nh;
    imu_pub_ = nh.advertise<sensor_msgs::Imu>("imu/data", 400);
    imu_sub_ = nh.subscribe("imu/data_raw", 400, &AttitudeFilterNode::onImu, this,
                            ros::TransportHints().tcpNoDelay());
    vo_sub_ = nh.subscribe("vo/pose", 40, &AttitudeFilterNode::onVoPose, this);
    vo_status_sub_ = nh.subscribe("vo/status", 40, &AttitudeFilterNode::onVoStatus, this);
    diagnostics_.updater().add("attitude", this, &AttitudeFilterNode::diagnose);
  }

 private:
  attitude::AttitudeParams loadParams(const NodeContext& context) {
    RosParamSource source(context.pnh);
    common::ParamReader reader(source);
    const attitude::AttitudeParams params = attitude::loadAttitudeParams(reader);
    publish_tf_ = reader.getBool("publish_tf", false);
    world_frame_ = reader.getString("world_frame", "world");
    // Not base_link: the position fuser owns world -> base_link.
    tf_child_frame_ = reader.getString("tf_child_frame", "base_link_attitude");
    printParams(reader, name_);
    return params;
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& raw) {
    const double t = raw->header.stamp.toSec();
    const Eigen::Vector3d gyro = toEigen(raw->angular_velocity);
    const Eigen::Vector3d accel = toEigen(raw->linear_acceleration);
    const auto result = filter_.addImu(t, gyro, accel);
    logNewRejects();
    if (result == AttitudeFilter::ImuResult::kRejected) {
      // Bad values: one message per raw sample keeps the lockstep going, but marked as no
      // measurement (sensor_msgs/Imu: covariance[0] = -1, disregard the field), never the bad
      // sample and never the last output passed off as fresh; the controller's IMU failsafe
      // counts these. Duplicates and backwards stamps get no message.
      if (last_output_ && raw->header.stamp > last_published_) {
        sensor_msgs::ImuPtr marked(new sensor_msgs::Imu(*last_output_));
        marked->header.stamp = raw->header.stamp;
        last_published_ = raw->header.stamp;
        marked->orientation_covariance[0] = kNoEstimate;
        marked->angular_velocity_covariance[0] = kNoEstimate;
        marked->linear_acceleration_covariance[0] = kNoEstimate;
        imu_pub_.publish(marked);
      }
    } else {
      publish(*raw);
    }
    diagnostics_.updater().update();
  }

  void publish(const sensor_msgs::Imu& raw) {
    sensor_msgs::ImuPtr out(new sensor_msgs::Imu);
    out->header = raw.header;
    out->orientation = toQuatMsg(filter_.q_ES());
    setCovarianceBlock(out->orientation_covariance, filter_.orientationCovariance());
    out->angular_velocity = toVector3Msg(filter_.correctedRate_S());
    out->angular_velocity_covariance = raw.angular_velocity_covariance;
    out->linear_acceleration = raw.linear_acceleration;
    out->linear_acceleration_covariance = raw.linear_acceleration_covariance;
    imu_pub_.publish(out);  // never changed after this: the subscribers in the manager hold it
    last_output_ = out;
    last_published_ = out->header.stamp;
    if (publish_tf_) {
      geometry_msgs::TransformStamped tf;
      tf.header.stamp = raw.header.stamp;
      tf.header.frame_id = world_frame_;
      tf.child_frame_id = tf_child_frame_;
      tf.transform.rotation = out->orientation;
      tf_broadcaster_.sendTransform(tf);
    }
  }

  void onVoPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    filter_.addVision(msg->header.stamp.toSec(), toQuat(msg->pose.pose.orientation));
    logNewRejects();
  }

  void onVoStatus(const monoquad::VoStatus::ConstPtr& msg) {
    if (have_reset_count_ && msg->reset_count != reset_count_) {
      ROS_INFO_STREAM(name_ << ": VO reset " << msg->reset_count
                                                << ", re-learning the vision heading");
      filter_.notifyVisionReset();
    }
    reset_count_ = msg->reset_count;
    have_reset_count_ = true;
  }

  // The filter counts its rejects; the node logs the first of each kind once, by the
  // RejectCounter pattern on its own counter of the kinds seen.
  void logNewRejects() {
    if (filter_.rejects().total() == logged_total_) return;
    logged_total_ = filter_.rejects().total();
    for (const auto& kind : filter_.rejects().byKind()) {
      if (logged_kinds_.count(kind.first) == 0 && logged_kinds_.reject(kind.first)) {
        ROS_WARN_STREAM(name_ << ": dropping input (" << kind.first
                                                  << "), counted in /diagnostics");
      }
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    if (!filter_.initialised()) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no IMU sample yet");
    } else if (!filter_.converged()) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "converging");
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "converged");
    }
    const Eigen::Vector3d& b = filter_.gyroBias_S();
    stat.add("gyro_bias_x [rad/s]", b.x());
    stat.add("gyro_bias_y [rad/s]", b.y());
    stat.add("gyro_bias_z [rad/s]", b.z());
    stat.add("converged", filter_.converged());
    stat.add("starting_up", filter_.startingUp());
    stat.add("beta", filter_.currentBeta());
    stat.add("vision_aligned", filter_.visionAligned());
    stat.add("vision_updates", filter_.visionUpdates());
    stat.add("vision_alignments", filter_.visionAlignments());
    stat.add("vision_rate_updates", filter_.visionRateUpdates());
    stat.add("accel_rejected", filter_.accelRejected());
    stat.add("gaps_restarted", filter_.gapsRestarted());
    stat.add("reinitialisations", filter_.reinitialisations());
    stat.add("rejected_total", filter_.rejects().total());
    for (const auto& kind : filter_.rejects().byKind()) stat.add("rejected_" + kind.first, kind.second);
  }

  std::string name_;
  bool publish_tf_ = false;
  std::string world_frame_, tf_child_frame_;
  AttitudeFilter filter_;
  NodeDiagnostics diagnostics_;
  ros::Publisher imu_pub_;
  ros::Subscriber imu_sub_, vo_sub_, vo_status_sub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  sensor_msgs::ImuConstPtr last_output_;  // the last one published, none before the first
  ros::Time last_published_;
  std::uint32_t reset_count_ = 0;
  bool have_reset_count_ = false;
  std::uint64_t logged_total_ = 0;
  common::RejectCounter logged_kinds_;
};

}  // namespace
}  // namespace ros_nodes
}  // namespace monoquad

MONOQUAD_NODE(monoquad::ros_nodes::AttitudeFilterNode, AttitudeFilterNodelet, "attitude_filter")
