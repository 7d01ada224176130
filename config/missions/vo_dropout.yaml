# sim_flight scenario:=vo_dropout: climb 0.5 m and hold while the camera blacks out; the
# controller flies open loop (thesis 5.2.3) and re-anchors after the re-initialisation, the
# mission pauses meanwhile and continues relative to the new hold point.
mission:
  name: vo_dropout
  start_delay: 2.0
  speed: 0.25
  ramp_time: 1.0
  waypoints: [0.0, 0.0, 0.5, 40.0]
  end_hold: 2.0
