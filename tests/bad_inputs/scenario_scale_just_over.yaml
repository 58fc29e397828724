# expect: 2
# message: limits.effort_scale: must be at most 1, got 1.0000001
robot: ../../models/chula2.yaml
limits: {effort_scale: 1.0000001}
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
