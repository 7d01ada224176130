// vo_emulator node: translates the simulator's topics for monoquad::sim::VoEmulator and
// publishes what a real VO would, behind the same topics (docs/vo_emulator.md).
//   in:  ground_truth/odom (true pose, interpolated at each frame stamp; its stamps are also
//        the clock that releases measurements at stamp + latency), imu/data (orientation
//        given to the VO at (re)initialisation: the last one before the frame's stamp; a frame
//        waits for the sample at or after its stamp, so that one is known),
//        camera/camera_info (one frame per message); the scenario's camera faults (a frozen
//        image, exposure and blur: sim/faults.h) from scenario_file
//   out: vo/pose, vo/status, vo/map, vo/points; lockstep/ack; service vo/reset and topic
//        vo/reset_request (ros_nodes::VoResetRequests: a new map from a stated frame)
// Lockstep (docs/architecture.md "Time and lockstep"): while an estimator publishes
// fusion/state, the measurements due at sample k (image stamp + latency <= t_k) are released on
// its fusion/state k, after the attitude filter and the fuser have processed sample k, so they
// use them from sample k + 1 whatever the load; then sample k is acknowledged on lockstep/ack.
// A tick waits for the frames due by then to be processed (their inputs in).
// Without an estimator the ground truth releases them and each truth sample is acknowledged.
// Relative names; the frame id of the VO's world is the parameter frames/vision.
#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include <monoquad/FusionState.h>
#include <monoquad/VoStatus.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Imu.h>

#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/lockstep.h"
#include "monoquad/ros/ros_params.h"
#include "monoquad/ros/vo_publisher.h"
#include "monoquad/ros/vo_reset.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/common/time_buffer.h"
#include "monoquad/sim/scenario.h"
#include "monoquad/sim/vo_emulator.h"
#include "monoquad/sim/world.h"

namespace monoquad {
namespace {

using sim::VoStage;
using namespace ros_conv;
static_assert(static_cast<int>(VoStage::kPaused) == monoquad::VoStatus::STAGE_PAUSED &&
                  static_cast<int>(VoStage::kInitializing) == monoquad::VoStatus::STAGE_INITIALIZING &&
                  static_cast<int>(VoStage::kTracking) == monoquad::VoStatus::STAGE_TRACKING &&
                  static_cast<int>(VoStage::kRelocalizing) == monoquad::VoStatus::STAGE_RELOCALIZING &&
                  static_cast<int>(VoStage::kLost) == monoquad::VoStatus::STAGE_LOST,
              "VoStage must match monoquad/VoStatus");

constexpr double kTruthWindow = 2.0;      // [s] of ground truth kept for interpolation
constexpr double kClockRestart = 1.0;     // [s] backwards: the simulation restarted
constexpr std::size_t kMaxPendingFrames = 100;
constexpr double kSameStamp = 1e-9;       // [s] stamps closer than this are one sample

// Relative paths are relative to the package, as in the scenario files (ros_nodes::resolvePath).
class VoEmulatorNode {
 public:
  VoEmulatorNode() : pnh_("~"), truth_p_(kTruthWindow), truth_q_(kTruthWindow), imu_q_(kTruthWindow) {
    ros_nodes::RosParamSource source(pnh_);
    common::ParamReader reader(source);
    params_ = sim::VoEmulatorParams::fromParams(reader);
    T_S_C_ = ros_nodes::loadAirframeParams(reader).T_S_camera;
    // The world: world_path, else the scenario's (as quad_sim picks it), else rich everywhere.
    std::string world_path = reader.getString("world_path", "");
    const std::string scenario_file = ros_nodes::resolvePath(reader.getString("scenario_file", ""));
    if (world_path.empty() && !scenario_file.empty()) {
      const auto scenario = common::YamlParamSource::fromFile(scenario_file);
      if (!scenario.getString("world", world_path)) world_path = "config/worlds/default.yaml";
    }
    if (!scenario_file.empty()) {  // its camera faults: a frozen image, exposure and blur (docs/sim.md)
      try {
        faults_ = sim::Scenario::load(scenario_file, params_.seed).faults;
      } catch (const sim::ScenarioError& e) {
        throw common::ParamError("parameter 'scenario_file': " + std::string(e.what()));
      }
    }
    world_path = ros_nodes::resolvePath(world_path);
    footprint_grid_ = reader.getInt("footprint_grid", 5, common::Range::closed(1, 50));
    vision_frame_ = reader.requireString("frames/vision");
    ros_nodes::printParams(reader);
    if (world_path.empty()) {
      quality_ = [](double, double) { return 1.0; };
      ROS_INFO("vo_emulator: no world, the ground is feature-rich everywhere");
    } else {
      try {
        world_ = sim::World::load(world_path);
      } catch (const sim::WorldError& e) {
        throw common::ParamError("parameter 'world_path': " + std::string(e.what()));
      }
      ROS_INFO_STREAM("vo_emulator: feature quality from " << world_path);
      const auto world = world_;
      quality_ = [world](double x, double y) { return world->featureQuality(x, y); };
    }
    vo_pub_ = std::make_unique<ros_nodes::VoPublisher>(nh_, vision_frame_);
    lockstep_ = std::make_unique<ros_nodes::LockstepAck>(nh_);
    const auto hints = ros::TransportHints().tcpNoDelay();
    odom_sub_ = nh_.subscribe("ground_truth/odom", 1000, &VoEmulatorNode::onTruth, this, hints);
    imu_sub_ = nh_.subscribe("imu/data", 100, &VoEmulatorNode::onImu, this, hints);
    info_sub_ = nh_.subscribe("camera/camera_info", 100, &VoEmulatorNode::onCameraInfo, this, hints);
    tick_sub_ = nh_.subscribe("fusion/state", 100, &VoEmulatorNode::onTick, this, hints);
    resets_ = std::make_unique<ros_nodes::VoResetRequests>(nh_, "vo_emulator");
  }

