// mission: plays a setpoint script (config/missions/<scenario>.yaml, core
// monoquad_control SetpointScript) relative to the point where the controller reached
// POSITION_HOLD. /setpoint at `rate`, clocked by /odom stamps.
// The script pauses while the controller is not holding or tracking (estimate lost) and
// re-anchors on the controller's hold point when it resumes, also after an origin reset.
// Lockstep (docs/architecture.md "Time and lockstep"): while a controller publishes
// motor_command, the mission ticks on it: at the command stamped t_k it consumes the /odom and
// controller/status stamped before t_k (published in earlier ticks, so already here whatever
// the machine's load), in stamp order, publishes what they give, and acknowledges t_k on
// lockstep/ack. Without a controller it consumes every input as it arrives.
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include "monoquad/ControllerStatus.h"
#include "monoquad/MotorCommand.h"
#include "monoquad/PositionTarget.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/common/rotation.h"
#include "monoquad/common/stamp_guard.h"
#include "monoquad/control/setpoint_script.h"
#include "monoquad/ros/lockstep.h"
#include "monoquad/ros/node.h"
#include "monoquad/ros/node_diagnostics.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/ros_params.h"

namespace monoquad {
namespace {

class MissionNode {
 public:
  explicit MissionNode(const ros_nodes::NodeContext& context) : nh_(context.nh), diagnostics_(context) {
    ros_nodes::RosParamSource source(context.pnh);
    common::ParamReader reader(source);
    const std::string path = reader.getString("mission_file", ros_nodes::packageFile("config/missions/hover.yaml"));
    period_ = 1.0 / reader.getDouble("rate", 50.0, common::Range::closed(1.0, 400.0));
    world_frame_ = reader.requireString("frames/world");
    // With the active-SLAM planner running, the script's points go to it as goals.
    goal_output_ = reader.getBool("goal_output", false);
    ros_nodes::printParams(reader, context.name);
    auto file = common::YamlParamSource::fromFile(path);
    common::ParamReader script_reader(file);
    script_ = control::SetpointScript::load(script_reader);
    ROS_INFO_STREAM("mission: script '" << script_.name() << "' from " << path << ", "
                                        << script_.duration() << " s after " << script_.startDelay()
                                        << " s in POSITION_HOLD\n" << script_reader.summary());

    if (goal_output_) {
      goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("goal", 10);
    } else {
      setpoint_pub_ = nh_.advertise<PositionTarget>("setpoint", 10);
    }
    status_pub_ = nh_.advertise<std_msgs::String>("mission/status", 1, true);
    lockstep_ = std::make_unique<ros_nodes::LockstepAck>(nh_, true, context.name);
    const auto hints = ros::TransportHints().tcpNoDelay();
    status_sub_ = nh_.subscribe("controller/status", 100, &MissionNode::onStatus, this, hints);
    odom_sub_ = nh_.subscribe("odom", 400, &MissionNode::onOdom, this, hints);
    tick_sub_ = nh_.subscribe("motor_command", 100, &MissionNode::onTick, this, hints);
    setPhase(Phase::kWaiting);
  }

 private:
  enum class Phase { kWaiting, kDelay, kRunning, kPaused, kFinished };
  static constexpr double kMaxScriptStep = 0.1;  // [s] script time per /odom at most
  static constexpr double kSameStamp = 1e-9;      // [s] stamps closer than this are one tick
  static const char* phaseName(Phase p) {
    switch (p) {
      case Phase::kWaiting: return "waiting";
      case Phase::kDelay: return "delay";
      case Phase::kRunning: return "running";
      case Phase::kPaused: return "paused";
      case Phase::kFinished: return "finished";
    }
    return "";
  }

  void reject(const std::string& kind) {
    if (rejects_.reject(kind)) ROS_WARN_STREAM("mission: dropped " << odom_sub_.getTopic() << " (" << kind << "); further ones are counted");
  }

  void setPhase(Phase p) {
    phase_ = p;
    std_msgs::String m;
    m.data = std::string(phaseName(p)) + " " + script_.name();
    status_pub_.publish(m);
    ROS_INFO_STREAM("mission: " << m.data);
  }

  void onStatus(const ControllerStatus::ConstPtr& msg) {
    statuses_.push_back(msg);
    if (tick_sub_.getNumPublishers() == 0) consumeBefore(std::numeric_limits<double>::infinity());
  }

  void onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
    odoms_.push_back(msg);
    if (tick_sub_.getNumPublishers() == 0) consumeBefore(std::numeric_limits<double>::infinity());
  }

  void onTick(const MotorCommand::ConstPtr& msg) {
    if (!lockstep_->accept(msg->header.stamp)) return;
    consumeBefore(msg->header.stamp.toSec() - kSameStamp);
    lockstep_->ack(msg->header.stamp);
  }

  // Applies the queued inputs stamped before t in stamp order (a status before an /odom of the
  // same stamp: the controller decided on that sample before the estimate of it existed).
  void consumeBefore(double t) {
    while (true) {
      const bool status_ready = !statuses_.empty() && statuses_.front()->header.stamp.toSec() < t;
      const bool odom_ready = !odoms_.empty() && odoms_.front()->header.stamp.toSec() < t;
      if (!status_ready && !odom_ready) return;
      if (status_ready && (!odom_ready || statuses_.front()->header.stamp <= odoms_.front()->header.stamp)) {
        applyStatus(*statuses_.front());
        statuses_.pop_front();
      } else {
        applyOdom(*odoms_.front());
        odoms_.pop_front();
      }
    }
  }

