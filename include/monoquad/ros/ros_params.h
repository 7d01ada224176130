// ROS side of parameter loading: the parameter server as a monoquad::common::ParamSource,
// and the start-up helpers every node uses (load, validate, print once, exit cleanly on error).
#pragma once

#include <functional>
#include <string>

#include <ros/ros.h>

#include "monoquad/common/airframe.h"
#include "monoquad/common/params.h"

namespace monoquad {
namespace ros_nodes {

// Reads "a/b" as the private parameter ~a/b of the node handle given.
class RosParamSource : public common::ParamSource {
 public:
  explicit RosParamSource(const ros::NodeHandle& nh) : nh_(nh) {}
  bool has(const std::string& name) const override;
  bool getDouble(const std::string& name, double& value) const override;
  bool getBool(const std::string& name, bool& value) const override;
  bool getString(const std::string& name, std::string& value) const override;
  bool getDoubleList(const std::string& name, std::vector<double>& value) const override;

 private:
  ros::NodeHandle nh_;
};

// Prints the parameters a reader has read, once, at start-up. node: the name the lines start
// with (in a nodelet manager the nodelet's, not the process's).
void printParams(const common::ParamReader& reader, const std::string& node = ros::this_node::getName());

// Airframe from ~urdf_path and ~propulsion_path (defaults: the package's config/ files).
common::Airframe loadAirframeParams(common::ParamReader& reader);

// Path of a file inside this package ("config/airframe.urdf").
std::string packageFile(const std::string& relative);

// A parameter path as given when absolute (or empty), else a file inside this package.
std::string resolvePath(const std::string& path);

// Runs `body`; a ParamError or AirframeError is printed as a fatal configuration error naming
// the node and the parameter, and the answer is false instead of a crash.
bool runConfigured(const std::string& node, const std::function<void()>& body);

// ros::init, then `body` as runConfigured does: a configuration error exits with status 2.
int runNode(const std::string& name, int argc, char** argv, int (*body)());

}  // namespace ros_nodes
}  // namespace monoquad