 private:
  void reject(const std::string& kind, const std::string& detail) {
    if (rejects_.reject(kind)) {
      ROS_WARN_STREAM("vo_emulator: dropped " << kind << " (" << detail << "); further ones are counted only");
    }
  }

  void onTruth(const nav_msgs::Odometry::ConstPtr& msg) {
    addTruth(*msg);
    if (tick_sub_.getNumPublishers() == 0) lockstep_->ack(msg->header.stamp);
  }

  void onTick(const monoquad::FusionState::ConstPtr& msg) {
    if (!lockstep_->take(msg->header.stamp)) return;  // a repeated state (the fuser's IMU watchdog)
    releaseTicks();
  }

  // A tick releases what is due by its stamp once every frame due by then has been processed: a
  // frame whose ground truth or IMU sample has not arrived yet holds the tick (and with it the
  // simulator).
  void releaseTicks() {
    lockstep_->releaseTicks([this](double t) {
      if (!pending_.empty() && pending_.front() + params_.latency <= t + kSameStamp) return false;
      for (const sim::VoOutput& out : queue_.popDue(t)) publish(out);
      return true;
    });
  }

  void addTruth(const nav_msgs::Odometry& m) {
    const double t = m.header.stamp.toSec();
    const Eigen::Vector3d p = toEigen(m.pose.pose.position);
    const common::Quat q = toQuat(m.pose.pose.orientation);
    if (!p.allFinite() || !common::isUnitQuaternion(q)) {
      reject("ground truth non-finite or non-unit", "stamp " + std::to_string(t));
      return;
    }
    if (!truth_p_.empty() && t <= truth_p_.newest().t) {
      if (t < truth_p_.newest().t - kClockRestart) {
        restart(t);
      } else {
        reject(t == truth_p_.newest().t ? "ground truth duplicate stamp" : "ground truth time going backwards",
               "stamp " + std::to_string(t));
        return;
      }
    }
    truth_p_.insert(t, p);
    truth_q_.insert(t, common::quatNormalized(q));
    processPending();
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& msg) {
    last_imu_t_ = std::max(last_imu_t_.value_or(-INFINITY), msg->header.stamp.toSec());
    const common::Quat q = toQuat(msg->orientation);
    if (!common::isUnitQuaternion(q) || msg->orientation_covariance[0] < 0.0) {
      reject("/imu/data without a valid orientation", "stamp " + std::to_string(msg->header.stamp.toSec()));
    } else {
      imu_q_.insert(msg->header.stamp.toSec(), common::quatNormalized(q));
    }
    processPending();
  }

