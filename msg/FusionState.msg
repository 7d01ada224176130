# State of the position fuser (thesis 4.4 and the robust integration of 5.2).
Header header
uint8 PHASE_WAITING=0        # no VO yet, or waiting for the VO to (re)initialise
uint8 PHASE_INITIALISING=1   # collecting consecutive good VO measurements / scale converging
uint8 PHASE_HEALTHY=2        # /odom is valid for control
uint8 PHASE_LOST=3           # VO lost or filter unhealthy; re-initialisation requested
uint8 phase
float64 scale                # lambda: unscaled VO units per metre (pbar = lambda p, thesis 4.27)
float64 scale_variance       # [(VO units/m)^2]
geometry_msgs/Vector3 accel_bias   # b_S [m/s^2], IMU frame
float64 time_since_vo        # [s] since the last accepted VO measurement
float64 vo_latency           # [s] measured VO latency (arrival - image stamp), filtered
uint32 origin_reset_count    # incremented at every (re)initialisation: the origin moved
uint32 vo_rejected_count     # VO measurements rejected by the innovation gate
uint32 bad_input_count       # inputs dropped as malformed (NaN, out of order, duplicate)
float64 position_std         # [m] sqrt(trace(P_pp))
# Why the phase is what it is (docs/fusion.md "Robust integration"):
string phase_reason          # the reason given at the last phase change
float64 scale_rel_std        # std(lambda)/lambda of the running filter
float64 scale_rel_std_needed # INITIALISING -> HEALTHY needs scale_rel_std below this ...
float64 mean_vision_nis      # ... and the running mean of the vision NIS (3 expected) ...
float64 max_mean_nis         # ... below this ...
float64 converged_for        # [s] ... held this long (converged_hold) with a steady scale
float64 last_vision_nis      # NIS of the last VO measurement
uint32 vo_softened_count     # VO applied with inflated noise by the soft innovation gate
uint32 consecutive_good_vo   # good VO in a row before the filter starts ...
uint32 init_good_count       # ... needed to start (thesis 5.2.2)
uint8 vo_stage               # the VO's last VoStatus.stage (VoStatus.STAGE_*)
bool scale_handed_over       # the running filter's scale came from the camera-height hand-over
uint32 handover_count        # scale hand-overs since start
# Optical-flow and range aiding (docs/flow.md; all zero/false without flow input):
bool flow_healthy            # a flow velocity was applied within flow/timeout
bool flow_bridging           # VO lost or starting a new map: HEALTHY held on flow and range
bool scale_converged         # the running filter's scale met the HEALTHY criterion
uint32 flow_applied_count    # flow velocities applied ...
uint32 flow_rejected_count   # ... and gated out (2-dof innovation gate)
uint32 range_applied_count   # range updates applied (only while the VO is lost)
float64 last_flow_nis        # NIS of the last flow velocity (2 expected)
