// The position fuser: the 13-state Kalman filter of thesis 4.4 (ScaleKf) inside the robust
// integration of thesis 5.2: pose health check (5.2.1), initialisation after consecutive good
// VO measurements and re-initialisation at the origin (5.2.2), failure handling (5.2.3) and
// the delay compensation of 5.2.4, done exactly: a VO measurement stamped t_img is applied to
// the buffered filter state at t_img and the newer IMU samples are re-propagated, so the
// output is always at the newest IMU stamp (the "velocity delay compensation" of 5.2.4 comes
// out of the re-propagation). The latency is measured from the stamps, not assumed.
//
// Time is the IMU stamp: every check (VO loss, latency) runs on the IMU clock, so the fuser
// behaves the same in lockstep simulation, in real time and in tests.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/input_guard.h"
#include "monoquad/common/params.h"
#include "monoquad/common/rotation.h"
#include "monoquad/fusion/scale_kf.h"

namespace monoquad {
namespace fusion {

// Values of monoquad/FusionState phase.
enum class Phase : std::uint8_t { Waiting = 0, Initialising = 1, Healthy = 2, Lost = 3 };
// Values of monoquad/VoStatus stage.
enum class VoStage : std::uint8_t { Paused = 0, Initializing = 1, Tracking = 2, Relocalizing = 3, Lost = 4 };

const char* phaseName(Phase phase);

struct FuserParams {
  KfNoise noise;
  // Initial state, thesis 4.6.2: x0 = [0, ..., 0, lambda0] with lambda0 = 10.
  double initial_scale = 10.0;           // lambda0 [VO units/m]
  double initial_inverse_scale_std = 1.0;  // std of mu0 = 1/lambda0 [m/VO unit]: covers
                                           // lambda in [0.5, inf) within 1 sigma of mu0 = 0.1
  double initial_position_std = 0.02;    // [m], on top of the scale-induced uncertainty
  double initial_velocity_std = 0.3;     // [m/s], on top of the scale-induced uncertainty
  double initial_accel_std = 0.5;        // [m/s^2]
  double initial_bias_std = 0.2;         // [m/s^2]
  // Re-initialisation starts from the last healthy scale with a relative spread instead of
  // from initial_scale: a VO that re-initialises keeps roughly its scale, and the thesis'
  // 1 s scale re-convergence (5.2.2) needs the head start.
  bool reinit_from_last_scale = true;
  double reinit_inverse_scale_rel_std = 0.3;  // std of mu0 relative to 1/last scale
  // Scale hand-over across a VO re-initialisation: the new map's scale is unobservable in
  // hover (no excitation), but its scene depth (VoStatus.scene_depth, VO units) divided by the
  // metric camera height carried through the loss by the IMU-only bridge gives it directly.
  // The floor height in E is learnt from the scene depth while healthy; the floor is assumed
  // flat (a downward camera over the ground, thesis 5.4).
  struct ScaleHandover {
    bool enabled = true;
    double rel_std = 0.02;           // relative std of the hand-over (floor flatness, depth noise)
    double max_bridge = 5.0;         // [s] longest IMU-only bridge whose height is trusted
    double min_height = 0.2;         // [m] lower camera heights give no hand-over
    double floor_gain = 0.05;        // first-order mean of the floor height over VO frames
    double converged_rel_std = 0.06;  // std(lambda)/lambda for HEALTHY after a hand-over
    Eigen::Vector3d camera_axis_S{0.0, 0.0, -1.0};  // optical axis in the IMU frame (unit)
  } handover;

