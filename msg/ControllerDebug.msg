# Intermediate signals of the cascaded controller (thesis figure 3.5), for tuning and plots.
Header header
geometry_msgs/Vector3 accel_desired        # a* after the thrust limit [m/s^2], world
float64 thrust_desired                     # T*_total [N]
geometry_msgs/Quaternion attitude_desired  # R* as a quaternion, world <- base_link
geometry_msgs/Vector3 attitude_error       # e_R (thesis 3.29)
geometry_msgs/Vector3 rate_error           # e_Omega [rad/s] (thesis 3.31)
geometry_msgs/Vector3 moment_desired       # M* [N m], base_link
float64 thrust_limit_beta                  # beta of (3.46); 1 when the limit is inactive
