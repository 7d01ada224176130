# Status of the simulator (quad_sim, /sim/status, 10 Hz sim time): bad input, lockstep waits.
Header header
bool held                        # kinematic mode: the body follows the scripted hand/trajectory
bool crashed
uint32 commands_rejected         # /motor_command dropped as malformed (NaN/Inf, out of range, bad stamp)
uint32 commands_disarmed         # /motor_command with armed = false (motors stopped)
uint32 command_timeouts          # times the last valid command expired (zero thrust)
uint32 lockstep_timeouts         # lockstep waits that gave up after lockstep/timeout
float32[4] thrust                # [N] current rotor thrusts 1..4
float64 real_time_factor         # sim seconds per wall second since start
