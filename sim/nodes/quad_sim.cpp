// quad_sim: the simulator node. Translates monoquad::sim::Simulation to ROS: /clock,
// /imu/data_raw, /ground_truth/odom + TF world -> base_link_gt, /button, /sim/contact,
// /sim/status, /camera/image_raw + /camera/camera_info; listens to /motor_command and, in
// lockstep, /vo/status (docs/architecture.md "Time and lockstep", docs/sim.md).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <sstream>
#include <vector>

#include <ros/callback_queue.h>

#include <ros/ros.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Bool.h>
#include <tf2_ros/transform_broadcaster.h>

#include "monoquad/FusionState.h"
#include "monoquad/MotorCommand.h"
#include "monoquad/SimContact.h"
#include "monoquad/SimStatus.h"
#include "monoquad/VoStatus.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/sim/camera_renderer.h"
#include "monoquad/sim/simulation.h"
#include "monoquad/sim/world.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/ros_params.h"

namespace monoquad {
namespace {

using common::ParamReader;
using common::Range;
using namespace ros_conv;

sensor_msgs::CameraInfo cameraInfo(const sim::CameraModel& c) {
  sensor_msgs::CameraInfo info;
  info.header.frame_id = "camera";
  info.width = c.width;
  info.height = c.height;
  info.distortion_model = c.distortion_model;
  info.D = c.D;
  info.K = {c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0};
  info.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  info.P = {c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  return info;
}

class QuadSimNode {
 public:
  int run();

 private:
  void onMotorCommand(const MotorCommand::ConstPtr& msg);
  void onFusionState(const FusionState::ConstPtr& msg) { last_fusion_stamp_ = msg->header.stamp.toSec(); }
  void onVoStatus(const VoStatus::ConstPtr& msg) {
    if (std::isfinite(msg->header.stamp.toSec())) last_vo_stamp_ = std::max(last_vo_stamp_, msg->header.stamp.toSec());
  }
  // Processes callbacks until `done()` or the lockstep timeout (wall time); never blocks when
  // nobody publishes on `sub`.
  template <typename Done>
  void waitFor(const ros::Subscriber& sub, Done done);
  void publishImu(const sim::StepEvents& e);
  void publishCamera(double t);
  void publishStatus(double t);

  ros::NodeHandle nh_;
  std::unique_ptr<sim::Simulation> sim_;
  ros::Publisher clock_pub_, imu_pub_, odom_pub_, button_pub_, contact_pub_, status_pub_, image_pub_, info_pub_;
  ros::Subscriber cmd_sub_, vo_sub_, fusion_sub_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  std::unique_ptr<sim::CameraRenderer> renderer_;
  sensor_msgs::CameraInfo camera_info_;
  sensor_msgs::Imu imu_msg_;
  common::RejectCounter rejects_;
  double pace_ = 0.0;  // sim seconds per wall second at most (0: unpaced lockstep)
  bool realtime_ = false, wait_command_ = true, wait_vo_ = true, wait_fusion_ = true;
  double lockstep_timeout_ = 1.0;
  double last_cmd_stamp_ = -INFINITY, last_vo_stamp_ = -INFINITY, last_fusion_stamp_ = -INFINITY;
  double last_frame_stamp_ = -INFINITY;
  std::uint64_t disarmed_ = 0, lockstep_timeouts_ = 0;
  ros::WallTime wall_start_;
};

void QuadSimNode::onMotorCommand(const MotorCommand::ConstPtr& msg) {
  const double stamp = msg->header.stamp.toSec();
  if (stamp < last_cmd_stamp_) {
    if (rejects_.reject("stamp_backwards")) ROS_WARN("quad_sim: /motor_command stamp went backwards: dropped (counted)");
    return;
  }
  last_cmd_stamp_ = stamp;  // a malformed command still answers its IMU sample
  const sim::RotorArray delta{msg->delta[0], msg->delta[1], msg->delta[2], msg->delta[3]};
  switch (sim_->submitCommand(delta, msg->armed)) {
    case sim::MotorCommandGate::Result::kRejected: {
      bool finite = true;
      for (double d : delta) finite = finite && std::isfinite(d);
      const std::string kind = finite ? "delta_out_of_range" : "delta_not_finite";
      if (rejects_.reject(kind)) {
        ROS_WARN_STREAM("quad_sim: /motor_command rejected (" << kind << "): the motors keep the last valid "
                        "command for command_timeout, then stop; further ones are counted on /sim/status");
      }
      break;
    }
    case sim::MotorCommandGate::Result::kDisarmed:
      ++disarmed_;
      break;
    case sim::MotorCommandGate::Result::kAccepted:
      break;
  }
}

template <typename Done>
void QuadSimNode::waitFor(const ros::Subscriber& sub, Done done) {
  ros::CallbackQueue& queue = *ros::getGlobalCallbackQueue();
  queue.callAvailable();
  if (realtime_ || sub.getNumPublishers() == 0) return;
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(lockstep_timeout_);
  while (!done() && ros::ok()) {
    if (ros::WallTime::now() > deadline) {
      if (lockstep_timeouts_++ == 0) {
        ROS_WARN_STREAM("quad_sim: lockstep wait on " << sub.getTopic() << " timed out after "
                        << lockstep_timeout_ << " s (counted on /sim/status)");
      }
      return;
    }
    queue.callAvailable(ros::WallDuration(0.0005));
  }
}

void QuadSimNode::publishImu(const sim::StepEvents& e) {
  const ros::Time stamp(e.imu->t);
  rosgraph_msgs::Clock clock;
  clock.clock = stamp;
  clock_pub_.publish(clock);

  imu_msg_.header.stamp = stamp;
  imu_msg_.angular_velocity = toVector3Msg(e.imu->gyro);
  imu_msg_.linear_acceleration = toVector3Msg(e.imu->accel);
  imu_pub_.publish(imu_msg_);

  const sim::TruthSample& s = e.imu_truth;
  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = "world";
  odom.child_frame_id = "base_link_gt";
  odom.pose.pose = toPoseMsg(s.p_ES, s.q_ES);
  odom.twist.twist.linear = toVector3Msg(s.q_ES.conjugate() * s.v_ES);  // child frame (nav_msgs)
  odom.twist.twist.angular = toVector3Msg(s.omega_S);
  odom_pub_.publish(odom);

  geometry_msgs::TransformStamped tf;
  tf.header = odom.header;
  tf.child_frame_id = odom.child_frame_id;
  tf.transform = toTransformMsg(odom.pose.pose);
  tf_->sendTransform(tf);
}

void QuadSimNode::publishCamera(double t) {
  // Lockstep: frame j + 1 waits for the VO's status of frame j.
  if (wait_vo_ && std::isfinite(last_frame_stamp_)) {
    waitFor(vo_sub_, [&] { return last_vo_stamp_ >= last_frame_stamp_ - 1e-9; });
  }
  const ros::Time stamp(t);
  camera_info_.header.stamp = stamp;
  if (renderer_) {
    std::vector<Eigen::Isometry3d> T_E_C;
    const Eigen::Isometry3d& T_S_C = sim_->dynamics().airframe().T_S_camera;
    for (double ts : renderer_->subframeTimes(t)) {
      const sim::TruthSample s = sim_->truthAt(ts);
      Eigen::Isometry3d T_E_S = Eigen::Isometry3d::Identity();
      T_E_S.linear() = s.q_ES.toRotationMatrix();
      T_E_S.translation() = s.p_ES;
      T_E_C.push_back(T_E_S * T_S_C);
    }
    cv::Mat image;
    renderer_->render(T_E_C, t, image);
    sensor_msgs::Image msg;
    msg.header = camera_info_.header;
    msg.height = image.rows;
    msg.width = image.cols;
    msg.encoding = "mono8";
    msg.step = image.cols;
    msg.data.resize(static_cast<std::size_t>(image.rows) * image.cols);
    for (int r = 0; r < image.rows; ++r) std::memcpy(&msg.data[r * image.cols], image.ptr(r), image.cols);
    image_pub_.publish(msg);
  }
  info_pub_.publish(camera_info_);
  last_frame_stamp_ = t;
}

void QuadSimNode::publishStatus(double t) {
  SimStatus st;
  st.header.stamp = ros::Time(t);
  st.held = sim_->held();
  st.crashed = sim_->dynamics().crashed();
  st.commands_rejected = rejects_.total();
  st.commands_disarmed = disarmed_;
  st.command_timeouts = sim_->commandTimeouts();
  st.lockstep_timeouts = lockstep_timeouts_;
  const sim::RotorArray T = sim_->dynamics().thrusts();
  for (int i = 0; i < 4; ++i) st.thrust[i] = T[i];
  const double wall = (ros::WallTime::now() - wall_start_).toSec();
  st.real_time_factor = wall > 0.0 ? t / wall : 0.0;
  status_pub_.publish(st);
}

int QuadSimNode::run() {
  ros::NodeHandle pnh("~");
  ros_nodes::RosParamSource source(pnh);
  ParamReader reader(source);
  const common::Airframe airframe = ros_nodes::loadAirframeParams(reader);
  const std::string scenario_file = ros_nodes::resolvePath(reader.requireString("scenario_file"));
  const std::uint64_t seed = static_cast<std::uint64_t>(reader.getInt("seed", 1, Range::closed(0, 2147483647)));
  realtime_ = reader.getBool("realtime", false);
  // A lockstep run that is recorded must not outrun rosbag record: its per-topic subscriber
  // queues drop messages when a burst of sim time arrives faster than it writes.
  const double max_speed = reader.getDouble("max_speed", 0.0, Range::nonNegative());
  pace_ = realtime_ ? 1.0 : max_speed;
  const bool render = reader.getBool("render", true);  // false: camera_info only
  lockstep_timeout_ = reader.getDouble("lockstep/timeout", 1.0, Range::positive());
  wait_command_ = reader.getBool("lockstep/wait_command", true);
  wait_vo_ = reader.getBool("lockstep/wait_vo", true);
  wait_fusion_ = reader.getBool("lockstep/wait_fusion", true);
  const bool expect_command = reader.getBool("startup/expect_command", false);
  const bool expect_vo = reader.getBool("startup/expect_vo", false);
  // Space-separated node names (resolved in this node's namespace) that must be registered.
  const std::string expect_nodes = reader.getString("startup/expect_nodes", "");
  const double startup_timeout = reader.getDouble("startup/timeout", 60.0, Range::nonNegative());
  const double startup_settle = reader.getDouble("startup/settle", 1.0, Range::closed(0.0, 60.0));
  std::string world_path = reader.getString("world", "");
  sim::SimulationParams params;
  params.duration = reader.getDouble("duration", 0.0, Range::nonNegative());
  params.command_timeout = reader.getDouble("command_timeout", params.command_timeout, Range::positive());
  ParamReader dyn_reader(source, "dynamics");
  params.dynamics = sim::DynamicsParams::fromParams(dyn_reader);
  params.dynamics.collision_box = sim::collisionBoxFromUrdf(
      reader.getString("urdf_path", ros_nodes::packageFile("config/airframe.urdf")));
  ParamReader imu_reader(source, "imu");
  params.imu = sim::ImuParams::fromParams(imu_reader);
  ParamReader cam_reader(source, "camera");
  sim::CameraModel camera = sim::CameraModel::fromParams(cam_reader);
  const sim::RenderSettings render_settings = sim::RenderSettings::fromParams(cam_reader);
  params.camera_rate = render_settings.frame_rate;
  for (const ParamReader* r : {&reader, &dyn_reader, &imu_reader, &cam_reader}) ros_nodes::printParams(*r);

  try {
    const sim::Scenario scenario = sim::Scenario::load(scenario_file, seed);
    if (world_path.empty()) world_path = scenario.world;
    if (render) renderer_ = std::make_unique<sim::CameraRenderer>(camera, sim::World::load(ros_nodes::resolvePath(world_path)),
                                                                  render_settings, seed);
    sim_ = std::make_unique<sim::Simulation>(airframe, scenario, params, seed);
  } catch (const std::runtime_error& e) {  // ScenarioError, WorldError, TrajectoryError
    ROS_FATAL_STREAM("quad_sim: " << e.what());
    return 2;
  }
  camera_info_ = cameraInfo(camera);
  imu_msg_.header.frame_id = "imu";
  imu_msg_.orientation_covariance[0] = -1.0;  // no orientation
  for (int i = 0; i < 3; ++i) {
    imu_msg_.angular_velocity_covariance[4 * i] = std::pow(params.imu.gyro.noise_density, 2) * params.imu.rate;
    imu_msg_.linear_acceleration_covariance[4 * i] = std::pow(params.imu.accel.noise_density, 2) * params.imu.rate;
  }

  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  imu_pub_ = nh_.advertise<sensor_msgs::Imu>("/imu/data_raw", 100);
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("/ground_truth/odom", 100);
  button_pub_ = nh_.advertise<std_msgs::Bool>("/button", 10);
  contact_pub_ = nh_.advertise<SimContact>("/sim/contact", 10, true);
  status_pub_ = nh_.advertise<SimStatus>("/sim/status", 10);
  image_pub_ = nh_.advertise<sensor_msgs::Image>("/camera/image_raw", 4);
  info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("/camera/camera_info", 10);
  tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  cmd_sub_ = nh_.subscribe("/motor_command", 10, &QuadSimNode::onMotorCommand, this, ros::TransportHints().tcpNoDelay());
  vo_sub_ = nh_.subscribe("/vo/status", 10, &QuadSimNode::onVoStatus, this, ros::TransportHints().tcpNoDelay());
  fusion_sub_ = nh_.subscribe("/fusion/state", 10, &QuadSimNode::onFusionState, this,
                              ros::TransportHints().tcpNoDelay());

  ROS_INFO_STREAM("quad_sim: scenario " << scenario_file << ", " << sim_->duration() << " s, seed " << seed
                  << (realtime_ ? ", real time" : ", lockstep"));
  // Time must not start before the nodes this run depends on are connected: otherwise a fast
  // lockstep run would be over (or past the release) before the controller even listens.
  const ros::WallTime startup_deadline = ros::WallTime::now() + ros::WallDuration(startup_timeout);
  std::vector<std::string> missing_nodes;
  auto connected = [&] {
    missing_nodes.clear();
    std::vector<std::string> nodes;
    ros::master::getNodes(nodes);
    std::istringstream names(expect_nodes);
    for (std::string name; names >> name;) {
      if (std::find(nodes.begin(), nodes.end(), ros::names::resolve(name)) == nodes.end()) missing_nodes.push_back(name);
    }
    return missing_nodes.empty() && (!expect_command || cmd_sub_.getNumPublishers() > 0) &&
           (!expect_vo || vo_sub_.getNumPublishers() > 0);
  };
  while (ros::ok() && !connected() && ros::WallTime::now() < startup_deadline) ros::WallDuration(0.1).sleep();
  if (!connected()) {
    std::string list;
    for (const auto& n : missing_nodes) list += " " + n;
    ROS_WARN_STREAM("quad_sim: after " << startup_timeout << " s the expected nodes/publishers are not all up"
                    << (list.empty() ? "" : " (missing:" + list + ")") << "; starting anyway");
  }
  ros::WallDuration(startup_settle).sleep();  // the rest of the chain connects meanwhile
  wall_start_ = ros::WallTime::now();
  double pending_frame = -1.0;  // stamp of the frame waiting for the end of its exposure (< 0: none)
  std::uint64_t status_count = 0;
  while (ros::ok() && !sim_->finished()) {
    const sim::StepEvents& e = sim_->step();
    const double t = sim_->time();
    if (e.released) ROS_INFO("quad_sim: released by the hand at %.3f s", t);
    if (e.contact) {
      SimContact c;
      c.header.stamp = ros::Time(e.contact->t);
      c.header.frame_id = "world";
      c.event = static_cast<std::uint8_t>(e.contact->type == sim::ContactEvent::Type::kLiftoff    ? SimContact::LIFTOFF
                                          : e.contact->type == sim::ContactEvent::Type::kTouchdown ? SimContact::TOUCHDOWN
                                                                                                   : SimContact::CRASH);
      c.in_contact = sim_->dynamics().inContact();
      c.impact_speed = e.contact->impact_speed;
      c.tilt = e.contact->tilt;
      c.position = toPointMsg(e.contact->p_ES);
      contact_pub_.publish(c);
      if (c.event == SimContact::CRASH) ROS_WARN("quad_sim: crash at %.3f s (%.2f m/s)", t, c.impact_speed);
    }
    if (e.button) {
      std_msgs::Bool b;
      b.data = *e.button;
      button_pub_.publish(b);
    }
    if (e.camera_time) pending_frame = *e.camera_time;
    // A frame is published once the physics has passed the end of its exposure.
    if (pending_frame >= 0.0 && (!renderer_ || t >= renderer_->subframeTimes(pending_frame).back() - 1e-9)) {
      publishCamera(pending_frame);
      pending_frame = -1.0;
    }
    if (e.imu) {
      publishImu(e);
      if (status_count++ % (params.imu.rate / 10) == 0) publishStatus(t);
      if (pace_ > 0.0) {
        const ros::WallTime due = wall_start_ + ros::WallDuration(e.imu->t / pace_);
        if (due > ros::WallTime::now()) (due - ros::WallTime::now()).sleep();
      }
      const double t_k = e.imu->t;
      if (wait_command_) waitFor(cmd_sub_, [&] { return last_cmd_stamp_ >= t_k - 1e-9; });
      if (wait_fusion_) waitFor(fusion_sub_, [&] { return last_fusion_stamp_ >= t_k - 1e-9; });
      if (!wait_command_ && !wait_fusion_) ros::getGlobalCallbackQueue()->callAvailable();
    }
  }
  publishStatus(sim_->time());
  const double wall = (ros::WallTime::now() - wall_start_).toSec();
  ROS_INFO("quad_sim: done, %.1f s simulated in %.1f s wall (x%.1f); %lu commands rejected, %lu lockstep "
           "timeouts", sim_->time(), wall, sim_->time() / std::max(wall, 1e-9),
           static_cast<unsigned long>(rejects_.total()), static_cast<unsigned long>(lockstep_timeouts_));
  ros::WallDuration(0.2).sleep();  // let the last messages go out
  return 0;
}

int body() {
  QuadSimNode node;
  return node.run();
}

}  // namespace
}  // namespace monoquad

int main(int argc, char** argv) { return monoquad::ros_nodes::runNode("quad_sim", argc, argv, &monoquad::body); }
