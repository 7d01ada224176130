#include "monoquad/planning/route.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

#include <Eigen/Geometry>

namespace monoquad {
namespace planning {

namespace {
// Points needed for a ground height (the median of their z).
constexpr std::size_t kMinGroundPoints = 3;
// Heights above the ground below this see too little to predict a view [m].
constexpr double kMinHeight = 0.2;
// Steepest ray considered when marking the ground seen [rad] (a tilted view near the horizon
// would sweep the whole grid).
constexpr double kMaxRayAngle = 1.2;
// Percentile of the map points' pixel offsets that bounds the part of the image the VO maps.
constexpr std::size_t kExtentPercentile = 95;
}  // namespace

RouteParams RouteParams::fromParams(common::ParamReader& reader, const std::string& prefix) {
  RouteParams p;
  p.enabled = reader.getBool(prefix + "enabled", p.enabled);
  p.cell = reader.getDouble(prefix + "cell", p.cell, common::Range::closed(0.05, 2.0));
  p.margin = reader.getDouble(prefix + "margin", p.margin, common::Range::nonNegative());
  p.unknown_share = reader.getDouble(prefix + "unknown_share", p.unknown_share, common::Range::unit());
  p.min_share = reader.getDouble(prefix + "min_share", p.min_share, common::Range::unit());
  p.good_share = reader.getDouble(prefix + "good_share", p.good_share, common::Range::unit());
  if (!(p.good_share > p.min_share)) {
    throw common::ParamError(reader.prefix() + "/" + prefix + "good_share: must exceed min_share");
  }
  p.share_cost = reader.getDouble(prefix + "share_cost", p.share_cost, common::Range::nonNegative());
  p.block_cost = reader.getDouble(prefix + "block_cost", p.block_cost, common::Range::closed(1.0, 1e6));
  p.lookahead = reader.getDouble(prefix + "lookahead", p.lookahead, common::Range::positive());
  p.border = reader.getDouble(prefix + "border", p.border, common::Range::nonNegative());
  p.view_samples = reader.getInt(prefix + "view_samples", p.view_samples, common::Range::closed(1, 100));
  return p;
}

RouteMap::RouteMap(const RouteParams& params, const vo::Camera& camera, const Eigen::Matrix3d& R_SC)
    : params_(params), camera_(camera), R_SC_(R_SC), max_view_angle_(maxViewAngle(camera)) {}

void RouteMap::clear() {
  cells_.clear();
  ground_z_.reset();
  extent_.setZero();
  track_share_.clear();
}

bool RouteMap::mapped(const Eigen::Vector3d& l_C) const {
  if (!(l_C.z() > 0)) return false;
  const std::optional<Eigen::Vector2d> px = camera_.project(l_C);
  if (!px || !camera_.inImage(*px, params_.border)) return false;
  if (extent_.isZero()) return true;
  const Eigen::Vector2d d = (*px - Eigen::Vector2d(camera_.cx(), camera_.cy())).cwiseAbs();
  return d.x() <= extent_.x() - params_.border && d.y() <= extent_.y() - params_.border;
}

std::optional<double> RouteMap::trackShareAt(const Eigen::Vector2d& xy) const {
  if (track_share_.empty() || !xy.allFinite()) return std::nullopt;
  const Index i = indexOf(xy) - window_lo_;
  if ((i.array() < 0).any() || (i.array() >= window_size_.array()).any()) return std::nullopt;
  return track_share_[i.x() * window_size_.y() + i.y()];
}

RouteMap::Index RouteMap::indexOf(const Eigen::Vector2d& xy) const {
  return {static_cast<int>(std::floor(xy.x() / params_.cell)), static_cast<int>(std::floor(xy.y() / params_.cell))};
}

Eigen::Vector2d RouteMap::centreOf(const Index& i) const { return (i.cast<double>().array() + 0.5) * params_.cell; }

std::int64_t RouteMap::key(const Index& i) {
  return (static_cast<std::int64_t>(i.x()) << 32) ^ static_cast<std::int64_t>(static_cast<std::uint32_t>(i.y()));
}

std::uint8_t RouteMap::state(const Index& i) const {
  const auto it = cells_.find(key(i));
  return it == cells_.end() ? kUnknown : it->second;
}

double RouteMap::value(const Index& i) const {
  switch (state(i)) {
    case kTextured: return 1.0;
    case kBare: return 0.0;
    default: return params_.unknown_share;
  }
}

int RouteMap::texturedCells() const {
  return static_cast<int>(std::count_if(cells_.begin(), cells_.end(), [](const auto& c) { return c.second == kTextured; }));
}

int RouteMap::bareCells() const {
  return static_cast<int>(std::count_if(cells_.begin(), cells_.end(), [](const auto& c) { return c.second == kBare; }));
}

void RouteMap::observe(const CameraPose& pose, const std::vector<MapPoint>& map) {
  std::vector<double> z;
  z.reserve(map.size());
  for (const MapPoint& m : map) {
    if (m.p_E.allFinite()) z.push_back(m.p_E.z());
  }
  if (z.size() < kMinGroundPoints) return;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  ground_z_ = z[z.size() / 2];
  const double h = pose.p_EC.z() - *ground_z_;
  if (h < kMinHeight) return;
  std::vector<double> du, dv;
  du.reserve(map.size());
  dv.reserve(map.size());
  for (const MapPoint& m : map) {
    const Eigen::Vector3d l_C = pose.R_EC.transpose() * (m.p_E - pose.p_EC);
    if (!(l_C.z() > 0) || !m.p_E.allFinite()) continue;
    if (const std::optional<Eigen::Vector2d> px = camera_.project(l_C)) {
      du.push_back(std::abs(px->x() - camera_.cx()));
      dv.push_back(std::abs(px->y() - camera_.cy()));
    }
  }
  if (du.size() >= kMinGroundPoints) {
    const std::size_t k = du.size() * kExtentPercentile / 100;
    std::nth_element(du.begin(), du.begin() + k, du.end());
    std::nth_element(dv.begin(), dv.begin() + k, dv.end());
    extent_ = extent_.cwiseMax(Eigen::Vector2d(du[k], dv[k]));
  }
  // Ground in view, marked bare unless it holds a point.
  const double reach = h * std::tan(std::min(max_view_angle_ + std::acos(std::clamp(-pose.R_EC(2, 2), -1.0, 1.0)),
                                             kMaxRayAngle));
  const Eigen::Vector2d c = pose.p_EC.head<2>();
  const Index lo = indexOf(c.array() - reach), hi = indexOf(c.array() + reach);
  for (int ix = lo.x(); ix <= hi.x(); ++ix) {
    for (int iy = lo.y(); iy <= hi.y(); ++iy) {
      const Index i(ix, iy);
      const Eigen::Vector2d g = centreOf(i);
      const Eigen::Vector3d l_C = pose.R_EC.transpose() * (Eigen::Vector3d(g.x(), g.y(), *ground_z_) - pose.p_EC);
      if (mapped(l_C)) cells_.emplace(key(i), kBare);  // an existing cell keeps its state
    }
  }
  for (const MapPoint& m : map) {
    if (m.p_E.allFinite()) cells_[key(indexOf(m.p_E.head<2>()))] = kTextured;
  }
}

std::vector<RouteMap::Index> RouteMap::footprint(double height, double yaw) const {
  const Eigen::Matrix3d R_EC = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_SC_;
  const Eigen::Vector2d half =
      extent_.isZero() ? Eigen::Vector2d(0.5 * camera_.width(), 0.5 * camera_.height()) : extent_;
  const Eigen::Vector2d c(camera_.cx(), camera_.cy());
  const int n = params_.view_samples;
  std::vector<Index> offsets;
  offsets.reserve(n * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d f((i + 0.5) / n * 2.0 - 1.0, (j + 0.5) / n * 2.0 - 1.0);
      const Eigen::Vector3d ray = R_EC * camera_.unproject(c + f.cwiseProduct(half));
      if (!(ray.z() < -std::cos(kMaxRayAngle))) continue;  // toward the ground, not near the horizon
      const Eigen::Vector2d g = ray.head<2>() * (height / -ray.z());
      offsets.emplace_back(static_cast<int>(std::lround(g.x() / params_.cell)),
                           static_cast<int>(std::lround(g.y() / params_.cell)));
    }
  }
  return offsets;
}

double RouteMap::predictedShare(const Eigen::Vector2d& xy, double height, double yaw) const {
  const std::vector<Index> offsets = footprint(height, yaw);
  if (offsets.empty()) return 0.0;
  const Index c = indexOf(xy);
  double sum = 0.0;
  for (const Index& o : offsets) sum += value(c + o);
  return sum / static_cast<double>(offsets.size());
}

double RouteMap::costPerMetre(double share) const {
  if (share < params_.min_share) return params_.block_cost;
  const double s = std::clamp((params_.good_share - share) / (params_.good_share - params_.min_share), 0.0, 1.0);
  return 1.0 + params_.share_cost * s * s;
}

// thesis 6.2 measures the goal term along the straight line; here it is measured along this
// route (the local search flies toward a point on it).
Route RouteMap::plan(const Eigen::Vector3d& p_E, const Eigen::Vector3d& goal, double yaw) {
  track_share_.clear();
  Route route;
  route.carrot = goal;
  route.points = {p_E.head<2>(), goal.head<2>()};
  route.length = (goal.head<2>() - p_E.head<2>()).norm();
  if (!params_.enabled || !ground_z_ || !p_E.allFinite() || !goal.allFinite()) return route;
  const double height = goal.z() - *ground_z_;
  const std::vector<Index> offsets = footprint(std::max(height, kMinHeight), yaw);
  if (offsets.empty()) return route;

  // The searched window and, around it, the ground its views reach.
  const Index a = indexOf(p_E.head<2>()), b = indexOf(goal.head<2>());
  const int m = static_cast<int>(std::ceil(params_.margin / params_.cell));
  const Index lo = a.cwiseMin(b).array() - m, hi = a.cwiseMax(b).array() + m;
  Index r = Index::Zero();
  for (const Index& o : offsets) r = r.cwiseMax(o.cwiseAbs());
  const Index vlo = lo - r, size_v = hi + r - vlo + Index::Ones();
  std::vector<double> values(static_cast<std::size_t>(size_v.x()) * size_v.y());
  for (int ix = 0; ix < size_v.x(); ++ix) {
    for (int iy = 0; iy < size_v.y(); ++iy) values[ix * size_v.y() + iy] = value(vlo + Index(ix, iy));
  }
  const Index size = hi - lo + Index::Ones();
  const int n = size.x() * size.y();
  std::vector<double> cpm(n);
  track_share_.assign(n, 0.0);
  std::vector<double>& share = track_share_;
  window_lo_ = lo;
  window_size_ = size;
  const double inv = 1.0 / static_cast<double>(offsets.size());
  for (int ix = 0; ix < size.x(); ++ix) {
    for (int iy = 0; iy < size.y(); ++iy) {
      double sum = 0.0;
      for (const Index& o : offsets) {
        const Index v = Index(ix, iy) + lo - vlo + o;
        sum += values[v.x() * size_v.y() + v.y()];
      }
      share[ix * size.y() + iy] = sum * inv;
      cpm[ix * size.y() + iy] = costPerMetre(share[ix * size.y() + iy]);
    }
  }

  // Dijkstra from the goal over the 8-neighbourhood; next[] points one cell toward the goal.
  const auto flat = [&](const Index& i) { return (i.x() - lo.x()) * size.y() + (i.y() - lo.y()); };
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> next(n, -1);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const int start = flat(a), target = flat(b);
  dist[target] = 0.0;
  open.emplace(0.0, target);
  while (!open.empty()) {
    const auto [d, k] = open.top();
    open.pop();
    if (d > dist[k]) continue;
    if (k == start) break;
    const int kx = k / size.y(), ky = k % size.y();
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        const int nx = kx + dx, ny = ky + dy;
        if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= size.x() || ny >= size.y()) continue;
        const int j = nx * size.y() + ny;
        const double nd = d + params_.cell * std::hypot(dx, dy) * 0.5 * (cpm[k] + cpm[j]);
        if (nd < dist[j]) {
          dist[j] = nd;
          next[j] = k;
          open.emplace(nd, j);
        }
      }
    }
  }

  route.planned = true;
  route.points = {p_E.head<2>()};
  route.min_share = share[start];
  for (int k = next[start]; k >= 0 && k != target; k = next[k]) {
    route.points.push_back(centreOf(lo + Index(k / size.y(), k % size.y())));
    route.min_share = std::min(route.min_share, share[k]);
  }
  route.points.push_back(goal.head<2>());
  route.min_share = std::min(route.min_share, share[target]);
  route.length = 0.0;
  double to_go = params_.lookahead;
  Eigen::Vector2d carrot = goal.head<2>();
  bool carrot_set = false;
  for (std::size_t i = 1; i < route.points.size(); ++i) {
    const double seg = (route.points[i] - route.points[i - 1]).norm();
    if (!carrot_set && seg >= to_go) {
      carrot = route.points[i - 1] + (route.points[i] - route.points[i - 1]) * (to_go / seg);
      carrot_set = true;
    }
    to_go -= seg;
    route.length += seg;
  }
  route.carrot = Eigen::Vector3d(carrot.x(), carrot.y(), goal.z());
  return route;
}

}  // namespace planning
}  // namespace monoquad
