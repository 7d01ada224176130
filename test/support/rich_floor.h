// The generated floor of config/worlds/default.yaml (rich, seed 1, 5 mm texels), 8 m square: the
// texture the VO and flow tests render with the simulator's cameras.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "monoquad/sim/texture.h"
#include "monoquad/sim/world.h"

namespace monoquad {
namespace test_support {

inline std::shared_ptr<const sim::World> richFloor() {
  static const std::shared_ptr<const sim::World> world = [] {
    sim::TextureSpec spec;
    spec.width = spec.height = 1600;
    spec.metres_per_pixel = 0.005;
    return sim::World::fromTexture(sim::generateTexture(spec), spec.metres_per_pixel, Eigen::Vector2d(-4.0, 4.0));
  }();
  return world;
}

}  // namespace test_support
}  // namespace monoquad