  int init_good_count = 20;              // consecutive good VO measurements, thesis 5.2.2
  double vo_max_speed = 10.0;            // [VO units/s] faster VO motion is a jump (5.2.2)
  double vo_loss_timeout = 0.5;          // [s] thesis 5.2.1
  double vo_reset_wait = 1.0;            // [s] after /vo/reset, ignore VO until it re-inits
  double vo_reset_retry = 3.0;           // [s] repeat /vo/reset while no good VO arrives
  double scale_min = 0.2;                // thesis 5.2.1
  double scale_max = 5.0;
  double converged_scale_rel_std = 0.01;  // std(lambda)/lambda for INITIALISING -> HEALTHY
  double converged_hold = 0.3;           // [s] the criterion must hold, scale steady within it
  // ... and the filter must be consistent: the running mean of the vision NIS (3 expected for
  // 3 dof) below this. A scale that looks certain but fits the VO badly is not healthy.
  double max_mean_nis = 6.0;
  double nis_filter_gain = 0.05;         // first-order mean over ~20 VO frames
  double gate_nis = 16.27;               // Mahalanobis gate, 3-dof chi-square 99.9 %
  // While the scale converges the filter is briefly overconfident: only giant jumps are gated.
  double init_gate_nis = 200.0;
  int max_consecutive_rejects = 8;       // gated VO in a row -> lost
  double max_state_variance = 1e4;       // any diagonal of P above -> diverged
  double history = 0.5;                  // [s] of filter states / IMU samples kept
  // [s] after a VO loss the filter keeps propagating on the IMU alone (not published); a
  // re-initialisation within this time starts from its velocity and acceleration, a later one
  // (up to handover.max_bridge, for the camera height) from its accelerometer bias only.
  double inertial_bridge = 5.0;
  double max_imu_gap = 0.1;              // [s] a longer IMU gap -> lost
  double latency_filter_gain = 0.1;      // first-order filter on the measured VO latency
};

// Reads the parameters (group `prefix`, e.g. "" for a node's private namespace) with ranges.
FuserParams loadFuserParams(common::ParamReader& reader);

struct ImuSample {
  double t = 0.0;                                       // stamp [s]
  common::Quat q_ES = common::quatIdentity();           // orientation from the attitude filter
  Eigen::Vector3d gyro_S = Eigen::Vector3d::Zero();     // bias-corrected rate [rad/s]
  Eigen::Vector3d accel_S = Eigen::Vector3d::Zero();    // raw specific force [m/s^2]
};

struct VoSample {
  double t = 0.0;                                       // image stamp [s]
  Eigen::Vector3d pbar_VS = Eigen::Vector3d::Zero();    // [VO units]
  common::Quat q_VS = common::quatIdentity();
  bool has_cov = false;                                 // use cov_VS instead of sigma_vs
  Eigen::Matrix3d cov_VS = Eigen::Matrix3d::Zero();     // position covariance [VO units^2]
};

struct FuserStatus {
  Phase phase = Phase::Waiting;
  double scale = 0.0;
  double scale_variance = 0.0;
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
  double time_since_vo = 0.0;         // [s] IMU time minus the last accepted VO stamp
  double vo_latency = 0.0;            // [s] filtered (IMU time at arrival - image stamp)
  std::uint32_t origin_reset_count = 0;
  std::uint32_t vo_rejected_count = 0;
  std::uint32_t vo_softened_count = 0;  // VO applied with inflated noise by the soft gate
  std::uint32_t bad_input_count = 0;
  double position_std = 0.0;          // [m] sqrt(trace(P_pp))
  double last_vision_nis = 0.0;
  double mean_vision_nis = 0.0;       // running mean (3 for a consistent filter)
  int consecutive_good_vo = 0;
  bool scale_handed_over = false;     // the running filter's scale came from the hand-over
  std::uint32_t handover_count = 0;
};

// The estimate at the newest IMU stamp.
struct FuserOutput {
  bool valid = false;                 // false before the filter is initialised
  double t = 0.0;
  Eigen::Vector3d p_ES = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ES = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ES = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_p = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d cov_v = Eigen::Matrix3d::Zero();
  common::Quat q_ES = common::quatIdentity();
  Eigen::Vector3d gyro_S = Eigen::Vector3d::Zero();
};

class PositionFuser {
 public:
  explicit PositionFuser(const FuserParams& params = FuserParams());

  // Each returns false when the input was dropped (malformed, out of order, duplicate).
  bool addImu(const ImuSample& imu);
  bool addVo(const VoSample& vo);
  // Per-frame VO status; a new reset_count means the VO re-initialised (new origin).
  // scene_depth: the frame's mean scene depth [VO units] (0: unknown, no scale hand-over).
  void addVoStatus(double t, VoStage stage, std::uint32_t reset_count, double scene_depth = 0.0);
  // /fusion/reset: drop the filter, ask the VO to re-initialise, wait for it.
  void reset();
  // The node reports an IMU stream that stopped (no sample for `silence` wall seconds).
  void reportImuTimeout(double silence);

  // True once per request: the node then calls /vo/reset.
  bool takeVoResetRequest();
  // Messages to log once (first rejection of a kind, phase changes with their reason).
  std::vector<std::string> takeLogMessages();

