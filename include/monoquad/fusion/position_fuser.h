// The position fuser: the 13-state Kalman filter of thesis 4.4 (ScaleKf) inside the robust
// integration of thesis 5.2: pose health check (5.2.1), initialisation after consecutive good
// VO measurements and re-initialisation at the origin (5.2.2, VoInitialiser), failure handling
// (5.2.3) and the delay compensation of 5.2.4 (StateBuffer). Across a VO re-initialisation in
// hover the new map's scale comes from the camera height (ScaleHandover). The latency is
// measured from the stamps, not assumed.
//
// Time is the IMU stamp: every check (VO loss, latency) runs on the IMU clock, so the fuser
// behaves the same in lockstep simulation, in real time and in tests.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/input_guard.h"
#include "monoquad/common/low_pass.h"
#include "monoquad/common/rotation.h"
#include "monoquad/common/stamp_guard.h"
#include "monoquad/fusion/fuser_params.h"
#include "monoquad/fusion/inputs.h"
#include "monoquad/fusion/scale_handover.h"
#include "monoquad/fusion/scale_kf.h"
#include "monoquad/fusion/state_buffer.h"
#include "monoquad/fusion/vo_initialiser.h"

namespace monoquad {
namespace fusion {

// Values of monoquad/FusionState phase (the node asserts that they agree).
enum class Phase : std::uint8_t { Waiting = 0, Initialising = 1, Healthy = 2, Lost = 3 };
// The FusionState constant's name (WAITING, INITIALISING, ...), for logs.
const char* phaseName(Phase phase);

// What decides the phase, and the counters (published in monoquad/FusionState).
struct FuserStatus {
  Phase phase = Phase::Waiting;
  std::string phase_reason;           // why the last phase change happened
  double scale = 0.0;
  double scale_variance = 0.0;
  double scale_rel_std = 0.0;         // std(lambda)/lambda (from mu: std(mu)/mu)
  double scale_rel_std_needed = 0.0;  // ... below this for HEALTHY (after a hand-over: its own)
  double converged_for = 0.0;         // [s] the HEALTHY criterion has held (converged_hold needed)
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
  double max_mean_nis = 0.0;          // the HEALTHY threshold of mean_vision_nis
  int consecutive_good_vo = 0;
  int init_good_count = 0;            // consecutive good VO needed to start
  VoStage vo_stage = VoStage::Paused;  // the VO's last reported stage
  bool scale_handed_over = false;     // the running filter's scale came from the hand-over
  std::uint32_t handover_count = 0;
  // Optical-flow and range aiding (docs/flow.md).
  bool flow_healthy = false;          // a flow velocity was applied within flow/timeout
  bool flow_bridging = false;         // the VO is lost or starting a new map: held on flow and range
  bool scale_converged = false;       // the running filter's scale has met the HEALTHY criterion
  std::uint32_t flow_applied_count = 0;
  std::uint32_t flow_rejected_count = 0;  // gated out by the 2-dof innovation gate
  std::uint32_t range_applied_count = 0;
  double last_flow_nis = 0.0;
  std::optional<double> floor_height;  // [m] in E, learnt from the range while the VO is healthy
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
  Eigen::Quaterniond q_ES = Eigen::Quaterniond::Identity();
  Eigen::Vector3d gyro_S = Eigen::Vector3d::Zero();
};

class PositionFuser {
 public:
  explicit PositionFuser(const FuserParams& params = FuserParams());

  // Each returns false when the input was dropped (malformed, out of order, duplicate).
  bool addImu(const ImuSample& imu);
  bool addVo(const VoSample& vo);
  // Optical-flow velocity and range (docs/flow.md): applied while the filter runs (or bridges
  // on the IMU); during a VO loss with the flow healthy they hold the estimate HEALTHY.
  bool addFlow(const FlowSample& flow);
  bool addRange(const RangeSample& range);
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
  const ScaleKf& filter() const { return states_.filter(); }
  const common::RejectCounter& rejects() const { return rejects_; }
  const FuserParams& params() const { return params_; }

 private:
  // The VO's last status.
  struct VoState {
    VoStage stage;
    double since;                  // stamp of the status that entered `stage` [s]
    std::uint32_t reset_count;
    double last;                   // stamp of the newest status [s]
  };
  // The HEALTHY criterion holds since `t`, at scale `scale`.
  struct Convergence {
    double t;
    double scale;
  };

