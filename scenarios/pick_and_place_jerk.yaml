# The pick and place of scenarios/pick_and_place.yaml under jerk and effort-rate limits:
# the same task-space motion (the tool pointing down passes down to the pick point, up
# above it, and ends at the place point, at rest with zero acceleration), planned by the
# collocation with the jerk and effort rate as constraints (docs/jerk.md). The via
# points are passed at free times with free velocities and accelerations, the tool
# targets reached by the NLP itself. Jerk limits [rad/s^3, m/s^3
# for d3] and effort-rate limits [N m/s, N/s for d3] per joint.
name: pick_and_place_jerk
robot: ../models/chula2.yaml
objective: minimum_time
start: {positions: [0, 0, 0, 0, pi/2]}
via:
  - {tool_position: [0.25, 0.35, 0.12], tool_axis: [0, 0, -1]}   # pick
  - {tool_position: [0.25, 0.35, 0.25], tool_axis: [0, 0, -1]}   # lift
goal: {tool_position: [0.40, -0.25, 0.12], tool_axis: [0, 0, -1]} # place
limits: {velocity_scale: 0.8, effort_scale: 0.9, jerk: [500, 800, 200, 2000, 2000],
         effort_rate: [400, 400, 1000, 100, 50]}
collocation: {intervals: 60}
output: {rate: 100}
