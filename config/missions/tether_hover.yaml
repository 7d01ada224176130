# sim_flight scenario:=tether_hover: the hover mission (config/missions/hover.yaml) on the tether:
# climb 0.5 m, hold.
mission:
  name: tether_hover
  start_delay: 2.0
  speed: 0.25
  ramp_time: 1.0
  blend_corners: true
  waypoints: [0.0, 0.0, 0.5, 48.0]
  end_hold: 2.0
