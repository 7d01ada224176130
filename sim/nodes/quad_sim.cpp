// quad_sim: the simulator node. Translates monoquad::sim::Simulation to ROS: /clock,
// imu/data_raw, ground_truth/odom + TF world -> base_link_gt, button, sim/contact,
// sim/status, camera/image_raw + camera/camera_info, power/state with a power model
// (docs/power.md), with flow_sensors/enabled also range and flow_camera/image_raw +
// camera_info (flow_sensors.h); listens to motor_command and, in lockstep, fusion/state,
// vo/status, lockstep/ack and controller/status (docs/architecture.md "Time and lockstep",
// docs/sim.md). Topic names are relative (a launch can push the node into a namespace) except
// /clock, which ROS requires global; frame ids are parameters (frames/*).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include <ros/callback_queue.h>

#include <ros/ros.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/BatteryState.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Header.h>
#include <tf2_ros/transform_broadcaster.h>

#include "monoquad/ControllerStatus.h"
#include "monoquad/FusionState.h"
#include "monoquad/MotorCommand.h"
#include "monoquad/SimContact.h"
#include "monoquad/SimStatus.h"
#include "monoquad/VoStatus.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/power/overlay_params.h"
#include "monoquad/sim/camera_renderer.h"
#include "monoquad/sim/simulation.h"
#include "monoquad/sim/world.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/power_state.h"
#include "monoquad/ros/ros_params.h"
#include "flow_sensors.h"