  FuserOutput output() const;
  FuserStatus status() const;
  Phase phase() const { return phase_; }
  bool running() const { return running_; }
  const ScaleKf& filter() const { return kf_; }
  const common::RejectCounter& rejects() const { return rejects_; }
  const FuserParams& params() const { return params_; }

 private:
  struct Snapshot {
    double t;
    StateVec x;
    StateCov P;
  };

  void reject(const std::string& kind, const std::string& detail);
  void setPhase(Phase phase, const std::string& reason);
  // Stops the filter (keeping the IMU-only propagation if asked and possible).
  void stopFilter(bool keep_inertial);
  void requestVoReset();
  void enterLost(const std::string& reason, bool request_vo_reset, bool keep_inertial);
  void processPendingVo();
  void processVo(const VoSample& vo);
  void initialiseAt(const VoSample& vo, const common::Quat& q_ES);
  // VO velocity from the newest init_track_ points [VO units/s].
  Eigen::Vector3d trackVelocity() const;
  // Restores the newest snapshot at or before t, predicts to t; false if t is too old.
  bool rollBackTo(double t);
  // Re-runs predict + accelerometer update over the buffered IMU samples newer than the
  // filter time, storing a snapshot after each.
  void repropagate();
  void stepImu(const ImuSample& imu);
  void checkHealth();
  bool orientationAt(double t, common::Quat& q_ES) const;
  // Scene depth [VO units] of the VO frame nearest to stamp t (within 0.1 s); false if none.
  bool sceneDepthAt(double t, double& depth) const;
  // Metric camera height above the floor for a frame of scene depth `depth` [VO units] at
  // orientation q_ES and inverse scale mu: depth mu cos(tilt of the optical axis).
  double cameraHeight(double depth, const common::Quat& q_ES, double mu) const;
  // While healthy: the floor height in E from this frame (the filter is at vo.t).
  void updateFloor(const VoSample& vo, const common::Quat& q_ES);

  FuserParams params_;
  ScaleKf kf_;
  Phase phase_ = Phase::Waiting;
  bool running_ = false;              // the filter is initialised and its output valid
  bool inertial_ = false;             // lost, the filter propagates on the IMU (not valid)
  double inertial_since_ = 0.0;
  double filter_t_ = 0.0;

  std::deque<ImuSample> imu_;       // oldest first, `history` seconds
  std::deque<Snapshot> snapshots_;  // filter state after each IMU sample while running
  std::deque<VoSample> pending_vo_;  // VO waiting for the IMU to pass its stamp

  bool have_imu_ = false;
  double first_imu_t_ = 0.0;
  bool have_vo_ = false;
  double last_vo_t_ = 0.0;            // last VO stamp received (order check)
  bool have_good_vo_ = false;
  double last_good_vo_t_ = 0.0;       // last VO stamp accepted (loss timer)
  // The consecutive good VO positions (in E) before initialisation: jump check, and the
  // initial velocity (their slope).
  struct TrackPoint {
    double t;
    Eigen::Vector3d pbar_E;
  };
  std::deque<TrackPoint> init_track_;
  int consecutive_good_ = 0;
  int consecutive_rejects_ = 0;

  bool have_status_ = false;
  VoStage vo_stage_ = VoStage::Paused;
  double vo_stage_since_ = 0.0;  // stamp of the status that entered vo_stage_ [s]
  std::uint32_t vo_reset_count_ = 0;
  bool waiting_for_vo_reset_ = false;
  double reset_request_t_ = 0.0;
  bool reset_requested_ = false;

  bool have_latency_ = false;
  double vo_latency_ = 0.0;
  std::deque<std::pair<double, double>> scene_depths_;  // (image stamp, depth [VO units])
  bool have_floor_ = false;
  double floor_z_E_ = 0.0;            // [m] floor height in the current E (origin frame)
  bool handed_over_ = false;          // the running filter's scale came from the hand-over
  std::uint32_t handover_count_ = 0;
  bool have_last_scale_ = false;
  double last_healthy_scale_ = 0.0;
  double last_nis_ = 0.0;
  double mean_nis_ = 0.0;             // running mean of the applied-or-gated vision NIS
  bool converging_ = false;           // the convergence criterion holds since converging_t_
  double converging_t_ = 0.0;
  double converging_scale_ = 0.0;

  std::uint32_t origin_reset_count_ = 0;
  std::uint32_t vo_rejected_count_ = 0;
  std::uint32_t vo_softened_count_ = 0;
  common::RejectCounter rejects_;
  std::vector<std::string> log_;
};

}  // namespace fusion
}  // namespace monoquad
