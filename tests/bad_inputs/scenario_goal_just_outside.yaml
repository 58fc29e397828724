# expect: 2
# message: goal.positions: joint q1 = 2.61800001 rad is outside its range [-2.618, 2.618] rad
# message: 1e-09 is accepted and clipped
robot: ../../models/chula2.yaml
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [2.61800001, -1.0, -0.15, 1.0, 0.5]}