  // A frame takes the orientation of the last /imu/data sample before its stamp. That sample is
  // known to be in once one stamped at or after the frame has come (one connection keeps its
  // order); the ground truth, on another connection, can arrive first on a loaded machine.
  bool imuReached(double t) const {
    return imu_sub_.getNumPublishers() == 0 || (last_imu_t_ && *last_imu_t_ >= t - kSameStamp);
  }

  void onCameraInfo(const sensor_msgs::CameraInfo::ConstPtr& msg) {
    const double t = msg->header.stamp.toSec();
    sim::Footprint fp;
    fp.width = static_cast<int>(msg->width);
    fp.height = static_cast<int>(msg->height);
    fp.fx = msg->K[0];
    fp.fy = msg->K[4];
    fp.cx = msg->K[2];
    fp.cy = msg->K[5];
    fp.grid = footprint_grid_;
    if (!fp.valid() || !std::isfinite(t)) {
      reject("camera_info with invalid intrinsics", "stamp " + std::to_string(t));
      return;
    }
    if (last_frame_t_ && t <= *last_frame_t_) {
      if (t < *last_frame_t_ - kClockRestart) {
        restart(t);
      } else {
        reject(t == *last_frame_t_ ? "frame duplicate stamp" : "frame time going backwards",
               "stamp " + std::to_string(t));
        return;
      }
    }
    if (last_frame_t_ && t - *last_frame_t_ <= params_.latency && !warned_latency_) {
      warned_latency_ = true;
      ROS_WARN("vo_emulator: latency %.3f s >= frame period %.3f s: a lockstep simulator will wait for "
               "/vo/status until its timeout at every frame", params_.latency, t - *last_frame_t_);
    }
    last_frame_t_ = t;
    if (!emulator_) {
      emulator_ = std::make_unique<sim::VoEmulator>(params_, T_S_C_, quality_, fp);
    } else {
      emulator_->setFootprint(fp);
    }
    if (pending_.size() >= kMaxPendingFrames) {
      reject("frame without ground truth", "stamp " + std::to_string(pending_.front()));
      pending_.pop_front();
    }
    pending_.push_back(t);
    processPending();
  }

  // Processes the frames whose stamp the ground truth has reached; without an estimator's tick
  // also publishes what is due (the ground truth is the clock: topics arrive in any order).
  void processPending() {
    while (!pending_.empty() && !truth_p_.empty() && truth_p_.newest().t >= pending_.front() &&
           imuReached(pending_.front())) {
      const double t = pending_.front();
      pending_.pop_front();
      const auto p = truth_p_.interpolate(t);
      const auto q = truth_q_.interpolate(t);
      if (!p || !q) {
        reject("frame older than the ground truth kept", "stamp " + std::to_string(t));
        continue;
      }
      sim::VoFrameInput in;
      in.t = t;
      in.T_E_S.linear() = common::quatToRotation(*q);
      in.T_E_S.translation() = *p;
      if (const auto q_given = imu_q_.latestAtOrBefore(t - kSameStamp)) in.q_ES_given = q_given->value;
      const sim::CameraFaults faults = faults_.camera(t, 0);
      in.frozen = faults.frozen;
      in.quality_factor = faults.vo_quality;
      const std::string why = emulator_->check(in);
      if (!why.empty()) {
        reject(why, "stamp " + std::to_string(t));
        continue;
      }
      if (resets_->dueAt(t)) emulator_->reset();
      sim::VoOutput out = emulator_->processFrame(in);
      if (out.used_fallback_orientation && !warned_fallback_) {
        warned_fallback_ = true;
        ROS_WARN("vo_emulator: no /imu/data yet: initialised with the true roll/pitch and yaw 0");
      }
      queue_.push(std::move(out));
    }
    if (tick_sub_.getNumPublishers() == 0 && !truth_p_.empty()) {
      for (const sim::VoOutput& out : queue_.popDue(truth_p_.newest().t)) publish(out);
    }
    releaseTicks();
  }

