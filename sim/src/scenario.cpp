#include "monoquad/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "monoquad/common/params.h"

namespace monoquad {
namespace sim {

namespace {

Interval readInterval(const YAML::Node& n, const std::string& where, const char* start_key) {
  if (!n.IsMap() || !n[start_key] || !n["duration"]) {
    throw ScenarioError(where + ": needs '" + start_key + "' and 'duration'");
  }
  Interval i{n[start_key].as<double>(), n["duration"].as<double>()};
  if (!std::isfinite(i.start) || !(i.duration >= 0.0) || !std::isfinite(i.duration)) {
    throw ScenarioError(where + ": times must be finite, duration >= 0");
  }
  return i;
}

std::vector<Interval> readIntervals(const YAML::Node& root, const std::string& key, const char* start_key) {
  std::vector<Interval> out;
  const YAML::Node list = root[key];
  if (!list) return out;
  if (!list.IsSequence()) throw ScenarioError("'" + key + "' must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    out.push_back(readInterval(list[i], key + "[" + std::to_string(i) + "]", start_key));
  }
  return out;
}

std::vector<VectorEvent> readVectorEvents(const YAML::Node& root, const std::string& key, const char* value_key) {
  std::vector<VectorEvent> out;
  const YAML::Node list = root[key];
  if (!list) return out;
  if (!list.IsSequence()) throw ScenarioError("'" + key + "' must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = key + "[" + std::to_string(i) + "]";
    VectorEvent e;
    e.when = readInterval(list[i], where, "start");
    const YAML::Node v = list[i][value_key];
    if (!v || !v.IsSequence() || v.size() != 3) throw ScenarioError(where + ": '" + value_key + "' must be [x, y, z]");
    for (int k = 0; k < 3; ++k) e.value(k) = v[k].as<double>();
    if (!e.value.allFinite()) throw ScenarioError(where + ": '" + value_key + "' must be finite");
    out.push_back(e);
  }
  return out;
}

std::vector<ImuFault> readImuFaults(const YAML::Node& root) {
  std::vector<ImuFault> out;
  const YAML::Node list = root["imu_faults"];
  if (!list) return out;
  if (!list.IsSequence()) throw ScenarioError("'imu_faults' must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = "imu_faults[" + std::to_string(i) + "]";
    ImuFault f;
    f.when = readInterval(list[i], where, "start");
    const std::string kind = list[i]["kind"] ? list[i]["kind"].as<std::string>() : "";
    if (kind == "nan") {
      f.kind = ImuFault::Kind::kNan;
    } else if (kind == "stall") {
      f.kind = ImuFault::Kind::kStall;
    } else {
      throw ScenarioError(where + ": 'kind' must be nan or stall");
    }
    out.push_back(f);
  }
  return out;
}

template <typename Events>
Eigen::Vector3d sumActive(const Events& events, double t) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& e : events) {
    if (e.when.contains(t)) sum += e.value;
  }
  return sum;
}

}  // namespace

Scenario Scenario::fromYaml(const std::string& text, std::uint64_t seed, const std::string& name) {
  using common::Range;
  Scenario s;
  s.name = name;
  try {
    const auto source = common::YamlParamSource::fromString(text);
    common::ParamReader reader(source);
    s.duration = reader.getDouble("duration", s.duration, Range::positive());
    s.world = reader.getString("world", "config/worlds/default.yaml");
    common::ParamReader motion(source, "motion");
    s.motion = TrajectorySpec::fromParams(motion, seed);
    s.held = reader.getBool("motion/held", true);
    const double release = reader.getDouble("release/time", -1.0);
    if (release >= 0.0) s.release_time = release;
    s.release_on_button = reader.getBool("release/on_button", false);
    s.release_delay = reader.getDouble("release/delay", s.release_delay, Range::nonNegative());
    s.release_min_thrust = reader.getDouble("release/min_thrust", s.release_min_thrust, Range::closed(0.0, 2.0));
    makeTrajectory(s.motion);  // validates the motion now, not mid-run

    const YAML::Node root = YAML::Load(text);
    s.buttons = readIntervals(root, "buttons", "time");
    std::sort(s.buttons.begin(), s.buttons.end(), [](const Interval& a, const Interval& b) { return a.start < b.start; });
    s.pushes = readVectorEvents(root, "pushes", "force");
    s.wind = readVectorEvents(root, "wind", "velocity");
    s.camera_blackouts = readIntervals(root, "camera_blackouts", "start");
    s.imu_faults = readImuFaults(root);
    if (const YAML::Node power = root["power"]) {
      if (!power.IsMap()) throw ScenarioError("'power' must be a map");
      YAML::Emitter out;
      out << YAML::BeginMap << YAML::Key << "power" << YAML::Value << power << YAML::EndMap;
      s.power_yaml = out.c_str();
      s.converter_resets = readIntervals(power, "converter_resets", "time");
      s.supply_losses = readIntervals(power, "supply_losses", "start");
    }
  } catch (const common::ParamError& e) {
    throw ScenarioError(name + ": " + e.what());
  } catch (const TrajectoryError& e) {
    throw ScenarioError(name + ": motion: " + e.what());
  } catch (const ScenarioError& e) {
    throw ScenarioError(name + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw ScenarioError(name + ": malformed YAML: " + e.what());
  }
  return s;
}

Scenario Scenario::load(const std::string& path, std::uint64_t seed) {
  std::ifstream file(path);
  if (!file) throw ScenarioError("cannot read scenario file '" + path + "'");
  std::stringstream text;
  text << file.rdbuf();
  return fromYaml(text.str(), seed, path);
}

double Scenario::releaseTime() const {
  if (!held) return 0.0;
  double t = release_time;
  if (release_on_button && !buttons.empty()) t = std::min(t, buttons.front().start + release_delay);
  return t;
}

bool Scenario::buttonPressed(double t) const {
  for (const auto& b : buttons) {
    if (b.contains(t)) return true;
  }
  return false;
}

Eigen::Vector3d Scenario::pushForce(double t) const { return sumActive(pushes, t); }
Eigen::Vector3d Scenario::windVelocity(double t) const { return sumActive(wind, t); }

bool Scenario::supplyLost(double t) const {
  return std::any_of(supply_losses.begin(), supply_losses.end(), [t](const Interval& i) { return i.contains(t); });
}

bool Scenario::cameraBlackout(double t) const {
  for (const auto& b : camera_blackouts) {
    if (b.contains(t)) return true;
  }
  return false;
}

const ImuFault* Scenario::imuFault(double t) const {
  for (const auto& f : imu_faults) {
    if (f.when.contains(t)) return &f;
  }
  return nullptr;
}

}  // namespace sim
}  // namespace monoquad
