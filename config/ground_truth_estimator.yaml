# ground_truth_estimator (sim/nodes/ground_truth_estimator.cpp): the estimator chain replaced
# by the simulator's truth (estimator:=ground_truth), behind the estimators' topics.
frames:
  world: world        # frame_id of odom (as position_fuser's)
  body: base_link     # child_frame_id of odom and of the TF it broadcasts
