# Per-frame status of the visual odometry (real VO or the simulator's emulator).
Header header                 # stamp: image stamp of the frame this status describes
uint8 STAGE_PAUSED=0          # not started or waiting for /vo/reset
uint8 STAGE_INITIALIZING=1    # building the first map (needs parallax)
uint8 STAGE_TRACKING=2        # pose valid
uint8 STAGE_RELOCALIZING=3    # tracking lost, trying to relocalise (pose not valid)
uint8 STAGE_LOST=4            # relocalisation given up; needs /vo/reset
uint8 stage
float32 tracking_quality      # [0, 1]: 1 = as many tracked features as wanted
uint32 n_tracked_features     # features matched in this frame
uint32 n_map_points           # points in the local map
uint32 n_keyframes
float32 scene_depth           # [VO units] mean depth of the tracked points along the optical axis
                              # (0: unknown); the fuser's scale hand-over across re-initialisations
float32 processing_time       # [s] wall time spent on this frame
uint32 frame_count            # frames processed since start
uint32 reset_count            # map (re)initialisations since start
uint32 rejected_inputs        # inputs dropped since start (NaN, time going backwards, duplicates)
