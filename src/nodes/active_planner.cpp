// active_planner: the active-SLAM planner of thesis chapter 6 (core: monoquad_planning,
// docs/planning.md) between the mission (goal) and the controller (setpoint). Every planning
// step dt it plans from the reference it commands (re-anchored on /odom when they drift apart)
// and publishes one setpoint stamped with the /odom it planned from: the reference there, with
// the velocity and the constant acceleration (6.4) that the controller's carry-forward turns
// into the planned point dt later. active:=false passes the goal through as a minimum-jerk
// setpoint instead.
// Lockstep (docs/architecture.md "Time and lockstep"; parameter `lockstep`, the simulator's
// realtime:=false), as the mission node: while a controller publishes motor_command, the planner
// ticks on it, consumes the inputs stamped before the tick in stamp order and acknowledges the
// tick on lockstep/ack; without a controller, and always outside lockstep (the vehicle), it
// consumes every input as it arrives and does not subscribe to the 400 Hz tick. A plain node or a nodelet (ros/node.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <unordered_map>
#include <utility>

#include <Eigen/Geometry>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include "monoquad/FusionState.h"
#include "monoquad/MapPoints.h"
#include "monoquad/MotorCommand.h"
#include "monoquad/PlannerStatus.h"
#include "monoquad/PositionTarget.h"
#include "monoquad/VoStatus.h"
#include "monoquad/common/constants.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/common/rotation.h"
#include "monoquad/common/stamp_guard.h"
#include "monoquad/planning/planner.h"
#include "monoquad/ros/lockstep.h"
#include "monoquad/ros/node.h"
#include "monoquad/ros/node_diagnostics.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/ros_params.h"

