// The position fuser's parameters (config/position_fuser.yaml, docs/fusion.md).
#pragma once

#include "monoquad/common/params.h"
#include "monoquad/fusion/scale_handover.h"
#include "monoquad/fusion/scale_kf.h"

namespace monoquad {
namespace fusion {

// Optical-flow velocity and range aiding (docs/flow.md). Without flow/range input nothing changes.
struct FlowAidingParams {
  double timeout = 0.1;          // [s] flow counts as healthy while its last applied sample is this recent
  double gate_nis = 13.82;       // 2-dof chi-square 99.9 %
  double max_bridge = 60.0;      // [s] longest VO outage held on flow (its drift grows with time)
  double range_std = 0.01;       // [m] range noise ...
  double range_rel_std = 0.005;  // ... plus this fraction of the range
  double range_gate_nis = 10.83; // 1-dof chi-square 99.9 %
  double floor_gain = 0.05;      // running mean of the floor height learnt from the range while the VO is healthy
  Eigen::Vector3d range_axis_S = Eigen::Vector3d(0.0, 0.0, -1.0);  // the beam in the IMU frame
  // Start the filter on flow and range before any VO (close-to-ground take-off, docs/flow.md):
  // HEALTHY on the flow bridge from the first flow velocity with a range reading at most
  // start_range_age old; the first VO map then starts as a new map on the bridge.
  bool start_without_vo = false;
  double start_range_age = 0.1;  // [s]
};

// Adaptive bias random walk (not in the thesis, docs/fusion.md): an IMU bias step (or the tilt
// error a gyro bias step leaves in q_ES) makes the VO disagree more and more with a filter whose
// bias may only creep; the soft gate then weights the VO down and the filter drifts off it. Along
// each E axis where the running mean of the vision NIS component (before that softening) is above
// nis / 3, sigma_b is multiplied by (mean / (nis / 3))^2, at most by max_factor: the bias follows
// the step within about a second. A VO jump is hard-gated (NIS above init_gate_nis) and does not count.
struct BiasAdaptParams {
  double nis = 6.0;          // of the 3-dof vision NIS (3 expected); a third of it per axis
  double gain = 0.5;         // first-order mean over ~2 VO frames
  double max_factor = 1000.0;  // sigma_b at most this many times its value
};

struct FuserParams {
  KfNoise noise;
  BiasAdaptParams bias_adapt;
  FlowAidingParams flow;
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
  ScaleHandoverParams handover;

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
  // [s] a re-initialisation within this time of a VO loss starts from the velocity and
  // acceleration of the IMU-only propagation (not published) that runs after the loss; a later
  // one (up to handover.max_bridge, for the camera height) from its accelerometer bias only.
  double inertial_bridge = 5.0;
  double max_imu_gap = 0.1;              // [s] a longer IMU gap -> lost
  double latency_filter_gain = 0.1;      // first-order filter on the measured VO latency
};

// Reads the parameters (names as in config/position_fuser.yaml), validated against their ranges.
FuserParams loadFuserParams(common::ParamReader& reader);

}  // namespace fusion
}  // namespace monoquad
