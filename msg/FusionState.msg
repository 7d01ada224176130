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
