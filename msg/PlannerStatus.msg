# Active-SLAM planner status (thesis chapter 6).
Header header
bool active                        # planner steering (false: goals passed straight through)
float64 predicted_trace_cov        # predicted Tr(P) of the pose at the chosen point [m^2]
geometry_msgs/Point chosen_point   # next action point [m], world
float64 plan_time                  # [s] wall time of the last plan
uint32 iterations                  # tree-search iterations of the last plan
