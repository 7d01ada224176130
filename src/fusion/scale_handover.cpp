#include "monoquad/fusion/scale_handover.h"

#include <cmath>

namespace monoquad {
namespace fusion {

ScaleHandover::ScaleHandover(const ScaleHandoverParams& params, double history)
    : params_(params), depths_(history) {}

void ScaleHandover::addSceneDepth(double t, double depth) {
  if (depths_.empty() || t > depths_.newest().t) depths_.insert(t, depth);
}

std::optional<double> ScaleHandover::sceneDepthAt(double t) const {
  std::optional<double> depth;
  double best = 0.0;
  // Oldest first: of two frames equally far from t, the older one is taken.
  for (const auto& s : depths_.between(t - kMaxStampDistance, t + kMaxStampDistance)) {
    if (!depth || std::abs(s.t - t) < best) {
      best = std::abs(s.t - t);
      depth = s.value;
    }
  }
  return depth;
}

double ScaleHandover::cameraHeight(double depth, const Eigen::Quaterniond& q_ES, double mu) const {
  // The depth is along the optical axis: a camera tilted by theta over a plane sees the floor
  // at depth h / cos(theta) in the image centre.
  const double cos_tilt = -(q_ES * params_.camera_axis_S).z();
  return depth * mu * cos_tilt;
}

void ScaleHandover::updateFloor(double t, const Eigen::Quaterniond& q_ES, double p_z, double mu) {
  if (!params_.enabled) return;
  const std::optional<double> depth = sceneDepthAt(t);
  if (!depth) return;
  const double h = cameraHeight(*depth, q_ES, mu);
  if (!(h > params_.min_height)) return;
  floor_z_E_.update(p_z - h, params_.floor_gain);
}

std::optional<ScaleHandover::Start> ScaleHandover::handOver(double t, const Eigen::Quaterniond& q_ES, double p_z,
                                                            double var_pz, double bridge_age) {
  if (!params_.enabled || !floor_z_E_.hasValue() || bridge_age > params_.max_bridge) return std::nullopt;
  const double height = p_z - floor_z_E_.value();
  if (!(height > params_.min_height)) return std::nullopt;
  const std::optional<double> depth = sceneDepthAt(t);
  if (!depth) return std::nullopt;
  // cameraHeight(depth, q, mu) = height gives mu; the height's variance comes from the bridge.
  Start s;
  s.height = height;
  s.mu0 = height / cameraHeight(*depth, q_ES, 1.0);
  s.sigma_mu0 = s.mu0 * std::sqrt(params_.rel_std * params_.rel_std + var_pz / (height * height));
  ++count_;
  return s;
}

void ScaleHandover::restartFloor(std::optional<double> floor_z_E) {
  if (floor_z_E) {
    floor_z_E_.reset(*floor_z_E);
  } else {
    floor_z_E_.reset();
  }
}

std::optional<double> ScaleHandover::floorHeight() const {
  if (!floor_z_E_.hasValue()) return std::nullopt;
  return floor_z_E_.value();
}

}  // namespace fusion
}  // namespace monoquad
