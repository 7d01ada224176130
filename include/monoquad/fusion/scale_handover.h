// Scale hand-over across a VO re-initialisation (not in the thesis, docs/fusion.md): the new
// map's scale is unobservable in hover, but the VO's scene depth d (VoStatus.scene_depth, VO
// units) over the metric camera height h carried through the loss by the IMU-only bridge gives
// it directly: mu0 = h / (d cos(tilt)). The floor height in E is learnt from the scene depth
// while the fuser is HEALTHY; the floor is assumed flat (a downward camera over the ground,
// thesis 5.4).
#pragma once

#include <cstdint>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/common/low_pass.h"
#include "monoquad/common/time_buffer.h"

namespace monoquad {
namespace fusion {

struct ScaleHandoverParams {
  bool enabled = true;
  double rel_std = 0.02;            // relative std of the hand-over (floor flatness, depth noise)
  double max_bridge = 5.0;          // [s] longest IMU-only bridge whose height is trusted
  double min_height = 0.2;          // [m] lower camera heights give no hand-over
  double floor_gain = 0.05;         // first-order mean of the floor height over VO frames
  double converged_rel_std = 0.06;  // std(lambda)/lambda for HEALTHY after a hand-over
  Eigen::Vector3d camera_axis_S{0.0, 0.0, -1.0};  // optical axis in the IMU frame (unit)
};

class ScaleHandover {
 public:
  // The inverse scale a hand-over starts the filter with.
  struct Start {
    double mu0;        // [m/VO unit]
    double sigma_mu0;  // its std [m/VO unit]
    double height;     // [m] camera height above the floor it came from
  };

  // history [s]: how long scene depths are kept to be matched with VO poses.
  ScaleHandover(const ScaleHandoverParams& params, double history);

  // The scene depth [VO units, > 0] of the VO frame stamped t.
  void addSceneDepth(double t, double depth);
  // The VO started a new map: the depths held are in the old map's units.
  void newMap() { depths_.clear(); }
  // Scene depth of the VO frame nearest to stamp t (within kMaxStampDistance); empty if none.
  std::optional<double> sceneDepthAt(double t) const;
  // Metric camera height above the floor for a frame of scene depth `depth` [VO units] at
  // orientation q_ES and inverse scale mu: depth mu cos(tilt of the optical axis).
  double cameraHeight(double depth, const Eigen::Quaterniond& q_ES, double mu) const;

  // While HEALTHY: the floor height in E from the frame stamped t, with the filter's camera
  // height p_z [m] and inverse scale mu at that stamp.
  void updateFloor(double t, const Eigen::Quaterniond& q_ES, double p_z, double mu);
  // At a re-initialisation after an IMU-only bridge of bridge_age [s] that ends at height p_z
  // (variance var_pz) with the frame stamped t: the new map's inverse scale, or empty when the
  // hand-over does not apply (disabled, no floor or depth, bridge too long, camera too low).
  // Counts the hand-overs given.
  std::optional<Start> handOver(double t, const Eigen::Quaterniond& q_ES, double p_z, double var_pz,
                                double bridge_age);
  // The filter restarted with a new origin: the floor height in its frame, or unknown.
  void restartFloor(std::optional<double> floor_z_E);

  std::optional<double> floorHeight() const;  // [m] in E
  std::uint32_t count() const { return count_; }
  const ScaleHandoverParams& params() const { return params_; }

  // Status and pose of one frame travel on separate topics, in either order, and the depth
  // changes slowly: a depth within a few frames of the pose is taken.
  static constexpr double kMaxStampDistance = 0.1;  // [s]

 private:
  ScaleHandoverParams params_;
  common::TimeBuffer<double> depths_;  // scene depths by image stamp [VO units]
  common::LowPass<double> floor_z_E_;  // [m] floor height in the current E (origin frame)
  std::uint32_t count_ = 0;
};

}  // namespace fusion
}  // namespace monoquad