  void applyStatus(const ControllerStatus& msg) {
    status_ = msg;
    have_status_ = true;
    if (msg.origin_reset_count != origin_count_) {
      origin_count_ = msg.origin_reset_count;
      if (phase_ == Phase::kRunning) setPhase(Phase::kPaused);  // re-anchor in the new frame
    }
  }

  // The controller's setpoint in use: p - (p - p*).
  Eigen::Vector3d controllerSetpoint() const {
    return p_odom_ - ros_conv::toEigen(status_.position_error);
  }

  void applyOdom(const nav_msgs::Odometry& msg) {
    const double t = msg.header.stamp.toSec();
    const auto& p = msg.pose.pose.position;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return reject("odom_not_finite");
    if (t <= t_odom_) return reject("odom_stamp_not_increasing");
    if (have_odom_ && !odom_jump_.accept(t_odom_, t)) return reject("odom_time_jump");
    // A starved mission (lockstep runs the clock at the controller's pace, not ours) slows
    // the script down instead of jumping it forward.
    const double dt = have_odom_ ? std::min(t - t_odom_, kMaxScriptStep) : 0.0;
    t_odom_ = t;
    have_odom_ = true;
    p_odom_ = ros_conv::toEigen(p);
    if (!have_status_) return;
    const bool holding = status_.state == ControllerStatus::STATE_POSITION_HOLD;
    const bool flying = holding || status_.state == ControllerStatus::STATE_TRACKING;

    switch (phase_) {
      case Phase::kWaiting:
        if (holding) {
          heading_ = common::yawOf(common::quatToRotation(ros_conv::toQuat(msg.pose.pose.orientation)));
          anchor_ = controllerSetpoint();
          delay_left_ = script_.startDelay();
          setPhase(Phase::kDelay);
        }
        return;
      case Phase::kDelay:
        if (!holding) return;
        delay_left_ -= dt;
        if (delay_left_ > 0.0) return;
        script_t_ = 0.0;
        next_publish_ = t;
        setPhase(Phase::kRunning);
        break;
      case Phase::kPaused:
        if (!holding) return;
        anchor_ = controllerSetpoint() - script_.at(script_t_).p_E;
        next_publish_ = t;
        setPhase(Phase::kRunning);
        break;
      case Phase::kRunning:
        if (!flying) {
          setPhase(Phase::kPaused);
          return;
        }
        script_t_ += dt;
        break;
      case Phase::kFinished:
        return;
    }
    if (t + 1e-9 < next_publish_) return;
    next_publish_ += period_;
    if (next_publish_ < t) next_publish_ = t + period_;
    publish(msg.header.stamp);
    if (script_t_ >= script_.duration()) setPhase(Phase::kFinished);
  }

  void publish(const ros::Time& stamp) {
    const control::PositionSetpoint s = script_.at(std::min(script_t_, script_.duration()));
    if (goal_output_) {
      geometry_msgs::PoseStamped g;
      g.header.stamp = stamp;
      g.header.frame_id = world_frame_;
      g.pose.position = ros_conv::toPointMsg(anchor_ + s.p_E);
      g.pose.orientation = ros_conv::toQuatMsg(
          Eigen::Quaterniond(Eigen::AngleAxisd(heading_ + s.heading, Eigen::Vector3d::UnitZ())));
      goal_pub_.publish(g);
      return;
    }
    PositionTarget m;
    // Stamp of the /odom this setpoint was computed from: the controller moves setpoints
    // stamped before an origin reset into the new frame.
    m.header.stamp = stamp;
    m.header.frame_id = world_frame_;
    m.position = ros_conv::toPointMsg(anchor_ + s.p_E);
    m.velocity = ros_conv::toVector3Msg(s.v_E);
    m.acceleration = ros_conv::toVector3Msg(s.a_E);
    m.heading = heading_ + s.heading;
    m.heading_rate = 0.0;
    setpoint_pub_.publish(m);
  }

  ros::NodeHandle nh_;
  ros_nodes::NodeDiagnostics diagnostics_;
  control::SetpointScript script_;
  ros::Publisher setpoint_pub_, goal_pub_, status_pub_;
  std::unique_ptr<ros_nodes::LockstepAck> lockstep_;
  bool goal_output_ = false;
  ros::Subscriber status_sub_, odom_sub_, tick_sub_;
  std::deque<ControllerStatus::ConstPtr> statuses_;
  std::deque<nav_msgs::Odometry::ConstPtr> odoms_;
  common::RejectCounter rejects_;
  Phase phase_ = Phase::kWaiting;
  ControllerStatus status_;
  bool have_status_ = false;
  uint32_t origin_count_ = 0;
  bool have_odom_ = false;
  double t_odom_ = -1e9;
  common::ForwardJumpGuard odom_jump_;  // one far-future stamp must not lock odom out
  Eigen::Vector3d p_odom_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();
  double heading_ = 0.0;
  double delay_left_ = 0.0;
  double script_t_ = 0.0;
  double next_publish_ = 0.0;
  double period_ = 0.02;
  std::string world_frame_;
};

}  // namespace
}  // namespace monoquad

MONOQUAD_NODE(monoquad::MissionNode, MissionNodelet, "mission")
