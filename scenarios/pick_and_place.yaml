# Pick and place in task space with the tool pointing down. Chula 2's approach axis is
# the x axis of frame 5 (along the last link); it points straight down (tool_axis
# [0, 0, -1]) when q5 = +pi/2. Pointing down, the tool reaches heights 0.07 m to 0.32 m
# (0.40 m column + quill d3 in [-0.25, 0] m - 0.08 m last link) at 0.22 m to 0.55 m
# from the base axis. The start is the arm stretched out with the tool down; the tool
# then passes down to the pick point, up above it, and ends at the place point, at rest.
# Via points are passed at free times, with free velocities.
name: pick_and_place
robot: ../models/chula2.yaml
objective: minimum_time
start: {positions: [0, 0, 0, 0, pi/2]}
via:
  - {tool_position: [0.25, 0.35, 0.12], tool_axis: [0, 0, -1]}   # pick
  - {tool_position: [0.25, 0.35, 0.25], tool_axis: [0, 0, -1]}   # lift
goal: {tool_position: [0.40, -0.25, 0.12], tool_axis: [0, 0, -1]} # place
limits: {velocity_scale: 0.8, effort_scale: 0.9}
collocation: {scheme: hermite_simpson, intervals: 60}
output: {rate: 100}
obstacles:
  - {center: [0.40, 0.05, 0.05], radius: 0.05}   # a ball between pick and place: avoided
