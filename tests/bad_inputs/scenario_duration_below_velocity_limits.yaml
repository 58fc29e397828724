# expect: 3
# message: the duration 0.2 s is too short: the velocity limits alone need at least 0.5 s
# message: joint q1 must move 1.5 rad at a velocity limit of 3 rad/s
robot: ../../models/chula2.yaml
objective: minimum_torque
duration: 0.2
start: {positions: [0, 0, 0, 0, 0]}
goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}
