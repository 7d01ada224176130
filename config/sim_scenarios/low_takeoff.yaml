# Flight scenario "low_takeoff" (format: docs/sim.md; issue 17, docs/flow.md): close-to-ground
# take-off and landing on optical flow and range. Run with flow:=true flow_takeoff:=true.
# The hand holds the vehicle 0.3 m above the floor, the button is pressed at 4 s and the hand
# lets go 1 s later; config/missions/low_takeoff.yaml climbs to 1 m, flies, and descends to the
# floor. The VO is unavailable below 0.5 m: stated here, not left to chance, as two main-camera
# blackouts (no image, no camera_info; the flow camera runs on) from the start until the climb
# has passed 0.5 m, and from 28.5 s (the descent starts at 1 m) to the end. The mission has no
# land command: it descends into the floor (the flow and the range hold to a few cm, where the
# range finder's span ends), and the user holds the button on the floor (thesis 5.4: a long
# press disarms).
duration: 42.0
world: config/worlds/fine_floor.yaml   # texture at the flow camera's scale down to a few cm
motion:
  type: hand_hold
  origin: [0.0, 0.0, 0.3]
  yaw0_deg: 0.0
  rest: 2.0              # [s] still after power-on (the attitude filter measures the gyro bias)
  hold_wiggle: 0.03      # [m] a gentle hold
  hold_frequency: 0.7    # [Hz]
  hold_tilt_deg: 3.0
release:
  on_button: true
  delay: 1.0             # [s] after the press
buttons:                 # pressed during [time, time + duration): short = press, long = hold
  - {time: 4.0, duration: 0.2}
  - {time: 36.5, duration: 3.0}   # on the floor: the user disarms
camera_blackouts:        # the VO unavailable below 0.5 m (see config/missions/low_takeoff.yaml for the times)
  - {start: 0.0, duration: 8.5}
  - {start: 28.5, duration: 14.0}
