// The simulated world: a textured ground plane z = 0 described by a world YAML
// (config/worlds/*.yaml, format in docs/sim.md): texture image or generated texture, metres
// per pixel, painted regions (uniform, low contrast), lighting events.
//
// Interface shared by the camera renderer and the VO emulator; implemented in sim/src/world.cpp.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace monoquad {
namespace sim {

class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class World {
 public:
  // Loads a world YAML; relative texture paths are relative to the YAML's folder.
  // Throws WorldError with a message naming the file and the bad field.
  static std::shared_ptr<const World> load(const std::string& yaml_path);

  // Grey texture (CV_8UC1) with regions painted; pixel (u, v) covers world
  // x = x_min + (u + 0.5) * metres_per_pixel, y = y_max - (v + 0.5) * metres_per_pixel.
  const cv::Mat& texture() const;
  double metresPerPixel() const;
  // World (x, y) of the texture's top-left corner (x_min, y_max) [m].
  Eigen::Vector2d topLeft() const;

  // Texture coordinates (u right, v down) [px, continuous] of the ground point (x, y).
  Eigen::Vector2d toTexture(double x, double y) const;

  // Local richness of trackable texture around ground point (x, y) in [0, 1]: 1 on the
  // feature-rich floor, near 0 on uniform or low-contrast regions. Used by the VO emulator
  // to lose tracking where a real VO would.
  double featureQuality(double x, double y) const;

  // Multiplier of the scene brightness at time t [s] from the lighting events (1 = nominal).
  double lightingGain(double t) const;

  struct Impl;
  explicit World(std::unique_ptr<Impl> impl);
  ~World();

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace sim
}  // namespace monoquad
