beta: [1, 2]
startup: 3
vision: {enabled: maybe}
planner:
  dt: .nan
  horizon: 1e12
  method: grid
K: [1, 0]
D: ~
flight_volume: {min: [a, b, c]}