namespace monoquad {
namespace {

using common::ParamReader;
using common::Range;
using namespace ros_conv;

constexpr double kSameStamp = 1e-9;  // [s] stamps closer than this answer the same sample
constexpr int kStatusRate = 10;      // [Hz] sim/status
constexpr int kPowerRate = 50;       // [Hz] power/state

sensor_msgs::CameraInfo cameraInfo(const sim::CameraModel& c, const std::string& frame) {
  sensor_msgs::CameraInfo info;
  info.header.frame_id = frame;
  info.width = c.width;
  info.height = c.height;
  info.distortion_model = c.distortion_model;
  info.D = c.D;
  info.K = {c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0};
  info.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  info.P = {c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  return info;
}

// Everything read from the parameter server at start-up.
struct SimNodeConfig {
  common::Airframe airframe;
  std::string scenario_file;
  std::string world_path;  // empty: the scenario's own
  std::uint64_t seed = 1;
  bool render = true;
  sim::SimulationParams params;
  sim::CameraModel camera;             // the lens the images are rendered with
  sim::PublishedCamera published;      // camera_info and the stamps: the calibration's view
  sim::RenderSettings render_settings;
  std::optional<sim_nodes::FlowSensorsConfig> flow_sensors;  // off: none
  bool expect_command = false, expect_vo = false;
  std::string expect_nodes;  // space-separated node names (resolved in this node's namespace)
  double startup_timeout = 60.0, startup_settle = 1.0;
  double shutdown_linger = 0.2;  // [s wall] up after the last sample
  double report_timeout = 60.0;  // [s wall] at most, for the end-of-run reports (sim/report_done)
};

struct Frames {
  std::string world, body_truth, imu, camera;
};

class QuadSimNode {
 public:
  int run();

 private:
  SimNodeConfig loadParams();
  bool build(const SimNodeConfig& c);  // false: the scenario or world cannot be loaded
  void advertise();
  void waitForGraph(const SimNodeConfig& c);
  void stepAll();
  void publishContact(const sim::ContactEvent& contact);
  void onImuSample(const sim::StepEvents& e);

  void onMotorCommand(const MotorCommand::ConstPtr& msg);
  void onAck(const ros::MessageEvent<const std_msgs::Header>& event);
  void onControllerStatus(const ControllerStatus::ConstPtr& msg) { controller_button_ = msg->button_pressed; }
  bool allAcked(double t) const;
  void onReportDone(const ros::MessageEvent<const std_msgs::Header>& event) {
    reports_done_.insert(event.getPublisherName());
  }
  void waitForReports(double timeout);
  void onFusionState(const FusionState::ConstPtr& msg) { last_fusion_stamp_ = msg->header.stamp.toSec(); }
  void onVoStatus(const VoStatus::ConstPtr& msg) {
    if (std::isfinite(msg->header.stamp.toSec())) last_vo_stamp_ = std::max(last_vo_stamp_, msg->header.stamp.toSec());
  }
  // Processes callbacks until `done()` or the lockstep timeout (wall time); never blocks when
  // nobody publishes on `sub`.
  template <typename Done>
  void waitFor(const ros::Subscriber& sub, Done done);
  void publishImu(const sim::StepEvents& e);
  void paceStalledImu(double t);
  bool frameDue(double t_frame, double t) const;
  void startFrame(double t_frame, const sim::CameraFaults& faults);
  void publishCamera();
  void publishStatus(double t);
  void publishPower(double t);

  ros::NodeHandle nh_;
  std::unique_ptr<sim::Simulation> sim_;
  ros::Publisher clock_pub_, imu_pub_, odom_pub_, button_pub_, contact_pub_, status_pub_, image_pub_, info_pub_;
  ros::Subscriber cmd_sub_, vo_sub_, fusion_sub_, ack_sub_, report_sub_, controller_status_sub_;
  Frames frames_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  std::unique_ptr<sim::CameraRenderer> renderer_;
  std::unique_ptr<sim_nodes::FlowSensors> flow_sensors_;
  sensor_msgs::CameraInfo camera_info_;
  sim::PublishedCamera published_camera_;
  sensor_msgs::Imu imu_msg_;
  common::RejectCounter rejects_;
  double pace_ = 0.0;  // sim seconds per wall second at most (0: unpaced lockstep)
  bool realtime_ = false, wait_command_ = true, wait_vo_ = true, wait_fusion_ = true, wait_ack_ = true;
  double lockstep_timeout_ = 1.0;
  double last_cmd_stamp_ = -INFINITY, last_vo_stamp_ = -INFINITY, last_fusion_stamp_ = -INFINITY;
  std::optional<double> last_frame_stamp_;  // of the last frame published
  std::map<std::string, double> acks_;  // lockstep/ack publisher -> newest stamp
  std::set<std::string> reports_done_;  // sim/report_done publishers that sent theirs
  std::optional<bool> pending_button_;  // sent after the command of the next IMU sample
  bool sent_button_ = false;            // the level last sent on button
  bool controller_button_ = false;      // the level the controller last reported taking
  std::optional<double> pending_frame_;  // true exposure middle of the frame waiting to be sent
  sim::CameraFaults pending_faults_;     // its scripted faults (frozen, delivered late)
  cv::Mat last_image_;                   // the last image published: a frozen camera repeats it
  // The frame being rendered (on its own thread) and transferred: one at a time, so the
  // renderer's state (auto exposure, noise) advances in frame order.
  struct FrameInFlight {
    double stamp = 0.0;       // [s] published stamp
    double publish_at = 0.0;  // [s] sim time it goes out
    std::future<cv::Mat> image;  // not valid without a renderer (camera_info only)
  };
  std::optional<FrameInFlight> in_flight_;
  std::uint64_t status_count_ = 0;
  std::uint64_t status_every_ = 40;  // IMU samples per /sim/status (10 Hz)
  std::uint64_t power_every_ = 8;    // IMU samples per power/state (50 Hz)
  ros::Publisher power_pub_;
  double nominal_voltage_ = 0.0;
  std::uint64_t disarmed_ = 0, lockstep_timeouts_ = 0;
  ros::WallTime wall_start_;
  std::optional<double> stall_t_;  // sim time at the start of the current IMU stall
  ros::WallTime stall_wall_;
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

void QuadSimNode::onAck(const ros::MessageEvent<const std_msgs::Header>& event) {
  const double stamp = event.getMessage()->stamp.toSec();
  auto [it, inserted] = acks_.emplace(event.getPublisherName(), stamp);
  if (!inserted) it->second = std::max(it->second, stamp);
}

// Every node connected on lockstep/ack has answered the sample stamped t.
bool QuadSimNode::allAcked(double t) const {
  std::size_t answered = 0;
  for (const auto& [name, stamp] : acks_) answered += stamp >= t - kSameStamp ? 1 : 0;
  return answered >= ack_sub_.getNumPublishers();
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

// IMU stall (scenario fault imu_stall): nothing answers a sample that was not sent, so the run goes
// on at wall speed, as the world would, and the nodes' watchdogs see silence on both clocks.
void QuadSimNode::paceStalledImu(double t) {
  if (!stall_t_) {
    stall_t_ = t;
    stall_wall_ = ros::WallTime::now();
  }
  const double remaining = (t - *stall_t_) - (ros::WallTime::now() - stall_wall_).toSec();
  if (remaining > 0.0) ros::WallDuration(remaining).sleep();
  ros::getGlobalCallbackQueue()->callAvailable();
}

void QuadSimNode::publishImu(const sim::StepEvents& e) {
  const ros::Time stamp(e.imu->t);
  if (flow_sensors_) flow_sensors_->onImuSample(e.imu->t, e.imu_truth, sim_->dynamics().airframe().T_S_camera);
  rosgraph_msgs::Clock clock;
  clock.clock = stamp;
  clock_pub_.publish(clock);

  imu_msg_.header.stamp = ros::Time(std::max(0.0, e.imu_stamp));  // the stamp faults (jitter, jump) only here
  imu_msg_.angular_velocity = toVector3Msg(e.imu->gyro);
  imu_msg_.linear_acceleration = toVector3Msg(e.imu->accel);
  if (!e.imu_stalled) imu_pub_.publish(imu_msg_);

  const sim::TruthSample& s = e.imu_truth;
  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = frames_.world;
  odom.child_frame_id = frames_.body_truth;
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

// A frame is rendered once the physics has passed the end of its exposure and its stamp (a late
// stamp is the time the image arrives).
bool QuadSimNode::frameDue(double t_frame, double t) const {
  return t >= published_camera_.stamp(t_frame) - kSameStamp &&
         (!renderer_ || t >= renderer_->subframeTimes(t_frame).back() - kSameStamp);
}

// t_frame: the true middle of the exposure; the messages carry the published stamp (time_offset).
// The image goes out camera/transfer_latency later; camera_info alone (no rendering, the VO
// emulator's trigger) has nothing to transfer and goes out at once.
// A frozen camera (scenario faults) repeats the last image; a latency spike delivers the frame
// late, and the frames due meanwhile are lost (one frame in flight).
void QuadSimNode::startFrame(double t_frame, const sim::CameraFaults& faults) {
  FrameInFlight frame;
  frame.stamp = published_camera_.stamp(t_frame);
  frame.publish_at = (renderer_ ? std::max(frame.stamp, renderer_->subframeTimes(t_frame).back()) +
                                      published_camera_.transfer_latency
                                : frame.stamp) +
                     faults.extra_latency;
  if (renderer_ && faults.frozen && !last_image_.empty()) {
    std::promise<cv::Mat> repeated;
    repeated.set_value(last_image_);
    frame.image = repeated.get_future();
  } else if (renderer_) {
    std::vector<Eigen::Isometry3d> T_E_C = renderer_->subframePoses(
        t_frame, [this](double ts) { return sim::bodyPose(sim_->truthAt(ts)); }, sim_->dynamics().airframe().T_S_camera);
    sim::CameraRenderer* renderer = renderer_.get();
    frame.image = std::async(std::launch::async, [renderer, T_E_C = std::move(T_E_C), t_frame] {
      cv::Mat image;
      renderer->render(T_E_C, t_frame, image);
      return image;
    });
  }
  in_flight_ = std::move(frame);
}

void QuadSimNode::publishCamera() {
  FrameInFlight& frame = *in_flight_;
  // Lockstep: frame j + 1 waits for the VO's status of frame j.
  if (wait_vo_ && last_frame_stamp_) {
    waitFor(vo_sub_, [&] { return last_vo_stamp_ >= *last_frame_stamp_ - kSameStamp; });
  }
  camera_info_.header.stamp = ros::Time(frame.stamp);
  if (frame.image.valid()) {
    const cv::Mat image = frame.image.get();
    last_image_ = image;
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
  last_frame_stamp_ = frame.stamp;
  in_flight_.reset();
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

// Without a power model: the ideal source, the nominal bus.
void QuadSimNode::publishPower(double t) {
  ros_conv::PowerReading r;
  r.voltage = nominal_voltage_;
  r.location = power::sourceName(power::Source::kIdeal);
  if (const power::PowerState* p = sim_->powerState()) {
    const power::Source source = sim_->powerSystem()->params().source;
    r.voltage = p->bus_voltage;
    r.load_current = p->load_current;
    if (p->capacity > 0.0) {
      r.charge = p->charge;
      r.capacity = p->capacity;
      r.soc = p->soc;
    }
    r.location = power::sourceName(source);
    if (source == power::Source::kTether) {
      r.location += "/" + power::converterStateName(p->converter);
      r.supply_feeding = p->converter == power::ConverterState::kOn;
      r.supply_lost = p->converter == power::ConverterState::kSupplyLost;
    }
  }
  sensor_msgs::BatteryState m = ros_conv::toBatteryState(r);
  m.header.stamp = ros::Time(t);
  m.header.frame_id = frames_.imu;
  power_pub_.publish(m);
}

SimNodeConfig QuadSimNode::loadParams() {
  ros::NodeHandle pnh("~");
  ros_nodes::RosParamSource source(pnh);
  ParamReader reader(source);
  SimNodeConfig c;
  c.airframe = ros_nodes::loadAirframeParams(reader);
  c.scenario_file = ros_nodes::resolvePath(reader.requireString("scenario_file"));
  c.seed = static_cast<std::uint64_t>(reader.getInt("seed", 1, Range::closed(0, 2147483647)));
  realtime_ = reader.getBool("realtime", false);
  // A lockstep run that is recorded must not outrun rosbag record: its per-topic subscriber
  // queues drop messages when a burst of sim time arrives faster than it writes.
  const double max_speed = reader.getDouble("max_speed", 0.0, Range::nonNegative());
  pace_ = realtime_ ? 1.0 : max_speed;
  c.render = reader.getBool("render", true);  // false: camera_info only
  lockstep_timeout_ = reader.getDouble("lockstep/timeout", lockstep_timeout_, Range::positive());
  wait_command_ = reader.getBool("lockstep/wait_command", true);
  wait_vo_ = reader.getBool("lockstep/wait_vo", true);
  wait_fusion_ = reader.getBool("lockstep/wait_fusion", true);
  wait_ack_ = reader.getBool("lockstep/wait_ack", true);
  c.expect_command = reader.getBool("startup/expect_command", false);
  c.expect_vo = reader.getBool("startup/expect_vo", false);
  c.expect_nodes = reader.getString("startup/expect_nodes", "");
  c.startup_timeout = reader.getDouble("startup/timeout", 60.0, Range::nonNegative());
  c.startup_settle = reader.getDouble("startup/settle", 1.0, Range::closed(0.0, 60.0));
  c.shutdown_linger = reader.getDouble("shutdown/linger", 0.2, Range::closed(0.0, 60.0));
  c.report_timeout = reader.getDouble("shutdown/report_timeout", 60.0, Range::closed(0.0, 600.0));
  frames_.world = reader.requireString("frames/world");
  frames_.body_truth = reader.requireString("frames/body_truth");
  frames_.imu = reader.requireString("frames/imu");
  frames_.camera = reader.requireString("frames/camera");
  c.world_path = reader.getString("world", "");
  c.params.duration = reader.getDouble("duration", 0.0, Range::nonNegative());
  c.params.command_timeout = reader.getDouble("command_timeout", c.params.command_timeout, Range::positive());
  ParamReader dyn_reader(source, "dynamics");
  c.params.dynamics = sim::DynamicsParams::fromParams(dyn_reader);
  c.params.dynamics.collision_box = sim::collisionBoxFromUrdf(
      reader.getString("urdf_path", ros_nodes::packageFile("config/airframe.urdf")));
  ParamReader imu_reader(source, "imu");
  c.params.imu = sim::ImuParams::fromParams(imu_reader);
  ParamReader cam_reader(source, "camera");
  c.camera = sim::CameraModel::fromParams(cam_reader);
  c.published = sim::PublishedCamera::fromParams(cam_reader, c.camera);
  c.render_settings = sim::RenderSettings::fromParams(cam_reader);
  // A frame waits for its stamp and its transfer; the next one must not be due before it went out.
  if (!(c.published.time_offset < 1.0 / c.render_settings.frame_rate)) {
    throw common::ParamError(cam_reader.prefix() + "/time_offset: must be shorter than the frame period");
  }
  if (!(std::max(c.published.time_offset, 0.0) + c.published.transfer_latency < 1.0 / c.render_settings.frame_rate)) {
    throw common::ParamError(cam_reader.prefix() + "/transfer_latency: with time_offset, must be shorter than the frame period");
  }
  c.params.camera_rate = c.render_settings.frame_rate;
  c.flow_sensors = sim_nodes::FlowSensorsConfig::load(source);
  for (const ParamReader* r : {&reader, &dyn_reader, &imu_reader, &cam_reader}) ros_nodes::printParams(*r);
  return c;
}

bool QuadSimNode::build(const SimNodeConfig& c) {
  try {
    const sim::Scenario scenario = sim::Scenario::load(c.scenario_file, c.seed);
    sim::SimulationParams sim_params = c.params;
    {  // the scenario's power block over config/power.yaml (this node's power/*)
      ros::NodeHandle pnh("~");
      ros_nodes::RosParamSource ros_source(pnh);
      const auto scenario_source = common::YamlParamSource::fromString(scenario.power_yaml.empty() ? "{}" : scenario.power_yaml);
      const power::OverlayParamSource source(scenario_source, ros_source);
      const power::PowerParams power = power::PowerParams::fromParams(source, c.airframe.propulsion.nominal_voltage);
      if (power.source != power::Source::kIdeal) {
        sim_params.power = power;
        ROS_INFO_STREAM("quad_sim: power model " << power::sourceName(power.source));
      }
    }
    const std::string world_path = c.world_path.empty() ? scenario.world : c.world_path;
    const std::shared_ptr<const sim::World> world =
        c.render || c.flow_sensors ? sim::World::load(ros_nodes::resolvePath(world_path)) : nullptr;
    if (c.render) renderer_ = std::make_unique<sim::CameraRenderer>(c.camera, world, c.render_settings, c.seed);
    if (c.flow_sensors) {
      flow_sensors_ = std::make_unique<sim_nodes::FlowSensors>(*c.flow_sensors, world, c.seed,
                                                              cameraInfo(c.flow_sensors->camera, frames_.camera), nh_);
    }
    sim_ = std::make_unique<sim::Simulation>(c.airframe, scenario, sim_params, c.seed);
    if (renderer_) renderer_->setFaults(&sim_->scenario().faults);
  } catch (const std::runtime_error& e) {  // ScenarioError, WorldError, TrajectoryError, power's errors
    ROS_FATAL_STREAM("quad_sim: " << e.what());
    return false;
  }
  published_camera_ = c.published;
  camera_info_ = cameraInfo(c.published.info, frames_.camera);
  status_every_ = std::max(1, c.params.imu.rate / kStatusRate);
  power_every_ = std::max(1, c.params.imu.rate / kPowerRate);
  nominal_voltage_ = c.airframe.propulsion.nominal_voltage;
  imu_msg_.header.frame_id = frames_.imu;
  imu_msg_.orientation_covariance[0] = -1.0;  // no orientation
  for (int i = 0; i < 3; ++i) {
    imu_msg_.angular_velocity_covariance[4 * i] = std::pow(c.params.imu.gyro.noise_density, 2) * c.params.imu.rate;
    imu_msg_.linear_acceleration_covariance[4 * i] = std::pow(c.params.imu.accel.noise_density, 2) * c.params.imu.rate;
  }
  return true;
}

void QuadSimNode::advertise() {
  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);  // global: ROS reads sim time there
  imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data_raw", 100);
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("ground_truth/odom", 100);
  button_pub_ = nh_.advertise<std_msgs::Bool>("button", 10);
  contact_pub_ = nh_.advertise<SimContact>("sim/contact", 10, true);
  status_pub_ = nh_.advertise<SimStatus>("sim/status", 10);
  power_pub_ = nh_.advertise<sensor_msgs::BatteryState>("power/state", 10);
  image_pub_ = nh_.advertise<sensor_msgs::Image>("camera/image_raw", 4);
  info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("camera/camera_info", 10);
  tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  const auto hints = ros::TransportHints().tcpNoDelay();
  cmd_sub_ = nh_.subscribe("motor_command", 10, &QuadSimNode::onMotorCommand, this, hints);
  vo_sub_ = nh_.subscribe("vo/status", 10, &QuadSimNode::onVoStatus, this, hints);
  fusion_sub_ = nh_.subscribe("fusion/state", 10, &QuadSimNode::onFusionState, this, hints);
  ack_sub_ = nh_.subscribe("lockstep/ack", 10, &QuadSimNode::onAck, this, hints);
  controller_status_sub_ = nh_.subscribe("controller/status", 10, &QuadSimNode::onControllerStatus, this, hints);
  report_sub_ = nh_.subscribe("sim/report_done", 10, &QuadSimNode::onReportDone, this, hints);
}

// Time must not start before the nodes this run depends on are connected: otherwise a fast
// lockstep run would be over (or past the release) before the controller even listens.
void QuadSimNode::waitForGraph(const SimNodeConfig& c) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(c.startup_timeout);
  std::vector<std::string> missing_nodes;
  auto connected = [&] {
    missing_nodes.clear();
    std::vector<std::string> nodes;
    ros::master::getNodes(nodes);
    std::istringstream names(c.expect_nodes);
    for (std::string name; names >> name;) {
      if (std::find(nodes.begin(), nodes.end(), ros::names::resolve(name)) == nodes.end()) missing_nodes.push_back(name);
    }
    return missing_nodes.empty() && (!c.expect_command || cmd_sub_.getNumPublishers() > 0) &&
           (!c.expect_vo || vo_sub_.getNumPublishers() > 0);
  };
  while (ros::ok() && !connected() && ros::WallTime::now() < deadline) ros::WallDuration(0.1).sleep();
  if (!connected()) {
    std::string list;
    for (const auto& n : missing_nodes) list += " " + n;
    ROS_WARN_STREAM("quad_sim: after " << c.startup_timeout << " s the expected nodes/publishers are not all up"
                    << (list.empty() ? "" : " (missing:" + list + ")") << "; starting anyway");
  }
  ros::WallDuration(c.startup_settle).sleep();  // the rest of the chain connects meanwhile
}

void QuadSimNode::publishContact(const sim::ContactEvent& contact) {
  SimContact c;
  c.header.stamp = ros::Time(contact.t);
  c.header.frame_id = frames_.world;
  c.event = static_cast<std::uint8_t>(contact.type == sim::ContactEvent::Type::kLiftoff    ? SimContact::LIFTOFF
                                      : contact.type == sim::ContactEvent::Type::kTouchdown ? SimContact::TOUCHDOWN
                                                                                           : SimContact::CRASH);
  c.in_contact = sim_->dynamics().inContact();
  c.impact_speed = contact.impact_speed;
  c.tilt = contact.tilt;
  c.position = toPointMsg(contact.p_ES);
  contact_pub_.publish(c);
  if (c.event == SimContact::CRASH) ROS_WARN("quad_sim: crash at %.3f s (%.2f m/s)", contact.t, c.impact_speed);
}

// One IMU sample k: publish it, pace, then the lockstep: the command answering it, the button
// (so that it reaches the controller before sample k + 1 whatever the load, never racing
// sample k), the estimator's state, and every lockstep/ack node (mission, planner).
void QuadSimNode::onImuSample(const sim::StepEvents& e) {
  const double t_k = e.imu->t;
  // The nodes answer the published stamp (a stamp fault moves it off t_k). After a jump back
  // the stamps stay below the ones already answered for a while: those waits end at once.
  const double stamp_k = e.imu_stamp;
  publishImu(e);
  if (status_count_ % power_every_ == 0) publishPower(t_k);
  if (status_count_++ % status_every_ == 0) publishStatus(t_k);
  if (pace_ > 0.0) {
    // The remaining time is read once: comparing and subtracting with two now() calls can
    // give a negative WallDuration, which sleep() takes as an unsigned 136 years.
    const double remaining = t_k / pace_ - (ros::WallTime::now() - wall_start_).toSec();
    if (remaining > 0.0) ros::WallDuration(remaining).sleep();
  }
  if (e.imu_stalled) {
    paceStalledImu(t_k);
  } else {
    stall_t_.reset();
    if (wait_command_) waitFor(cmd_sub_, [&] { return last_cmd_stamp_ >= stamp_k - kSameStamp; });
  }
  if (pending_button_) {
    std_msgs::Bool b;
    b.data = *pending_button_;
    button_pub_.publish(b);
    pending_button_.reset();
    // A change must reach the controller before sample k + 1: sent over its own connection, it
    // could be read after that sample on a loaded machine. The controller answers a change with
    // a controller/status that carries the new level.
    if (b.data != sent_button_) {
      sent_button_ = b.data;
      if (wait_command_) waitFor(controller_status_sub_, [&] { return controller_button_ == sent_button_; });
    }
  }
  if (!e.imu_stalled) {
    if (wait_fusion_) waitFor(fusion_sub_, [&] { return last_fusion_stamp_ >= stamp_k - kSameStamp; });
    if (wait_ack_) waitFor(ack_sub_, [&] { return allAcked(stamp_k); });
  }
  if (!wait_command_ && !wait_fusion_ && !wait_ack_) ros::getGlobalCallbackQueue()->callAvailable();
}

// The launch ends with this node, so it stays up until every node that reports on the run
// (flight_monitor: it is not in the lockstep and may lag behind on a loaded machine) has
// written its end-of-run report.
void QuadSimNode::waitForReports(double timeout) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && reports_done_.size() < report_sub_.getNumPublishers()) {
    if (ros::WallTime::now() > deadline) {
      ROS_WARN("quad_sim: %zu of %u end-of-run reports in after %.0f s: ending without the others",
               reports_done_.size(), report_sub_.getNumPublishers(), timeout);
      return;
    }
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));
  }
}

void QuadSimNode::stepAll() {
  wall_start_ = ros::WallTime::now();
  while (ros::ok() && !sim_->finished()) {
    const sim::StepEvents& e = sim_->step();
    const double t = sim_->time();
    if (e.released) ROS_INFO("quad_sim: released by the hand at %.3f s", t);
    if (e.contact) publishContact(*e.contact);
    if (e.button) pending_button_ = *e.button;
    if (e.camera_time) {
      pending_frame_ = *e.camera_time;
      pending_faults_ = e.camera_faults;
    }
    if (pending_frame_ && !in_flight_ && frameDue(*pending_frame_, t)) {
      startFrame(*pending_frame_, pending_faults_);
      pending_frame_.reset();
    }
    if (in_flight_ && t >= in_flight_->publish_at - kSameStamp) publishCamera();
    if (e.imu) onImuSample(e);
  }
}

int QuadSimNode::run() {
  const SimNodeConfig config = loadParams();
  if (!build(config)) return 2;
  advertise();
  ROS_INFO_STREAM("quad_sim: scenario " << config.scenario_file << ", " << sim_->duration() << " s, seed "
                  << config.seed << (realtime_ ? ", real time" : ", lockstep"));
  waitForGraph(config);
  stepAll();
  publishStatus(sim_->time());
  waitForReports(config.report_timeout);
  const double wall = (ros::WallTime::now() - wall_start_).toSec();
  ROS_INFO("quad_sim: done, %.1f s simulated in %.1f s wall (x%.1f); %lu commands rejected, %lu lockstep "
           "timeouts", sim_->time(), wall, sim_->time() / std::max(wall, 1e-9),
           static_cast<unsigned long>(rejects_.total()), static_cast<unsigned long>(lockstep_timeouts_));
  // The launch ends with this node: the last messages must go out, and the monitors publish
  // their end-of-run report meanwhile (computed from the last seconds of the run).
  ros::WallDuration(config.shutdown_linger).sleep();
  return 0;
}

int body() {
  QuadSimNode node;
  return node.run();
}

}  // namespace
}  // namespace monoquad

int main(int argc, char** argv) { return monoquad::ros_nodes::runNode("quad_sim", argc, argv, &monoquad::body); }
