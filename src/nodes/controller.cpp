// controller: the cascaded SE(3) controller and flight state machine (core:
// monoquad_control FlightController). One /motor_command per /imu/data sample, stamped with
// it, also while disarmed (the lockstep simulator waits for it). A watchdog sends the IMU
// failsafe's motors-off command when /imu/data stops altogether. The button and setpoints are
// taken only from the configured publishers, arming by service only through its confirmation
// and rate limit (control/arming.h, docs/security.md). A plain node or a nodelet (ros/node.h).
#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <optional>

#include <boost/thread/recursive_mutex.hpp>

#include <dynamic_reconfigure/server.h>
#include <nav_msgs/Odometry.h>
#include <ros/names.h>
#include <ros/ros.h>
#include <sensor_msgs/BatteryState.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Bool.h>

#include "monoquad/Arm.h"
#include "monoquad/ControllerConfig.h"
#include "monoquad/ControllerDebug.h"
#include "monoquad/ControllerStatus.h"
#include "monoquad/FusionState.h"
#include "monoquad/VoStatus.h"
#include "monoquad/MotorCommand.h"
#include "monoquad/PositionTarget.h"
#include "monoquad/common/stamp_guard.h"
#include "monoquad/control/arming.h"
#include "monoquad/control/flight_controller.h"
#include "monoquad/ros/node.h"
#include "monoquad/ros/node_diagnostics.h"
#include "monoquad/ros/power_state.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/ros_params.h"
#include "monoquad/ros/stream_silence.h"

