# Per flow-camera frame, from the flow node (docs/flow.md).
uint8 OK = 0           # velocity published on flow/twist
uint8 FIRST_FRAME = 1  # no previous frame (start, or after a gap)
uint8 LOW_QUALITY = 2  # too few consistent points (texture-less floor, blur): no velocity
uint8 NO_RANGE = 3     # no valid range: flow measured, not scaled
uint8 BAD_INPUT = 4    # image, gyro or stamp rejected

std_msgs/Header header
uint8 status
float32 quality             # [0, 1] fraction of the grid tracked consistently (min_quality needed)
uint16 tracked              # grid points Lucas-Kanade tracked
uint16 inliers              # ... consistent with the median flow
float32 range               # [m] the range used (NaN: none valid)
float32 flow_x              # [px] mean raw flow of the inliers over the frame interval
float32 flow_y
float32 rotation_x          # [px] the part of it due to the gyro's rotation
float32 rotation_y
float32 dt                  # [s] frame interval
float32 process_time        # [s] wall time of the update
uint32 bad_input_count
