// A camera frame of the VO: the image pyramid, the pose, and the features measured in it;
// and the feature detector that fills a frame's empty grid cells (FAST corners with a
// minimum score per cell, edgelets where a cell has no corner).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "monoquad/vo/camera.h"

namespace monoquad {
namespace vo {

struct Point;

enum class FeatureType : std::uint8_t {
  kCorner,   // FAST corner: constrains both image directions
  kEdgelet,  // gradient feature: constrains only the direction of `grad`
};

struct Feature {
  FeatureType type = FeatureType::kCorner;
  Eigen::Vector2d px = Eigen::Vector2d::Zero();    // [px, level 0]
  Eigen::Vector3d f = Eigen::Vector3d::UnitZ();    // unit bearing, camera frame
  int level = 0;                                   // pyramid level it was found on
  Eigen::Vector2d grad = Eigen::Vector2d::Zero();  // edgelets: unit image gradient direction
  float score = 0.f;                               // FAST score or gradient magnitude [DN/px]
  std::shared_ptr<Point> point;                    // the map point, once there is one
};

// Pyramid levels as in rpg_svo's convention: level k has (w / 2^k, h / 2^k) pixels built by
// cv::pyrDown, and a level-0 coordinate u maps to u / 2^k on level k.
std::vector<cv::Mat> buildPyramid(const cv::Mat& image_u8, int levels);
// cv::pyrDown of a CV_8UC1 image, the same pixels (the [1 4 6 4 1] / 16 binomial in both
// directions at the even pixels, BORDER_REFLECT_101, (sum + 128) / 256) in loops the
// compiler vectorises: 56 against OpenCV's 68 us for 640 x 480 on the development machine.
void pyrDown(const cv::Mat& src, cv::Mat& dst);

class Frame {
 public:
  // `image` is CV_8UC1 of the camera's size (the caller checks; this throws otherwise).
  Frame(std::shared_ptr<const Camera> camera, const cv::Mat& image, double stamp, int levels);

  std::uint64_t id() const { return id_; }
  double stamp() const { return stamp_; }
  const Camera& camera() const { return *camera_; }
  const std::shared_ptr<const Camera>& cameraPtr() const { return camera_; }
  const std::vector<cv::Mat>& pyramid() const { return pyramid_; }
  const cv::Mat& image() const { return pyramid_[0]; }

  // Camera centre in `vision`.
  Eigen::Vector3d centre() const { return T_VC().translation(); }
  Eigen::Isometry3d T_VC() const { return T_CV.inverse(); }
  // Pixel of the vision-frame point p_V if it is in front, within the lens and `border`
  // pixels inside the image.
  std::optional<Eigen::Vector2d> visible(const Eigen::Vector3d& p_V, double border = 0.0) const;

  Eigen::Isometry3d T_CV = Eigen::Isometry3d::Identity();  // camera <- vision
  // The IMU's camera orientation R_ES R_SC at this frame. `vision` takes the IMU orientation at
  // every (re)initialisation (thesis 5.2.2), so this is also R_VC up to the VO's drift; the
  // tracker uses it for rotation priors between frames.
  Eigen::Matrix3d R_VC_imu = Eigen::Matrix3d::Identity();
  std::vector<Feature> features;
  bool is_keyframe = false;

 private:
  std::uint64_t id_;
  double stamp_;
  std::shared_ptr<const Camera> camera_;
  std::vector<cv::Mat> pyramid_;
};

struct DetectorSettings {
  int cell_size = 32;                 // [px, level 0] grid cell: at most one new feature each
  int fast_threshold = 15;            // [DN] FAST intensity threshold
  double min_corner_score = 25.0;     // [DN] a cell's best corner needs at least this FAST score
  double min_edgelet_gradient = 12.0; // [DN/px] an edgelet needs at least this gradient
  int border = 8;                     // [px at the feature's level] from the image edge
};

class FeatureDetector {
 public:
  FeatureDetector(const DetectorSettings& settings, int width, int height);

  // Adds features to the grid cells of `frame` that none of its features occupy: the best
  // FAST corner of the cell over all pyramid levels if its score reaches min_corner_score,
  // else the pixel of strongest gradient (an edgelet) if it reaches min_edgelet_gradient.
  void detect(Frame& frame) const;
  // The same for a frame read only (as the mapping thread may): the new features of the cells
  // that no pixel of `occupied` [level 0] falls into.
  std::vector<Feature> detect(const Frame& frame, const std::vector<Eigen::Vector2d>& occupied) const;

  int cellOf(const Eigen::Vector2d& px) const;
  int cellCount() const { return cols_ * rows_; }

 private:
  DetectorSettings settings_;
  int cols_, rows_;
};

}  // namespace vo
}  // namespace monoquad
