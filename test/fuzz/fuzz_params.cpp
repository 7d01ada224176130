// YAML parameter files into the parameter reader and every core module's loader: any text
// loads or stops with a common::ParamError (the message a node prints before it exits); no
// other exception, no crash.
#include <optional>
#include <string>

#include "fuzz_input.h"
#include "monoquad/attitude/attitude_filter.h"
#include "monoquad/common/params.h"
#include "monoquad/control/flight_controller.h"
#include "monoquad/fusion/fuser_params.h"
#include "monoquad/planning/planner.h"
#include "monoquad/vo/odometry.h"

namespace common = monoquad::common;

namespace {
// Runs one loader; a ParamError is the documented way to refuse a file.
template <typename Load>
void load(const common::ParamSource& source, const std::string& prefix, Load&& loader) {
  try {
    common::ParamReader reader(source, prefix);
    loader(reader);
    reader.summary();
  } catch (const common::ParamError&) {
  }
}
}  // namespace

MONOQUAD_FUZZ_TARGET(params) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<common::YamlParamSource> source;
  try {
    source = common::YamlParamSource::fromString(text);
  } catch (const common::ParamError&) {
    return 0;
  }
  load(*source, "", [](common::ParamReader& r) { monoquad::attitude::loadAttitudeParams(r); });
  load(*source, "", [](common::ParamReader& r) { monoquad::fusion::loadFuserParams(r); });
  load(*source, "", [](common::ParamReader& r) { monoquad::control::loadControllerParams(r); });
  load(*source, "", [](common::ParamReader& r) { monoquad::vo::OdometrySettings::fromParams(r); });
  load(*source, "planner", [](common::ParamReader& r) { monoquad::planning::PlannerParams::fromParams(r); });
  load(*source, "", [](common::ParamReader& r) { monoquad::planning::cameraFromParams(r); });
  // The generic getters on names a file may hold in any shape.
  load(*source, "", [](common::ParamReader& r) {
    r.getDoubleList("flight_volume/min", {0, 0, 0}, 3);
    r.getString("frames/world", "world");
    r.getInt("budget", 1, common::Range::closed(1, 1000));
    r.getBool("active", true);
  });
  return 0;
}
