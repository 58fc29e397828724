# The PUMA 560 swings its waist by 1.8 rad next to a wall (a vertical half-space): the
# straight-through optimum would put the forearm into the wall, so the planner folds
# the elbow on the way. The wall faces the base, 0.70 m from the waist axis.
name: puma_wall
robot: ../models/puma560.yaml
objective: minimum_time
start: {positions: [0, 0.4, -1.4, 0, 0, 0]}
goal: {positions: [1.8, 0.4, -1.4, 0, 0, 0]}
method: collocation
collocation: {scheme: hermite_simpson, intervals: 30}
obstacles:
  - {point: [0.495, 0.495, 0.0], normal: [-0.7071068, -0.7071068, 0.0], name: wall}
clearance: 0.005
output: {rate: 100}
