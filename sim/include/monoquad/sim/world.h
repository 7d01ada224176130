// The simulated world: a textured ground plane z = 0 described by a world YAML
// (config/worlds/*.yaml, format in docs/sim_camera.md): texture image or generated texture, metres
// per pixel, painted regions (uniform, low contrast), lighting events, low boxes on the floor.
//
// Interface shared by the camera renderer and the VO emulator; implemented in sim/src/world.cpp.
#pragma once

#include <memory>
#include <optional>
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

// A low axis-aligned box standing on the floor, seen by the camera renderer only (no
// collision: the vehicle flies above them). Its top and sides show the floor texture at the
// surface point shifted by texture_offset (top: (x, y); a side: (along the side, z)), or a
// uniform grey.
struct FloorBox {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // [m] x, y
  Eigen::Vector2d size = Eigen::Vector2d::Zero();    // [m] along x, y
  double height = 0.0;                               // [m]
  Eigen::Vector2d texture_offset = Eigen::Vector2d::Zero();  // [m]
  std::optional<double> grey;                        // [DN] uniform instead of the texture

  Eigen::Vector2d min() const { return centre - 0.5 * size; }
  Eigen::Vector2d max() const { return centre + 0.5 * size; }
};

class World {
 public:
  // Loads a world YAML; relative texture paths are relative to the YAML's folder.
  // Throws WorldError with a message naming the file and the bad field.
  static std::shared_ptr<const World> load(const std::string& yaml_path);
  // The same from YAML text; `base_dir` resolves relative image paths, `origin` names the
  // text in error messages.
  static std::shared_ptr<const World> parse(const std::string& yaml_text, const std::string& base_dir,
                                            const std::string& origin = "<world yaml>");
  // A world made of a given texture (CV_8UC1), without regions or lighting events (tests).
  static std::shared_ptr<const World> fromTexture(const cv::Mat& texture, double metres_per_pixel,
                                                  const Eigen::Vector2d& top_left);

  // Grey texture (CV_8UC1) with regions painted; pixel (u, v) covers world
  // x = x_min + (u + 0.5) * metres_per_pixel, y = y_max - (v + 0.5) * metres_per_pixel.
  const cv::Mat& texture() const;
  double metresPerPixel() const;
  // World (x, y) of the texture's top-left corner (x_min, y_max) [m].
  Eigen::Vector2d topLeft() const;

  // Texture coordinates (u right, v down) [px, continuous] of the ground point (x, y), with
  // texel (u, v)'s centre at integer (u, v): u = (x - x_min) / metres_per_pixel - 0.5.
  Eigen::Vector2d toTexture(double x, double y) const;
  // Whether (x, y) lies on the texture.
  bool contains(double x, double y) const;

  // Local richness of trackable texture around ground point (x, y) in [0, 1]: 1 on the
  // feature-rich floor, near 0 on uniform or low-contrast regions. Used by the VO emulator
  // to lose tracking where a real VO would.
  double featureQuality(double x, double y) const;

  // The boxes on the floor (world key `boxes`; none in the shipped default worlds).
  const std::vector<FloorBox>& boxes() const;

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