namespace monoquad {
namespace {

using control::FlightController;
using control::FlightState;
using control::LedPattern;

// The core's enums are sent as the message's numbers.
constexpr bool sameState(FlightState s, unsigned msg_value) { return static_cast<unsigned>(s) == msg_value; }
static_assert(sameState(FlightState::kDisarmed, ControllerStatus::STATE_DISARMED) &&
                  sameState(FlightState::kArmed, ControllerStatus::STATE_ARMED) &&
                  sameState(FlightState::kLaunch, ControllerStatus::STATE_LAUNCH) &&
                  sameState(FlightState::kPositionHold, ControllerStatus::STATE_POSITION_HOLD) &&
                  sameState(FlightState::kTracking, ControllerStatus::STATE_TRACKING) &&
                  sameState(FlightState::kOpenLoopHover, ControllerStatus::STATE_OPEN_LOOP_HOVER) &&
                  sameState(FlightState::kLanding, ControllerStatus::STATE_LANDING),
              "control::FlightState must match monoquad/ControllerStatus STATE_*");
constexpr bool sameLed(LedPattern l, unsigned msg_value) { return static_cast<unsigned>(l) == msg_value; }
static_assert(sameLed(LedPattern::kOff, ControllerStatus::LED_OFF) && sameLed(LedPattern::kSolid, ControllerStatus::LED_SOLID) &&
                  sameLed(LedPattern::kSlowBlink, ControllerStatus::LED_SLOW_BLINK) &&
                  sameLed(LedPattern::kFastBlink, ControllerStatus::LED_FAST_BLINK) &&
                  sameLed(LedPattern::kDoubleBlink, ControllerStatus::LED_DOUBLE_BLINK),
              "control::LedPattern must match monoquad/ControllerStatus LED_*");

using ros_conv::toEigen;
using ros_conv::toQuat;
using ros_conv::toQuatMsg;
using ros_conv::toVector3Msg;

constexpr double kSameStamp = 1e-9;  // [s] stamps closer than this belong to one IMU sample
constexpr std::size_t kMaxPendingEstimates = 400;  // 1 s of odom / fusion/state at most

class ControllerNode {
 public:
  explicit ControllerNode(const ros_nodes::NodeContext& context)
      : nh_(context.nh), pnh_(context.pnh), diagnostics_(context) {
    ros_nodes::RosParamSource source(pnh_);
    common::ParamReader reader(source);
    const control::ControllerParams params = control::loadControllerParams(reader);
    const common::Airframe airframe = ros_nodes::loadAirframeParams(reader);
    status_period_ = 1.0 / reader.getDouble("status_rate", 20.0, common::Range::closed(1.0, 400.0));
    debug_every_ = reader.getInt("debug_decimation", 4, common::Range::closed(0, 400));
    expect_power_ = reader.getBool("power/expect_state", true);
    world_frame_ = reader.getString("frames/world", "world");
    body_frame_ = reader.getString("frames/body", "base_link");
    const control::ArmingParams arming = control::loadArmingParams(reader);
    ros_nodes::printParams(reader, context.name);
    button_publishers_ = allowList(arming.button_publishers, std::nullopt);
    // Nodelets loaded into the same manager (the active planner) publish under its name.
    setpoint_publishers_ = allowList(arming.setpoint_publishers, context.cpu_scope == ros_nodes::CpuScope::kManager
                                                                     ? std::optional<std::string>(ros::this_node::getName())
                                                                     : std::nullopt);
    arm_gate_.emplace(arming.service);
    controller_ = std::make_unique<FlightController>(params, airframe);
    imu_timeout_ = params.imu_timeout;

    motor_pub_ = nh_.advertise<MotorCommand>("motor_command", 10);
    status_pub_ = nh_.advertise<ControllerStatus>("controller/status", 10, true);
    debug_pub_ = nh_.advertise<ControllerDebug>("controller/debug", 10);
    const auto hints = ros::TransportHints().tcpNoDelay();
    imu_sub_ = nh_.subscribe("imu/data", 20, &ControllerNode::onImu, this, hints);
    odom_sub_ = nh_.subscribe("odom", 20, &ControllerNode::onOdom, this, hints);
    setpoint_sub_ = nh_.subscribe("setpoint", 10, &ControllerNode::onSetpoint, this, hints);
    fusion_sub_ = nh_.subscribe("fusion/state", 10, &ControllerNode::onFusion, this, hints);
    button_sub_ = nh_.subscribe("button", 10, &ControllerNode::onButton, this, hints);
    power_sub_ = nh_.subscribe("power/state", 10, &ControllerNode::onPower, this, hints);
    arm_service_ = pnh_.advertiseService("arm", &ControllerNode::onArm, this);
    diagnostics_.updater().add("power", this, &ControllerNode::powerDiagnostics);
    // Wall timer: it must run when the ROS clock stops as well (a simulator or bag that stalls).
    watchdog_ = nh_.createWallTimer(ros::WallDuration(imu_timeout_ / kWatchdogTicksPerTimeout),
                                    &ControllerNode::onWatchdog, this);

    // dynamic_reconfigure starts from the YAML gains, not from the .cfg defaults.
    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<ControllerConfig>>(reconfigure_mutex_, pnh_);
    reconfigure_->updateConfig(toConfig(params));
    reconfigure_->setCallback([this](ControllerConfig& c, uint32_t) { onReconfigure(c); });
  }

 private:
  // Each gain vector with its dynamic_reconfigure fields (x = y, z).
  template <typename F>
  static void forEachGain(control::AttitudeGains& a, control::PositionGains& p, F f) {
    f(a.k_p, &ControllerConfig::att_kp_xy, &ControllerConfig::att_kp_z);
    f(a.k_d, &ControllerConfig::att_kd_xy, &ControllerConfig::att_kd_z);
    f(p.k_i, &ControllerConfig::pos_ki_xy, &ControllerConfig::pos_ki_z);
    f(p.k_p, &ControllerConfig::pos_kp_xy, &ControllerConfig::pos_kp_z);
    f(p.k_a, &ControllerConfig::pos_ka_xy, &ControllerConfig::pos_ka_z);
    f(p.k_h, &ControllerConfig::pos_kh_xy, &ControllerConfig::pos_kh_z);
  }

  static ControllerConfig toConfig(control::ControllerParams p) {
    ControllerConfig c;
    forEachGain(p.attitude, p.position, [&](const Eigen::Vector3d& g, auto xy, auto z) {
      c.*xy = g.x();
      c.*z = g.z();
    });
    return c;
  }

