// Attitude filter: the orientation half of the thesis' visual-inertial fusion (chapter 4.3).
// One step per IMU sample on q_ES: gyro propagation with the bias-corrected rate, a gradient
// step towards gravity (normalised above a knee), an integral gyro-bias estimate, and, when a VO orientation
// newer than the last one is available, a heading-only correction from the vision field
// (roll and pitch come from the IMU alone) and a gyro-bias correction from the VO's relative
// rotation (no absolute tilt in it). No ROS: the node src/nodes/attitude_filter.cpp only
// translates messages.
//
// The state is a common::Quat, the additive 4-vector form, and not an Eigen::Quaterniond as
// elsewhere: thesis (4.14) integrates qdot as a 4-vector (q += qdot dt, then normalised) and the
// gradient step (4.15) subtracts beta times a direction in that 4-space (the Jacobians of
// field_objectives.h are d f / d q by component). Figures: docs/attitude.md.
#pragma once

#include <cstdint>
#include <deque>

#include <Eigen/Core>

#include "monoquad/common/constants.h"
#include "monoquad/common/input_guard.h"
#include "monoquad/common/params.h"
#include "monoquad/common/rotation.h"
#include "monoquad/common/time_buffer.h"

namespace monoquad {
namespace attitude {

using common::Quat;

struct AttitudeParams {
  // Gravity step gain after start-up [rad/s]: the tilt correction rate is at most 2 beta.
  // Small, so linear acceleration (hand-held 1-2 m/s^2) barely tilts the estimate.
  // thesis (4.15), (4.17)
  double beta = 0.003;
  // Below this error angle [rad] the step is proportional to the error instead of normalised
  // (4.16): rate 2 beta (error / knee). The pure normalised step is a bang-bang corrector whose
  // pull back to the vertical, when linear acceleration dominates the error direction, is only
  // 2 beta / (|a_lin| / g): its tilt error under hand-held motion is several times larger.
  double knee = 10.0 * common::kDegToRad;
  // Gyro-bias integral gain on the gravity error (tilt axes). thesis (4.22), (4.24)
  // A bias error db leaves a tilt error db knee / (2 beta): larger zeta follows the gyro bias
  // random walk better but takes more hand-held linear acceleration for bias. While the VO runs
  // its relative rotation (vision_rate_gain) keeps the bias and zeta hardly matters; this is the
  // gain for VO dropouts and flights without vision.
  double zeta = 0.0001;
  // Start-up: the gravity gain ramps linearly from startup_beta down to beta over
  // startup_time [s] (fast convergence from any attitude, as x-io Fusion's initialisation).
  // It ends early once converged at rest (power-on on the ground): a high gain still running
  // when the motion starts would follow the linear acceleration and leave a tilt error that
  // the small final gain removes only with time constant knee / (2 beta).
  double startup_beta = 5.0;
  double startup_time = 1.0;
  // Bias acquisition: when the power-on rest was too short to measure the bias, beta and
  // zeta start at acquire_beta / acquire_zeta after start-up and ramp down linearly to beta /
  // zeta over acquire_time [s], so an unknown bias is found within about that time.
  double acquire_beta = 0.02;
  double acquire_zeta = 0.005;
  double acquire_time = 60.0;
  // Heading step gain [rad/s] (correction rate 2 beta_vision) and bias gain of the vision
  // field (axis along gravity); applied once per VO orientation, scaled by the VO interval.
  double beta_vision = 0.05;
  double knee_vision = 5.0 * common::kDegToRad;
  double zeta_vision = 0.002;
  // Gyro-bias gain [1/s] on the VO's relative rotation, all three axes: since the VO
  // orientation about vision_rate_baseline [s] earlier the VO turned by dq_VS and the
  // bias-corrected gyro alone by dq_gyro; their difference is (bias error) x (interval), with
  // no absolute tilt in it. A bias error then decays at this rate, so the gyro bias random
  // walk no longer drives a tilt error (it would stay at lag x knee / (2 beta) under the slow
  // gravity step). Vision still never tilts the estimate: it only calibrates the gyro that
  // propagates it. The baseline spreads the VO noise: consecutive frames would kick the bias by
  // gain x noise at every frame.
  double vision_rate_gain = 0.5;
  double vision_rate_baseline = 0.5;
  // A difference larger than this [rad] is a VO glitch, counted and not used.
  double vision_rate_outlier = 2.0 * common::kDegToRad;
  bool vision_enabled = true;
  // VO orientations skipped after a (re)initialisation before V -> E is learnt: the first
  // poses of a fresh map are the unreliable ones (thesis 5.2.2 waits for 20 before its EKF).
  int vision_settle = 10;
  // V -> E is the mean heading offset over this many VO orientations after the settle ones:
  // a single one would keep its own noise as a heading offset for good.
  int vision_align = 20;
  // A VO interval longer than this [s] (dropout) is clipped so one sample never turns heading
  // by more than 2 beta_vision vision_max_dt, and restarts the rotation comparison.
  double vision_max_dt = 0.1;
  // Accelerometer samples with | |a|/g - 1 | above this (hard manoeuvres, impacts) are not
  // used for the gravity step.
  double accel_norm_tolerance = 0.15;
  // Gaps longer than max_gap [s] restart the integration step instead of integrating one
  // giant dt; a time jump backwards by more than reinit_jump [s] (bag loop) reinitialises.
  double max_gap = 0.1;
  double reinit_jump = 1.0;
  // Past orientations kept for matching delayed VO stamps [s].
  double history = 0.5;
  // |bias| estimate limit [rad/s].
  double bias_limit = 0.2;
  // Initialise tilt from the first accelerometer sample (heading 0) rather than identity.
  bool init_from_accel = true;
  // Power-on rest: while the vehicle has not moved since initialisation (every gyro sample
  // within rest_gyro [rad/s] of the mean gyro since then, every accelerometer sample within
  // rest_accel [m/s^2] of the mean), the gyro mean is the bias, including the heading axis
  // that nothing else observes before the VO runs. The running mean is used from the start;
  // a rest shorter than rest_time [s] counts as none (acquisition from zero).
  double rest_gyro = 0.6 * common::kDegToRad;
  double rest_accel = 0.5;
  double rest_time = 0.25;
  // Converged once start-up is over and the low-passed gravity error (vector, so linear
  // acceleration averages out) is below converge_angle [rad], time constant converge_tau [s].
  double converge_angle = 2.0 * common::kDegToRad;
  double converge_tau = 0.5;
  // Orientation covariance model [rad], [rad/s]: tilt sigma when converged, heading sigma
  // right after a vision update growing by heading_drift per second without one, and the
  // sigma reported before convergence.
  double tilt_sigma = 0.5 * common::kDegToRad;
  double heading_sigma = 1.0 * common::kDegToRad;
  double heading_drift = 0.3 * common::kDegToRad;
  double unconverged_sigma = 30.0 * common::kDegToRad;
};

// Reads and validates every parameter (angles in the file in degrees, names ending _deg).
AttitudeParams loadAttitudeParams(common::ParamReader& reader);

class AttitudeFilter {
 public:
  enum class ImuResult {
    kUpdated,      // one filter step done
    kRestarted,    // first sample, or after a gap, a time jump or a reinitialisation: no dt
    kRejected,     // dropped (bad values, duplicate stamp), state untouched
  };

