// Shared fixtures of the simulator tests: the project's airframe and dynamics parameters.
#pragma once

#include <string>

#include "monoquad/common/airframe.h"
#include "monoquad/sim/dynamics.h"
#include "../support/source_tree.h"

namespace monoquad {
namespace sim {
namespace testing {

using test_support::airframe;
using test_support::sourceFile;

inline DynamicsParams dynamicsParams() {
  DynamicsParams p;
  p.collision_box = collisionBoxFromUrdf(sourceFile("config/airframe.urdf"));
  return p;
}

}  // namespace testing
}  // namespace sim
}  // namespace monoquad
