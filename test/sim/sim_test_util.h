// Shared fixtures of the simulator tests: the project's airframe and dynamics parameters.
#pragma once

#include <string>

#include "monoquad/common/airframe.h"
#include "monoquad/sim/dynamics.h"

namespace monoquad {
namespace sim {
namespace testing {

inline std::string sourceFile(const std::string& relative) { return std::string(MONOQUAD_SOURCE_DIR) + "/" + relative; }

inline common::Airframe airframe() {
  return common::loadAirframe(sourceFile("config/airframe.urdf"), sourceFile("config/propulsion.yaml"));
}

inline DynamicsParams dynamicsParams() {
  DynamicsParams p;
  p.collision_box = collisionBoxFromUrdf(sourceFile("config/airframe.urdf"));
  return p;
}

}  // namespace testing
}  // namespace sim
}  // namespace monoquad
