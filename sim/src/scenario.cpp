#include "monoquad/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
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

Eigen::Vector3d readVector(const YAML::Node& n, const std::string& where, const char* key, bool required) {
  const YAML::Node v = n[key];
  if (!v) {
    if (required) throw ScenarioError(where + ": needs '" + key + "' [x, y, z]");
    return Eigen::Vector3d::Zero();
  }
  if (!v.IsSequence() || v.size() != 3) throw ScenarioError(where + ": '" + key + "' must be [x, y, z]");
  Eigen::Vector3d out;
  for (int k = 0; k < 3; ++k) out(k) = v[k].as<double>();
  if (!out.allFinite()) throw ScenarioError(where + ": '" + key + "' must be finite");
  return out;
}

double readScalar(const YAML::Node& n, const std::string& where, const char* key, std::optional<double> fallback,
                  double min, double max) {
  if (!n[key]) {
    if (!fallback) throw ScenarioError(where + ": needs '" + key + "'");
    return *fallback;
  }
  const double v = n[key].as<double>();
  if (!(v >= min && v <= max)) {
    throw ScenarioError(where + ": '" + key + "' must be in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// One entry of `faults` (docs/sim.md "Faults"): kind, start, duration and the kind's fields.
FaultWindow readFault(const YAML::Node& n, const std::string& where) {
  FaultWindow w;
  w.when = readInterval(n, where, "start");
  const std::string kind = n["kind"] ? n["kind"].as<std::string>() : "";
  using K = FaultKind;
  static const std::map<std::string, K> kinds = {
      {"camera_blackout", K::kCameraBlackout}, {"camera_frozen", K::kCameraFrozen},   {"camera_drop", K::kCameraDrop},
      {"exposure_step", K::kExposureStep},     {"exposure_hunting", K::kExposureHunting},
      {"motion_blur", K::kMotionBlur},         {"imu_nan", K::kImuNan},               {"imu_stall", K::kImuStall},
      {"imu_bias", K::kImuBias},               {"imu_noise", K::kImuNoise},           {"imu_jitter", K::kImuJitter},
      {"imu_time_jump", K::kImuTimeJump},      {"vo_latency", K::kVoLatency},         {"push", K::kPush},
      {"wind", K::kWind},                      {"rotor_loss", K::kRotorLoss}};
  const auto it = kinds.find(kind);
  if (it == kinds.end()) throw ScenarioError(where + ": unknown 'kind' '" + kind + "' (docs/sim.md \"Faults\")");
  w.kind = it->second;
  // Defaults of the emulator's quality factor: an image that changed but still shows the floor.
  double vo_quality = 1.0;
  switch (w.kind) {
    case K::kCameraDrop:
      w.value = readScalar(n, where, "probability", 0.3, 0.0, 1.0);
      break;
    case K::kExposureStep:
      w.value = readScalar(n, where, "gain", std::nullopt, 1e-3, 1e3);
      vo_quality = 0.8;
      break;
    case K::kExposureHunting:
      w.value = readScalar(n, where, "amplitude", 2.0, 1.0, 1e3);
      w.period = readScalar(n, where, "period", 1.0, 1e-3, kInf);
      vo_quality = 0.7;
      break;
    case K::kMotionBlur:
      w.value = readScalar(n, where, "exposure", 0.03, 0.0, 1.0);
      vo_quality = 0.5;
      break;
    case K::kImuBias:
      w.vec_a = readVector(n, where, "gyro", false);
      w.vec_b = readVector(n, where, "accel", false);
      break;
    case K::kImuNoise:
      w.vec_a(0) = readScalar(n, where, "gyro_sigma", 0.0, 0.0, 1e3);
      w.vec_b(0) = readScalar(n, where, "accel_sigma", 0.0, 0.0, 1e3);
      break;
    case K::kImuJitter:
      w.value = readScalar(n, where, "max", std::nullopt, 0.0, 1.0);
      break;
    case K::kImuTimeJump:
      w.value = readScalar(n, where, "offset", std::nullopt, 0.0, 1e3);
      break;
    case K::kVoLatency:
      w.value = readScalar(n, where, "latency", std::nullopt, 0.0, 10.0);
      break;
    case K::kPush:
      w.vec_a = readVector(n, where, "force", true);
      break;
    case K::kWind:
      w.vec_a = readVector(n, where, "velocity", true);
      break;
    case K::kRotorLoss:
      w.rotor = static_cast<int>(readScalar(n, where, "rotor", std::nullopt, 0, 3));
      w.value = readScalar(n, where, "loss", std::nullopt, 0.0, 1.0);
      break;
    default:
      break;
  }
  w.vo_quality = readScalar(n, where, "vo_quality", vo_quality, 0.0, 1.0);
  return w;
}

// The keys older than `faults`, each a list of windows of one kind.
void readLegacyFaults(const YAML::Node& root, std::vector<FaultWindow>& out) {
  auto each = [&](const char* key, auto read) {
    const YAML::Node list = root[key];
    if (!list) return;
    if (!list.IsSequence()) throw ScenarioError(std::string("'") + key + "' must be a list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string where = std::string(key) + "[" + std::to_string(i) + "]";
      FaultWindow w;
      w.when = readInterval(list[i], where, "start");
      read(list[i], where, w);
      out.push_back(w);
    }
  };
  each("pushes", [](const YAML::Node& n, const std::string& where, FaultWindow& w) {
    w.kind = FaultKind::kPush;
    w.vec_a = readVector(n, where, "force", true);
  });
  each("wind", [](const YAML::Node& n, const std::string& where, FaultWindow& w) {
    w.kind = FaultKind::kWind;
    w.vec_a = readVector(n, where, "velocity", true);
  });
  each("camera_blackouts", [](const YAML::Node&, const std::string&, FaultWindow& w) { w.kind = FaultKind::kCameraBlackout; });
  each("imu_faults", [](const YAML::Node& n, const std::string& where, FaultWindow& w) {
    const std::string kind = n["kind"] ? n["kind"].as<std::string>() : "";
    if (kind != "nan" && kind != "stall") throw ScenarioError(where + ": 'kind' must be nan or stall");
    w.kind = kind == "nan" ? FaultKind::kImuNan : FaultKind::kImuStall;
  });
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
    std::vector<FaultWindow> faults;
    readLegacyFaults(root, faults);
    if (const YAML::Node list = root["faults"]) {
      if (!list.IsSequence()) throw ScenarioError("'faults' must be a list");
      for (std::size_t i = 0; i < list.size(); ++i) faults.push_back(readFault(list[i], "faults[" + std::to_string(i) + "]"));
    }
    s.faults = FaultSchedule(std::move(faults), seed);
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

Eigen::Vector3d Scenario::pushForce(double t) const { return faults.sum(FaultKind::kPush, t); }
Eigen::Vector3d Scenario::windVelocity(double t) const { return faults.sum(FaultKind::kWind, t); }

bool Scenario::supplyLost(double t) const {
  return std::any_of(supply_losses.begin(), supply_losses.end(), [t](const Interval& i) { return i.contains(t); });
}

}  // namespace sim
}  // namespace monoquad
