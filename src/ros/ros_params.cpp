#include "monoquad/ros/ros_params.h"

#include <iostream>

#include <ros/package.h>

namespace monoquad {
namespace ros_nodes {

bool RosParamSource::has(const std::string& name) const { return nh_.hasParam(name); }

namespace {
XmlRpc::XmlRpcValue fetch(const ros::NodeHandle& nh, const std::string& name, bool& found) {
  XmlRpc::XmlRpcValue v;
  found = nh.getParam(name, v);
  return v;
}
bool toDouble(XmlRpc::XmlRpcValue& v, double& out) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
    out = static_cast<double>(v);
    return true;
  }
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    out = static_cast<int>(v);
    return true;
  }
  return false;
}
}  // namespace

bool RosParamSource::getDouble(const std::string& name, double& value) const {
  bool found = false;
  XmlRpc::XmlRpcValue v = fetch(nh_, name, found);
  if (!found) return false;
  if (!toDouble(v, value)) throw common::ParamError("parameter '" + name + "' must be a number");
  return true;
}

bool RosParamSource::getBool(const std::string& name, bool& value) const {
  bool found = false;
  XmlRpc::XmlRpcValue v = fetch(nh_, name, found);
  if (!found) return false;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean) {
    throw common::ParamError("parameter '" + name + "' must be true or false");
  }
  value = static_cast<bool>(v);
  return true;
}

bool RosParamSource::getString(const std::string& name, std::string& value) const {
  bool found = false;
  XmlRpc::XmlRpcValue v = fetch(nh_, name, found);
  if (!found) return false;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeString) {
    throw common::ParamError("parameter '" + name + "' must be a string");
  }
  value = static_cast<std::string>(v);
  return true;
}

bool RosParamSource::getDoubleList(const std::string& name, std::vector<double>& value) const {
  bool found = false;
  XmlRpc::XmlRpcValue v = fetch(nh_, name, found);
  if (!found) return false;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray) {
    throw common::ParamError("parameter '" + name + "' must be a list of numbers");
  }
  value.clear();
  for (int i = 0; i < v.size(); ++i) {
    double d = 0.0;
    if (!toDouble(v[i], d)) throw common::ParamError("parameter '" + name + "' must be a list of numbers");
    value.push_back(d);
  }
  return true;
}

void printParams(const common::ParamReader& reader, const std::string& node) {
  ROS_INFO_STREAM(node << " parameters:\n" << reader.summary());
}

std::string packageFile(const std::string& relative) {
  return ros::package::getPath("monoquad") + "/" + relative;
}

std::string resolvePath(const std::string& path) {
  return path.empty() || path[0] == '/' ? path : packageFile(path);
}

common::Airframe loadAirframeParams(common::ParamReader& reader) {
  const std::string urdf = reader.getString("urdf_path", packageFile("config/airframe.urdf"));
  const std::string prop = reader.getString("propulsion_path", packageFile("config/propulsion.yaml"));
  return common::loadAirframe(urdf, prop);
}

namespace {
// To the log and /rosout, and to stderr so it shows even when the launch sends the node's
// output to a log file only.
void fatal(const std::string& node, const std::string& what) {
  ROS_FATAL_STREAM(node << ": " << what);
  std::cerr << node << ": " << what << std::endl;
}
}  // namespace

bool runConfigured(const std::string& node, const std::function<void()>& body) {
  try {
    body();
    return true;
  } catch (const common::ParamError& e) {
    fatal(node, "configuration error: " + std::string(e.what()));
  } catch (const common::AirframeError& e) {
    fatal(node, "airframe error: " + std::string(e.what()));
  }
  return false;
}

int runNode(const std::string& name, int argc, char** argv, int (*body)()) {
  ros::init(argc, argv, name);
  // Keeps the node up while `body` unwinds: when the last NodeHandle goes, roscpp shuts down
  // and the fatal message would never be printed.
  ros::NodeHandle keep_alive;
  int status = 2;
  runConfigured(ros::this_node::getName(), [&] { status = body(); });
  return status;
}

}  // namespace ros_nodes
}  // namespace monoquad
