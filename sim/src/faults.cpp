#include "monoquad/sim/faults.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "monoquad/common/constants.h"
#include "monoquad/sim/hash_noise.h"

namespace monoquad {
namespace sim {

const char* faultKindName(FaultKind kind) {
  switch (kind) {
    case FaultKind::kCameraBlackout: return "camera_blackout";
    case FaultKind::kCameraFrozen: return "camera_frozen";
    case FaultKind::kCameraDrop: return "camera_drop";
    case FaultKind::kExposureStep: return "exposure_step";
    case FaultKind::kExposureHunting: return "exposure_hunting";
    case FaultKind::kMotionBlur: return "motion_blur";
    case FaultKind::kImuNan: return "imu_nan";
    case FaultKind::kImuStall: return "imu_stall";
    case FaultKind::kImuBias: return "imu_bias";
    case FaultKind::kImuNoise: return "imu_noise";
    case FaultKind::kImuJitter: return "imu_jitter";
    case FaultKind::kImuTimeJump: return "imu_time_jump";
    case FaultKind::kVoLatency: return "vo_latency";
    case FaultKind::kPush: return "push";
    case FaultKind::kWind: return "wind";
    case FaultKind::kRotorLoss: return "rotor_loss";
  }
  return "unknown";
}

FaultSchedule::FaultSchedule(std::vector<FaultWindow> windows, std::uint64_t seed)
    : windows_(std::move(windows)), seed_(seed) {}

double FaultSchedule::unit(std::size_t i, std::uint64_t n, std::uint64_t channel) const {
  return unitOf(mix(mix(mix(seed_ ^ 0xfa017ULL) + i) + n) ^ (channel << 56));
}

double FaultSchedule::normal(std::size_t i, std::uint64_t n, std::uint64_t channel) const {
  const std::uint64_t h = mix(mix(mix(seed_ ^ 0x4015eULL) + i) + n) ^ (channel << 56);
  return normalOf(mix(h), mix(h + 1));
}

bool FaultSchedule::active(FaultKind kind, double t) const {
  return std::any_of(windows_.begin(), windows_.end(),
                     [&](const FaultWindow& w) { return w.kind == kind && w.when.contains(t); });
}

Eigen::Vector3d FaultSchedule::sum(FaultKind kind, double t) const {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (const FaultWindow& w : windows_) {
    if (w.kind == kind && w.when.contains(t)) out += w.vec_a;
  }
  return out;
}

CameraFaults FaultSchedule::camera(double t, std::uint64_t frame) const {
  CameraFaults out;
  for (std::size_t i = 0; i < windows_.size(); ++i) {
    const FaultWindow& w = windows_[i];
    if (!w.when.contains(t)) continue;
    switch (w.kind) {
      case FaultKind::kCameraBlackout:
        out.skipped = true;
        break;
      case FaultKind::kCameraDrop:
        out.skipped = out.skipped || unit(i, frame, 0) < w.value;
        break;
      case FaultKind::kCameraFrozen:
        out.frozen = true;
        break;
      case FaultKind::kExposureStep:
        out.exposure_gain *= w.value;
        break;
      case FaultKind::kExposureHunting:
        out.exposure_gain *= std::pow(w.value, std::sin(2.0 * common::kPi * (t - w.when.start) / w.period));
        break;
      case FaultKind::kMotionBlur:
        out.blur_exposure = std::max(out.blur_exposure, w.value);
        break;
      case FaultKind::kVoLatency:
        out.extra_latency = std::max(out.extra_latency, w.value);
        break;
      default:
        continue;  // not a camera fault
    }
    out.vo_quality *= w.vo_quality;
  }
  return out;
}

ImuFaults FaultSchedule::imu(double t, std::uint64_t sample) const {
  ImuFaults out;
  for (std::size_t i = 0; i < windows_.size(); ++i) {
    const FaultWindow& w = windows_[i];
    if (!w.when.contains(t)) continue;
    switch (w.kind) {
      case FaultKind::kImuNan:
        out.nan = true;
        break;
      case FaultKind::kImuStall:
        out.stall = true;
        break;
      case FaultKind::kImuBias:
        out.gyro_offset += w.vec_a;
        out.accel_offset += w.vec_b;
        break;
      case FaultKind::kImuNoise:
        for (int k = 0; k < 3; ++k) {
          out.gyro_offset(k) += w.vec_a(0) * normal(i, sample, k);
          out.accel_offset(k) += w.vec_b(0) * normal(i, sample, 3 + k);
        }
        break;
      case FaultKind::kImuJitter:
        out.stamp_offset += w.value * (2.0 * unit(i, sample, 0) - 1.0);
        break;
      case FaultKind::kImuTimeJump:
        out.stamp_offset -= w.value;
        break;
      default:
        break;
    }
  }
  return out;
}

std::array<double, 4> FaultSchedule::rotorGain(double t) const {
  std::array<double, 4> gain{1.0, 1.0, 1.0, 1.0};
  for (const FaultWindow& w : windows_) {
    if (w.kind == FaultKind::kRotorLoss && w.when.contains(t)) gain[w.rotor] *= 1.0 - w.value;
  }
  return gain;
}

}  // namespace sim
}  // namespace monoquad
