// Control allocation: desired moment and total thrust to rotor thrusts and ESC commands,
// thesis (3.35) to (3.37), with per-rotor saturation that gives up yaw first.
#pragma once

#include <Eigen/Core>

#include "monoquad/common/airframe.h"

namespace monoquad {
namespace control {

struct MixResult {
  Eigen::Vector4d thrust_N = Eigen::Vector4d::Zero();  // T* per rotor 1..4 [N]
  Eigen::Vector4d delta = Eigen::Vector4d::Zero();     // ESC command per rotor, [0, 1]
  double yaw_scale = 1.0;        // fraction of M*_z delivered (yaw is given up first)
  double roll_pitch_scale = 1.0; // fraction of M*_x, M*_y delivered
  bool saturated = false;        // any rotor would have left [0, T_max] unmodified
};

class MotorMixer {
 public:
  explicit MotorMixer(const common::Airframe& airframe);

  // T* = mixer^-1 [M*; T*_total], thesis (3.36), then the bounds 0 <= T_i <= T_max: roll and
  // pitch are scaled down only if their spread alone exceeds T_max, the collective is shifted
  // to fit them (total thrust yields before attitude), then as much yaw as fits is added.
  // delta_i from the inverse propulsion map, thesis (3.37).
  MixResult mix(const Eigen::Vector3d& M_S, double thrust_total) const;
  // [M; T_total] produced by rotor thrusts T, thesis (3.35).
  Eigen::Vector4d wrench(const Eigen::Vector4d& thrust_N) const { return mixer_ * thrust_N; }
  double maxRotorThrust() const { return t_max_; }

 private:
  Eigen::Matrix4d mixer_;
  Eigen::Matrix4d inverse_;
  common::Propulsion propulsion_;
  double t_max_;
};

}  // namespace control
}  // namespace monoquad
