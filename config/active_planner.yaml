# Active-SLAM planner (thesis chapter 6; docs/planning.md). Loaded as active_planner's private
# parameters by launch/include/planner.launch.
active: true              # false: the goal is passed through as a minimum-jerk setpoint
frames:
  world: world
  vision: vision
# Goals outside this box are rejected with a message: world, whose origin is the VO's
# (re)initialisation point (the hand-hold pose), as the controller's volume (controller.yaml).
flight_volume:
  min: [-10.0, -10.0, -0.8]
  max: [10.0, 10.0, 3.0]
passive:
  speed: 0.3              # [m/s] cruise speed of the minimum-jerk passthrough
  min_duration: 1.0       # [s]
max_position_std: 0.5     # [m] /odom covariance above this (or zero, or NaN): "no covariance"
markers: true             # planner/markers (off saves the message on a loaded CPU)
deadline_in_sim: false    # on /use_sim_time the whole budget is planned (a lockstep run stays reproducible)
planner:
  dt: 0.2                 # [s] planning step (thesis delta t)
  a_max: 1.0              # [m/s^2] per axis, (6.17)
  v_max: 0.5              # [m/s] per axis, (6.18)
  goal_weight: 1.0        # w of (6.2) [1]
  horizon: 3              # steps of look-ahead (1 = the thesis' one step)
  budget: 100             # cost evaluations per cycle
  time_budget: 0.005      # [s] wall time per cycle; the best point so far when it runs out
  method: hoo             # hoo | grid | random
  max_points: 100         # map points per cycle at most (thinned evenly, weighted up)
  seed: 1
  hoo:
    nu1: 0.03             # v1 of (6.22), reward units
    rho: 0.0              # rho of (6.22); 0 = 2^(-1/D)
    exploration: 0.0      # factor on sqrt(2 ln i / v): the cost is deterministic
    sample_centre: true   # a node's action is its centre (false: uniform in it, thesis)
  quality:
    pixel_sigma: 1.0      # [px] tracking noise R_ck
    prior_sigma: 3.0      # [m] prior; Tr = 27 m^2 when track is lost
    image_border: 4.0     # [px]
    m_min: 40.0           # (6.15) in expected recognised map points, track_model points or no share known (tuned at 1.5 m)
    m_max: 90.0
    track_mixture: true   # P* = p_t P_track + (1 - p_t) P_prior (false: thesis' I = p_t sum)
    track_model: share    # p_t in the share of the view on mapped texture (route grid); points: in m (m_min, m_max)
    share_min: 0.3        # (6.15) in the textured share of the view: p_t = 0 at and below
    share_max: 0.4        # p_t = 1 at and above
    angle_sigma: 0.6      # [rad] recognition vs change of viewing angle
    scale_sigma: 0.5      # [ln] recognition vs change of scale
  route:                  # global route the local search follows (docs/planning.md)
    enabled: true
    cell: 0.3             # [m] coverage grid
    margin: 3.0           # [m] searched around the vehicle and the goal
    unknown_share: 0.5    # expected textured share of ground never seen
    min_share: 0.4        # predicted textured share of the view: below, block_cost per metre
    good_share: 0.52      # at and above: 1 per metre
    share_cost: 3.0       # extra cost per metre at min_share
    block_cost: 50.0
    lookahead: 1.0        # [m] along the route: the local search's goal
    border: 10.0          # [px] inside the part of the image the VO maps (learned from its maps)
    view_samples: 5       # rays per side of the predicted view (5: the VO emulator's sampling)