  explicit AttitudeFilter(const AttitudeParams& params);

  // Full reset: start-up again from `q_ES` (or from the next accelerometer sample when
  // init_from_accel), bias zero, vision alignment forgotten.
  void reset();
  void reset(const Quat& q_ES);

  // One IMU sample at time t [s]: gyro [rad/s] and accelerometer [m/s^2] in S.
  ImuResult addImu(double t, const Eigen::Vector3d& gyro_S, const Eigen::Vector3d& accel_S);

  // A VO orientation q_VS with its image stamp t [s]. Used once the IMU has passed t, against
  // the filter's orientation at t; only if newer than the last one used. Returns false when
  // rejected (bad values, not newer, older than the history).
  bool addVision(double t, const Quat& q_VS);
  // The VO (re)initialised its map (VoStatus.reset_count changed): the heading relation
  // V -> E is re-learnt from the next VO orientation instead of jumping.
  void notifyVisionReset();

  const Quat& q_ES() const { return q_ES_; }
  const Eigen::Vector3d& gyroBias_S() const { return bias_S_; }
  // Last bias-corrected gyro rate [rad/s], thesis (4.23).
  const Eigen::Vector3d& correctedRate_S() const { return omega_c_S_; }
  bool initialised() const { return initialised_; }
  bool startingUp() const { return !initialised_ || !startup_done_; }
  bool converged() const { return converged_; }
  bool visionAligned() const { return vision_aligned_; }
  // Still at rest since initialisation (power-on bias learning active).
  bool restingSinceInit() const { return resting_since_init_; }
  // Orientation covariance, row major about the E axes (roll, pitch about x, y; heading z).
  Eigen::Matrix3d orientationCovariance() const;
  // Current gravity-step and bias gains (start-up and acquisition ramps included).
  double currentBeta() const;
  double currentZeta() const;

