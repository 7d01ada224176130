# Setpoint for the position/velocity controller (thesis 3.51 to 3.53), all in frame `world`.
Header header                        # frame_id: world
geometry_msgs/Point position         # p* [m]
geometry_msgs/Vector3 velocity       # v* [m/s], feed-forward
geometry_msgs/Vector3 acceleration   # a* [m/s^2], feed-forward
float64 heading                      # desired heading proj[x_b*]: yaw [rad] about world z
float64 heading_rate                 # [rad/s], feed-forward for Omega* (thesis 3.32)