namespace monoquad {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kSameStamp = 1e-9;     // [s] stamps closer than this are one tick
constexpr double kReanchor = 0.3;       // [m] reference this far from /odom: plan from /odom
constexpr double kRotationChange = 1e-3;  // [rad, about] R_EV change that rebuilds the metric map
constexpr double kMinJerkPeak = 1.875;  // peak / mean speed of a rest-to-rest minimum-jerk move
constexpr std::size_t kTrailLength = 300;  // past poses drawn with their uncertainty
constexpr double kTrailSpacing = 0.03;     // [m] between drawn poses
constexpr double kThicknessPerStd = 0.3;   // marker diameter per sqrt(Tr(P*)) [1]
constexpr double kMinThickness = 0.01, kMaxThickness = 0.5;  // [m]
constexpr double kNoDeadline = 1e3;  // [s]
constexpr std::size_t kOrientationHistory = 400;  // /odom and vo/pose orientations kept to pair by stamp

// Minimum-jerk (quintic) segment from (p0, v0, a0) to rest at p1 over T: a goal that changes
// while the last segment runs starts the next from the reference's state, so the reference
// stays smooth however often the goal moves.
struct MinJerk {
  Eigen::Matrix<double, 3, 6> c = Eigen::Matrix<double, 3, 6>::Zero();  // p(tau) = sum c_k tau^k
  double t0 = 0.0, T = 1.0;
  void start(double t, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& a0,
             const Eigen::Vector3d& p1, double duration) {
    t0 = t;
    T = duration;
    const Eigen::Vector3d d = p1 - p0;
    c.col(0) = p0;
    c.col(1) = v0;
    c.col(2) = 0.5 * a0;
    c.col(3) = (20 * d - 12 * v0 * T - 3 * a0 * T * T) / (2 * std::pow(T, 3));
    c.col(4) = (-30 * d + 16 * v0 * T + 3 * a0 * T * T) / (2 * std::pow(T, 4));
    c.col(5) = (12 * d - 6 * v0 * T - a0 * T * T) / (2 * std::pow(T, 5));
  }
  void at(double t, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a) const {
    const double x = std::clamp(t - t0, 0.0, T);
    p = c.col(0) + x * (c.col(1) + x * (c.col(2) + x * (c.col(3) + x * (c.col(4) + x * c.col(5)))));
    v = c.col(1) + x * (2 * c.col(2) + x * (3 * c.col(3) + x * (4 * c.col(4) + x * 5 * c.col(5))));
    a = 2 * c.col(2) + x * (6 * c.col(3) + x * (12 * c.col(4) + x * 20 * c.col(5)));
  }
};

class ActivePlannerNode {
 public:
  // Every planner callback on the planner's own thread (ros_nodes::OwnThread): a cycle can take
  // tens of ms.
  explicit ActivePlannerNode(const ros_nodes::NodeContext& context)
      : thread_(context.nh), nh_(thread_.nh()), lockstep_(nh_, false, context.name), diagnostics_(context) {
    ros_nodes::RosParamSource source(context.pnh);
    common::ParamReader reader(source);
    active_ = reader.getBool("active", true);
    world_frame_ = reader.getString("frames/world", "world");
    vision_frame_ = reader.getString("frames/vision", "vision");
    const auto vmin = reader.getDoubleList("flight_volume/min", {-10.0, -10.0, -0.8}, 3);
    const auto vmax = reader.getDoubleList("flight_volume/max", {10.0, 10.0, 3.0}, 3);
    volume_min_ = Eigen::Vector3d(vmin[0], vmin[1], vmin[2]);
    volume_max_ = Eigen::Vector3d(vmax[0], vmax[1], vmax[2]);
    if (!(volume_min_.array() < volume_max_.array()).all()) {
      throw common::ParamError("flight_volume/max: must exceed flight_volume/min on every axis");
    }
    passive_speed_ = reader.getDouble("passive/speed", 0.3, common::Range::positive());
    passive_min_duration_ = reader.getDouble("passive/min_duration", 1.0, common::Range::positive());
    max_position_std_ = reader.getDouble("max_position_std", 0.5, common::Range::positive());
    markers_ = reader.getBool("markers", true);
    const bool lockstep = reader.getBool("lockstep", false);
    common::ParamReader planner_reader(source, "planner");
    planning::PlannerParams params = planning::PlannerParams::fromParams(planner_reader);
    // On the simulator's clock the run must not depend on the machine's load: the wall-time
    // deadline would cut cycles short at random (the whole budget is planned instead).
    if (ros::Time::isSimTime() && !reader.getBool("deadline_in_sim", false)) params.time_budget = kNoDeadline;
    const std::string camera_file =
        ros_nodes::resolvePath(reader.getString("camera_file", ros_nodes::packageFile("config/camera.yaml")));
    const common::Airframe airframe = ros_nodes::loadAirframeParams(reader);
    ros_nodes::printParams(reader, context.name);
    ros_nodes::printParams(planner_reader, context.name);
    auto camera_src = common::YamlParamSource::fromFile(camera_file);
    common::ParamReader camera_reader(camera_src);
    camera_ = std::make_unique<vo::Camera>(planning::cameraFromParams(camera_reader));
    planner_ = std::make_unique<planning::Planner>(params, *camera_, airframe.T_S_camera.linear(),
                                                   airframe.T_S_camera.translation());
    route_ = std::make_unique<planning::RouteMap>(params.route, *camera_, airframe.T_S_camera.linear());
    planner_->useTrackShare(route_.get());

    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    setpoint_pub_ = nh_.advertise<PositionTarget>("setpoint", 10);
    status_pub_ = nh_.advertise<PlannerStatus>("planner/status", 10);
    marker_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("planner/markers", 2);
    subs_.push_back(nh_.subscribe("goal", 20, &ActivePlannerNode::onGoal, this, hints));
    subs_.push_back(nh_.subscribe("odom", 400, &ActivePlannerNode::onOdom, this, hints));
    subs_.push_back(nh_.subscribe("vo/map", 5, &ActivePlannerNode::onMap, this, hints));
    subs_.push_back(nh_.subscribe("vo/status", 100, &ActivePlannerNode::onVoStatus, this, hints));
    subs_.push_back(nh_.subscribe("vo/pose", 100, &ActivePlannerNode::onVoPose, this, hints));
    subs_.push_back(nh_.subscribe("fusion/state", 400, &ActivePlannerNode::onFusion, this, hints));
    if (lockstep) tick_sub_ = nh_.subscribe("motor_command", 100, &ActivePlannerNode::onTick, this, hints);
    ROS_INFO("active_planner: %s, dt %.3f s, horizon %d, budget %d (%s)", active_ ? "active" : "passive",
             params.dt, params.horizon, params.budget, planning::searchMethodName(params.method));
    thread_.start();
  }

