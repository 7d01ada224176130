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
