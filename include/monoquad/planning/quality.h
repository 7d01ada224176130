// Predicted localisation quality of a candidate next position (thesis 6.3): the attitude the
// vehicle needs to get there (6.4 to 6.8), the map points the downward camera sees from it
// (6.9, 6.10), the Fisher information of each (6.11 to 6.14, with the tracking noise R_ck the
// thesis drops in 6.14), the recognition probability of each point, the probability of keeping
// track (6.15) and the predicted position covariance P* = I^-1 (6.16). docs/planning.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/params.h"
#include "monoquad/vo/camera.h"

namespace monoquad {
namespace planning {

// One map point, metric, in `world` (E).
struct MapPoint {
  Eigen::Vector3d p_E = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_E = Eigen::Matrix3d::Zero();  // R_lk [m^2]
  // Camera centre when the point was first observed: the reference for the change of viewing
  // angle and scale. Without it the floor normal (+z) stands in (thesis 6.3.3).
  std::optional<Eigen::Vector3d> first_view_E;
};

struct QualityParams {
  double pixel_sigma = 1.0;     // [px] tracking noise: R_ck = sigma^2 I_2 (6.13)
  // [m] prior information I_3 / sigma^2: P* stays defined with no points, and Tr(P*) of a
  // view that loses track (3 sigma^2) is a barrier the goal term of (6.2) cannot outweigh
  // within the few metres of a flight: IMU-only dead reckoning is metres off in seconds.
  double prior_sigma = 3.0;
  double image_border = 4.0;    // [px] points closer to the image edge than this are not active
  // Probability of keeping track (6.15) in the expected number m of recognised points.
  double m_min = 15.0;
  double m_max = 60.0;
  // How p_t enters P*. true: the expected covariance of keeping track (P = I^-1 of the points)
  // or losing it (P = the prior), P* = p_t P_track + (1 - p_t) P_prior, which rises as soon as
  // p_t falls below 1. false: the thesis' (6.15), I = p_t sum p_k I_k, whose inverse stays
  // tiny until p_t is ~1e-5, so the planner rides the very edge of losing track.
  bool track_mixture = true;
  // Keep-track model: "share" takes p_t of (6.15) in the share of the view on mapped texture
  // (the VO's own criterion, the same at any height) between share_min and share_max, where
  // the caller knows it (the route's coverage grid); "points" (and without a share) in the
  // expected point count m between m_min and m_max (tuned at one height: m grows with the
  // view, and p_k falls with the scale change against the points' first, lower views).
  bool track_share = true;
  double share_min = 0.3;
  double share_max = 0.4;
  // Recognition probability p_k = exp(-(1 - cos a) / angle_sigma^2 - ln(s)^2 / (2 scale_sigma^2))
  // (~ a Gaussian in a for small a), a the change of viewing angle, s the ratio of distances
  // against the first view.
  double angle_sigma = 0.6;     // [rad]
  double scale_sigma = 0.5;     // [ln units]: 0.5 halves p_k at a scale change of 1.8

  // Names under `prefix` ("quality/").
  static QualityParams fromParams(common::ParamReader& reader, const std::string& prefix);
};

// Camera pose in E: x_E = R_EC x_C + p_EC.
struct CameraPose {
  Eigen::Matrix3d R_EC = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_EC = Eigen::Vector3d::Zero();
};

struct Quality {
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();  // predicted position covariance [m^2]
  double trace = 0.0;            // Tr(P) [m^2]
  int n_active = 0;              // points projected inside the image
  double expected_points = 0.0;  // m = sum of p_k over the active points
  double p_track = 0.0;          // probability of keeping track (6.15)
};

// thesis (6.4): the constant acceleration that takes (p, v) to p_next in dt.
Eigen::Vector3d requiredAcceleration(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                     const Eigen::Vector3d& p_next, double dt);
// thesis (6.5) to (6.8): body attitude R_ES that produces the acceleration a_E, heading `yaw`
// (body x projected on the horizontal plane).
Eigen::Matrix3d attitudeFor(const Eigen::Vector3d& a_E, double yaw);
// thesis (6.15) in the expected point count m (continuous, so the search sees a slope).
double trackProbability(double m, double m_min, double m_max);

// The VO's camera model (the one of the tree) from config/camera.yaml's fields: width, height,
// K (row-major 3x3), distortion_model, D, as sensor_msgs/CameraInfo. A field the model
// rejects throws common::ParamError naming it.
vo::Camera cameraFromParams(common::ParamReader& reader);
// Largest angle off the optical axis [rad] at which a pixel of the image is seen (its corners).
double maxViewAngle(const vo::Camera& camera);

class QualityModel {
 public:
  // T_S_C: the camera optical frame in base_link (the URDF camera joint).
  QualityModel(const QualityParams& params, const vo::Camera& camera,
               const Eigen::Matrix3d& R_SC, const Eigen::Vector3d& p_SC);

  CameraPose cameraPose(const Eigen::Matrix3d& R_ES, const Eigen::Vector3d& p_ES) const;

  // Fisher information of one map point about the camera position (thesis 6.14 with R_ck):
  // I_k = H^T (V R_lk V^T + R_ck)^-1 H, H = d u / d p = -V. False if it is not active.
  bool pointInformation(const CameraPose& pose, const MapPoint& point, Eigen::Matrix3d& I_k) const;
  // Recognition probability of a point seen from camera centre p_EC (thesis 6.3.3, smooth).
  double recognitionProbability(const MapPoint& point, const Eigen::Vector3d& p_EC) const;

  // thesis (6.15), (6.16) (see track_mixture): P* from all points; `weight` multiplies every point's information
  // and count (a thinned map stands for the whole one).
  Quality evaluate(const CameraPose& pose, const std::vector<MapPoint>& points, double weight = 1.0,
                   std::optional<double> view_share = std::nullopt) const;

  const QualityParams& params() const { return params_; }
  const vo::Camera& camera() const { return camera_; }
  double maxViewAngle() const { return max_view_angle_; }
  const Eigen::Matrix3d& R_SC() const { return R_SC_; }
  const Eigen::Vector3d& p_SC() const { return p_SC_; }

 private:
  QualityParams params_;
  const vo::Camera& camera_;
  double max_view_angle_;
  Eigen::Matrix3d R_SC_;
  Eigen::Vector3d p_SC_;
  double R_c_ = 1.0;  // pixel variance [px^2]
};

}  // namespace planning
}  // namespace monoquad
