# Flight state machine of the controller (thesis figures 5.11 and 5.24).
Header header
uint8 STATE_DISARMED=0
uint8 STATE_ARMED=1             # armed by the user, waiting for a healthy estimate
uint8 STATE_LAUNCH=2            # hand launch: holding the launch point, spinning up
uint8 STATE_POSITION_HOLD=3
uint8 STATE_TRACKING=4          # following /setpoint
uint8 STATE_OPEN_LOOP_HOVER=5   # estimate lost: attitude-level hover (thesis 5.2.3)
uint8 STATE_LANDING=6           # estimate not back in time: descending at a safe rate
uint8 state
string state_name
uint8 LED_OFF=0
uint8 LED_SOLID=1
uint8 LED_SLOW_BLINK=2
uint8 LED_FAST_BLINK=3
uint8 LED_DOUBLE_BLINK=4
uint8 led_pattern
bool attitude_loop_engaged
bool acceleration_loop_engaged
bool position_loop_engaged
geometry_msgs/Vector3 position_error   # p - p* [m], world
uint32 rejected_input_count            # inputs dropped as malformed (NaN, stale)
uint32 clamped_setpoint_count          # setpoints clamped to the flight volume / speed limits
uint32 origin_reset_count              # fusion origin resets the controller has followed
bool imu_failsafe                      # no valid /imu/data for imu/timeout: motors off (docs/control.md)
bool button_pressed                    # the last /button sample taken; a status goes out at once on each change (the lockstep's handshake, docs/architecture.md)
