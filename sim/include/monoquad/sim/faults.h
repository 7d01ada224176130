// Fault injection (docs/sim.md "Faults"): every scripted fault of a scenario is a window
// [start, start + duration) of one kind with the kind's parameters, held in one FaultSchedule
// that the simulation, the camera renderer, quad_sim and the VO emulator query by time (and by
// sample or frame number for the random ones). Random effects (dropped frames, IMU noise and
// stamp jitter) are hashes of (seed, window, sample number): the same in every run whatever the
// order of the queries, so a lockstep run with faults stays deterministic.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace monoquad {
namespace sim {

struct Interval {
  double start = 0.0;     // [s]
  double duration = 0.0;  // [s]
  bool contains(double t) const { return t >= start && t < start + duration; }
};

enum class FaultKind {
  kCameraBlackout,   // no image and no camera_info
  kCameraFrozen,     // the previous image again, with the new stamp
  kCameraDrop,       // each frame dropped with `value` probability
  kExposureStep,     // exposure x value
  kExposureHunting,  // exposure x value^sin(2 pi (t - start) / period): the auto exposure hunting
  kMotionBlur,       // exposure time `value` [s], poses spread over it
  kImuNan,           // NaN samples
  kImuStall,         // no samples while the clock runs on
  kImuBias,          // + vec_a [rad/s] on the gyro, + vec_b [m/s^2] on the accelerometer
  kImuNoise,         // + white noise, per-sample sigma vec_a(0) [rad/s] gyro, vec_b(0) [m/s^2] accel
  kImuJitter,        // stamps + uniform(-value, value) [s]
  kImuTimeJump,      // stamps - value [s]: the IMU clock jumps back at start, forward at the end
  kVoLatency,        // frames delivered value [s] late (the frames due meanwhile are lost)
  kPush,             // force vec_a [N] on the CoM, world axes
  kWind,             // air velocity vec_a [m/s], world axes
  kRotorLoss,        // rotor `rotor` gives (1 - value) of its thrust
};
const char* faultKindName(FaultKind kind);

struct FaultWindow {
  FaultKind kind = FaultKind::kCameraBlackout;
  Interval when;
  double value = 0.0;   // the kind's scalar (above)
  double period = 0.0;  // [s] kExposureHunting
  int rotor = 0;        // kRotorLoss
  Eigen::Vector3d vec_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d vec_b = Eigen::Vector3d::Zero();
  // The VO emulator's feature-quality factor while the window is active (camera kinds that
  // change the image without removing it: the emulator has no image to judge).
  double vo_quality = 1.0;
};

// The camera faults of the frame stamped t, number j.
struct CameraFaults {
  bool skipped = false;        // blackout or dropped: no image, no camera_info
  bool frozen = false;         // the last image published is sent again
  double exposure_gain = 1.0;  // x the exposure (scale of the image and of the blur window)
  double blur_exposure = 0.0;  // [s] > 0: a motion-blur burst, the exposure time
  double extra_latency = 0.0;  // [s] delivered this much later
  double vo_quality = 1.0;     // the VO emulator's feature-quality factor
};

// The IMU faults of sample k at t.
struct ImuFaults {
  bool nan = false;
  bool stall = false;
  Eigen::Vector3d gyro_offset = Eigen::Vector3d::Zero();   // [rad/s] bias + noise
  Eigen::Vector3d accel_offset = Eigen::Vector3d::Zero();  // [m/s^2]
  double stamp_offset = 0.0;                               // [s] published stamp - t
};

class FaultSchedule {
 public:
  FaultSchedule() = default;
  FaultSchedule(std::vector<FaultWindow> windows, std::uint64_t seed);

  const std::vector<FaultWindow>& windows() const { return windows_; }
  bool empty() const { return windows_.empty(); }
  bool active(FaultKind kind, double t) const;
  // Sum of vec_a over the active windows of `kind` (pushes, winds).
  Eigen::Vector3d sum(FaultKind kind, double t) const;
  CameraFaults camera(double t, std::uint64_t frame) const;
  ImuFaults imu(double t, std::uint64_t sample) const;
  // Thrust factor per rotor.
  std::array<double, 4> rotorGain(double t) const;

 private:
  // Uniform [0, 1) of (seed, window i, n, channel).
  double unit(std::size_t i, std::uint64_t n, std::uint64_t channel) const;
  double normal(std::size_t i, std::uint64_t n, std::uint64_t channel) const;

  std::vector<FaultWindow> windows_;
  std::uint64_t seed_ = 1;
};

}  // namespace sim
}  // namespace monoquad
