// Global route of the active planner (beyond the thesis, whose one-step look-ahead cannot see
// a way round): a coverage grid of the ground the VO has seen (textured where it mapped points,
// bare where it saw ground but mapped none, unknown elsewhere), the textured share of the view
// predicted from every cell (the VO's own criterion: it loses track when too little of its view
// has texture, so the share does not depend on the height the way a point count does), and a
// Dijkstra route to the goal whose cost per metre grows as that share falls. The local search
// (planner.h) flies toward a point `lookahead` metres along the route. docs/planning.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/params.h"
#include "monoquad/planning/quality.h"
#include "monoquad/vo/camera.h"

namespace monoquad {
namespace planning {

struct RouteParams {
  bool enabled = true;
  double cell = 0.3;           // [m] grid cell
  double margin = 3.0;         // [m] the grid searched: the box of vehicle and goal, this much larger
  // Expected textured share of ground never seen: between bare (0) and carpet (1), so the
  // route explores toward the goal until the camera shows what is there.
  double unknown_share = 0.5;
  // Predicted share of the view on texture: at or above good_share a metre costs 1; below it
  // 1 + share_cost ((good_share - s) / (good_share - min_share))^2; below min_share block_cost
  // (finite: the route always exists, crossing bad ground by its shortest stretch).
  double min_share = 0.4;
  double good_share = 0.52;
  double share_cost = 3.0;
  double block_cost = 50.0;
  double lookahead = 1.0;      // [m] along the route: the local search's goal
  // [px] inside the part of the image where the VO maps points (learned from its maps: the
  // emulator maps a pinhole footprint, a fisheye VO few points near the rim): ground seen
  // there without a point is bare, and the predicted view covers it.
  double border = 10.0;
  // The predicted view: view_samples x view_samples rays through a pixel grid over the mapped
  // part of the image (5: the VO emulator's own sampling of the view's texture).
  int view_samples = 5;

  // Names under `prefix` ("route/").
  static RouteParams fromParams(common::ParamReader& reader, const std::string& prefix);
};

struct Route {
  std::vector<Eigen::Vector2d> points;  // polyline from the vehicle to the goal (x, y in E)
  Eigen::Vector3d carrot = Eigen::Vector3d::Zero();  // the local goal: lookahead along it, at the goal's z
  double length = 0.0;                  // [m] of the polyline
  double min_share = 1.0;               // lowest predicted share of its cells
  bool planned = false;                 // false: no ground height yet, the carrot is the goal
};

class RouteMap {
 public:
  RouteMap(const RouteParams& params, const vo::Camera& camera, const Eigen::Matrix3d& R_SC);

  void clear();
  // Records a tracked view: `map` (in E) holds the points the VO maps from camera pose `pose`;
  // their cells become textured, the other ground in the mapped part of the view bare. The
  // ground height is the median height of the points; the mapped part of the image grows to
  // the 95th percentile of the points' pixel offsets from the principal point.
  void observe(const CameraPose& pose, const std::vector<MapPoint>& map);
  // Route from p_E to goal at heading yaw, the view predicted level at the goal's height. Keeps
  // the predicted share of every cell of its window for trackShareAt().
  Route plan(const Eigen::Vector3d& p_E, const Eigen::Vector3d& goal, double yaw);
  // The predicted share of the view on texture at the last plan()'s height, from the cell
  // under xy; nullopt outside its window.
  std::optional<double> trackShareAt(const Eigen::Vector2d& xy) const;
  // Predicted textured share of a level view from (x, y), `height` above the ground.
  double predictedShare(const Eigen::Vector2d& xy, double height, double yaw) const;

  std::optional<double> groundZ() const { return ground_z_; }
  int texturedCells() const;
  int bareCells() const;

 private:
  enum : std::uint8_t { kUnknown = 0, kBare = 1, kTextured = 2 };
  using Index = Eigen::Vector2i;
  Index indexOf(const Eigen::Vector2d& xy) const;
  Eigen::Vector2d centreOf(const Index& i) const;
  static std::int64_t key(const Index& i);
  std::uint8_t state(const Index& i) const;
  double value(const Index& i) const;
  // Whether px (of the camera model) lies in the part of the image the VO maps.
  bool mapped(const Eigen::Vector3d& l_C) const;
  // Cell offsets of the ground a level camera `height` up sees through the view_samples^2 rays
  // of the mapped part of the image (repeated where rays share a cell).
  std::vector<Index> footprint(double height, double yaw) const;
  double costPerMetre(double share) const;

  RouteParams params_;
  const vo::Camera& camera_;
  Eigen::Matrix3d R_SC_;
  double max_view_angle_;
  std::unordered_map<std::int64_t, std::uint8_t> cells_;
  std::optional<double> ground_z_;
  Eigen::Vector2d extent_ = Eigen::Vector2d::Zero();  // [px] half sizes of the mapped part; 0: not yet known
  // The last plan()'s window and its shares (trackShareAt).
  Index window_lo_ = Index::Zero(), window_size_ = Index::Zero();
  std::vector<double> track_share_;
};

}  // namespace planning
}  // namespace monoquad
