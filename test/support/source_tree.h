// Files of the source tree for the tests: the project's own configuration, read where it lives
// (MONOQUAD_SOURCE_DIR is set for every test target), and the airframe every test flies.
#pragma once

#include <string>

#include "monoquad/common/airframe.h"

namespace monoquad {
namespace test_support {

inline std::string sourceFile(const std::string& relative) { return std::string(MONOQUAD_SOURCE_DIR) + "/" + relative; }

// config/airframe.urdf + config/propulsion.yaml.
inline common::Airframe airframe() {
  return common::loadAirframe(sourceFile("config/airframe.urdf"), sourceFile("config/propulsion.yaml"));
}

}  // namespace test_support
}  // namespace monoquad
