# The pick and place of scenarios/pick_and_place.yaml under jerk limits, as a fixed
# joint-space path retimed with the jerk bounded (method: retime). The jerk-limited
# collocation takes joint targets only (no tool targets, no via points), so the path
# runs through the joint positions of the collocation plan of pick_and_place.yaml at its
# pick, lift and place points (the tool pointing down, q5 = pi/2), with one point on
# the way to each of pick and place that keeps the spline's quill d3 within its range.
# The spline through them is timed in minimum time under the same velocity and effort
# scales, the jerk limits below and effort-rate limits [N m/s, N/s for d3]. It passes
# the pick and lift points while moving (as the collocation passes its via points) and
# ends at rest with zero acceleration.
name: pick_and_place_jerk
robot: ../models/chula2.yaml
objective: minimum_time
method: retime
start: {positions: [0, 0, 0, 0, pi/2]}
path:
  - [0.1042, 0.4057, -0.08, 0.2347, 1.5708]   # on the way, the quill kept up
  - [0.3472, 1.3524, -0.2, 0.7822, 1.5708]    # pick: tool at [0.25, 0.35, 0.12]
  - [0.3472, 1.3524, -0.07, 0.7822, 1.5708]   # lift: tool at [0.25, 0.35, 0.25]
  - [-0.489, 1.1921, -0.1, -0.2143, 1.5708]   # on the way, the quill kept up
goal: {positions: [-1.0465, 1.0853, -0.2, -0.8786, 1.5708]}   # place: [0.40, -0.25, 0.12]
limits: {velocity_scale: 0.8, effort_scale: 0.9, jerk: [500, 800, 200, 2000, 2000],
         effort_rate: [400, 400, 1000, 100, 50]}
output: {rate: 100}