  void restart(double t) {
    ROS_WARN("vo_emulator: time jumped back to %.3f s: restarting (new map, buffers cleared)", t);
    rejects_.reject("time jump back (restart)");
    truth_p_.clear();
    truth_q_.clear();
    imu_q_.clear();
    pending_.clear();
    queue_.clear();
    last_frame_t_.reset();
    last_imu_t_.reset();
    lockstep_->restart();
    resets_->clear();
    emulator_.reset();
  }

  void publish(const sim::VoOutput& out) {
    if (out.has_pose) vo_pub_->publishPose(out.stamp, out.T_V_B, out.pose_covariance);
    if (out.keyframe) {
      std::vector<ros_nodes::MapPointOut> points(out.map.size());
      for (std::size_t i = 0; i < out.map.size(); ++i) {
        points[i] = {out.map[i].id, out.map[i].p_V, out.map[i].cov_V, out.map[i].n_observations};
      }
      vo_pub_->publishMap(out.stamp, points);
    }
    monoquad::VoStatus status;
    status.stage = static_cast<std::uint8_t>(out.stage);
    status.tracking_quality = static_cast<float>(out.tracking_quality);
    status.n_tracked_features = out.n_tracked_features;
    status.n_map_points = out.n_map_points;
    status.n_keyframes = out.n_keyframes;
    status.scene_depth = static_cast<float>(out.scene_depth);
    status.processing_time = static_cast<float>(out.processing_time);
    status.frame_count = out.frame_count;
    status.reset_count = out.reset_count;
    status.rejected_inputs = static_cast<std::uint32_t>(rejects_.total());
    vo_pub_->publishStatus(out.stamp, status);
  }

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  sim::VoEmulatorParams params_;
  Eigen::Isometry3d T_S_C_ = Eigen::Isometry3d::Identity();
  int footprint_grid_ = 5;
  std::shared_ptr<const sim::World> world_;
  sim::FeatureQualityFn quality_;
  sim::FaultSchedule faults_;  // the scenario's
  std::unique_ptr<sim::VoEmulator> emulator_;
  sim::LatencyQueue queue_;
  common::TimeBuffer<Eigen::Vector3d> truth_p_;
  common::TimeBuffer<common::Quat, common::QuatInterpolation> truth_q_;
  std::deque<double> pending_;  // frame stamps waiting for their ground truth and IMU sample
  std::optional<double> last_frame_t_, last_imu_t_;
  common::TimeBuffer<common::Quat, common::QuatInterpolation> imu_q_;  // /imu/data orientation q_ES
  std::string vision_frame_;
  common::RejectCounter rejects_;
  bool warned_fallback_ = false;
  bool warned_latency_ = false;
  std::unique_ptr<ros_nodes::VoPublisher> vo_pub_;
  std::unique_ptr<ros_nodes::LockstepAck> lockstep_;
  ros::Subscriber odom_sub_, imu_sub_, info_sub_, tick_sub_;
  std::unique_ptr<ros_nodes::VoResetRequests> resets_;
};

int body() {
  VoEmulatorNode node;
  ros::spin();
  return 0;
}

}  // namespace
}  // namespace monoquad

int main(int argc, char** argv) { return monoquad::ros_nodes::runNode("vo_emulator", argc, argv, monoquad::body); }