  void onReconfigure(const ControllerConfig& c) {
    control::AttitudeGains a = controller_->params().attitude;
    control::PositionGains p = controller_->params().position;
    forEachGain(a, p, [&](Eigen::Vector3d& g, auto xy, auto z) { g = Eigen::Vector3d(c.*xy, c.*xy, c.*z); });
    controller_->setGains(a, p);
    ROS_INFO("controller: gains retuned (att k_p %.1f/%.1f k_d %.1f/%.1f, pos k_i %.2f/%.2f k_p %.2f/%.2f)",
             c.att_kp_xy, c.att_kp_z, c.att_kd_xy, c.att_kd_z, c.pos_ki_xy, c.pos_ki_z, c.pos_kp_xy, c.pos_kp_z);
  }

  // The names of a space-separated list resolved as node names are (relative ones in this
  // node's namespace), "*" kept; `own_process` added when given.
  control::PublisherAllowList allowList(const std::string& list, const std::optional<std::string>& own_process) const {
    std::vector<std::string> names;
    for (const std::string& n : control::PublisherAllowList::split(list)) {
      names.push_back(n == control::PublisherAllowList::kAnyPublisher ? n : ros::names::resolve(nh_.getNamespace(), n));
    }
    if (own_process) names.push_back(*own_process);
    return control::PublisherAllowList(std::move(names));
  }

  // A command input from a node not allowed to send it: refused, logged once, counted.
  bool allowed(const control::PublisherAllowList& list, const std::string& publisher, const ros::Subscriber& sub,
               const std::string& kind, const char* param) {
    if (list.allows(publisher)) return true;
    controller_->refuseInput(kind);
    if (!controller_->newRejectKind().empty()) {
      ROS_WARN("controller: refused %s from %s (not in %s); further ones are counted in %s (docs/security.md)",
               sub.getTopic().c_str(), publisher.c_str(), param, status_pub_.getTopic().c_str());
    }
    return false;
  }

  // The core's RejectCounter flags the first reject of each kind: logged once, then counted.
  void logReject(const ros::Subscriber& sub) {
    const std::string& kind = controller_->newRejectKind();
    if (!kind.empty()) {
      ROS_WARN("controller: dropped %s (%s); further ones are counted in %s", sub.getTopic().c_str(), kind.c_str(),
               status_pub_.getTopic().c_str());
    }
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& msg) {
    // The IMU clock moved: not a stall (a lone far-future stamp does not move it, or every
    // later sample would look like silence to the watchdog).
    if (msg->header.stamp > last_imu_stamp_ &&
        (last_imu_stamp_.isZero() || watchdog_jump_.accept(last_imu_stamp_.toSec(), msg->header.stamp.toSec()))) {
      last_imu_stamp_ = msg->header.stamp;
      imu_silence_.heard(msg->header.stamp);
    }
    control::ImuSample s;
    s.t = msg->header.stamp.toSec();
    s.q_ES = toQuat(msg->orientation);
    s.omega_S = toEigen(msg->angular_velocity);
    s.accel_S = toEigen(msg->linear_acceleration);
    s.valid = msg->orientation_covariance[0] >= 0.0;  // -1: the attitude filter had no new sample
    applyEstimatesBefore(s.t);
    applyPowerBefore(s.t);
    const control::MotorOutput out = controller_->step(s);
    logReject(imu_sub_);
    publishCommand(out, msg->header.stamp);  // the lockstep acknowledgement
    afterStep(msg->header.stamp);
  }

  // /imu/data silent (ros_nodes::StreamSilence): the controller decides, from the silence,
  // whether the failsafe holds the motors off.
  void onWatchdog(const ros::WallTimerEvent&) {
    if (last_imu_stamp_.isZero()) return;  // no IMU yet: the motors never ran
    const double silence = imu_silence_.silence();
    if (silence < imu_timeout_) return;
    const control::MotorOutput out = controller_->imuSilent(last_imu_stamp_.toSec() + silence);
    if (!controller_->status().imu_failsafe) return;
    publishCommand(out, ros::Time(out.t));
    afterStep(ros::Time(out.t));
  }