  void reject(const std::string& kind, const std::string& detail);
  bool acceptStamp(const std::string& stream, const std::string& name, double t, std::optional<double>& last_t);
  void setPhase(Phase phase, const std::string& reason);
  // Stops the filter (keeping the IMU-only propagation if asked and possible).
  void stopFilter(bool keep_inertial);
  void requestVoReset();
  // No VO status for vo_loss_timeout: no camera frames (a blackout), not a failed VO.
  bool voSilent(double t) const;
  void enterLost(const std::string& reason, bool request_vo_reset, bool keep_inertial);
  void processPendingVo();
  void processVo(const VoSample& vo);
  // Sets the filter's bias noise shape from the vision NIS per E axis (BiasAdaptParams).
  void adaptBiasNoise(ScaleKf& kf, const Eigen::Vector3d& component_nis_E, const Eigen::Matrix3d& R_ES);
  void processPendingAiding();
  void processFlow(const FlowSample& flow);
  void processRange(const RangeSample& range);
  bool flowHealthy(double t) const;
  // flow/start_without_vo: starts the filter on the flow bridge from this flow velocity.
  bool startOnFlow(const FlowSample& flow);
  void initialiseAt(const VoSample& vo, const Eigen::Quaterniond& q_ES);
  void checkHealth();
  void checkConvergence(double t, bool certain);
  // The std(lambda)/lambda the HEALTHY criterion needs now.
  double scaleRelStdNeeded() const;
  double now() const { return states_.newestImu().t; }  // only with states_.hasImu()

  FuserParams params_;
  StateBuffer states_;
  VoInitialiser initialiser_;
  ScaleHandover handover_;
  Phase phase_ = Phase::Waiting;
  std::string phase_reason_;
  bool running_ = false;                   // the filter is initialised and its output valid
  // Lost, the filter propagates on the IMU alone (not valid) since this filter time.
  std::optional<double> bridge_since_;
  std::deque<VoSample> pending_vo_;        // VO waiting for the IMU to pass its stamp

  std::optional<double> first_imu_t_;
  std::optional<double> last_vo_t_;        // last VO stamp received (order check)
  std::optional<double> last_good_vo_t_;   // last VO stamp accepted (loss timer)
  int consecutive_rejects_ = 0;

  std::optional<VoState> vo_;
  std::optional<double> vo_reset_request_t_;  // IMU time of the last /vo/reset request
  bool waiting_for_vo_reset_ = false;      // VO ignored until it re-initialises or vo_reset_wait
  bool reset_requested_ = false;           // not yet taken by the node

  common::LowPass<double> vo_latency_;     // [s]
  bool handed_over_ = false;               // the running filter's scale came from the hand-over
  std::optional<double> last_healthy_scale_;
  double last_nis_ = 0.0;
  common::LowPass<double> mean_nis_;       // of the applied-or-gated vision NIS
  common::LowPass<Eigen::Vector3d> model_nis_E_;  // per E axis, of the vision NIS before the soft gate (bias adaptation)
  std::optional<Convergence> converging_;
  bool scale_converged_ = false;           // the running filter's scale met the HEALTHY criterion

  std::deque<FlowSample> pending_flow_;    // waiting for the IMU to pass their stamps
  std::deque<RangeSample> pending_range_;
  std::optional<double> last_flow_t_, last_range_t_;  // order checks
  std::optional<double> last_applied_flow_t_;
  std::optional<RangeSample> last_range_;  // the newest reading, also while not running
  std::optional<double> flow_start_t_;     // the filter started on flow here, no VO since
  bool flow_bridging_ = false;             // VO lost, held on flow (running, HEALTHY)
  bool new_map_pending_ = false;           // the VO started a new map during the flow bridge
  common::LowPass<double> floor_z_;        // [m] floor height in E from the range
  std::uint32_t flow_applied_count_ = 0, flow_rejected_count_ = 0, range_applied_count_ = 0;
  double last_flow_nis_ = 0.0;

  std::uint32_t origin_reset_count_ = 0;
  std::uint32_t vo_rejected_count_ = 0;
  std::uint32_t vo_softened_count_ = 0;
  common::RejectCounter rejects_;
  common::ForwardJumpGuard imu_jump_;  // one far-future IMU stamp must not lock the stream out
  std::vector<std::string> log_;
};

}  // namespace fusion
}  // namespace monoquad
