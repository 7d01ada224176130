// power_monitor: the vehicle's power/state (sensor_msgs/BatteryState, fields in
// include/monoquad/ros/power_state.h and docs/power.md) from the ADC channels of a power module,
// read from files (sysfs) at a fixed rate: the same topic the simulator publishes. A reading
// that fails or is not a voltage is dropped, warned about once and counted (its status on
// /diagnostics); the node never exits for it.
#include <memory>
#include <optional>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/BatteryState.h>

#include "monoquad/common/input_guard.h"
#include "monoquad/power/adc_reading.h"
#include "monoquad/ros/node.h"
#include "monoquad/ros/node_diagnostics.h"
#include "monoquad/ros/power_state.h"
#include "monoquad/ros/ros_params.h"

namespace monoquad {
namespace {

class PowerMonitorNode {
 public:
  explicit PowerMonitorNode(const ros_nodes::NodeContext& context) : nh_(context.nh), diagnostics_(context) {
    ros_nodes::RosParamSource source(context.pnh);
    common::ParamReader r(source);
    voltage_.path = r.requireString("voltage/path");
    voltage_.scale = r.getDouble("voltage/scale", 1.0, common::Range::positive());
    voltage_.offset = r.getDouble("voltage/offset", 0.0);
    const std::string current_path = r.getString("current/path", "");
    if (!current_path.empty()) {
      current_ = power::AdcChannel{current_path, r.getDouble("current/scale", 1.0), r.getDouble("current/offset", 0.0)};
    }
    location_ = r.getString("location", "battery");
    frame_ = r.getString("frames/body", "base_link");
    const double rate = r.getDouble("rate", 20.0, common::Range::closed(0.5, 200.0));
    ros_nodes::printParams(r, context.name);
    pub_ = nh_.advertise<sensor_msgs::BatteryState>("power/state", 10);
    diagnostics_.updater().add("power input", this, &PowerMonitorNode::diagnose);
    timer_ = nh_.createTimer(ros::Duration(1.0 / rate), &PowerMonitorNode::onTimer, this);
  }

 private:
  void onTimer(const ros::TimerEvent&) {
    const std::optional<double> v = power::readAdc(voltage_);
    if (!v || *v <= 0.0) {
      if (rejects_.reject(v ? "voltage_not_positive" : "voltage_unreadable")) {
        ROS_WARN_STREAM("power_monitor: no valid voltage from " << voltage_.path << " (counted on /diagnostics)");
      }
      return;
    }
    ros_conv::PowerReading reading;
    reading.voltage = *v;
    reading.location = location_;
    if (current_) {
      const std::optional<double> i = power::readAdc(*current_);
      if (i) {
        reading.load_current = *i;
      } else if (rejects_.reject("current_unreadable")) {
        ROS_WARN_STREAM("power_monitor: no current from " << current_->path << " (counted on /diagnostics)");
      }
    }
    sensor_msgs::BatteryState m = ros_conv::toBatteryState(reading);
    m.header.stamp = ros::Time::now();
    m.header.frame_id = frame_;
    pub_.publish(m);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    stat.summary(rejects_.total() == 0 ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::WARN,
                 rejects_.total() == 0 ? "ok" : "bad readings dropped");
    stat.add("rejected_readings", rejects_.total());
  }

  ros::NodeHandle nh_;
  ros_nodes::NodeDiagnostics diagnostics_;
  power::AdcChannel voltage_;
  std::optional<power::AdcChannel> current_;
  std::string location_, frame_;
  ros::Publisher pub_;
  ros::Timer timer_;
  common::RejectCounter rejects_;
};

}  // namespace
}  // namespace monoquad

MONOQUAD_NODE(monoquad::PowerMonitorNode, PowerMonitorNodelet, "power_monitor")