  void publishCommand(const control::MotorOutput& out, const ros::Time& stamp) {
    MotorCommandPtr cmd(new MotorCommand);
    cmd->header.stamp = stamp;
    cmd->header.frame_id = body_frame_;
    for (int i = 0; i < 4; ++i) cmd->delta[i] = out.delta[i];
    cmd->armed = out.armed;
    motor_pub_.publish(cmd);
  }

  void afterStep(const ros::Time& stamp) {
    const auto& st = controller_->status();
    if (st.imu_failsafes > failsafes_logged_) {
      failsafes_logged_ = st.imu_failsafes;
      ROS_ERROR("controller: IMU failsafe in %s: no valid %s for %.0f ms, motors off (docs/control.md)",
                control::stateName(last_state_), imu_sub_.getTopic().c_str(), 1e3 * imu_timeout_);
    }
    const bool changed = st.state != last_state_;
    if (changed) {
      ROS_INFO("controller: %s -> %s", control::stateName(last_state_), control::stateName(st.state));
      last_state_ = st.state;
    }
    const double t = stamp.toSec();
    if (changed || !last_status_ || t - *last_status_ >= status_period_ || t < *last_status_) {
      publishStatus(stamp);
      last_status_ = t;
    }
    if (debug_every_ > 0 && ++debug_count_ % debug_every_ == 0 && control::motorsOn(st.state)) {
      publishDebug(stamp);
    }
  }

  // The step for the IMU sample stamped t uses the odom and fusion/state stamped before t, in
  // the estimator's order (odom, then fusion/state, per sample). The estimator answers sample t
  // while this step runs, and on a loaded machine either may come first: by stamp, a lockstep
  // run does not depend on that race (docs/architecture.md "Time and lockstep").
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
    odoms_.push_back(msg);
    if (odoms_.size() > kMaxPendingEstimates) odoms_.pop_front();  // no IMU to apply them
  }
  void onFusion(const FusionState::ConstPtr& msg) {
    fusions_.push_back(msg);
    if (fusions_.size() > kMaxPendingEstimates) fusions_.pop_front();
  }

  void applyEstimatesBefore(double t) {
    auto before = [t](const auto& queue) { return !queue.empty() && queue.front()->header.stamp.toSec() < t - kSameStamp; };
    while (before(odoms_) || before(fusions_)) {
      if (before(odoms_) && (!before(fusions_) || odoms_.front()->header.stamp <= fusions_.front()->header.stamp)) {
        applyOdom(*odoms_.front());
        odoms_.pop_front();
      } else {
        applyFusion(*fusions_.front());
        fusions_.pop_front();
      }
    }
  }

  void applyOdom(const nav_msgs::Odometry& m) {
    control::Odometry o;
    o.t = m.header.stamp.toSec();
    o.p_ES = toEigen(m.pose.pose.position);
    o.q_ES = toQuat(m.pose.pose.orientation);
    o.v_S = toEigen(m.twist.twist.linear);  // child frame base_link
    controller_->setOdometry(o);
    logReject(odom_sub_);
  }

  // Refused from any other node in every state: one taken while disarmed would be flown after
  // the launch.
  void onSetpoint(const ros::MessageEvent<PositionTarget const>& event) {
    if (!allowed(setpoint_publishers_, event.getPublisherName(), setpoint_sub_, "setpoint_publisher_not_allowed",
                 "inputs/setpoint_publishers")) {
      return;
    }
    const PositionTarget::ConstPtr& msg = event.getConstMessage();
    control::SetpointInput in;
    in.t = msg->header.stamp.toSec();
    in.setpoint.p_E = toEigen(msg->position);
    in.setpoint.v_E = toEigen(msg->velocity);
    in.setpoint.a_E = toEigen(msg->acceleration);
    in.setpoint.heading = msg->heading;
    const auto clamped = controller_->status().clamped_setpoints;
    controller_->setSetpoint(in);
    logReject(setpoint_sub_);
    if (controller_->status().clamped_setpoints > clamped && !clamp_logged_) {
      clamp_logged_ = true;
      ROS_WARN("controller: %s outside the flight volume or speed limits, clamped (counted in %s)",
               setpoint_sub_.getTopic().c_str(), status_pub_.getTopic().c_str());
    }
  }

