#include "monoquad/vo/odometry.h"

namespace monoquad {
namespace vo {

OdometrySettings OdometrySettings::fromParams(common::ParamReader& r) {
  using common::Range;
  OdometrySettings s;
  s.pyramid_levels = r.getInt("pyramid_levels", s.pyramid_levels, Range::closed(2, 6));
  s.detector.cell_size = r.getInt("detector/cell_size", s.detector.cell_size, Range::closed(8, 128));
  s.detector.fast_threshold = r.getInt("detector/fast_threshold", s.detector.fast_threshold, Range::closed(1, 100));
  s.detector.min_corner_score = r.getDouble("detector/min_corner_score", s.detector.min_corner_score, Range::nonNegative());
  s.detector.min_edgelet_gradient =
      r.getDouble("detector/min_edgelet_gradient", s.detector.min_edgelet_gradient, Range::positive());
  s.detector.border = r.getInt("detector/border", s.detector.border, Range::closed(6, 32));

  s.init.min_tracks = r.getInt("init/min_tracks", s.init.min_tracks, Range::closed(8, 2000));
  s.init.min_disparity = r.getDouble("init/min_disparity", s.init.min_disparity, Range::positive());
  s.init.ransac_threshold = r.getDouble("init/ransac_threshold", s.init.ransac_threshold, Range::positive());
  s.init.min_inlier_ratio = r.getDouble("init/min_inlier_ratio", s.init.min_inlier_ratio, Range::unit());
  s.init.max_normal_error_deg = r.getDouble("init/max_normal_error_deg", s.init.max_normal_error_deg, Range::closed(0, 90));
  s.init.max_rotation_error_deg =
      r.getDouble("init/max_rotation_error_deg", s.init.max_rotation_error_deg, Range::closed(0, 180));
  s.init.klt_window = r.getInt("init/klt_window", s.init.klt_window, Range::closed(5, 61));
  s.init.klt_levels = r.getInt("init/klt_levels", s.init.klt_levels, Range::closed(0, 6));

  s.align.max_level = r.getInt("align/max_level", s.align.max_level, Range::closed(0, 5));
  s.align.min_level = r.getInt("align/min_level", s.align.min_level, Range::closed(0, 5));
  if (s.align.min_level > s.align.max_level) throw common::ParamError(r.prefix() + "/align/min_level: must be <= align/max_level");
  s.align.max_iterations = r.getInt("align/max_iterations", s.align.max_iterations, Range::closed(1, 100));
  s.align.min_step = r.getDouble("align/min_step", s.align.min_step, Range::positive());
  s.align.estimate_brightness = r.getBool("align/estimate_brightness", s.align.estimate_brightness);
  s.align.rotation_prior_sigma =
      r.getDouble("align/rotation_prior_sigma_deg", s.align.rotation_prior_sigma * 180 / M_PI, Range::positive()) * M_PI / 180;

  s.feature_align.max_iterations = r.getInt("feature_align/max_iterations", s.feature_align.max_iterations, Range::closed(1, 100));
  s.feature_align.min_step = r.getDouble("feature_align/min_step", s.feature_align.min_step, Range::positive());
  s.feature_align.max_residual = r.getDouble("feature_align/max_residual", s.feature_align.max_residual, Range::positive());
  s.feature_align.floor_patches = r.getBool("feature_align/floor_patches", s.feature_align.floor_patches);

  s.pose.outlier_threshold = r.getDouble("pose/outlier_threshold", s.pose.outlier_threshold, Range::positive());
  s.pose.pixel_sigma = r.getDouble("pose/pixel_sigma", s.pose.pixel_sigma, Range::positive());

  s.depth_filter.convergence_ratio =
      r.getDouble("depth_filter/convergence_ratio", s.depth_filter.convergence_ratio, Range::positive());
  s.depth_filter.min_inlier_ratio = r.getDouble("depth_filter/min_inlier_ratio", s.depth_filter.min_inlier_ratio, Range::unit());
  s.depth_filter.max_zmssd = r.getDouble("depth_filter/max_zmssd", s.depth_filter.max_zmssd, Range::positive());
  s.depth_filter.max_seed_frames = r.getInt("depth_filter/max_seed_frames", s.depth_filter.max_seed_frames, Range::closed(1, 10000));
  s.depth_filter.max_queued =
      static_cast<std::size_t>(r.getInt("depth_filter/max_queued", static_cast<int>(s.depth_filter.max_queued), Range::closed(1, 100)));

  s.max_features = r.getInt("tracking/max_features", s.max_features, Range::closed(10, 2000));
  s.min_features = r.getInt("tracking/min_features", s.min_features, Range::closed(6, 2000));
  if (s.min_features > s.max_features) throw common::ParamError(r.prefix() + "/tracking/min_features: must be <= tracking/max_features");
  s.close_keyframes = r.getInt("tracking/close_keyframes", s.close_keyframes, Range::closed(1, 100));
  s.structure_points = r.getInt("tracking/structure_points", s.structure_points, Range::closed(0, 2000));
  s.relocalize_timeout = r.getDouble("tracking/relocalize_timeout", s.relocalize_timeout, Range::nonNegative());
  s.max_keyframes = static_cast<std::size_t>(r.getInt("map/max_keyframes", static_cast<int>(s.max_keyframes), Range::closed(2, 1000)));
  s.keyframe_distance = r.getDouble("map/keyframe_distance", s.keyframe_distance, Range::positive());
  s.mapping_thread = r.getBool("map/mapping_thread", s.mapping_thread);
  return s;
}

}  // namespace vo
}  // namespace monoquad