  ~ActivePlannerNode() { thread_.stop(); }

 private:
  // Inputs in stamp order; equal stamps in topic order (the estimate before what uses it).
  enum Priority { kFusion = 0, kVoStatus, kMap, kGoal, kOdom, kVoPose };
  void enqueue(const ros::Time& stamp, Priority prio, std::function<void()> apply) {
    queue_.emplace(std::make_pair(stamp.toSec(), static_cast<int>(prio)), std::move(apply));
    if (tick_sub_.getNumPublishers() == 0) consumeBefore(std::numeric_limits<double>::infinity());
  }
  void consumeBefore(double t) {
    while (!queue_.empty() && queue_.begin()->first.first < t) {
      auto apply = std::move(queue_.begin()->second);
      queue_.erase(queue_.begin());
      apply();
    }
  }
  void onTick(const MotorCommand::ConstPtr& msg) {
    if (!lockstep_.accept(msg->header.stamp)) return;
    consumeBefore(msg->header.stamp.toSec() - kSameStamp);
    lockstep_.ack(msg->header.stamp);
  }

  void reject(const std::string& kind, const std::string& message) {
    if (rejects_.reject(kind)) ROS_WARN_STREAM("active_planner: " << message << " (counted in planner/status)");
  }

  void onGoal(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    enqueue(msg->header.stamp, kGoal, [this, msg] { applyGoal(*msg); });
  }
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
    enqueue(msg->header.stamp, kOdom, [this, msg] { applyOdom(*msg); });
  }
  void onMap(const MapPoints::ConstPtr& msg) {
    enqueue(msg->header.stamp, kMap, [this, msg] { applyMap(*msg); });
  }
  void onVoPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    enqueue(msg->header.stamp, kVoPose, [this, msg] {
      const common::Quat q = ros_conv::toQuat(msg->pose.pose.orientation);
      if (msg->header.frame_id != vision_frame_ || !q.allFinite() || !(q.norm() > 0.5)) return;
      pairOrientation(vo_R_, odom_R_, msg->header.stamp.toNSec(), common::quatToRotation(q.normalized()), false);
    });
  }
  // R_EV = R_ES R_VS^T from /odom and vo/pose of the same stamp (as /viz/map_points): the VO
  // starts aligned with the IMU orientation, but its yaw then drifts from the fuser's.
  void pairOrientation(std::map<std::uint64_t, Eigen::Matrix3d>& mine, const std::map<std::uint64_t, Eigen::Matrix3d>& other,
                       std::uint64_t stamp, const Eigen::Matrix3d& R, bool is_odom) {
    mine[stamp] = R;
    while (mine.size() > kOrientationHistory) mine.erase(mine.begin());
    const auto it = other.find(stamp);
    if (it == other.end()) return;
    const Eigen::Matrix3d R_EV = is_odom ? R * it->second.transpose() : it->second * R.transpose();
    if ((R_EV - R_EV_).norm() > kRotationChange) map_dirty_ = true;
    if (!have_R_EV_) {
      have_R_EV_ = true;
      ROS_INFO("active_planner: vision -> world rotation from vo/pose and odom: %.2f deg",
               Eigen::AngleAxisd(R_EV).angle() / common::kDegToRad);
    }
    R_EV_ = R_EV;
  }

  void onVoStatus(const VoStatus::ConstPtr& msg) {
    enqueue(msg->header.stamp, kVoStatus, [this, msg] { vo_stage_ = msg->stage; });
  }
  void onFusion(const FusionState::ConstPtr& msg) {
    enqueue(msg->header.stamp, kFusion, [this, msg] {
      const bool usable = (msg->phase == FusionState::PHASE_HEALTHY || msg->phase == FusionState::PHASE_INITIALISING) &&
                          std::isfinite(msg->scale) && msg->scale > 0;
      const std::optional<double> scale = usable ? std::optional<double>(msg->scale) : std::nullopt;
      if (scale != scale_) map_dirty_ = true;
      scale_ = scale;
      healthy_ = msg->phase == FusionState::PHASE_HEALTHY;
      if (msg->origin_reset_count != origin_count_) {
        origin_count_ = msg->origin_reset_count;
        // The origin moved: the goal, the reference and the first views were in the old frame.
        // The mission sends its goals again in the new one.
        first_views_.clear();
        route_->clear();
        reference_.reset();
        goal_.reset();
      }
    });
  }

  void applyGoal(const geometry_msgs::PoseStamped& msg) {
    const Eigen::Vector3d g = ros_conv::toEigen(msg.pose.position);
    if (!msg.header.frame_id.empty() && msg.header.frame_id != world_frame_) {
      reject("goal_frame", "goal in frame '" + msg.header.frame_id + "', not '" + world_frame_ + "': rejected");
      return;
    }
    if (!g.allFinite()) {
      reject("goal_nonfinite", "goal with a NaN or infinite position: rejected");
      return;
    }
    if ((g.array() < volume_min_.array()).any() || (g.array() > volume_max_.array()).any()) {
      ROS_WARN_STREAM_THROTTLE(5.0, "active_planner: goal " << g.transpose()
                                                            << " outside the flight volume: rejected");
      rejects_.reject("goal_outside_volume");
      return;
    }
    const auto& q = msg.pose.orientation;
    const common::Quat quat(q.w, q.x, q.y, q.z);
    const double yaw = quat.allFinite() && quat.norm() > 0.5 ? common::yawOf(common::quatToRotation(quat.normalized()))
                                                             : goal_yaw_;
    const bool moved = !goal_ || (*goal_ - g).norm() > 1e-6;
    goal_ = g;
    goal_yaw_ = yaw;
    if (moved && !active_ && reference_) startMinJerk(msg.header.stamp.toSec());
  }

  void startMinJerk(double t) {
    Eigen::Vector3d p, v, a;
    referenceAt(t, p, v, a);
    min_jerk_.start(t, p, v, a, *goal_,
                    std::max(passive_min_duration_, kMinJerkPeak * (*goal_ - p).norm() / passive_speed_));
  }

  void applyMap(const MapPoints& msg) {
    if (msg.header.frame_id != vision_frame_) {
      reject("map_frame", "vo/map in frame '" + msg.header.frame_id + "', not '" + vision_frame_ +
                              "': planned as an empty map");
      map_vision_.clear();
      map_dirty_ = true;
      return;
    }
    map_vision_ = msg.points;
    map_dirty_ = true;
    map_new_ = true;
    // First views: the camera centre when an id is first seen (the VO map carries none).
    if (have_odom_) {
      for (const MapPoint& m : map_vision_) first_views_.emplace(m.id, p_camera_E_);
    }
  }

  // vision -> world: p_E = mu R_EV pbar_V with mu = 1 / scale (thesis 4.26); the VO's origin
  // is the fuser's (it resets the origin at each VO initialisation).
  void rebuildMap() {
    map_dirty_ = false;
    map_E_.clear();
    if (!scale_) return;
    const double mu = 1.0 / *scale_;
    for (const MapPoint& m : map_vision_) {
      planning::MapPoint p;
      p.p_E = mu * R_EV_ * ros_conv::toEigen(m.position);
      p.cov_E = mu * mu * R_EV_ * Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.covariance.data()) *
                R_EV_.transpose();
      const auto it = first_views_.find(m.id);
      if (it != first_views_.end()) p.first_view_E = it->second;
      map_E_.push_back(p);
    }
  }

  // The commanded reference carried forward to t, as the controller does.
  void referenceAt(double t, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a) const {
    const double dt = t - reference_->t;
    p = reference_->p + reference_->v * dt + 0.5 * reference_->a * dt * dt;
    v = reference_->v + reference_->a * dt;
    a = reference_->a;
  }

  void applyOdom(const nav_msgs::Odometry& msg) {
    const double t = msg.header.stamp.toSec();
    const Eigen::Vector3d p = ros_conv::toEigen(msg.pose.pose.position);
    const Eigen::Vector3d v_S = ros_conv::toEigen(msg.twist.twist.linear);
    const auto& q = msg.pose.pose.orientation;
    const common::Quat quat(q.w, q.x, q.y, q.z);
    if (!p.allFinite() || !v_S.allFinite() || !quat.allFinite() || !(quat.norm() > 0.5) || !std::isfinite(t) ||
        t <= t_odom_) {
      reject("odom", "odom with NaN, a zero quaternion or a stamp going backwards: dropped");
      return;
    }
    if (std::isfinite(t_odom_) && !odom_jump_.accept(t_odom_, t)) {
      reject("odom_time_jump", "odom stamp far ahead of the previous one, not confirmed by the next: dropped");
      return;
    }
    t_odom_ = t;
    const Eigen::Matrix3d R_ES = common::quatToRotation(quat.normalized());
    p_E_ = p;
    v_E_ = R_ES * v_S;  // nav_msgs/Odometry: twist in the child frame
    R_ES_ = R_ES;
    pairOrientation(odom_R_, vo_R_, msg.header.stamp.toNSec(), R_ES, true);
    p_camera_E_ = p + R_ES * planner_->model().p_SC();
    const Eigen::Matrix3d P = ros_conv::covarianceBlock(msg.pose.covariance);
    have_covariance_ = P.allFinite() && P.trace() > 0 && std::sqrt(P.trace()) <= max_position_std_;
    have_odom_ = true;
    if (t + kSameStamp < next_plan_) return;
    next_plan_ = t + planner_->params().dt;
    cycle(msg.header.stamp);
  }

  void cycle(const ros::Time& stamp) {
    const double t = stamp.toSec();
    if (map_dirty_) rebuildMap();
    // The VO's map stands while it tracks (a hover makes no new keyframes, so no new map).
    const bool map_fresh = vo_stage_ == VoStatus::STAGE_TRACKING;
    static const std::vector<planning::MapPoint> kNoMap;
    const std::vector<planning::MapPoint>& map = map_fresh ? map_E_ : kNoMap;
    // A new map is what the VO maps from about here: its cells become textured, the rest of the
    // view bare.
    if (map_new_ && map_fresh && !map.empty()) route_->observe(planner_->model().cameraPose(R_ES_, p_E_), map);
    map_new_ = false;

    PlannerStatusPtr status_msg(new PlannerStatus);
    PlannerStatus& status = *status_msg;
    status.header.stamp = stamp;
    status.header.frame_id = world_frame_;
    status.active = active_;
    status.deadline_count = deadline_count_;
    status.rejected_inputs = static_cast<std::uint32_t>(rejects_.total() + planner_->rejectedPoints());
    const planning::Quality quality = planner_->qualityAt(R_ES_, p_E_, map);
    status.current_trace_cov = quality.trace;
    trail(p_E_, status.current_trace_cov);
    status.expected_points = quality.expected_points;
    status.view_share = route_->trackShareAt(p_E_.head<2>()).value_or(-1.0);
    // Nothing to fly to, or an estimate not fit to plan from: the status only, no setpoint (the
    // controller holds or flies open loop on its own, as without a planner).
    if (!goal_ || !healthy_) {
      status.fallback = !goal_ ? "no_goal" : "estimate_not_healthy";
      status_pub_.publish(status_msg);
      return;
    }
    Eigen::Vector3d p_ref, v_ref, a_ref;
    if (reference_) referenceAt(t, p_ref, v_ref, a_ref);
    if (!reference_ || (p_ref - p_E_).norm() > kReanchor) {
      p_ref = p_E_;
      v_ref = v_E_;
      reference_ = Reference{t, p_ref, v_ref, Eigen::Vector3d::Zero()};
      if (!active_) startMinJerk(t);
    }
    status.goal = ros_conv::toPointMsg(*goal_);
    Eigen::Vector3d a_cmd, p_next;
    if (active_) {
      planning::VehicleState s;
      s.p_E = p_ref;
      s.v_E = v_ref;
      s.yaw = goal_yaw_;
      // While the VO relocalises its map is not in view: brake and hold instead of flying on
      // toward the goal (a straight step there carried the vehicle over the bare floor).
      const bool relocalizing = vo_stage_ == VoStatus::STAGE_RELOCALIZING;
      const auto t0 = Clock::now();
      route_plan_ = route_->plan(p_ref, *goal_, goal_yaw_);
      const planning::Plan plan = planner_->plan(s, relocalizing ? p_ref : route_plan_.carrot, map, have_covariance_);
      status.plan_time = std::chrono::duration<double>(Clock::now() - t0).count();
      if (plan.steps.empty()) {
        reject("plan_empty", "no plan from a non-finite reference: setpoint not updated");
        return;
      }
      if (plan.fallback != planning::Fallback::kNone) {
        reject(std::string("fallback_") + planning::fallbackName(plan.fallback),
               std::string("straight-line step: ") + planning::fallbackName(plan.fallback));
      }
      deadline_count_ += plan.deadline_hit;
      a_cmd = plan.steps[0].a_E;
      p_next = plan.steps[0].p_E;
      status.predicted_trace_cov = plan.steps[0].trace_cov;
      status.trace_term = plan.trace_term;
      status.goal_term = plan.goal_term;
      status.route_target = ros_conv::toPointMsg(route_plan_.carrot);
      status.route_length = route_plan_.length;
      status.iterations = plan.evaluations;
      status.points_used = plan.points_used;
      status.deadline_hit = plan.deadline_hit;
      status.fallback = relocalizing ? "vo_relocalizing" : planning::fallbackName(plan.fallback);
      if (markers_ && marker_pub_.getNumSubscribers() > 0) publishMarkers(stamp, plan);
    } else {
      Eigen::Vector3d v_mj;
      min_jerk_.at(t, p_ref, v_ref, a_cmd);
      Eigen::Vector3d a_next;
      min_jerk_.at(t + planner_->params().dt, p_next, v_mj, a_next);
      status.fallback = "none";
    }
    reference_ = Reference{t, p_ref, v_ref, a_cmd};
    PositionTargetPtr sp(new PositionTarget);
    sp->header.stamp = stamp;
    sp->header.frame_id = world_frame_;
    sp->position = ros_conv::toPointMsg(p_ref);
    sp->velocity = ros_conv::toVector3Msg(v_ref);
    sp->acceleration = ros_conv::toVector3Msg(a_cmd);
    sp->heading = goal_yaw_;
    sp->heading_rate = 0.0;
    setpoint_pub_.publish(sp);

    status.chosen_point = ros_conv::toPointMsg(p_next);
    status.deadline_count = deadline_count_;
    status.rejected_inputs = static_cast<std::uint32_t>(rejects_.total() + planner_->rejectedPoints());
    status_pub_.publish(status_msg);
  }

  void trail(const Eigen::Vector3d& p, double trace) {
    if (!trail_.empty() && (trail_.back().first - p).norm() < kTrailSpacing) return;
    trail_.emplace_back(p, trace);
    if (trail_.size() > kTrailLength) trail_.pop_front();
  }

  static std_msgs::ColorRGBA colour(double s) {  // s in [0, 1]: green (good) to red
    std_msgs::ColorRGBA c;
    c.r = static_cast<float>(std::clamp(2.0 * s, 0.0, 1.0));
    c.g = static_cast<float>(std::clamp(2.0 * (1.0 - s), 0.0, 1.0));
    c.b = 0.1f;
    c.a = 0.9f;
    return c;
  }

  // Thesis figures 6.4 to 6.7: the flown path, thickness from the predicted Tr(P*) at each pose;
  // this cycle's candidates coloured by cost; the planned steps.
  void publishMarkers(const ros::Time& stamp, const planning::Plan& plan) {
    visualization_msgs::MarkerArray array;
    visualization_msgs::Marker base;
    base.header.stamp = stamp;
    base.header.frame_id = world_frame_;
    base.pose.orientation.w = 1.0;
    base.action = visualization_msgs::Marker::ADD;

    // A SPHERE_LIST has one size for all: one marker per pose.
    int id = 0;
    for (const auto& [p, trace] : trail_) {
      visualization_msgs::Marker m = base;
      m.ns = "uncertainty_trail";
      m.id = id++;
      m.type = visualization_msgs::Marker::SPHERE;
      m.pose.position = ros_conv::toPointMsg(p);
      const double d = std::clamp(kThicknessPerStd * std::sqrt(trace), kMinThickness, kMaxThickness);
      m.scale.x = m.scale.y = m.scale.z = d;
      m.color = colour(std::min(1.0, d / kMaxThickness));
      array.markers.push_back(m);
    }

    visualization_msgs::Marker cand = base;
    cand.ns = "candidates";
    cand.type = visualization_msgs::Marker::POINTS;
    cand.scale.x = cand.scale.y = 0.01;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& c : plan.candidates) {
      lo = std::min(lo, c.cost);
      hi = std::max(hi, c.cost);
    }
    for (const auto& c : plan.candidates) {
      cand.points.push_back(ros_conv::toPointMsg(c.p_E));
      cand.colors.push_back(colour(hi > lo ? (c.cost - lo) / (hi - lo) : 0.0));
    }
    array.markers.push_back(cand);

    visualization_msgs::Marker steps = base;
    steps.ns = "plan";
    steps.type = visualization_msgs::Marker::LINE_STRIP;
    steps.scale.x = 0.01;
    steps.color.b = steps.color.a = 1.0f;
    steps.points.push_back(ros_conv::toPointMsg(p_E_));
    for (const auto& s : plan.steps) steps.points.push_back(ros_conv::toPointMsg(s.p_E));
    array.markers.push_back(steps);

    visualization_msgs::Marker route = base;
    route.ns = "route";
    route.type = visualization_msgs::Marker::LINE_STRIP;
    route.scale.x = 0.02;
    route.color.r = route.color.g = 1.0f;
    route.color.a = 0.8f;
    for (const Eigen::Vector2d& p : route_plan_.points) {
      route.points.push_back(ros_conv::toPointMsg(Eigen::Vector3d(p.x(), p.y(), route_plan_.carrot.z())));
    }
    array.markers.push_back(route);
    marker_pub_.publish(array);
  }

  struct Reference {
    double t;
    Eigen::Vector3d p, v, a;
  };

  ros_nodes::OwnThread thread_;  // first: destroyed after everything its callbacks use
  ros::NodeHandle nh_;
  // lockstep/ack advertised at the first tick: a simulator waits for every connected ack
  // publisher, and without a controller (sim_estimation) no tick would ever come.
  ros_nodes::LockstepAck lockstep_;
  ros_nodes::NodeDiagnostics diagnostics_;
  ros::Publisher setpoint_pub_, status_pub_, marker_pub_;
  std::vector<ros::Subscriber> subs_;
  ros::Subscriber tick_sub_;
  std::multimap<std::pair<double, int>, std::function<void()>> queue_;

  bool active_ = true;
  std::string world_frame_, vision_frame_;
  Eigen::Vector3d volume_min_, volume_max_;
  double passive_speed_ = 0.3, passive_min_duration_ = 1.0;
  double max_position_std_ = 0.5;
  bool markers_ = true;
  std::unique_ptr<vo::Camera> camera_;
  std::unique_ptr<planning::Planner> planner_;
  std::unique_ptr<planning::RouteMap> route_;
  planning::Route route_plan_;

  // Inputs.
  bool have_odom_ = false, have_covariance_ = false;
  double t_odom_ = -std::numeric_limits<double>::infinity();
  common::ForwardJumpGuard odom_jump_;  // one far-future stamp must not lock odom out
  Eigen::Vector3d p_E_ = Eigen::Vector3d::Zero(), v_E_ = Eigen::Vector3d::Zero(), p_camera_E_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ES_ = Eigen::Matrix3d::Identity();
  // vision -> world rotation; the identity until a vo/pose pairs with an /odom.
  Eigen::Matrix3d R_EV_ = Eigen::Matrix3d::Identity();
  std::map<std::uint64_t, Eigen::Matrix3d> odom_R_, vo_R_;  // by stamp [ns]
  bool have_R_EV_ = false;
  std::optional<double> scale_;
  std::uint32_t origin_count_ = 0;
  bool healthy_ = false;  // the fuser's /odom is fit for control
  std::uint8_t vo_stage_ = VoStatus::STAGE_PAUSED;
  std::vector<MapPoint> map_vision_;
  bool map_dirty_ = false;
  bool map_new_ = false;  // a vo/map the route has not observed yet
  std::vector<planning::MapPoint> map_E_;
  std::unordered_map<std::uint64_t, Eigen::Vector3d> first_views_;
  std::optional<Eigen::Vector3d> goal_;
  double goal_yaw_ = 0.0;

  // Output.
  std::optional<Reference> reference_;
  MinJerk min_jerk_;
  double next_plan_ = -std::numeric_limits<double>::infinity();
  std::uint32_t deadline_count_ = 0;
  std::deque<std::pair<Eigen::Vector3d, double>> trail_;
  common::RejectCounter rejects_;
};

}  // namespace
}  // namespace monoquad

MONOQUAD_NODE(monoquad::ActivePlannerNode, ActivePlannerNodelet, "active_planner")
