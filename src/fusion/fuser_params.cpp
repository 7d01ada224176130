#include "monoquad/fusion/fuser_params.h"

#include <vector>

namespace monoquad {
namespace fusion {

FuserParams loadFuserParams(common::ParamReader& r) {
  using common::Range;
  FuserParams p;
  p.noise.sigma_a = r.getDouble("sigma_a", p.noise.sigma_a, Range::positive());
  p.flow.timeout = r.getDouble("flow/timeout", p.flow.timeout, Range::positive());
  p.flow.gate_nis = r.getDouble("flow/gate_nis", p.flow.gate_nis, Range::positive());
  p.flow.max_bridge = r.getDouble("flow/max_bridge", p.flow.max_bridge, Range::nonNegative());
  p.flow.range_std = r.getDouble("flow/range_std", p.flow.range_std, Range::positive());
  p.flow.range_rel_std = r.getDouble("flow/range_rel_std", p.flow.range_rel_std, Range::closed(0.0, 0.5));
  p.flow.range_gate_nis = r.getDouble("flow/range_gate_nis", p.flow.range_gate_nis, Range::positive());
  p.flow.floor_gain = r.getDouble("flow/floor_gain", p.flow.floor_gain, Range::closed(1e-4, 1.0));
  const std::vector<double> range_axis = r.getDoubleList("flow/range_axis_S", {0.0, 0.0, -1.0}, 3);
  p.flow.range_axis_S = Eigen::Vector3d(range_axis[0], range_axis[1], range_axis[2]);
  if (!(p.flow.range_axis_S.norm() > 0.5)) throw common::ParamError("flow/range_axis_S: must be a direction");
  p.flow.range_axis_S.normalize();
  p.flow.start_without_vo = r.getBool("flow/start_without_vo", p.flow.start_without_vo);
  p.flow.start_range_age = r.getDouble("flow/start_range_age", p.flow.start_range_age, Range::positive());
  p.noise.sigma_b = r.getDouble("sigma_b", p.noise.sigma_b, Range::nonNegative());
  p.noise.sigma_s = r.getDouble("sigma_scale", p.noise.sigma_s, Range::nonNegative());
  p.noise.sigma_as = r.getDouble("sigma_as", p.noise.sigma_as, Range::positive());
  p.noise.sigma_vs = r.getDouble("sigma_vs", p.noise.sigma_vs, Range::positive());
  p.initial_scale = r.getDouble("initial_scale", p.initial_scale, Range::positive());
  p.initial_inverse_scale_std =
      r.getDouble("initial_inverse_scale_std", p.initial_inverse_scale_std, Range::closed(1e-3, 10.0));
  p.initial_position_std = r.getDouble("initial_position_std", p.initial_position_std, Range::positive());
  p.initial_velocity_std = r.getDouble("initial_velocity_std", p.initial_velocity_std, Range::positive());
  p.initial_accel_std = r.getDouble("initial_accel_std", p.initial_accel_std, Range::positive());
  p.initial_bias_std = r.getDouble("initial_bias_std", p.initial_bias_std, Range::positive());
  p.reinit_from_last_scale = r.getBool("reinit_from_last_scale", p.reinit_from_last_scale);
  p.reinit_inverse_scale_rel_std =
      r.getDouble("reinit_inverse_scale_rel_std", p.reinit_inverse_scale_rel_std, Range::closed(1e-3, 10.0));
  ScaleHandoverParams& h = p.handover;
  h.enabled = r.getBool("scale_handover/enabled", h.enabled);
  h.rel_std = r.getDouble("scale_handover/rel_std", h.rel_std, Range::closed(1e-4, 1.0));
  h.max_bridge = r.getDouble("scale_handover/max_bridge", h.max_bridge, Range::closed(0.0, 30.0));
  h.min_height = r.getDouble("scale_handover/min_height", h.min_height, Range::positive());
  h.floor_gain = r.getDouble("scale_handover/floor_gain", h.floor_gain, Range::closed(1e-3, 1.0));
  h.converged_rel_std =
      r.getDouble("scale_handover/converged_rel_std", h.converged_rel_std, Range::closed(1e-4, 1.0));
  const std::vector<double> axis = r.getDoubleList("scale_handover/camera_axis_S", {0.0, 0.0, -1.0}, 3);
  h.camera_axis_S = Eigen::Vector3d(axis[0], axis[1], axis[2]);
  if (!(h.camera_axis_S.norm() > 0.5)) {
    throw common::ParamError("parameter 'scale_handover/camera_axis_S' must be a direction (non-zero)");
  }
  h.camera_axis_S.normalize();
  p.init_good_count = r.getInt("init_good_count", p.init_good_count, Range::closed(1, 1000));
  p.vo_max_speed = r.getDouble("vo_max_speed", p.vo_max_speed, Range::positive());
  p.vo_loss_timeout = r.getDouble("vo_loss_timeout", p.vo_loss_timeout, Range::closed(0.05, 10.0));
  p.vo_reset_wait = r.getDouble("vo_reset_wait", p.vo_reset_wait, Range::closed(0.0, 10.0));
  p.vo_reset_retry = r.getDouble("vo_reset_retry", p.vo_reset_retry, Range::closed(0.1, 60.0));
  p.scale_min = r.getDouble("scale_min", p.scale_min, Range::positive());
  p.scale_max = r.getDouble("scale_max", p.scale_max, Range::positive());
  if (!(p.scale_max > p.scale_min)) throw common::ParamError("parameter 'scale_max' must exceed 'scale_min'");
  p.converged_scale_rel_std =
      r.getDouble("converged_scale_rel_std", p.converged_scale_rel_std, Range::closed(1e-4, 1.0));
  p.converged_hold = r.getDouble("converged_hold", p.converged_hold, Range::closed(0.0, 10.0));
  p.bias_adapt.nis = r.getDouble("bias_adapt/nis", p.bias_adapt.nis, Range::positive());
  p.bias_adapt.gain = r.getDouble("bias_adapt/gain", p.bias_adapt.gain, Range::closed(0.001, 1.0));
  p.bias_adapt.max_factor = r.getDouble("bias_adapt/max_factor", p.bias_adapt.max_factor, Range::closed(1.0, 1000.0));
  p.max_mean_nis = r.getDouble("max_mean_nis", p.max_mean_nis, Range::positive());
  p.nis_filter_gain = r.getDouble("nis_filter_gain", p.nis_filter_gain, Range::closed(0.001, 1.0));
  p.gate_nis = r.getDouble("gate_nis", p.gate_nis, Range::nonNegative());
  p.init_gate_nis = r.getDouble("init_gate_nis", p.init_gate_nis, Range::nonNegative());
  p.max_consecutive_rejects =
      r.getInt("max_consecutive_rejects", p.max_consecutive_rejects, Range::closed(1, 1000));
  p.max_state_variance = r.getDouble("max_state_variance", p.max_state_variance, Range::positive());
  p.history = r.getDouble("history", p.history, Range::closed(0.05, 5.0));
  p.inertial_bridge = r.getDouble("inertial_bridge", p.inertial_bridge, Range::closed(0.0, 30.0));
  p.max_imu_gap = r.getDouble("max_imu_gap", p.max_imu_gap, Range::closed(0.005, 5.0));
  p.latency_filter_gain = r.getDouble("latency_filter_gain", p.latency_filter_gain, Range::closed(0.001, 1.0));
  return p;
}

}  // namespace fusion
}  // namespace monoquad