  void applyFusion(const FusionState& m) {
    control::FusionInput f;
    f.healthy = m.phase == FusionState::PHASE_HEALTHY;
    f.parallax_wanted = m.flow_bridging && m.vo_stage == VoStatus::STAGE_INITIALIZING;
    f.origin_reset_count = m.origin_reset_count;
    f.accel_bias_S = toEigen(m.accel_bias);
    controller_->setFusion(f);
    logReject(fusion_sub_);
  }

  // A change of the button's level is answered at once by a status that carries it: in the
  // lockstep, quad_sim waits for that status before the next IMU sample, so the press lands on
  // the same sample whatever the load (docs/architecture.md "Time and lockstep"). Another
  // node's button is refused and changes nothing, the handshake included.
  void onButton(const ros::MessageEvent<std_msgs::Bool const>& event) {
    if (!allowed(button_publishers_, event.getPublisherName(), button_sub_, "button_publisher_not_allowed",
                 "inputs/button_publishers")) {
      return;
    }
    const std_msgs::Bool::ConstPtr& msg = event.getConstMessage();
    if (msg->data == controller_->buttonPressed()) return;
    controller_->setButton(msg->data);
    publishStatus(last_imu_stamp_);
  }

  // ~arm (srv/Arm.srv): one short press, the next IMU step acts on it.
  bool onArm(Arm::Request& req, Arm::Response& res) {
    const auto state = controller_->state();
    const control::ArmDecision d = arm_gate_->request(ros::WallTime::now().toSec(), req.confirmation, state);
    res.accepted = d == control::ArmDecision::kAccepted;
    if (res.accepted) {
      controller_->requestArm();
      res.message = std::string("accepted in ") + control::stateName(state) + ": acts as one short button press";
      ROS_INFO("controller: %s accepted in %s", arm_service_.getService().c_str(), control::stateName(state));
    } else {
      res.message = control::armDecisionName(d);
      controller_->refuseInput("arm_request_refused");
      if (!controller_->newRejectKind().empty()) {
        ROS_WARN("controller: %s refused (%s); further refusals are counted in %s", arm_service_.getService().c_str(),
                 res.message.c_str(), status_pub_.getTopic().c_str());
      }
    }
    return true;
  }

