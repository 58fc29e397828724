# expect: 2
# message: goal.velocities: joint d3 is at its upper limit 0 m and arrives from beyond it at -0.2 m/s
robot: ../../models/chula2.yaml
start: {positions: [0, 0, -0.2, 0, 0]}
goal: {positions: [1.5, -1.0, 0, 1.0, 0.5], velocities: [0, 0, -0.2, 0, 0]}
