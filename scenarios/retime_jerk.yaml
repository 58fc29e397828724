# The fixed joint-space path of scenarios/retime.yaml timed under jerk limits: the
# minimum-time timing of the spline through the start, the waypoints and the goal, with
# the path's jerk a piecewise-constant control (the jerk-limited retiming, seeded by
# TOPPRA's profile), at rest with zero acceleration at both ends. Jerk limits
# [rad/s^3, m/s^3 for d3] per joint.
name: retime_jerk
robot: ../models/chula2.yaml
objective: minimum_time
method: retime
start: {positions: [0, 0, 0, 0, 0]}
path:
  - [0.4, -0.6, -0.05, 0.2, 0.3]
  - [1.0, -0.3, -0.12, 0.6, 0.6]
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
limits: {jerk: [500, 800, 200, 2000, 2000]}
retime: {gridpoints: 200}
output: {rate: 100}