  // power/state (ros/power_state.h), applied by stamp as the estimates are.
  void onPower(const sensor_msgs::BatteryState::ConstPtr& msg) {
    powers_.push_back(msg);
    if (powers_.size() > kMaxPendingEstimates) powers_.pop_front();
  }
  void applyPowerBefore(double t) {
    while (!powers_.empty() && powers_.front()->header.stamp.toSec() < t - kSameStamp) {
      const sensor_msgs::BatteryState& m = *powers_.front();
      control::PowerInput in;
      in.t = m.header.stamp.toSec();
      in.voltage = m.voltage;
      in.tethered = m.location.rfind(ros_conv::kTetherLocationPrefix, 0) == 0;
      in.supply_feeding = m.power_supply_status == sensor_msgs::BatteryState::POWER_SUPPLY_STATUS_CHARGING;
      powers_.pop_front();
      last_power_stamp_ = in.t;
      controller_->setPower(in);
      logReject(power_sub_);
      const auto& reason = controller_->power().landReason();
      if (reason && !land_logged_) {
        land_logged_ = true;
        ROS_WARN("controller: %s (bus %.2f V): landing", reason->c_str(), controller_->power().voltage().value_or(0.0));
      }
    }
  }
  // No power/state while the IMU runs: the vehicle flies without compensation or power
  // failsafes (docs/power.md).
  void powerDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    const double t = last_imu_stamp_.toSec();
    const bool missing = !last_power_stamp_ || t - *last_power_stamp_ > kPowerSilence;
    if (expect_power_ && !last_imu_stamp_.isZero() && missing) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no " + power_sub_.getTopic() + ": no voltage compensation, no low-battery landing");
      if (!power_missing_logged_) {
        power_missing_logged_ = true;
        ROS_WARN("controller: no %s for %.0f s: flying without voltage compensation and power failsafes",
                 power_sub_.getTopic().c_str(), kPowerSilence);
      }
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    }
    const auto v = controller_->power().voltage();
    stat.add("bus_voltage", v ? *v : std::nan(""));
    stat.add("land_requested", controller_->power().landRequested());
  }

  void publishStatus(const ros::Time& stamp) {
    const auto& st = controller_->status();
    ControllerStatusPtr msg(new ControllerStatus);
    ControllerStatus& m = *msg;
    m.header.stamp = stamp;
    m.header.frame_id = world_frame_;
    m.state = static_cast<uint8_t>(st.state);
    m.state_name = control::stateName(st.state);
    m.led_pattern = static_cast<uint8_t>(st.led);
    m.attitude_loop_engaged = st.attitude_loop;
    m.acceleration_loop_engaged = st.acceleration_loop;
    m.position_loop_engaged = st.position_loop;
    m.position_error = toVector3Msg(st.position_error_E);
    m.rejected_input_count = st.rejected_inputs;
    m.clamped_setpoint_count = st.clamped_setpoints;
    m.origin_reset_count = st.origin_resets;
    m.imu_failsafe = st.imu_failsafe;
    m.button_pressed = controller_->buttonPressed();
    status_pub_.publish(msg);
  }

  void publishDebug(const ros::Time& stamp) {
    const auto& d = controller_->debug();
    ControllerDebugPtr msg(new ControllerDebug);
    ControllerDebug& m = *msg;
    m.header.stamp = stamp;
    m.header.frame_id = world_frame_;
    m.accel_desired = toVector3Msg(d.accel_des_E);
    m.thrust_desired = d.thrust_des;
    m.attitude_desired = toQuatMsg(common::rotationToQuat(d.R_ES_des));
    m.attitude_error = toVector3Msg(d.e_R);
    m.rate_error = toVector3Msg(d.e_Omega);
    m.moment_desired = toVector3Msg(d.moment_des);
    m.thrust_limit_beta = d.beta;
    debug_pub_.publish(msg);
  }

  ros::NodeHandle nh_, pnh_;
  ros_nodes::NodeDiagnostics diagnostics_;
  std::unique_ptr<FlightController> controller_;
  boost::recursive_mutex reconfigure_mutex_;  // the server's; callbacks run on the spin thread
  std::unique_ptr<dynamic_reconfigure::Server<ControllerConfig>> reconfigure_;
  ros::Publisher motor_pub_, status_pub_, debug_pub_;
  ros::Subscriber imu_sub_, odom_sub_, setpoint_sub_, fusion_sub_, button_sub_, power_sub_;
  ros::ServiceServer arm_service_;
  control::PublisherAllowList button_publishers_, setpoint_publishers_;
  std::optional<control::ArmGate> arm_gate_;
  std::deque<sensor_msgs::BatteryState::ConstPtr> powers_;
  static constexpr double kPowerSilence = 2.0;  // [s] of IMU time without power/state: a warning
  bool expect_power_ = true, power_missing_logged_ = false, land_logged_ = false;
  std::optional<double> last_power_stamp_;
  common::ForwardJumpGuard watchdog_jump_;
  std::deque<nav_msgs::Odometry::ConstPtr> odoms_;  // not yet applied (stamped at or after the last step)
  std::deque<FusionState::ConstPtr> fusions_;
  static constexpr double kWatchdogTicksPerTimeout = 5.0;  // detection within 1.2 timeouts
  ros::WallTimer watchdog_;
  double imu_timeout_ = 0.025;
  ros::Time last_imu_stamp_;    // newest /imu/data stamp
  ros_nodes::StreamSilence imu_silence_;  // since the newest sample's arrival
  std::uint32_t failsafes_logged_ = 0;
  control::FlightState last_state_ = control::FlightState::kDisarmed;
  std::string world_frame_, body_frame_;
  double status_period_ = 0.05;
  std::optional<double> last_status_;  // stamp of the latest /controller/status
  int debug_every_ = 4;
  unsigned long debug_count_ = 0;
  bool clamp_logged_ = false;
};

}  // namespace
}  // namespace monoquad

MONOQUAD_NODE(monoquad::ControllerNode, ControllerNodelet, "controller")