  // Dropped inputs by kind: nonfinite_imu, zero_accel, duplicate_stamp, bad_vision,
  // vision_not_newer, vision_too_old, vision_before_converged; time_backwards is counted
  // here too (that sample restarts the step or, beyond reinit_jump, reinitialises).
  const common::RejectCounter& rejects() const { return rejects_; }
  // Accelerometer samples kept out of the gravity step (far from 1 g), time gaps that
  // restarted the step, reinitialisations, vision updates and alignments.
  std::uint64_t accelRejected() const { return accel_rejected_; }
  std::uint64_t gapsRestarted() const { return gaps_restarted_; }
  std::uint64_t reinitialisations() const { return reinitialisations_; }
  std::uint64_t visionUpdates() const { return vision_updates_; }
  std::uint64_t visionAlignments() const { return vision_alignments_; }
  std::uint64_t visionRateUpdates() const { return vision_rate_updates_; }

  const AttitudeParams& params() const { return params_; }

 private:
  // Past orientation with the heading corrections applied up to then, so a late VO sample
  // is compared with the past orientation as corrected since.
  struct PastAttitude {
    Quat q_ES;
    double heading_correction;
    Quat q_gyro;  // bias-corrected gyro alone, integrated from initialisation (frame arbitrary)
  };
  struct PastInterpolation {
    static PastAttitude interpolate(const PastAttitude& a, const PastAttitude& b, double s);
  };
  struct VisionSample {
    double t;
    Quat q_VS;
  };

  void initialiseAt(double t, const Eigen::Vector3d& accel_S);
  void updateRestBias(double dt, const Eigen::Vector3d& gyro_S, const Eigen::Vector3d& accel_S);
  void step(double dt, const Eigen::Vector3d& gyro_S, const Eigen::Vector3d& accel_S, double accel_norm);
  void processPendingVision();
  void applyVision(double t, const Quat& q_VS);
  void applyVisionRate(double t, const Quat& q_VS, const Quat& q_gyro);

  AttitudeParams params_;
  Quat q_init_;
  bool have_q_init_ = false;

  bool initialised_ = false;
  double t_last_ = 0.0;
  Quat q_ES_;
  Eigen::Vector3d bias_S_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_c_S_ = Eigen::Vector3d::Zero();
  double startup_elapsed_ = 0.0;
  bool startup_done_ = false;
  double acquire_left_ = 0.0;  // [s] of bias acquisition still to run
  bool resting_since_init_ = true;
  double rest_elapsed_ = 0.0;
  Eigen::Vector3d rest_gyro_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rest_accel_sum_ = Eigen::Vector3d::Zero();
  std::uint64_t rest_samples_ = 0;
  Eigen::Vector3d gravity_error_lp_ = Eigen::Vector3d::Zero();
  bool converged_ = false;
  bool tilt_settled_ = false;  // low-passed gravity error below converge_angle

  common::TimeBuffer<PastAttitude, PastInterpolation> history_;
  double heading_correction_ = 0.0;  // sum of heading corrections applied [rad]
  std::deque<VisionSample> pending_vision_;
  bool vision_aligned_ = false;
  int vision_seen_ = 0;               // VO orientations since the last (re)initialisation
  Eigen::Vector2d align_sum_ = Eigen::Vector2d::Zero();  // sum of (cos, sin) heading offsets
  int align_count_ = 0;
  double heading_EV_ = 0.0;          // yaw of V in E learnt at alignment [rad]
  double t_last_vision_ = -1e300;    // stamp of the last VO orientation accepted
  double t_last_vision_update_ = -1e300;
  double t_last_heading_fix_ = 0.0;  // for the heading covariance
  Quat q_gyro_;                      // see PastAttitude::q_gyro
  // VO orientations of the last vision_rate_baseline with the gyro-only orientation at their
  // stamps, oldest first: the references the rotation is compared over.
  struct RateReference {
    double t;
    Quat q_VS;
    Quat q_gyro;
  };
  std::deque<RateReference> rate_refs_;

  common::RejectCounter rejects_;
  std::uint64_t accel_rejected_ = 0;
  std::uint64_t gaps_restarted_ = 0;
  std::uint64_t reinitialisations_ = 0;
  std::uint64_t vision_updates_ = 0;
  std::uint64_t vision_alignments_ = 0;
  std::uint64_t vision_rate_updates_ = 0;
};

}  // namespace attitude
}  // namespace monoquad
