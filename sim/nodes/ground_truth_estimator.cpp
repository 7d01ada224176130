// ground_truth_estimator: the estimator chain (attitude_filter + position_fuser) replaced by the
// simulator's truth behind the same topics (estimator:=ground_truth). For each imu/data_raw
// sample: imu/data (true orientation, the raw gyro and accel, same stamp), odom and TF
// world -> base_link (truth at that stamp), fusion/state (healthy, scale 1). Relative names;
// frame ids from the parameters frames/world and frames/body.
#include <cmath>
#include <map>

#include <ros/ros.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <tf2_ros/transform_broadcaster.h>

#include "monoquad/FusionState.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/ros_params.h"

namespace monoquad {
namespace {

bool finite(const geometry_msgs::Vector3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

class GroundTruthEstimator {
 public:
  GroundTruthEstimator() {
    ros::NodeHandle pnh("~");
    ros_nodes::RosParamSource source(pnh);
    common::ParamReader reader(source);
    world_frame_ = reader.requireString("frames/world");
    body_frame_ = reader.requireString("frames/body");
    ros_nodes::printParams(reader);
    imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data", 100);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 100);
    state_pub_ = nh_.advertise<FusionState>("fusion/state", 10);
    const auto hints = ros::TransportHints().tcpNoDelay();
    imu_sub_ = nh_.subscribe("imu/data_raw", 100, &GroundTruthEstimator::onImu, this, hints);
    truth_sub_ = nh_.subscribe("ground_truth/odom", 100, &GroundTruthEstimator::onTruth, this, hints);
  }

 private:
  // quad_sim publishes both at the IMU stamp; either may arrive first, so both wait by stamp.
  void onImu(const sensor_msgs::Imu::ConstPtr& msg) {
    const double t = msg->header.stamp.toSec();
    if (!finite(msg->angular_velocity) || !finite(msg->linear_acceleration)) return reject("imu_not_finite");
    if (t <= last_published_) return reject("imu_stamp_not_increasing");
    imu_[t] = msg;
    if (imu_.size() > kMaxPending) imu_.erase(imu_.begin());
    match(t);
  }
  void onTruth(const nav_msgs::Odometry::ConstPtr& msg) {
    const double t = msg->header.stamp.toSec();
    if (t <= last_published_) return;
    truth_[t] = msg;
    if (truth_.size() > kMaxPending) truth_.erase(truth_.begin());
    match(t);
  }
  void reject(const std::string& kind) {
    if (rejects_.reject(kind)) ROS_WARN_STREAM("ground_truth_estimator: dropped /imu/data_raw (" << kind << "), counted");
  }

  void match(double t) {
    auto imu = imu_.find(t);
    auto truth = truth_.find(t);
    if (imu == imu_.end() || truth == truth_.end()) return;
    publish(*imu->second, *truth->second);
    last_published_ = t;
    imu_.erase(imu_.begin(), std::next(imu));
    truth_.erase(truth_.begin(), std::next(truth));
  }

  void publish(const sensor_msgs::Imu& raw, const nav_msgs::Odometry& truth) {
    sensor_msgs::Imu imu = raw;
    imu.orientation = truth.pose.pose.orientation;
    imu.orientation_covariance = {};
    imu_pub_.publish(imu);

    nav_msgs::Odometry odom = truth;
    odom.header.frame_id = world_frame_;
    odom.child_frame_id = body_frame_;
    odom_pub_.publish(odom);

    geometry_msgs::TransformStamped tf;
    tf.header = odom.header;
    tf.child_frame_id = body_frame_;
    tf.transform = ros_conv::toTransformMsg(odom.pose.pose);
    tf_.sendTransform(tf);

    FusionState state;
    state.header.stamp = raw.header.stamp;
    state.phase = FusionState::PHASE_HEALTHY;
    state.scale = 1.0;
    state.bad_input_count = rejects_.total();
    state_pub_.publish(state);
  }

  static constexpr std::size_t kMaxPending = 400;  // 1 s of unmatched samples at most
  ros::NodeHandle nh_;
  std::string world_frame_, body_frame_;
  ros::Publisher imu_pub_, odom_pub_, state_pub_;
  ros::Subscriber imu_sub_, truth_sub_;
  tf2_ros::TransformBroadcaster tf_;
  std::map<double, sensor_msgs::Imu::ConstPtr> imu_;
  std::map<double, nav_msgs::Odometry::ConstPtr> truth_;
  double last_published_ = -INFINITY;
  common::RejectCounter rejects_;
};

int body() {
  GroundTruthEstimator node;
  ros::spin();
  return 0;
}

}  // namespace
}  // namespace monoquad

int main(int argc, char** argv) {
  return monoquad::ros_nodes::runNode("ground_truth_estimator", argc, argv, &monoquad::body);
}
