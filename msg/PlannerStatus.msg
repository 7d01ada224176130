# Active-SLAM planner status (thesis chapter 6; docs/planning.md).
Header header
bool active                        # planner steering (false: goals passed through, minimum jerk)
float64 predicted_trace_cov        # predicted Tr(P*) at the chosen point [m^2]
float64 current_trace_cov          # predicted Tr(P*) at the current pose [m^2] (thesis 6.5 trends)
float64 expected_points            # expected recognised map points m at the current pose (6.15)
float64 view_share                 # share of the view on mapped texture at the current pose (route grid; -1: unknown)
geometry_msgs/Point route_target   # the local search's goal: route lookahead along the route [m], world
float64 route_length               # [m] of the route to the goal (the straight line without a route)
float64 trace_term                 # cost (6.2): mean Tr(P*) over the planned steps [m^2]
float64 goal_term                  # cost (6.2): mean goal term over the planned steps [m^2]
geometry_msgs/Point chosen_point   # next action point [m], world
geometry_msgs/Point goal           # goal in use [m], world
float64 plan_time                  # [s] wall time of the last plan
uint32 iterations                  # cost evaluations of the last plan
uint32 points_used                 # map points the last plan considered
bool deadline_hit                  # the last plan ran out of time (best point so far used)
string fallback                    # none; empty_map, no_covariance, bad_input: straight-line step;
                                   # vo_relocalizing: braking to hold; no_goal,
                                   # estimate_not_healthy: status only, no setpoint
uint32 deadline_count              # plans cut short since start
uint32 rejected_inputs             # inputs dropped since start (NaN, wrong frame, out of volume)
